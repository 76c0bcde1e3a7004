//! Figure 4: the total energy with the line energy (A-C), the preferred-shape bars and the preferred α against φs
//! (D), with the checks of the paper's statements.

use std::fmt::Write as _;

use morphology::{selection::Selection, LineEnergyScale};
use plotters::style::RGBColor;

use super::{
    alpha_color, alpha_levels, curve, error_mesh_at_inflation_limit, find, pass, resolution_note,
    SweepData, MESH_LIMITED,
};
use crate::{
    engine::selections,
    error::XtaskError,
    figures::Options,
    output::Csv,
    plot::{Chart, Draw, Figure, Heatmap, Series, PALETTE},
    report::Report,
};

/// Figure 4 A-C (total energy with the line energy; preferred-shape bars) and 4D (preferred α against φs).
pub(in crate::figures) fn fig4(
    opts: &Options,
    d: &SweepData,
    report: &mut Report,
) -> Result<(), XtaskError> {
    let p = &d.profile;
    let scale = LineEnergyScale::default();
    let (sel, incomplete) = selections(&d.rows, p.alphas, &scale)?;
    let (panels, csv) = total_energy_panels(d, &sel, &scale)?;
    csv.write(&opts.out.join("fig4_total_energy.csv"))?;
    let note = format!(
        "B = {} kT, σ = {} kT/nm, D = {} µm. {}",
        scale.bending_kt,
        scale.line_energy_kt_per_nm,
        scale.diameter_um,
        resolution_note(d)
    );
    Figure {
        panels,
        note: note.clone(),
    }
    .save(&opts.out.join("fig4abc_total_energy"))?;
    preferred_shape_csv(&sel).write(&opts.out.join("fig4_preferred_shape.csv"))?;
    Figure {
        panels: vec![
            preferred_shape_bars(d, &sel),
            preferred_alpha_chart(d, &sel),
        ],
        note,
    }
    .save(&opts.out.join("fig4d_preferred_shape"))?;
    let mut body = fig4_checks(d, &sel);
    if incomplete > 0 {
        let _ = write!(
            body,
            "\n{incomplete} (φs, v̄) left out of the selection: an α failed or is missing there (see the sweep section).\n"
        );
    }
    report.section(
        "Figure 4: shape selection checked on the computed energies",
        body,
    );
    Ok(())
}

/// Figure 4 A-C: one panel per φs of the total energy (elastic + σP) over v̄ per α with the preferred states
/// marked, and the same numbers as `fig4_total_energy.csv`.
fn total_energy_panels(
    d: &SweepData,
    sel: &[Selection],
    scale: &LineEnergyScale,
) -> Result<(Vec<Chart>, Csv), XtaskError> {
    let p = &d.profile;
    let mut csv = Csv::new(&[
        "alpha",
        "solid_area_fraction",
        "reduced_volume",
        "elastic_energy_over_8pi_b",
        "line_energy_over_8pi_b",
        "total_energy_over_8pi_b",
        "energy_error_estimate",
    ]);
    let mut panels = Vec::new();
    for (k, &phi) in p.solid_area_fractions.iter().enumerate() {
        let mut chart = Chart {
            title: format!("Figure 4{}: φs = {phi}", (b'A' + k as u8) as char),
            x_label: "reduced volume v̄".into(),
            y_label: "(E_elastic + σP) / 8πB".into(),
            ..Default::default()
        };
        for &alpha in p.alphas {
            let line = morphology::line_energy::line_energy_over_8pi_b(alpha, phi, scale)
                .map_err(|e| XtaskError::Compute(format!("line energy: {e}")))?;
            let c = curve(&d.rows, alpha, phi);
            for r in &c {
                csv.row(&[
                    alpha,
                    phi,
                    r.point.reduced_volume,
                    r.result.energy_over_8pi_b,
                    line,
                    r.result.energy_over_8pi_b + line,
                    r.result.energy_error_estimate,
                ]);
            }
            chart.series.push(Series {
                label: format!("α = {alpha}"),
                points: c
                    .iter()
                    .map(|r| (r.point.reduced_volume, r.result.energy_over_8pi_b + line))
                    .collect(),
                color: alpha_color(p, alpha),
                draw: Draw::Line,
            });
        }
        let (clear, unclear): (Vec<&Selection>, Vec<&Selection>) = sel
            .iter()
            .filter(|s| s.solid_area_fraction == phi)
            .partition(|s| s.distinguishable);
        for (list, label, color) in [
            (clear, "preferred", RGBColor(0, 0, 0)),
            (
                unclear,
                "preferred, within error of runner-up",
                RGBColor(150, 150, 150),
            ),
        ] {
            if !list.is_empty() {
                chart.series.push(Series {
                    label: label.into(),
                    points: list
                        .iter()
                        .map(|s| (s.reduced_volume, s.total_energy_over_8pi_b))
                        .collect(),
                    color,
                    draw: Draw::Markers,
                });
            }
        }
        panels.push(chart);
    }
    Ok((panels, csv))
}

/// `fig4_preferred_shape.csv`: the selection per (φs, v̄).
fn preferred_shape_csv(sel: &[Selection]) -> Csv {
    let mut bars = Csv::new(&[
        "solid_area_fraction",
        "reduced_volume",
        "preferred_alpha",
        "runner_up_alpha",
        "margin_over_8pi_b",
        "distinguishable",
        "continuous_alpha",
        "continuous_alpha_low",
        "continuous_alpha_high",
    ]);
    for s in sel {
        let (lo, hi) = s
            .continuous_alpha_range
            .unwrap_or((s.preferred_alpha, s.preferred_alpha));
        bars.row(&[
            s.solid_area_fraction,
            s.reduced_volume,
            s.preferred_alpha,
            s.runner_up_alpha.unwrap_or(s.preferred_alpha),
            s.margin_over_8pi_b.unwrap_or(0.0),
            if s.distinguishable { 1.0 } else { 0.0 },
            s.continuous_alpha.unwrap_or(s.preferred_alpha),
            lo,
            hi,
        ]);
    }
    bars
}

/// The preferred-shape bars: v̄ across, one row per φs, colour = preferred α, grey markers where the preferred
/// shape cannot be told apart from the runner-up within the error bars.
fn preferred_shape_bars(d: &SweepData, sel: &[Selection]) -> Chart {
    let p = &d.profile;
    let vs: Vec<f64> = p.reduced_volumes.to_vec();
    let phis: Vec<f64> = p.solid_area_fractions.to_vec();
    let lookup = |phi: f64, v: f64| {
        sel.iter()
            .find(|s| s.solid_area_fraction == phi && s.reduced_volume == v)
    };
    let values: Vec<Vec<Option<f64>>> = vs
        .iter()
        .map(|&v| {
            phis.iter()
                .map(|&phi| lookup(phi, v).map(|s| s.preferred_alpha))
                .collect()
        })
        .collect();
    let unclear: Vec<(f64, f64)> = sel
        .iter()
        .filter(|s| !s.distinguishable)
        .map(|s| (s.reduced_volume, s.solid_area_fraction))
        .collect();
    Chart {
        title: "Figure 4A-C bars: preferred shape (blank: an α failed)".into(),
        x_label: "reduced volume v̄".into(),
        y_label: "solid area fraction φs".into(),
        heatmap: Some(Heatmap {
            x: vs.clone(),
            y: phis.clone(),
            values,
            levels: alpha_levels(p.alphas),
            unit: "(α band)".into(),
        }),
        series: vec![Series {
            label: "within error of runner-up".into(),
            points: unclear,
            color: RGBColor(60, 60, 60),
            draw: Draw::Markers,
        }],
        legend_lower_right: true,
        ..Default::default()
    }
}

/// Figure 4D: preferred α against φs at fixed v̄ (the first, middle and last v̄ of the grid), with the continuous
/// optimum α*.
fn preferred_alpha_chart(d: &SweepData, sel: &[Selection]) -> Chart {
    let p = &d.profile;
    let vs = p.reduced_volumes;
    let mut chart_d = Chart {
        title: "Figure 4D: preferred shape against φs".into(),
        x_label: "solid area fraction φs".into(),
        y_label: "preferred α".into(),
        y_range: Some((p.alphas[0] - 0.2, p.alphas[p.alphas.len() - 1] + 0.2)),
        ..Default::default()
    };
    let n = vs.len();
    let mut picks: Vec<f64> = vec![vs[0], vs[n / 2], vs[n - 1]];
    picks.dedup();
    for (k, &v) in picks.iter().enumerate() {
        let mut pts: Vec<&Selection> = sel.iter().filter(|s| s.reduced_volume == v).collect();
        pts.sort_by(|a, b| a.solid_area_fraction.total_cmp(&b.solid_area_fraction));
        chart_d.series.push(Series {
            label: format!("v̄ = {v}"),
            points: pts
                .iter()
                .map(|s| (s.solid_area_fraction, s.preferred_alpha))
                .collect(),
            color: PALETTE[k],
            draw: Draw::Line,
        });
        chart_d.series.push(Series {
            label: String::new(),
            points: pts
                .iter()
                .map(|s| (s.solid_area_fraction, s.preferred_alpha))
                .collect(),
            color: PALETTE[k],
            draw: Draw::Markers,
        });
        chart_d.series.push(Series {
            label: format!("α* (spline), v̄ = {v}"),
            points: pts
                .iter()
                .filter_map(|s| s.continuous_alpha.map(|a| (s.solid_area_fraction, a)))
                .collect(),
            color: PALETTE[k],
            draw: Draw::Dashed,
        });
    }
    chart_d
}

/// The Figure 4 statements: φs = 0.02 prefers the compact shape over nearly all v̄; at fixed v̄ the preferred α does
/// not decrease as φs grows.
fn fig4_checks(d: &SweepData, sel: &[Selection]) -> String {
    let p = &d.profile;
    let compact = p.alphas[0];
    let smallest = p.solid_area_fractions[0];
    let at_small: Vec<&Selection> = sel
        .iter()
        .filter(|s| s.solid_area_fraction == smallest)
        .collect();
    let compact_n = at_small
        .iter()
        .filter(|s| s.preferred_alpha == compact)
        .count();
    let unclear_n = at_small.iter().filter(|s| !s.distinguishable).count();
    let frac = compact_n as f64 / at_small.len().max(1) as f64;
    let mut s = String::from(
        "| statement (paper, Figure 4) | check | measured | result |\n|---|---|---|---|\n",
    );
    let _ = writeln!(
        s,
        "| φs = {smallest} prefers the compact shape over nearly all v̄ | α = {compact} preferred at ≥ 80% of the v̄ \
         points | {compact_n}/{} v̄ points ({:.0}%); {unclear_n} of them not distinguishable from the runner-up within \
         the error | {} |",
        at_small.len(),
        100.0 * frac,
        pass(!at_small.is_empty() && frac >= 0.8)
    );
    let (mut pairs, mut decreasing, mut decreasing_clear) = (0, 0, 0);
    for &v in p.reduced_volumes {
        let mut row: Vec<&Selection> = sel.iter().filter(|s| s.reduced_volume == v).collect();
        row.sort_by(|a, b| a.solid_area_fraction.total_cmp(&b.solid_area_fraction));
        for w in row.windows(2) {
            pairs += 1;
            if w[1].preferred_alpha < w[0].preferred_alpha {
                decreasing += 1;
                if w[0].distinguishable && w[1].distinguishable {
                    decreasing_clear += 1;
                }
            }
        }
    }
    let _ = writeln!(
        s,
        "| the preferred α does not decrease as φs grows (fixed v̄) | consecutive φs pairs at each v̄ | {decreasing}/{pairs} \
         pairs decrease ({decreasing_clear} of them between distinguishable selections) | {} |",
        pass(pairs > 0 && decreasing == 0)
    );
    s.push_str(&switch_check(d, sel));
    let _ = write!(
        s,
        "\nSelection per (φs, v̄) with B = 25 kT, σ = 1 kT/nm, D = 30 µm (`fig4_preferred_shape.csv`):\n\n\
         | φs | v̄ | preferred α | runner-up | margin / 8πB | distinguishable | α* (range) |\n|---|---|---|---|---|---|---|\n"
    );
    for x in sel {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            x.solid_area_fraction,
            x.reduced_volume,
            x.preferred_alpha,
            x.runner_up_alpha.map_or("-".into(), |a| a.to_string()),
            x.margin_over_8pi_b
                .map_or("-".into(), |m| format!("{m:.4}")),
            if x.distinguishable { "yes" } else { "no" },
            match (x.continuous_alpha, x.continuous_alpha_range) {
                (Some(a), Some((lo, hi))) => format!("{a:.2} ({lo:.2}-{hi:.2})"),
                _ => "-".into(),
            }
        );
    }
    s
}

/// The central statement of Figure 4: at the largest φs the preferred shape switches from the compact one at the
/// lowest v̄ (distinguishable from the runner-up) to a petaled one (a larger α) at the highest, where the compact
/// shape's total energy lies above the preferred one's by more than their combined error. (Which petaled α wins
/// there may be within the error; that the compact one loses is the statement.) Where the error meshes at the
/// highest v̄ are at their inflation limit, a positive gap without the errors is reported as [`MESH_LIMITED`].
fn switch_check(d: &SweepData, sel: &[Selection]) -> String {
    let p = &d.profile;
    let (Some(&phi), Some(&compact), Some(&v0), Some(&v1)) = (
        p.solid_area_fractions.last(),
        p.alphas.first(),
        p.reduced_volumes.first(),
        p.reduced_volumes.last(),
    ) else {
        return String::new();
    };
    let at = |v: f64| {
        sel.iter()
            .find(|s| s.solid_area_fraction == phi && s.reduced_volume == v)
    };
    let total = |s: &Selection, a: f64| s.totals.iter().find(|t| t.0 == a).map(|t| t.1);
    let error = |a: f64| find(&d.rows, a, phi, v1).map(|r| r.result.energy_error_estimate);
    let (measured, result) = match (at(v0), at(v1)) {
        (Some(lo), Some(hi)) => {
            let gap = match (
                total(hi, compact),
                error(compact),
                error(hi.preferred_alpha),
            ) {
                (Some(t), Some(ec), Some(ep)) if hi.preferred_alpha != compact => {
                    Some((t - hi.total_energy_over_8pi_b, ec.hypot(ep)))
                }
                _ => None,
            };
            let measured = format!(
                "v̄ = {v0}: α = {} ({}); v̄ = {v1}: α = {}{}",
                lo.preferred_alpha,
                if lo.distinguishable {
                    "distinguishable"
                } else {
                    "not distinguishable"
                },
                hi.preferred_alpha,
                gap.map_or(String::new(), |(g, e)| format!(
                    ", the compact shape {g:.1} above it (combined error {e:.1})"
                ))
            );
            let low_ok = lo.preferred_alpha == compact && lo.distinguishable;
            let limited = [compact, hi.preferred_alpha]
                .iter()
                .filter_map(|&a| find(&d.rows, a, phi, v1))
                .any(error_mesh_at_inflation_limit);
            let result = match gap {
                Some((g, e)) if low_ok && g > e => pass(true),
                Some((g, _)) if low_ok && g > 0.0 && limited => MESH_LIMITED,
                _ => pass(false),
            };
            (measured, result)
        }
        _ => ("a selection is missing".into(), pass(false)),
    };
    format!(
        "| at φs = {phi} the crystal switches from compact to petals as v̄ → 1 | α = {compact} preferred at the lowest v̄; \
         at the highest a larger α, with the compact shape above it by more than the combined error | {measured} | \
         {result} |\n"
    )
}
