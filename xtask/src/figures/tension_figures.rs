//! Figures 5 and 2 (lower panels): tension histories during cooling and tension over size and solid fraction.

use phase::Membrane;
use plotters::style::RGBColor;
use tension::products::Figure5Curve;

use crate::{
    error::XtaskError,
    output::Csv,
    plot::{Chart, Draw, Figure, Series, PALETTE},
    report::Report,
};

use super::{Options, COMPOSITIONS_WT};

/// Figure 5: tension histories for D = 10/30/50 µm, three compositions and the thermal-only curve, with the lysis
/// band; and the tension anchors of the paper (eqs 6, 7, 9 and the Figure 5 statements).
pub(super) fn fig5(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    use tension::products::figure_5;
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
    fig5_plot(opts, &curves)?;
    fig5_anchors(&curves, report)?;
    report.section("Figure 5 statements", fig5_statements(&curves));
    Ok(())
}

/// The Figure 5 panels: tension against temperature per diameter, one curve per composition.
fn fig5_plot(opts: &Options, curves: &[Figure5Curve]) -> Result<(), XtaskError> {
    use tension::products::FIGURE5_DIAMETERS_UM;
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
    Ok(())
}

/// The eq 6, 7 and 9 anchors of the Figure 5 curves against the paper's numbers.
fn fig5_anchors(curves: &[Figure5Curve], report: &mut Report) -> Result<(), XtaskError> {
    let compute = |e: tension::TensionError| XtaskError::Compute(format!("Figure 5: {e}"));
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
    Ok(())
}

/// The Figure 5 statements, checked on the computed curves (a Markdown table).
fn fig5_statements(curves: &[Figure5Curve]) -> String {
    use tension::products::FIGURE5_DIAMETERS_UM;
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
    facts
}

/// τ over (vesicle diameter, φs) at the moment each φs is reached during the paper's cooling, for the three
/// compositions (φs levels every 0.01).
pub(super) fn figure_2_grids() -> Result<Vec<tension::products::Figure2Grid>, XtaskError> {
    let solver = tension::SolverOptions {
        output_points: 721,
        ..tension::SolverOptions::with_rtol(1e-9)
    };
    tension::products::figure_2_grid(0.01, &solver)
        .map_err(|e| XtaskError::Compute(format!("Figure 2: {e}")))
}

/// Figure 2, lower panels: τ over (vesicle diameter, φs) during the paper's cooling, per composition, as filled
/// contour bands.
/// Returns the grid, which the predicted shape classes (`fig2-shapes`) reuse.
pub(super) fn fig2(
    opts: &Options,
    report: &mut Report,
) -> Result<Vec<tension::products::Figure2Grid>, XtaskError> {
    let grids = figure_2_grids()?;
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
    Ok(grids)
}
