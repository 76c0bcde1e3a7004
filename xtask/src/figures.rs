//! `cargo xtask reproduce-figures`: the paper's figures as data (CSV), and REPORT.md.

use std::{path::PathBuf, time::Instant};

use plotters::style::RGBColor;

use phase::{
    equilibrium_area::relative_equilibrium_area_equal_kappa,
    liquidus::{LiquidusModel, PaperPolynomial},
    LiquidusTable, Membrane, SolidFraction,
};

use crate::{
    error::XtaskError,
    output::{prepare_dir, write_atomic, Csv},
    plot::{Chart, Draw, Figure, Series, PALETTE},
    report::Report,
};

/// Every figure this command can produce.
pub const FIGURES: &[&str] = &["fig1b", "fig1c", "fig5", "fig2"];

/// Command-line options.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output folder.
    pub out: PathBuf,
    /// Figures to produce (all if empty).
    pub only: Vec<String>,
}

impl Options {
    /// Parses `[--out DIR] [--only a,b]`.
    pub fn parse(args: &[String]) -> Result<Self, XtaskError> {
        let mut out = PathBuf::from("figures");
        let mut only = Vec::new();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match a.as_str() {
                "--out" => {
                    out = PathBuf::from(
                        it.next()
                            .ok_or_else(|| XtaskError::Usage("`--out` needs a folder".into()))?,
                    )
                }
                "--only" => {
                    let list = it
                        .next()
                        .ok_or_else(|| XtaskError::Usage("`--only` needs a comma-separated list".into()))?;
                    for f in list.split(',').map(str::trim).filter(|f| !f.is_empty()) {
                        if !FIGURES.contains(&f) {
                            return Err(XtaskError::Usage(format!(
                                "`--only`: unknown figure `{f}`; valid: {}",
                                FIGURES.join(", ")
                            )));
                        }
                        only.push(f.to_string());
                    }
                }
                other => {
                    return Err(XtaskError::Usage(format!(
                        "unknown option `{other}` for reproduce-figures (valid: --out DIR, --only LIST)"
                    )))
                }
            }
        }
        Ok(Self { out, only })
    }

    fn wants(&self, fig: &str) -> bool {
        self.only.is_empty() || self.only.iter().any(|f| f == fig)
    }
}

/// The three compositions of Figure 1B/C, DPPC wt%.
pub const COMPOSITIONS_WT: [f64; 3] = [30.0, 50.0, 70.0];

/// Runs the requested figures and writes REPORT.md.
pub fn reproduce(opts: &Options) -> Result<(), XtaskError> {
    prepare_dir(&opts.out)?;
    let mut report = Report::default();
    let start = Instant::now();
    if opts.wants("fig1b") {
        let t = Instant::now();
        eprintln!("[fig1b] liquidus data and fits");
        fig1b(opts, &mut report)?;
        report.timing("fig1b: liquidus fits", t.elapsed().as_secs_f64());
    }
    if opts.wants("fig1c") {
        let t = Instant::now();
        eprintln!("[fig1c] solid area fraction and equilibrium area");
        fig1c(opts, &mut report)?;
        report.timing("fig1c: phase anchors and curves", t.elapsed().as_secs_f64());
    }
    if opts.wants("fig5") {
        let t = Instant::now();
        eprintln!("[fig5] tension histories (12 curves)");
        fig5(opts, &mut report)?;
        report.timing(
            "fig5: tension histories and anchors",
            t.elapsed().as_secs_f64(),
        );
    }
    if opts.wants("fig2") {
        let t = Instant::now();
        eprintln!("[fig2] tension over vesicle size and solid fraction");
        fig2(opts, &mut report)?;
        report.timing("fig2: tension grid", t.elapsed().as_secs_f64());
    }
    report.timing("total", start.elapsed().as_secs_f64());
    write_atomic(&opts.out.join("REPORT.md"), report.render().as_bytes())?;
    eprintln!("wrote {}", opts.out.join("REPORT.md").display());
    Ok(())
}

/// Figure 1B / S1: the liquidus table and both fits.
fn fig1b(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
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
fn fig1c(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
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

/// Figure 5: tension histories for D = 10/30/50 µm, three compositions and the thermal-only curve, with the lysis
/// band; and the tension anchors of the paper (eqs 6, 7, 9 and the Figure 5 statements).
fn fig5(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    use tension::products::{figure_5, FIGURE5_DIAMETERS_UM};
    let compute = |e: tension::TensionError| XtaskError::Compute(format!("Figure 5: {e}"));
    let solver = tension::SolverOptions {
        output_points: 361,
        ..tension::SolverOptions::with_rtol(1e-10)
    };
    let curves = figure_5(tension::Method::Convolution, &solver).map_err(compute)?;
    let mut csv = Csv::new(&[
        "diameter_um",
        "dppc_wt_percent",
        "time_s",
        "temperature_c",
        "solid_area_fraction",
        "tension_mn_per_m",
    ]);
    for c in &curves {
        for r in &c.summary.history {
            csv.row(&[
                c.diameter_um,
                c.dppc_wt_percent.unwrap_or(0.0),
                r.time_s,
                r.temperature_c,
                r.solid_area_fraction,
                r.tension_mn_per_m,
            ]);
        }
    }
    csv.write(&opts.out.join("fig5_tension.csv"))?;
    let mut panels = Vec::new();
    for &d in &FIGURE5_DIAMETERS_UM {
        let mut chart = Chart {
            title: format!("Figure 5: D = {d:.0} µm"),
            x_label: "temperature (°C)".into(),
            y_label: "membrane tension τ (mN/m)".into(),
            x_reversed: true,
            bands: vec![(7.0, 10.0, "lysis 7-10 mN/m".into())],
            legend_lower_right: d > 20.0,
            ..Default::default()
        };
        for (k, c) in curves.iter().filter(|c| c.diameter_um == d).enumerate() {
            let (label, color, draw) = match c.dppc_wt_percent {
                Some(w) => (format!("{w:.0} wt% DPPC"), PALETTE[k], Draw::Line),
                None => (
                    "thermal only (no solid)".to_string(),
                    RGBColor(120, 130, 150),
                    Draw::Dashed,
                ),
            };
            chart.series.push(Series {
                label,
                points: tension::products::tension_vs_temperature(c),
                color,
                draw,
            });
        }
        panels.push(chart);
    }
    Figure {
        panels,
        note: "Zero-tension sphere at 40 °C, 0.3 °C/min to 22 °C, Table 1 properties, monotone liquidus on the \
               reconstructed table, no lysis (band shaded for reference)."
            .into(),
    }
    .save(&opts.out.join("fig5_tension"))?;

    // Anchors.
    let props = tension::PhysicalProperties::default();
    let k = |d: f64| tension::relaxation_rate_per_s(&props, d).map_err(compute);
    for (d, paper) in [(10.0, 0.0116), (30.0, 0.0013), (50.0, 0.00046)] {
        report.anchor(
            "eq 6",
            &format!("k'' (1/s), D = {d:.0} µm"),
            paper,
            k(d)?,
            0.5 * 10f64.powi(paper.log10().floor() as i32 - if paper >= 0.01 { 2 } else { 1 }),
            "℘/ρ = P_f V_w/(R T) at 25 °C",
        );
    }
    report.anchor(
        "eq 6",
        "1/k'' (s), D = 10 µm",
        86.0,
        1.0 / k(10.0)?,
        1.0,
        "",
    );
    report.anchor(
        "eq 6",
        "1/k'' (min), D = 50 µm",
        36.0,
        1.0 / k(50.0)? / 60.0,
        0.5,
        "",
    );
    let rate = 0.3 / 60.0;
    report.anchor(
        "eq 7",
        "ΔT_max (K), D = 30 µm, 0.3 °C/min",
        3.5,
        tension::delta_t_max_eq7_k(rate, k(30.0)?),
        0.5,
        "paper: \"between 3 and 4 K\"",
    );
    for (w, paper) in [(70.0, 34.0), (30.0, 2.9)] {
        let c = curves
            .iter()
            .find(|c| c.diameter_um == 30.0 && c.dppc_wt_percent == Some(w))
            .expect("figure_5 computes every composition at 30 µm");
        let m = Membrane::from_wt_percent(w)?;
        report.anchor(
            "eq 9",
            &format!("τ_max (mN/m), D = 30 µm, {w:.0} wt%"),
            paper,
            c.summary.tau_max_eq9_mn_per_m.unwrap_or(f64::NAN),
            0.25 * paper,
            &format!(
                "our liquidus slope S_liq = {:.2} K per unit mole fraction (the paper's own slope is not given)",
                m.liquidus_slope_k()?
            ),
        );
    }
    // Figure 5 statements, checked on the computed curves.
    let at = |d: f64, w: f64| {
        curves
            .iter()
            .find(|c| c.diameter_um == d && c.dppc_wt_percent == Some(w))
            .expect("figure_5 computes every curve")
    };
    let mut facts =
        String::from("| statement (Figure 5 text) | holds in our curves |\n|---|---|\n");
    let yes = |b: bool| if b { "yes" } else { "**no**" };
    for d in [30.0, 50.0] {
        let t30 = at(d, 30.0)
            .summary
            .tension_at_entry_mn_per_m
            .unwrap_or(f64::NAN);
        let t70 = at(d, 70.0)
            .summary
            .tension_at_entry_mn_per_m
            .unwrap_or(f64::NAN);
        facts.push_str(&format!(
            "| at entry, 30 wt% is under more tension than 70 wt% (D = {d:.0} µm): {t30:.2} vs {t70:.2} mN/m | {} |\n",
            yes(t30 > t70)
        ));
    }
    let grows = COMPOSITIONS_WT.iter().all(|&w| {
        let m: Vec<f64> = FIGURE5_DIAMETERS_UM
            .iter()
            .map(|&d| at(d, w).summary.max_tension_mn_per_m)
            .collect();
        m[0] < m[1] && m[1] < m[2]
    });
    facts.push_str(&format!(
        "| peak tension grows with vesicle size at every composition | {} |\n",
        yes(grows)
    ));
    let m70 = at(30.0, 70.0);
    let sharp = {
        let h = &m70.summary.history;
        let entry = m70.summary.liquidus_entry_temperature_c;
        let tau = |t: f64| {
            h.iter()
                .min_by(|a, b| {
                    (a.temperature_c - t)
                        .abs()
                        .total_cmp(&(b.temperature_c - t).abs())
                })
                .map_or(f64::NAN, |r| r.tension_mn_per_m)
        };
        let m30 = at(30.0, 30.0);
        let h30 = &m30.summary.history;
        let e30 = m30.summary.liquidus_entry_temperature_c;
        let tau30 = |t: f64| {
            h30.iter()
                .min_by(|a, b| {
                    (a.temperature_c - t)
                        .abs()
                        .total_cmp(&(b.temperature_c - t).abs())
                })
                .map_or(f64::NAN, |r| r.tension_mn_per_m)
        };
        (tau(entry - 1.0) - tau(entry)) > 3.0 * (tau30(e30 - 1.0) - tau30(e30))
    };
    facts.push_str(&format!(
        "| 70 wt% rises sharply on entry (rise in the first K below entry > 3× that of 30 wt%, D = 30 µm) | {} |\n",
        yes(sharp)
    ));
    report.section("Figure 5 statements", facts);
    Ok(())
}

/// Figure 2, lower panels: τ over (vesicle diameter, φs) during the paper's cooling, per composition, as filled
/// contour bands.
fn fig2(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    let compute = |e: tension::TensionError| XtaskError::Compute(format!("Figure 2: {e}"));
    let solver = tension::SolverOptions {
        output_points: 721,
        ..tension::SolverOptions::with_rtol(1e-9)
    };
    let grids = tension::products::figure_2_grid(0.01, &solver).map_err(compute)?;
    let mut csv = Csv::new(&[
        "dppc_wt_percent",
        "diameter_um",
        "solid_area_fraction",
        "temperature_c",
        "tension_mn_per_m",
    ]);
    let mut panels = Vec::new();
    let mut orientation = String::from(
        "| composition | τ change along D (φs fixed, 30 → 50 µm) | τ change along φs (D = 50 µm, first → last level) |\n|---|---|---|\n",
    );
    for g in &grids {
        for (i, &d) in g.diameters_um.iter().enumerate() {
            for (j, &phi) in g.solid_area_fractions.iter().enumerate() {
                if let (Some(t), Some(tau)) = (g.temperatures_c[j], g.tension_mn_per_m[i][j]) {
                    csv.row(&[g.dppc_wt_percent, d, phi, t, tau]);
                }
            }
        }
        // Which way the contours run: compare the change of τ with D and with φs.
        let col = |d: f64| g.diameters_um.iter().position(|&x| x == d);
        if let (Some(i30), Some(i50)) = (col(30.0), col(50.0)) {
            let j_mid = g.solid_area_fractions.len() / 2;
            let along_d = g.tension_mn_per_m[i50][j_mid]
                .zip(g.tension_mn_per_m[i30][j_mid])
                .map(|(a, b)| a - b);
            let row = &g.tension_mn_per_m[i50];
            let first = row.iter().flatten().next().copied();
            let last = row.iter().flatten().last().copied();
            let along_phi = first.zip(last).map(|(a, b)| b - a);
            orientation.push_str(&format!(
                "| {:.0} wt% | {} | {} |\n",
                g.dppc_wt_percent,
                along_d.map_or("n/a".into(), |v| format!("{v:+.2} mN/m")),
                along_phi.map_or("n/a".into(), |v| format!("{v:+.2} mN/m")),
            ));
        }
        panels.push(Chart {
            title: format!("Figure 2 (lower): {:.0} wt% DPPC", g.dppc_wt_percent),
            x_label: "vesicle diameter (µm)".into(),
            y_label: "solid area fraction φs".into(),
            heatmap: Some(crate::plot::Heatmap {
                x: g.diameters_um.clone(),
                y: g.solid_area_fractions.clone(),
                values: g.tension_mn_per_m.clone(),
                levels: vec![1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0],
                unit: "mN/m".into(),
            }),
            legend_lower_right: true,
            ..Default::default()
        });
    }
    csv.write(&opts.out.join("fig2_tension_grid.csv"))?;
    Figure {
        panels,
        note: "Tension at the moment each φs is reached during 0.3 °C/min cooling from a zero-tension sphere at 40 °C \
               (no lysis). Blank: φs not reached by 22 °C."
            .into(),
    }
    .save(&opts.out.join("fig2_tension_contours"))?;
    report.section(
        "Figure 2, lower panels: direction of the constant-tension lines",
        format!(
            "The paper: at 30 wt% the lines of constant tension are mostly vertical (τ set by size, nearly constant \
             as the crystal grows); at 50 and 70 wt% they gain horizontal character (τ grows with φs), more so on \
             large vesicles.\n\n{orientation}"
        ),
    );
    Ok(())
}
