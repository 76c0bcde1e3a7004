//! Figures 1B/S1 and 1C: the phase diagram and what it implies for the solid area fraction and the area.

use phase::{
    equilibrium_area::relative_equilibrium_area_equal_kappa,
    liquidus::{LiquidusModel, PaperPolynomial},
    LiquidusTable, Membrane, SolidFraction,
};

use crate::{
    error::XtaskError,
    output::Csv,
    plot::{Chart, Draw, Figure, Series, PALETTE},
    report::Report,
};

use super::{Options, COMPOSITIONS_WT};

/// Figure 1B / S1: the liquidus table and both fits.
pub(super) fn fig1b(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    let table = LiquidusTable::embedded();
    let mono = phase::default_liquidus();
    let poly = PaperPolynomial::fit(&table)?;
    let mut data = Csv::new(&["dppc_mole_fraction", "t_liquidus_c", "t_std_c"]);
    for p in table.points() {
        data.row(&[
            p.dppc_mole_fraction,
            p.t_liquidus_c,
            p.t_std_c.unwrap_or(f64::NAN),
        ]);
    }
    data.write(&opts.out.join("fig1b_liquidus_data.csv"))?;
    let mut fits = Csv::new(&[
        "temperature_c",
        "monotone_fluid_mole_fraction",
        "polynomial_fluid_mole_fraction",
    ]);
    let (lo, hi) = mono.valid_range_c();
    let n = 480;
    for i in 0..=n {
        let t = lo + (hi - lo) * i as f64 / n as f64;
        // Where the polynomial is invalid it has no value: the cell is left empty (NaN in the row).
        fits.row(&[
            t,
            mono.fluid_mole_fraction(t)?,
            poly.fluid_mole_fraction(t).unwrap_or(f64::NAN),
        ]);
    }
    fits.write(&opts.out.join("fig1b_liquidus_fits.csv"))?;
    let curve = |f: &dyn Fn(f64) -> Option<f64>| -> Vec<(f64, f64)> {
        (0..=n)
            .map(|i| {
                let t = lo + (hi - lo) * i as f64 / n as f64;
                (f(t).unwrap_or(f64::NAN), t)
            })
            .collect()
    };
    Figure {
        panels: vec![Chart {
            title: "Figure 1B/S1: DOPC/DPPC liquidus (reconstructed table)".into(),
            x_label: "DPPC mole fraction of the fluid, x_A".into(),
            y_label: "temperature (°C)".into(),
            series: vec![
                Series {
                    label: "table (reconstruction)".into(),
                    points: table.points().iter().map(|p| (p.dppc_mole_fraction, p.t_liquidus_c)).collect(),
                    color: PALETTE[6],
                    draw: Draw::Markers,
                },
                Series {
                    label: "monotone cubic (default)".into(),
                    points: curve(&|t| mono.fluid_mole_fraction(t).ok()),
                    color: PALETTE[0],
                    draw: Draw::Line,
                },
                Series {
                    label: "paper's 6th-order polynomial (valid part)".into(),
                    points: curve(&|t| poly.fluid_mole_fraction(t).ok()),
                    color: PALETTE[1],
                    draw: Draw::Dashed,
                },
            ],
            legend_lower_right: true,
            ..Default::default()
        }],
        note: format!(
            "The polynomial is not drawn below {:.1} °C, where it leaves 0..1 / stops being monotone.",
            poly.diagnostics().valid_range_c.0
        ),
    }
    .save(&opts.out.join("fig1b_liquidus"))?;
    let d = poly.diagnostics();
    report.section(
        "Liquidus fits (Figure 1B / S1)",
        format!(
            "The liquidus table is a reconstruction from the paper's anchor values, not the measured Figure S1 \
             data.\n\n- paper's sixth-order polynomial (Chebyshev basis, SVD): condition number {:.1}, rms residual \
             {:.2e} in x_A; valid (monotone and inside 0..1) from {:.2} to {:.2} °C; leaves 0..1 on {:?} °C; not \
             monotone on {:?} °C.\n- monotone cubic (default): interpolates the data, valid {:.1}-{:.1} °C.\n",
            d.condition_number.unwrap_or(f64::NAN),
            d.rms_residual,
            d.valid_range_c.0,
            d.valid_range_c.1,
            d.out_of_unit_ranges_c,
            d.non_monotone_ranges_c,
            lo,
            hi
        ),
    );
    Ok(())
}

/// Figure 1C: φs(T) and A_eq(T) for 30/50/70 wt%, and the phase anchors of the paper.
pub(super) fn fig1c(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    let mut csv_rows: Vec<Vec<f64>> = Vec::new();
    let mut csv = Csv::new(&[
        "dppc_wt_percent",
        "temperature_c",
        "solid_area_fraction",
        "equilibrium_area",
    ]);
    for &w in &COMPOSITIONS_WT {
        let m = Membrane::from_wt_percent(w)?;
        let n = 360;
        for i in 0..=n {
            let t = 40.0 - 18.0 * i as f64 / n as f64;
            let phi = m.solid_area_fraction(t)?;
            let a = relative_equilibrium_area_equal_kappa(&m, t, 40.0, 0.005, 0.17)?;
            csv.row(&[w, t, phi, a]);
            csv_rows.push(vec![w, t, phi, a]);
        }
    }
    csv.write(&opts.out.join("fig1c_phase.csv"))?;
    let mut top = Chart {
        title: "Figure 1C (top): equilibrium solid area fraction".into(),
        x_label: "temperature (°C)".into(),
        y_label: "solid area fraction φs".into(),
        x_reversed: true,
        ..Default::default()
    };
    let mut bottom = Chart {
        title: "Figure 1C (bottom): zero-tension membrane area".into(),
        x_label: "temperature (°C)".into(),
        y_label: "A_eq(T) / A_eq(40 °C)".into(),
        x_reversed: true,
        ..Default::default()
    };
    for (k, &w) in COMPOSITIONS_WT.iter().enumerate() {
        let rows: Vec<&[f64]> = csv_rows
            .iter()
            .filter(|r| r[0] == w)
            .map(|r| r.as_slice())
            .collect();
        top.series.push(Series {
            label: format!("{w:.0} wt% DPPC"),
            points: rows.iter().map(|r| (r[1], r[2])).collect(),
            color: PALETTE[k],
            draw: Draw::Line,
        });
        bottom.series.push(Series {
            label: format!("{w:.0} wt% DPPC"),
            points: rows.iter().map(|r| (r[1], r[3])).collect(),
            color: PALETTE[k],
            draw: Draw::Line,
        });
    }
    Figure {
        panels: vec![top, bottom],
        note: "Monotone liquidus on the reconstructed table; κ_F = κ_S = 0.005 /°C, ΔA = 0.17, y_A = 0.95, c = 46.4/69.6."
            .into(),
    }
    .save(&opts.out.join("fig1c_phase"))?;

    let m50 = Membrane::from_mole_fraction(0.517)?;
    report.anchor(
        "SI §2",
        "x_A at 34 °C, z_A = 0.517",
        0.432,
        m50.fluid_mole_fraction(34.0)?,
        0.005,
        "monotone liquidus on the reconstructed table",
    );
    report.anchor(
        "SI §2, eq S1",
        "φs at 34 °C, z_A = 0.517",
        0.12,
        m50.solid_area_fraction(34.0)?,
        0.01,
        "",
    );
    report.anchor(
        "SI §2, eq S2",
        "A_eq(34 °C)/A_eq(40 °C), z_A = 0.517",
        0.95,
        relative_equilibrium_area_equal_kappa(&m50, 34.0, 40.0, 0.005, 0.17)?,
        0.005,
        "closed form of eq 1B for κ_F = κ_S",
    );
    let m70 = Membrane::from_wt_percent(70.0)?;
    report.anchor(
        "Fig 1C text",
        "φs 2 °C below the liquidus, 70 wt%",
        0.30,
        m70.solid_area_fraction(m70.liquidus_temperature_c() - 2.0)?,
        0.05,
        "\"~30%\" read from the text; the table is a reconstruction",
    );
    let m30 = Membrane::from_wt_percent(30.0)?;
    report.anchor(
        "Fig 1C text",
        "φs at 22 °C, 30 wt%",
        0.14,
        m30.solid_area_fraction(22.0)?,
        0.03,
        "\"~14%\" at room temperature (22 °C assumed)",
    );
    report.anchor(
        "Fig 2C text",
        "φs at 22 °C, 70 wt%",
        0.50,
        m70.solid_area_fraction(22.0)?,
        0.05,
        "the reconstructed table cannot meet this and the 2 °C statement at once (see shared/data/README.md)",
    );
    Ok(())
}
