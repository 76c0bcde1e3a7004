//! The minimiser's work-precision rows as CSV, markdown and a plot of error against CPU time.

use std::fmt::Write as _;
use std::path::Path;

use super::{Config, Row, StartKind};
use crate::error::XtaskError;
use crate::plot::{Chart, Draw, Figure, Series, PALETTE};

/// The CSV header, one column per field of [`Row`].
pub const CSV_COLUMNS: [&str; 17] = [
    "alpha",
    "phi_s",
    "reduced_volume",
    "thickness_over_radius",
    "refinement",
    "mesh_size",
    "facets",
    "start",
    "status",
    "iterations",
    "cpu_seconds",
    "energy_over_8pi_b",
    "error",
    "reference_energy_over_8pi_b",
    "reference_error_estimate",
    "observed_order",
    "note",
];

fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v}"))
}

/// Refinements as `1.000, 1.414, 2.000`.
fn list(v: &[f64]) -> String {
    v.iter()
        .map(|s| format!("{s:.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn short(v: Option<f64>) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.2e}"))
}

/// The rows as CSV (text fields quoted where they need it; an empty cell is a value that does not exist).
pub fn to_csv(config: &Config, rows: &[Row]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing into a Vec cannot fail.
    let _ = w.write_record(CSV_COLUMNS);
    for r in rows {
        let p = &r.point;
        let _ = w.write_record([
            format!("{}", p.alpha),
            format!("{}", p.phi_s),
            format!("{}", p.reduced_volume),
            format!("{}", config.thickness_over_radius),
            format!("{}", r.refinement),
            format!("{}", r.mesh_size),
            r.run.facets.to_string(),
            r.start.name().to_string(),
            r.run.failure.clone().unwrap_or_else(|| "converged".into()),
            r.run.iterations.to_string(),
            cell(r.run.cpu_seconds),
            cell(r.run.energy_over_8pi_b),
            cell(r.error),
            cell(r.reference),
            cell(r.reference_estimate),
            cell(r.observed_order),
            r.run.note.clone(),
        ]);
    }
    let text = w
        .into_inner()
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .unwrap_or_default();
    text
}

/// Slope of log error against log h over `(h, error)` (least squares), the observed order of the cold
/// levels; `None` with fewer than two positive errors.
pub(super) fn error_order(points: &[(f64, f64)]) -> Option<f64> {
    let xy: Vec<(f64, f64)> = points
        .iter()
        .filter(|(h, e)| *h > 0.0 && *e > 0.0)
        .map(|(h, e)| (h.ln(), e.ln()))
        .collect();
    if xy.len() < 2 {
        return None;
    }
    let n = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// The markdown report: one table row per point × level, and per point the reference, the order of the
/// cold errors, the warm-start speedup and the Evolver CPU ratio.
pub fn to_markdown(config: &Config, rows: &[Row]) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Minimiser: energy error against CPU time\n\nt/R = {:e}; levels s = {} of `CompositeSpec::new(α, φs, {})` \
         with h0 = {} (`uniformly_refined`, h = h0/s); E∞ the Richardson value of s = {}; warm start from \
         v̄ − {} on the same mesh (its cost not counted); CPU time of each relaxation, one after the other, \
         sequential factorisation.\n",
        config.thickness_over_radius,
        list(&config.levels),
        config.base_target_facets,
        config.base_outline_edge,
        list(&config.reference),
        config.neighbour_step
    );
    md.push_str(
        "| α | φs | v̄ | s | facets | cold iterations | cold CPU s | cold error | warm iterations | warm CPU s | warm \
         error | Evolver hessian_seek | Evolver CPU s | Evolver error |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut points: Vec<_> = Vec::new();
    for r in rows {
        if !points.contains(&r.point) {
            points.push(r.point);
        }
    }
    let find = |p, s: f64, k: StartKind| {
        rows.iter()
            .find(|r| r.point == p && r.start == k && (r.refinement - s).abs() < 1e-9)
    };
    let mut summary = String::new();
    let (mut speedups, mut ratios) = (Vec::new(), Vec::new());
    for &p in &points {
        let mut cold_errors = Vec::new();
        let (mut cold_cpu, mut warm_cpu) = (0.0, 0.0);
        for &s in &config.levels {
            let Some(c) = find(p, s, StartKind::Cold) else {
                continue;
            };
            let w = find(p, s, StartKind::Warm);
            let e = find(p, s, StartKind::Evolver);
            let fmt = |r: Option<&Row>, k: usize| -> String {
                let Some(r) = r else { return "–".into() };
                let flag = if r.run.failure.is_some() { " (!)" } else { "" };
                match k {
                    0 => r.run.iterations.to_string(),
                    1 => r.run.cpu_seconds.map_or("–".into(), |c| format!("{c:.2}")),
                    _ => format!("{}{flag}", short(r.error)),
                }
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {s:.3} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                p.alpha,
                p.phi_s,
                p.reduced_volume,
                c.run.facets,
                fmt(Some(c), 0),
                fmt(Some(c), 1),
                fmt(Some(c), 2),
                fmt(w, 0),
                fmt(w, 1),
                fmt(w, 2),
                fmt(e, 0),
                fmt(e, 1),
                fmt(e, 2)
            );
            if let Some(err) = c.error {
                cold_errors.push((c.mesh_size, err));
            }
            if let (Some(wc), Some(cc)) = (w.and_then(|w| w.run.cpu_seconds), c.run.cpu_seconds) {
                if w.is_some_and(|w| w.run.failure.is_none()) && c.run.failure.is_none() {
                    cold_cpu += cc;
                    warm_cpu += wc;
                }
            }
            if let (Some(ec), Some(cc)) = (e.and_then(|e| e.run.cpu_seconds), c.run.cpu_seconds) {
                let converged = e.is_some_and(|e| e.run.failure.is_none());
                if converged && c.run.failure.is_none() && cc > 0.0 {
                    ratios.push(ec / cc);
                }
            }
        }
        let any = rows.iter().find(|r| r.point == p);
        let speedup = (warm_cpu > 0.0).then(|| cold_cpu / warm_cpu);
        if let Some(s) = speedup {
            speedups.push(s);
        }
        let _ = writeln!(
            summary,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            any.and_then(|r| r.reference)
                .map_or("–".into(), |e| format!("{e:.7}")),
            short(any.and_then(|r| r.reference_estimate)),
            any.and_then(|r| r.observed_order)
                .map_or("–".into(), |o| format!("{o:.2}")),
            error_order(&cold_errors).map_or("–".into(), |o| format!("{o:.2}")),
            speedup.map_or("–".into(), |s| format!("{s:.1}"))
        );
    }
    md.push_str(
        "\n(!): the run did not converge (the CSV's `status` says why); its error is of the energy it ended \
         with.\n\n| α | φs | v̄ | E∞/8πB | estimate | reference order | order of the cold errors in h | warm \
         speedup (cold CPU / warm CPU, summed over levels) |\n|---|---|---|---|---|---|---|---|\n",
    );
    md.push_str(&summary);
    let _ = writeln!(
        md,
        "\nMedian warm speedup {}; median Evolver CPU / cold CPU on the same level {} ({} levels where both \
         converged).",
        median(speedups).map_or("–".into(), |s| format!("{s:.1}")),
        median(ratios.clone()).map_or("–".into(), |s| format!("{s:.1}")),
        ratios.len()
    );
    md
}

/// Error against CPU time on log axes, one panel per α, one line per point and start (cold solid, warm
/// dashed, Surface Evolver markers), converged runs only (a run that ran out of its budget can be orders of
/// magnitude off and would flatten the rest); writes `stem.png` and `stem.svg`.
pub fn plot(config: &Config, rows: &[Row], stem: &Path) -> Result<(), XtaskError> {
    let mut alphas: Vec<f64> = Vec::new();
    for r in rows {
        if !alphas.contains(&r.point.alpha) {
            alphas.push(r.point.alpha);
        }
    }
    let mut panels = Vec::new();
    for &alpha in &alphas {
        let mut chart = Chart {
            title: format!("Minimiser, α = {alpha}: energy error against CPU time"),
            x_label: "log10 CPU time per relaxation (s)".into(),
            y_label: "log10 |E − E∞| / 8πB".into(),
            ..Default::default()
        };
        let mut points = Vec::new();
        for r in rows.iter().filter(|r| r.point.alpha == alpha) {
            if !points.contains(&r.point) {
                points.push(r.point);
            }
        }
        for (k, p) in points.iter().enumerate() {
            for (start, draw) in [
                (StartKind::Cold, Draw::Line),
                (StartKind::Warm, Draw::Dashed),
                (StartKind::Evolver, Draw::Markers),
            ] {
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.point == *p && r.start == start && r.run.failure.is_none())
                    .filter_map(|r| {
                        let (c, e) = (r.run.cpu_seconds?, r.error?);
                        Some((c.max(1e-3).log10(), e.max(1e-12).log10()))
                    })
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                chart.series.push(Series {
                    label: format!("φs {} v̄ {} {}", p.phi_s, p.reduced_volume, start.name()),
                    points: pts,
                    color: PALETTE[k % PALETTE.len()],
                    draw,
                });
            }
        }
        panels.push(chart);
    }
    Figure {
        panels,
        note: format!(
            "t/R = {:e}; levels s = 1 ... {:.3} of target {} (h0 = {}); E∞ Richardson of s = {}; converged runs \
             only; measured on this machine (work_precision_minimizer.md).",
            config.thickness_over_radius,
            config.levels.last().copied().unwrap_or(1.0),
            config.base_target_facets,
            config.base_outline_edge,
            list(&config.reference)
        ),
    }
    .save(stem)
}
