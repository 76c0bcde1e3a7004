//! The comparison and cross-start tables (markdown with a legend, and CSV).

use std::fmt::Write as _;

use super::cross::{cross_status, CrossRow, CROSS_START_ITERATIONS, SAME_MINIMUM};
use super::parse::EvolverStatus;
use super::points::PointSet;
use super::runs::Row;
use super::scripts::EvolverProtocol;

/// `v` with `digits` decimals, `—` when missing.
pub(super) fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".into(), |v| format!("{v:.digits$}"))
}

/// `v` in scientific notation with one decimal, `—` when missing.
pub(super) fn sci(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |v| format!("{v:.1e}"))
}

/// A CSV cell: `v` in full precision, empty when missing.
pub(super) fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v}"))
}

/// A quoted CSV cell (inner double quotes become single quotes).
pub(super) fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "'"))
}

/// The CSV table (full precision; empty cells where a value does not exist).
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "alpha,phi_s,reduced_volume,thickness_over_radius,target_facets,facets,vertices,timing_row,\
ours_status,ours_energy_over_8pi_b,ours_step,ours_constraint_residual,ours_lowest_eigenvalue,\
ours_solid_gaussian_curvature,ours_strain_over_8pi_b,ours_iterations,ours_seconds,ours_cpu_seconds,\
evolver_status,evolver_energy_over_8pi_b,evolver_step,evolver_scale,evolver_newton_total,\
evolver_newton_final,evolver_seconds,evolver_cpu_seconds,evolver_met_step,evolver_constraint_residual,\
evolver_warnings,evolver_energy_check,evolver_strain_over_8pi_b,rel_diff_ours_minus_evolver,\
cpu_time_ratio,warm_from_reduced_volume,warm_status,warm_fallback,warm_energy_over_8pi_b,warm_step,\
warm_iterations,warm_seconds,warm_cpu_seconds,warm_rel_diff_vs_cold,warm_cpu_time_ratio\n",
    );
    for r in rows {
        let p = &r.point;
        let o = &r.ours;
        let e = &r.evolver;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            p.target_facets,
            r.facets,
            r.vertices,
            p.timing_row,
            quoted(o.error.as_deref().unwrap_or("converged")),
            cell(o.energy_over_8pi_b),
            cell(o.step),
            cell(o.constraint_residual),
            cell(o.lowest_eigenvalue),
            cell(o.solid_gaussian_curvature),
            cell(o.strain_over_8pi_b),
            o.iterations,
            o.seconds,
            cell(o.cpu_seconds),
            quoted(&e.status.text()),
            cell(e.energy_over_8pi_b),
            cell(e.step),
            cell(e.scale),
            e.newton_total,
            e.newton_final,
            e.seconds,
            cell(e.cpu_seconds),
            e.status == EvolverStatus::Converged,
            cell(e.constraint_residual),
            e.warnings,
            cell(e.energy_check),
            cell(e.strain_over_8pi_b),
            cell(r.rel_diff()),
            cell(r.cpu_ratio()),
        );
        let _ = match &r.warm {
            Some(w) => writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{}",
                w.from_reduced_volume,
                quoted(w.run.error.as_deref().unwrap_or("converged")),
                quoted(w.fallback.as_deref().unwrap_or("")),
                cell(w.run.energy_over_8pi_b),
                cell(w.run.step),
                w.run.iterations,
                w.run.seconds,
                cell(w.run.cpu_seconds),
                cell(r.warm_rel_diff()),
                cell(r.warm_cpu_ratio()),
            ),
            None => writeln!(s, ",\"no neighbour\",,,,,,,,"),
        };
    }
    s
}

/// The markdown table with a legend.
pub fn to_markdown(rows: &[Row], protocol: &EvolverProtocol, set: PointSet) -> String {
    let mut s = String::new();
    legend(&mut s, protocol, set);
    comparison_table(&mut s, rows);
    energy_split_table(&mut s, rows);
    same_function_summary(&mut s, rows);
    ratio_summary(&mut s, rows);
    s
}

/// The median and range of `v` (`None` when empty).
pub(super) fn median_range(mut v: Vec<f64>) -> Option<(f64, f64, f64)> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = match n {
        0 => return None,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    };
    Some((median, v[0], v[n - 1]))
}

/// The same-start and warm-start CPU time ratios over the rows that have them.
fn ratio_summary(s: &mut String, rows: &[Row]) {
    let summary = |v: Vec<f64>| {
        let n = v.len();
        median_range(v).map_or_else(
            || "no row has both CPU times".to_string(),
            |(m, lo, hi)| format!("median {m:.1}, range {lo:.1}–{hi:.1} over {n} rows"),
        )
    };
    let _ = writeln!(
        s,
        "\nCPU time ratio, Evolver / ours from the same two-cap start: {}. Evolver's (same, cold) CPU time \
/ ours warm from the converged state of the neighbour at lower v̄ (same α, φs, t/R, mesh): {}.",
        summary(rows.iter().filter_map(Row::cpu_ratio).collect()),
        summary(rows.iter().filter_map(Row::warm_cpu_ratio).collect()),
    );
}

/// The legend of [`to_markdown`]: the physics, both protocols and the columns.
fn legend(s: &mut String, protocol: &EvolverProtocol, set: PointSet) {
    let _ = writeln!(
        s,
        "Our minimiser and Surface Evolver 2.70 (`evolver-nox-d`) on the same mesh, start and physics \
(points `{}`; B = R = 1, ν = 0.4, Y = B/t², fixed A_solid, A_fluid, V). Ours: `minimize::relax_composite` \
(Y ramp from 10⁴, Newton to a 10⁻⁹ step, saddle check). Evolver: Y ramp from {:e} by ×{:.4} per stage, each \
stage `V` (fluid vertices), `g {}` (conjugate gradient), up to {} `hessian_seek`; at the target Y up to {} `hessian_seek` until the full Newton \
step (max vertex displacement / `last_hessian_scale`) < {:e}; budget {} s of CPU time per run. \
\"step\" is the infinity norm of the last full Newton step; \"resid.\" the largest relative residual of \
A_solid, A_fluid, V; ΔE = (ours − Evolver)/Evolver of E/8πB. The first row (†) is the side-by-side timing \
on one ≈2.5·10³-facet mesh at Y = 10⁸. The time ratio is Evolver's CPU time (its `clock`) over \
ours (user + system time of all our threads), so that other jobs on the machine do not change it. \
The warm columns: ours relaxed from the converged state of the point of the next lower v̄ at equal α, φs, t/R \
and mesh (`minimize::relax_composite_carried`, timed the same way; \"from the two-cap start\" when it fell back \
to the cold protocol), its ΔE against our cold run, and Evolver's cold CPU time over ours warm; \"–\" where \
the run has no such converged neighbour.\n",
        set.name(),
        protocol.initial_young_modulus,
        protocol.young_factor,
        protocol.gradient_steps,
        protocol.stage_newton,
        protocol.final_newton,
        protocol.step_tolerance,
        protocol.timeout.as_secs()
    );
}

/// The main table of [`to_markdown`]: one line per point, both programs' results.
fn comparison_table(s: &mut String, rows: &[Row]) {
    let _ = writeln!(
        s,
        "| α | φs | v̄ | t/R | facets | ours E/8πB | ours step | ours resid. | ours λ_min | ours its | ours s \
| ours CPU s | Evolver E/8πB | Evolver step | Evolver scale | Evolver Newton | Evolver s | Evolver CPU s | Evolver < 10⁻⁹ \
| Evolver resid. | ΔE | CPU time ratio | warm from v̄ | warm its | warm CPU s | warm E/8πB | warm ΔE vs cold \
| warm ratio |"
    );
    let _ = writeln!(
        s,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in rows {
        let p = &r.point;
        let o = &r.ours;
        let e = &r.evolver;
        let ours_e = match (&o.error, o.energy_over_8pi_b) {
            (None, Some(v)) => format!("{v:.8}"),
            (Some(err), _) => format!("failed: {err}"),
            (None, None) => "—".into(),
        };
        let ev_e = match (&e.status, e.energy_over_8pi_b) {
            (EvolverStatus::Converged | EvolverStatus::Budget, Some(v)) => format!("{v:.8}"),
            (status, _) => status.text(),
        };
        let met = match e.status {
            EvolverStatus::Converged => "yes",
            EvolverStatus::Budget => "no",
            _ => "—",
        };
        let ratio = match (o.error.is_none(), e.cpu_seconds, o.cpu_seconds) {
            (true, Some(ec), Some(oc)) if oc > 0.0 => format!("{:.1}", ec / oc),
            (true, _, _) if o.seconds > 0.0 => format!("{:.1} (wall)", e.seconds / o.seconds),
            _ => "—".into(),
        };
        let cpu = |c: Option<f64>| c.map_or_else(|| "—".into(), |c| format!("{c:.1}"));
        let _ = write!(
            s,
            "| {}{} | {} | {} | {:e} | {} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} |",
            p.alpha,
            if p.timing_row { " †" } else { "" },
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            r.facets,
            ours_e,
            sci(o.step),
            sci(o.constraint_residual),
            o.lowest_eigenvalue.map_or_else(|| "—".into(), |v| format!("{v:.2e}")),
            o.iterations,
            o.seconds,
            cpu(o.cpu_seconds),
            ev_e,
            sci(e.step),
            e.scale.map_or_else(|| "—".into(), |v| format!("{v:.2}")),
            e.newton_total,
            e.seconds,
            cpu(e.cpu_seconds),
            met,
            sci(e.constraint_residual),
            r.rel_diff().map_or_else(|| "—".into(), |v| format!("{v:+.2e}")),
            ratio,
        );
        warm_cells(s, r);
    }
}

/// The warm columns of one line of the comparison table (`–` without a neighbour).
fn warm_cells(s: &mut String, r: &Row) {
    let Some(w) = &r.warm else {
        s.push_str(" – | – | – | – | – | – |\n");
        return;
    };
    let o = &w.run;
    let energy = match (&o.error, o.energy_over_8pi_b) {
        (None, Some(v)) if w.fallback.is_some() => format!("{v:.8} (from the two-cap start)"),
        (None, Some(v)) => format!("{v:.8}"),
        (Some(err), _) => format!("failed: {err}"),
        (None, None) => "—".into(),
    };
    let _ = writeln!(
        s,
        " {} | {} | {} | {} | {} | {} |",
        w.from_reduced_volume,
        o.iterations,
        o.cpu_seconds
            .map_or_else(|| "—".into(), |c| format!("{c:.1}")),
        energy,
        r.warm_rel_diff()
            .map_or_else(|| "—".into(), |v| format!("{v:+.2e}")),
        r.warm_cpu_ratio()
            .map_or_else(|| "—".into(), |v| format!("{v:.1}")),
    );
}

/// Where the energy goes: strain of both final states and our solid's Gaussian curvature.
fn energy_split_table(s: &mut String, rows: &[Row]) {
    let _ = writeln!(
        s,
        "\nWhere the energy goes (both evaluated with our functionals): strain / 8πB of the final states \
and our solid's integrated Gaussian curvature (angle deficits of the solid-interior vertices).\n\n\
| α | φs | v̄ | t/R | ours strain/8πB | Evolver strain/8πB | ours ∫K dA, solid |\n|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in rows {
        let p = &r.point;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:e} | {} | {} | {} |",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            sci(r.ours.strain_over_8pi_b),
            sci(r.evolver.strain_over_8pi_b),
            sci(r.ours.solid_gaussian_curvature),
        );
    }
}

/// The same-function check over all rows and Evolver's warning count.
fn same_function_summary(s: &mut String, rows: &[Row]) {
    let checks: Vec<f64> = rows.iter().filter_map(|r| r.evolver.energy_check).collect();
    if let Some(worst) = checks.iter().copied().reduce(f64::max) {
        let _ = writeln!(
            s,
            "\nSame function: our energy functional evaluated at Evolver's final positions differs from \
Evolver's `total_energy` by at most {worst:.1e} (relative) over {} rows.",
            checks.len()
        );
    }
    let warnings: usize = rows.iter().map(|r| r.evolver.warnings).sum();
    let _ = writeln!(
        s,
        "Evolver printed {warnings} warnings over {} runs (non-positive-definite Hessians, constraint \
projections not converging in 10 steps); its logs are in `minimizer_vs_evolver/<point>/evolver.log`.",
        rows.len()
    );
}

/// The cross-start CSV (full precision; empty cells where a value does not exist).
pub fn cross_to_csv(rows: &[CrossRow]) -> String {
    let mut s = String::from(
        "alpha,phi_s,reduced_volume,thickness_over_radius,target_facets,facets,\
ours_status,ours_energy_over_8pi_b,ours_step,evolver_status,evolver_energy_over_8pi_b,evolver_step,\
rel_diff_ours_minus_evolver,\
from_ours_status,from_ours_start_energy_over_8pi_b,from_ours_start_rel_diff,\
from_ours_start_constraint_residual,from_ours_energy_over_8pi_b,from_ours_step,from_ours_newton,\
from_ours_moving_newton,from_ours_last_moving_step,\
from_ours_seconds,from_ours_warnings,from_ours_energy_check,from_ours_strain_over_8pi_b,\
from_ours_rel_diff_vs_ours,from_ours_stays,from_ours_verdict,\
from_evolver_status,from_evolver_start_energy_over_8pi_b,from_evolver_energy_over_8pi_b,\
from_evolver_step,from_evolver_lowest_eigenvalue,from_evolver_strain_over_8pi_b,\
from_evolver_iterations,from_evolver_seconds,from_evolver_rel_diff_vs_ours,from_evolver_reaches_ours,\
from_evolver_verdict\n",
    );
    for c in rows {
        let r = &c.row;
        let p = &r.point;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            p.target_facets,
            r.facets,
            quoted(r.ours.error.as_deref().unwrap_or("converged")),
            cell(r.ours.energy_over_8pi_b),
            cell(r.ours.step),
            quoted(&r.evolver.status.text()),
            cell(r.evolver.energy_over_8pi_b),
            cell(r.evolver.step),
            cell(r.rel_diff()),
        );
        match &c.evolver_from_ours {
            Some(e) => {
                let _ = write!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},",
                    quoted(&cross_status(e)),
                    cell(e.start_energy_over_8pi_b),
                    cell(c.evolver_start_diff()),
                    cell(e.start_constraint_residual),
                    cell(e.energy_over_8pi_b),
                    cell(e.step),
                    e.newton_final,
                    e.moves.map_or_else(String::new, |(k, _)| k.to_string()),
                    cell(e.moves.and_then(|(_, step)| step)),
                    e.seconds,
                    e.warnings,
                    cell(e.energy_check),
                    cell(e.strain_over_8pi_b),
                    cell(c.evolver_final_diff()),
                    c.evolver_stays(),
                    quoted(c.evolver_verdict()),
                );
            }
            None => s.push_str("\"not run: ours did not converge\",,,,,,,,,,,,,,false,\"no\","),
        }
        match &c.ours_from_evolver {
            Some(o) => {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{}",
                    quoted(o.error.as_deref().unwrap_or("converged")),
                    cell(o.start_energy_over_8pi_b),
                    cell(o.energy_over_8pi_b),
                    cell(o.step),
                    cell(o.lowest_eigenvalue),
                    cell(o.strain_over_8pi_b),
                    o.iterations,
                    o.seconds,
                    cell(c.ours_final_diff()),
                    c.ours_reaches(),
                    quoted(c.ours_verdict()),
                );
            }
            None => s.push_str("\"not run: no Evolver final state\",,,,,,,,,false,\"no\"\n"),
        }
    }
    s
}

/// The cross-start markdown table with a legend.
pub fn cross_to_markdown(rows: &[CrossRow], protocol: &EvolverProtocol, set: PointSet) -> String {
    let mut s = String::new();
    cross_legend(&mut s, protocol, set);
    let _ = writeln!(
        s,
        "| α | φs | v̄ | facets | ours E/8πB | Evolver E/8πB | Evolver step | ΔE(ours−Ev.) \
| Ev. from ours: ΔE₀ | end | final E/8πB | step | moving / all hessian_seek | s | ΔE | same \
| ours from Ev.: start E/8πB | final E/8πB | step | its | λ_min | s | ΔE | same |"
    );
    let _ = writeln!(
        s,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    for c in rows {
        cross_table_row(&mut s, c);
    }
    s
}

/// The legend of [`cross_to_markdown`]: both cross-starts and the verdicts.
fn cross_legend(s: &mut String, protocol: &EvolverProtocol, set: PointSet) {
    let _ = writeln!(
        s,
        "Cross-starts (points `{}`; t/R, mesh and physics as in the comparison table). **Evolver from ours**: \
our final positions (same flat reference, targets, Y) as a datafile, then Evolver's final stage only: up to {} \
`hessian_seek` until the full Newton step < {:e} (no `V`, no `g`), budget {} s. E₀ is Evolver's `total_energy` \
before the first move; ΔE₀ = (E₀ − ours)/ours checks that both evaluate the same function. **Ours from Evolver**: \
our final stage (10⁻⁹ step, saddle check, at most {} iterations; full space, normal-only fluid steps, the solid's \
rigid motion held) from Evolver's final state of the comparison run. ΔE = (final − our minimum)/our minimum; \"same\" is \"yes\" when the \
run converged (Evolver: met the 10⁻⁹ step) with |ΔE| ≤ {:e}, \"stays, no descent\" when Evolver stayed within it but \
stopped because `hessian_seek` found no lower energy, \"lower\"/\"higher\" when the converged run ended further away. ΔE(ours−Ev.) is the comparison's (ours − Evolver)/Evolver. Evolver's \"step\" is the full Newton step of its last \
`hessian_seek` that moved; \"no descent\" means a `hessian_seek` found no lower energy along its direction (no \
move, `last_hessian_scale` ≤ 0), where the run stops.\n",
        set.name(),
        protocol.final_newton,
        protocol.step_tolerance,
        protocol.timeout.as_secs(),
        CROSS_START_ITERATIONS,
        SAME_MINIMUM,
    );
}

/// A relative difference with its sign, `—` when missing.
fn pct(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |v| format!("{v:+.2e}"))
}

/// One line of [`cross_to_markdown`]: the comparison run and both cross-starts of a point.
fn cross_table_row(s: &mut String, c: &CrossRow) {
    let r = &c.row;
    let p = &r.point;
    let ours_e = match (&r.ours.error, r.ours.energy_over_8pi_b) {
        (None, Some(v)) => format!("{v:.10}"),
        (Some(err), _) => format!("failed: {err}"),
        (None, None) => "—".into(),
    };
    let ev_e = match (&r.evolver.status, r.evolver.energy_over_8pi_b) {
        (EvolverStatus::Converged | EvolverStatus::Budget, Some(v)) => format!("{v:.10}"),
        (status, _) => status.text(),
    };
    let _ = write!(
        s,
        "| {} | {} | {} | {} | {} | {} | {} | {} |",
        p.alpha,
        p.phi_s,
        p.reduced_volume,
        r.facets,
        ours_e,
        ev_e,
        sci(r.evolver.step),
        pct(r.rel_diff()),
    );
    match &c.evolver_from_ours {
        Some(e) => {
            let fin = match (&e.status, e.energy_over_8pi_b) {
                (EvolverStatus::Converged | EvolverStatus::Budget, Some(v)) => {
                    format!("{v:.10}")
                }
                (status, _) => status.text(),
            };
            let moving = e.moves.map_or(e.newton_final, |(k, _)| k);
            let step = e.moves.map_or(e.step, |(_, step)| step);
            let _ = write!(
                s,
                " {} | {} | {} | {} | {} / {} | {:.1} | {} | {} |",
                pct(c.evolver_start_diff()),
                cross_status(e),
                fin,
                sci(step),
                moving,
                e.newton_final,
                e.seconds,
                pct(c.evolver_final_diff()),
                c.evolver_verdict(),
            );
        }
        None => s.push_str(" not run: ours did not converge | | | | | | | no |"),
    }
    match &c.ours_from_evolver {
        Some(o) => {
            let fin = match (&o.error, o.energy_over_8pi_b) {
                (None, Some(v)) => format!("{v:.10}"),
                (Some(err), Some(v)) => format!("failed at {v:.10}: {err}"),
                (Some(err), None) => format!("failed: {err}"),
                (None, None) => "—".into(),
            };
            let _ = writeln!(
                s,
                " {} | {} | {} | {} | {} | {:.1} | {} | {} |",
                opt(o.start_energy_over_8pi_b, 10),
                fin,
                sci(o.step),
                o.iterations,
                o.lowest_eigenvalue
                    .map_or_else(|| "—".into(), |v| format!("{v:.2e}")),
                o.seconds,
                pct(c.ours_final_diff()),
                c.ours_verdict(),
            );
        }
        None => s.push_str(" not run: no Evolver final state | | | | | | | no |\n"),
    }
}
