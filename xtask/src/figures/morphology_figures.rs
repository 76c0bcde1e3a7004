//! Figures 3, 4 (A-D), S3 and S4, the mesh-convergence estimate of the Figure 3 energies and the Legendre check
//! of the tension, on `morphology`'s resumable sweep with `minimize::relax_composite` per point.
//!
//! # One sweep point
//! Every point (α, φs, v̄, F) is relaxed twice with the composite protocol (SI section 4, step 5): on the mesh of
//! a coarse target (the profile's `coarse_facets`) and on the mesh of target `F`. Both results go into one line of the results
//! file, so a line is either complete (with its error estimate) or absent, and a killed run loses only the points in
//! flight. The chains of the sweep (equal α, φs, F) run in parallel (rayon, one point per core); the sparse
//! factorisations inside run sequentially ([`minimize::Par::Seq`]). `relax_composite` starts every point from its own
//! two-cap embedding at the target v̄, so no state is carried along v̄ (the sweep's continuation state is `()`).
//!
//! # Discretisation error (Figure 3 error bars)
//! With edge length h ∝ N^{-1/2} (N facets) and a discretisation error of order p in h,
//! E(N) = E∞ + C N^{-p/2}. Two levels with r = N_f/N_c (measured facet counts) give
//!
//! E∞ = E_f + (E_f − E_c) / (r^{p/2} − 1),
//!
//! i.e. E∞ = E_f + (E_f − E_c)/3 for p = 2 and r = 4 (the Richardson value, kept in `fig3_mesh_convergence.csv`).
//! The error of the fine energy is |E_f − E∞| = |E_f − E_c| / (r^{p/2} − 1), which is at most |E_f − E_c|
//! whenever r^{p/2} ≥ 2: every order p ≥ 1 at r = 4, p = 2 from r = 2. So `fig3_elastic_energy.csv` holds the fine
//! energy E_f with the error estimate |E_f − E_c| · max(1, 1/(r − 1)): |E_f − E_c| where r ≥ 2, the p = 2 Richardson
//! correction where the measured facet ratio is smaller (petaled outlines keep the coarse mesh fine near the
//! outline: α = 2.1 at targets 800/200 gives 7224/5820 facets).
//!
//! # Tension (Legendre transform)
//! The minimiser's Lagrangian is L = E + Σ ν_k (c_k − target_k), so dE*/d target_k = −ν_k and the fluid tension at
//! fixed V and A_s is τ = −∂E*/∂A_f = ν_fluid (constraint index 1). With B = 1 and A = 4πR² = 4π (R = 1) it is τR²/B
//! directly. `morphology::legendre` gives the same quantity from the energy curves,
//! τR²/B = 3 v̄ ∂e/∂v̄ + 2 φs ∂e/∂φs with e = E/(8πB).

use std::{collections::BTreeMap, fmt::Write as _, path::Path, time::Instant};

use minimize::{relax_composite, Par, Protocol};
use morphology::{
    selection::{select, EnergyPoint, Selection},
    sweep::{self, Continuation, PointOutcome, SweepOptions, SweepPoint, SweepReport},
    LineEnergyScale,
};
use nalgebra::{Rotation3, Vector3};
use plotters::style::RGBColor;

use crate::{
    error::XtaskError,
    output::Csv,
    plot::{Chart, Draw, Figure, Heatmap, Series, PALETTE},
    render::{save_row, SurfacePicture},
    report::Report,
};

use super::Options;

/// A sweep grid with its resolution: the one constant to change for a quicker or a finer default run.
#[derive(Debug, Clone, Copy)]
pub struct SweepProfile {
    /// Name used on the figures ("quick" or "full").
    pub name: &'static str,
    /// Outline ratios α (eq M1).
    pub alphas: &'static [f64],
    /// Solid area fractions φs.
    pub solid_area_fractions: &'static [f64],
    /// Reduced volumes v̄ (at least 3 for the Legendre check).
    pub reduced_volumes: &'static [f64],
    /// Target facets of the fine mesh (`CompositeSpec::target_facets`).
    pub facets: usize,
    /// Target facets of the coarse mesh of the error estimate.
    pub coarse_facets: usize,
    /// Reduced thickness t/R of the solid.
    pub thickness_over_radius: f64,
}

/// The default (quick) profile: a coarse grid that runs in a few minutes on 2 cores. α = 3.5 is left out: with the
/// current protocol one α = 3.5 point takes minutes at these meshes, or fails (measured: 816 s, then a typed
/// continuation failure, at 200 target facets).
///
/// v̄ stops at 0.995 because a closed mesh of N facets with a flat patch cannot be inflated beyond about
/// v̄ ≈ 1 − 7.5/N (measured: the 200-target error mesh, ~1.9·10³ facets, sticks at v̄ ≈ 0.996; the 800-target
/// mesh, ~5·10³ facets, at ≈ 0.9985), and near that limit the mesh, not the physics, sets the energy.
pub const QUICK: SweepProfile = SweepProfile {
    name: "quick",
    alphas: &[1.0, 1.4, 2.1],
    solid_area_fractions: &[0.02, 0.08],
    reduced_volumes: &[0.985, 0.99, 0.995],
    facets: 800,
    coarse_facets: 200,
    thickness_over_radius: 1e-3,
};

/// The paper's grid (`--full`): seven α, three φs, 11 v̄ from 0.98 to 0.999 denser toward 1 (the paper: 0.98-1.00;
/// the compact shape's energy diverges within it: E/8πB = 1.13, 2.51, 324 at v̄ = 0.995, 0.997, 0.999 for α = 1,
/// φs = 0.08), t/R = 10⁻⁴, fine meshes of about 10⁴ facets (measured: target 2000 gives 6720 facets at α = 1,
/// φs = 0.02, 25 s per relaxation). The error meshes (target 1500, about 5-8·10³ facets) must still reach v̄ = 0.999
/// (quick profile's note); measured: they do for α = 1 and 2.1 at φs = 0.08 and α = 1 at φs = 0.02, with energies
/// 447, 3.3 and 1.033 against 324, 1.2 and 1.017 on the fine meshes, so the error bars there are large.
pub const FULL: SweepProfile = SweepProfile {
    name: "full",
    alphas: &[1.0, 1.1, 1.2, 1.4, 1.7, 2.1, 3.5],
    solid_area_fractions: &[0.02, 0.04, 0.08],
    reduced_volumes: &[
        0.98, 0.983, 0.985, 0.987, 0.99, 0.992, 0.994, 0.995, 0.997, 0.998, 0.999,
    ],
    facets: 3000,
    coarse_facets: 1500,
    thickness_over_radius: 1e-4,
};

/// Poisson ratio of the solid (paper: 0.4).
pub const POISSON_RATIO: f64 = 0.4;

/// Columns of a sweep results file after the key columns (`morphology::sweep::KEY_COLUMNS`).
pub const VALUE_COLUMNS: [&str; 25] = [
    "energy_over_8pi_b",
    "energy_error_estimate",
    "energy_richardson_over_8pi_b",
    "coarse_energy_over_8pi_b",
    "bending_fluid_over_8pi_b",
    "bending_solid_over_8pi_b",
    "strain_over_8pi_b",
    "reduced_volume_reached",
    "solid_area_fraction_reached",
    "solid_gaussian_curvature",
    "lowest_eigenvalue",
    "saddle_checked",
    "step",
    "gradient",
    "constraint_residual",
    "iterations",
    "seconds",
    "solid_area_multiplier",
    "fluid_area_multiplier",
    "volume_multiplier",
    "coarse_fluid_area_multiplier",
    "mesh_facets",
    "coarse_mesh_facets",
    "coarse_iterations",
    "coarse_seconds",
];

/// Solver settings of one sweep point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PointSettings {
    /// Reduced thickness t/R.
    pub thickness_over_radius: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
    /// Target facets of the coarse mesh.
    pub coarse_facets: usize,
}

/// The value columns as owned strings (for `SweepOptions`).
pub(crate) fn value_columns() -> Vec<String> {
    VALUE_COLUMNS.iter().map(|s| s.to_string()).collect()
}

/// One relaxation at a given target facet count, with the parallelism of the factorisations switched off.
///
/// The composite mesh refines its outline to `min(h_bg/2, P/96)` whatever the target (`mesh::composite_vesicle`),
/// so a smaller target alone hardly coarsens it (measured: targets 200 and 400 give 3264 and 3360 facets). The
/// coarse level therefore also scales the outline edge by the same factor as the background edge,
/// h0_c = h0_f √(N_f/N_c), so that every edge length grows by √(N_f/N_c) and h ∝ N^{-1/2} holds.
fn relax(p: &SweepPoint, facets: usize, s: &PointSettings) -> Result<minimize::Relaxation, String> {
    relax_protocol(&point_protocol(p, facets, s)?, facets)
}

/// Runs a protocol of [`point_protocol`] at `facets` target facets, its error naming the resolution.
pub(super) fn relax_protocol(
    protocol: &Protocol,
    facets: usize,
) -> Result<minimize::Relaxation, String> {
    relax_composite(protocol, &mut |_| {}).map_err(|e| format!("{facets} target facets: {e}"))
}

/// The protocol of [`relax`] (mesh spec, t/R, ν, v̄; sequential factorisations).
pub(crate) fn point_protocol(
    p: &SweepPoint,
    facets: usize,
    s: &PointSettings,
) -> Result<Protocol, String> {
    let mut spec = mesh::CompositeSpec::new(p.alpha, p.solid_area_fraction, facets);
    if facets < p.facets {
        let h_bg = |n: usize| (16.0 * std::f64::consts::PI / (3f64.sqrt() * n as f64)).sqrt();
        let perimeter =
            mesh::Outline::with_area(p.alpha, 4.0 * std::f64::consts::PI * p.solid_area_fraction)
                .map_err(|e| format!("outline: {e}"))?
                .perimeter();
        let h0_fine = (0.5 * h_bg(p.facets))
            .min(perimeter / 96.0)
            .min(h_bg(p.facets));
        spec =
            spec.with_outline_edge((h0_fine * (p.facets as f64 / facets as f64).sqrt()).min(0.5));
    }
    let mut protocol = Protocol::new(
        spec,
        s.thickness_over_radius,
        s.poisson_ratio,
        p.reduced_volume,
    );
    protocol.settings.par = Par::Seq;
    protocol.stage_settings.par = Par::Seq;
    Ok(protocol)
}

/// Minimises one sweep point at both resolutions and returns the values of [`VALUE_COLUMNS`].
pub(crate) fn solve_point(p: &SweepPoint, s: &PointSettings) -> Result<Vec<f64>, String> {
    let coarse = relax(p, s.coarse_facets, s)?;
    let fine = relax(p, p.facets, s)?;
    let mult = |r: &minimize::Relaxation, k: usize| -> Result<f64, String> {
        r.outcome.state.multipliers.get(k).copied().ok_or_else(|| {
            format!(
                "the minimiser returned {} multipliers; expected solid area, fluid area, volume first",
                r.outcome.state.multipliers.len()
            )
        })
    };
    let (ef, ec) = (
        fine.report.energy_over_8pi_b,
        coarse.report.energy_over_8pi_b,
    );
    let (nf, nc) = (
        fine.mesh.surface.n_facets() as f64,
        coarse.mesh.surface.n_facets() as f64,
    );
    let ratio = nf / nc;
    if ratio.is_nan() || ratio <= 1.0 {
        return Err(format!(
            "the fine mesh ({nf} facets) is not finer than the coarse one ({nc} facets)"
        ));
    }
    // Second order in h ∝ N^{-1/2}: E∞ = E_f + (E_f − E_c)/(r − 1) (module docs).
    let richardson = ef + (ef - ec) / (ratio - 1.0);
    // |E_f − E_c| bounds the fine error for p ≥ 1 at r ≥ 4 and for p = 2 at r ≥ 2; below r = 2 (petaled outlines,
    // whose curvature-resolved outline keeps both meshes fine) the p = 2 correction |E_f − E_c|/(r − 1) is larger.
    let error = (ef - ec).abs() * (1.0 / (ratio - 1.0)).max(1.0);
    let r = &fine.report;
    let o = &fine.outcome;
    Ok(vec![
        ef,
        error,
        richardson,
        ec,
        r.bending_fluid_over_8pi_b,
        r.bending_solid_over_8pi_b,
        r.strain_over_8pi_b,
        r.reduced_volume,
        r.solid_area_fraction,
        r.solid_gaussian_curvature,
        o.lowest_eigenvalue.unwrap_or(0.0),
        if o.lowest_eigenvalue.is_some() {
            1.0
        } else {
            0.0
        },
        o.state.step,
        o.state.gradient,
        o.state.constraint_residual,
        fine.iterations as f64,
        fine.seconds,
        mult(&fine, 0)?,
        mult(&fine, 1)?,
        mult(&fine, 2)?,
        mult(&coarse, 1)?,
        nf,
        nc,
        coarse.iterations as f64,
        coarse.seconds,
    ])
}

fn morph_err(e: morphology::MorphologyError) -> XtaskError {
    XtaskError::from(e)
}

/// Runs (or resumes) a sweep into `results`, printing a progress line (points done/total, ETA) on stderr.
pub(crate) fn run_sweep(
    tag: &str,
    points: &[SweepPoint],
    results: &Path,
    settings: &PointSettings,
    shard: (usize, usize),
    retry_failed: bool,
) -> Result<SweepReport, XtaskError> {
    let options = SweepOptions {
        value_columns: value_columns(),
        settings: settings.columns(),
        shard,
        continuation: Continuation::Inflating,
        retry_failed,
    };
    let report = sweep::run(
        points,
        results,
        &options,
        |p, _warm: Option<()>| {
            let r = solve_point(p, settings).map(|v| (v, ()));
            if let Err(e) = &r {
                eprintln!(
                    "[{tag}] point α = {}, φs = {}, v̄ = {}, {} facets failed: {e}",
                    p.alpha, p.solid_area_fraction, p.reduced_volume, p.facets
                );
            }
            r
        },
        |pr| {
            let eta = pr.eta_s.map_or("?".to_string(), |s| format!("{s:.0} s"));
            eprintln!(
                "[{tag}] {}/{} points, {:.0} s elapsed, ETA {eta}",
                pr.finished, pr.to_run, pr.elapsed_s
            );
        },
    )
    .map_err(morph_err)?;
    Ok(report)
}

/// One line of a sweep results file.
#[derive(Debug, Clone)]
pub(crate) struct Row {
    /// The key.
    pub point: SweepPoint,
    values: Vec<f64>,
}

impl Row {
    /// The value of a column of [`VALUE_COLUMNS`].
    pub fn get(&self, column: &str) -> f64 {
        let k = VALUE_COLUMNS
            .iter()
            .position(|c| *c == column)
            .expect("a known value column");
        self.values[k]
    }

    fn energy_point(&self) -> EnergyPoint {
        EnergyPoint {
            alpha: self.point.alpha,
            solid_area_fraction: self.point.solid_area_fraction,
            reduced_volume: self.point.reduced_volume,
            energy_over_8pi_b: self.get("energy_over_8pi_b"),
            energy_error_estimate: self.get("energy_error_estimate"),
        }
    }
}

/// Reads a results file and keeps the rows of `settings` whose key is one of `points`, in the order of `points`.
pub(crate) fn read_rows(
    results: &Path,
    points: &[SweepPoint],
    settings: &PointSettings,
) -> Result<Vec<Row>, XtaskError> {
    let options = SweepOptions {
        value_columns: value_columns(),
        settings: settings.columns(),
        shard: (0, 1),
        continuation: Continuation::Inflating,
        retry_failed: false,
    };
    let by_key: BTreeMap<String, Vec<f64>> = sweep::read_results(results, &options)
        .map_err(morph_err)?
        .into_iter()
        .map(|(p, v)| (p.key(), v))
        .collect();
    Ok(points
        .iter()
        .filter_map(|p| {
            by_key.get(&p.key()).map(|v| Row {
                point: *p,
                values: v.clone(),
            })
        })
        .collect())
}

/// The grid of a profile.
fn profile_points(profile: &SweepProfile) -> Vec<SweepPoint> {
    sweep::grid(
        profile.alphas,
        profile.solid_area_fractions,
        profile.reduced_volumes,
        profile.facets,
    )
}

/// Selection at every (φs, v̄) of `rows` at which every α of `alphas` has an energy (Figure 4). A (φs, v̄) with a
/// failed or missing α is left out, not decided among the remaining shapes; its count is returned.
pub(crate) fn selections(
    rows: &[Row],
    alphas: &[f64],
    scale: &LineEnergyScale,
) -> Result<(Vec<Selection>, usize), XtaskError> {
    let mut count: BTreeMap<(u64, u64), usize> = BTreeMap::new();
    for r in rows {
        *count
            .entry((
                r.point.solid_area_fraction.to_bits(),
                r.point.reduced_volume.to_bits(),
            ))
            .or_default() += 1;
    }
    let complete = |r: &Row| {
        count[&(
            r.point.solid_area_fraction.to_bits(),
            r.point.reduced_volume.to_bits(),
        )] == alphas.len()
    };
    let incomplete = count.values().filter(|&&n| n != alphas.len()).count();
    let pts: Vec<EnergyPoint> = rows
        .iter()
        .filter(|r| complete(r))
        .map(Row::energy_point)
        .collect();
    let sel = select(&pts, scale).map_err(|e| XtaskError::Compute(format!("selection: {e}")))?;
    Ok((sel, incomplete))
}

/// The sweep of one run of `reproduce-figures`, shared by the figures that need it.
pub(super) struct SweepData {
    pub(super) profile: SweepProfile,
    pub(super) rows: Vec<Row>,
    missing: usize,
}

impl SweepData {
    /// Every computed state as an [`EnergyPoint`] (energy and error estimate).
    pub(super) fn energy_points(&self) -> Vec<EnergyPoint> {
        self.rows.iter().map(Row::energy_point).collect()
    }

    /// The profile's resolution, for figure notes.
    pub(super) fn note(&self) -> String {
        resolution_note(self)
    }

    /// The profile's α grid.
    pub(super) fn alphas(&self) -> &'static [f64] {
        self.profile.alphas
    }
}

/// Runs (or resumes) the Figure 3 sweep into `OUT/fig3_sweep.csv` and records its wall time.
pub(super) fn fig3_sweep(opts: &Options, report: &mut Report) -> Result<SweepData, XtaskError> {
    let profile = if opts.full { FULL } else { QUICK };
    let points = profile_points(&profile);
    let results = opts.out.join("fig3_sweep.csv");
    let settings = PointSettings {
        thickness_over_radius: profile.thickness_over_radius,
        poisson_ratio: POISSON_RATIO,
        coarse_facets: profile.coarse_facets,
    };
    eprintln!(
        "[fig3] {} sweep: {} points × 2 resolutions ({} and {} target facets), t/R = {:e} -> {}",
        profile.name,
        points.len(),
        settings.coarse_facets,
        profile.facets,
        profile.thickness_over_radius,
        results.display()
    );
    let start = Instant::now();
    let sweep_report = run_sweep(
        "fig3",
        &points,
        &results,
        &settings,
        opts.shard.unwrap_or((0, 1)),
        opts.retry_failed,
    )?;
    let wall = start.elapsed().as_secs_f64();
    let (done, skipped, failed_n) = sweep_report.counts();
    let failed: Vec<(SweepPoint, String)> = sweep_report
        .points
        .iter()
        .filter_map(|(p, o)| match o {
            PointOutcome::Failed(m) => Some((*p, m.clone())),
            _ => None,
        })
        .collect();
    let rows = read_rows(&results, &points, &settings)?;
    let missing = points.len() - rows.len();
    let per_point = |col: &str| {
        if rows.is_empty() {
            0.0
        } else {
            rows.iter().map(|r| r.get(col)).sum::<f64>() / rows.len() as f64
        }
    };
    let mean_facets = per_point("mesh_facets");
    let mut body = format!(
        "Profile `{}`: α ∈ {:?}, φs ∈ {:?}, v̄ ∈ {:?}, t/R = {:e}, ν = {POISSON_RATIO}, each point at {} and {} target \
         facets (mean {:.0} and {:.0} facets). Results file: `fig3_sweep.csv` (resumable).\n\n\
         - this run: {done} points computed, {skipped} already in the file, {failed_n} failed; wall time {wall:.1} s\
         {}\n\
         - solver time per point (from the file, {} points): fine mesh {:.1} s, coarse mesh {:.1} s\n",
        profile.name,
        profile.alphas,
        profile.solid_area_fractions,
        profile.reduced_volumes,
        profile.thickness_over_radius,
        settings.coarse_facets,
        profile.facets,
        per_point("coarse_mesh_facets"),
        mean_facets,
        if done > 0 {
            format!(
                " ({:.1} s per computed point on {} cores)",
                wall / done as f64,
                std::thread::available_parallelism().map_or(1, |n| n.get())
            )
        } else {
            String::new()
        },
        rows.len(),
        per_point("seconds"),
        per_point("coarse_seconds"),
    );
    body.push_str(&solver_time_table(&rows));
    if !failed.is_empty() {
        body.push_str("\nFailed points (not in the figures; recorded in `fig3_sweep.csv.failed.csv`, a rerun reports them without running \
             them, `--retry-failed` runs them again):\n\n| α | φs | v̄ | error |\n|---|---|---|---|\n");
        for (p, m) in &failed {
            let _ = writeln!(
                body,
                "| {} | {} | {} | {} |",
                p.alpha,
                p.solid_area_fraction,
                p.reduced_volume,
                m.replace('|', "/")
            );
        }
    }
    report.section("Figure 3 sweep", body);
    report.timing("fig3: sweep (both resolutions)", wall);
    Ok(SweepData {
        profile,
        rows,
        missing,
    })
}

/// The energy axis of one Figure 3 panel: from just below the lowest energy to the top of the highest error bar, but
/// at most twice the panel's median energy, so that the divergence near v̄ = 1 (E/8πB in the hundreds) does not
/// flatten the curves whose differences the figure is about. None for an empty panel (automatic range).
fn fig3_y_range(values: &[(f64, f64)]) -> Option<(f64, f64)> {
    let mut energies: Vec<f64> = values
        .iter()
        .map(|v| v.0)
        .filter(|e| e.is_finite())
        .collect();
    if energies.is_empty() {
        return None;
    }
    energies.sort_by(f64::total_cmp);
    let median = energies[energies.len() / 2];
    let lowest = energies[0];
    let top = values
        .iter()
        .map(|(e, err)| e + if err.is_finite() { *err } else { 0.0 })
        .filter(|v| v.is_finite())
        .fold(lowest, f64::max)
        .min(2.0 * median);
    let span = (top - lowest).max(1e-6 * lowest.abs().max(1.0));
    Some((lowest - 0.08 * span, top + 0.04 * span))
}

/// Surface Evolver 2.70's time per point on this problem: 30-45 s, without reaching the 10⁻⁹ step in 120 Newton iterations; its
/// 10⁴-facet runs blew up during the volume ramp.
const EVOLVER_SECONDS_PER_POINT: (f64, f64) = (30.0, 45.0);

/// The solver time of the finished points per α (both resolutions), their sum, and the estimate of an uninterrupted
/// sweep's wall time on this machine's cores; Surface Evolver's time per point alongside.
fn solver_time_table(rows: &[Row]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let mut alphas: Vec<f64> = rows.iter().map(|r| r.point.alpha).collect();
    alphas.sort_by(f64::total_cmp);
    alphas.dedup();
    let mut out = String::from(
        "\nSolver time of the points in the file (wall time of each relaxation, summed over both resolutions):\n\n\
         | α | points | mean facets (fine / coarse) | fine s: mean / max | coarse s: mean / max | iterations (fine, mean) |\n\
         |---|---|---|---|---|---|\n",
    );
    let stats = |rs: &[&Row], col: &str| {
        let v: Vec<f64> = rs.iter().map(|r| r.get(col)).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (mean, v.iter().copied().fold(0.0, f64::max))
    };
    for a in &alphas {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.point.alpha == *a).collect();
        let (fine, fine_max) = stats(&rs, "seconds");
        let (coarse, coarse_max) = stats(&rs, "coarse_seconds");
        let _ = writeln!(
            out,
            "| {a} | {} | {:.0} / {:.0} | {fine:.1} / {fine_max:.1} | {coarse:.1} / {coarse_max:.1} | {:.0} |",
            rs.len(),
            stats(&rs, "mesh_facets").0,
            stats(&rs, "coarse_mesh_facets").0,
            stats(&rs, "iterations").0,
        );
    }
    let total: f64 = rows
        .iter()
        .map(|r| r.get("seconds") + r.get("coarse_seconds"))
        .sum();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let fine_mean = rows.iter().map(|r| r.get("seconds")).sum::<f64>() / rows.len() as f64;
    let _ = writeln!(
        out,
        "\nSummed solver time: {total:.0} s ({:.2} h) for {} points, i.e. about {:.0} s ({:.2} h) of wall time for an \
         uninterrupted sweep on {cores} cores (points run in parallel, one per core). Per point, the fine mesh alone \
         takes {fine_mean:.1} s on average (to a 10⁻⁹ step, saddle-checked); Surface Evolver 2.70 took {}-{} s per \
         point at about 2.5·10³ facets without reaching the 10⁻⁹ step, and blew up at 10⁴ facets.",
        total / 3600.0,
        rows.len(),
        total / cores as f64,
        total / cores as f64 / 3600.0,
        EVOLVER_SECONDS_PER_POINT.0,
        EVOLVER_SECONDS_PER_POINT.1,
    );
    out
}

fn resolution_note(d: &SweepData) -> String {
    let mean =
        |col: &str| d.rows.iter().map(|r| r.get(col)).sum::<f64>() / d.rows.len().max(1) as f64;
    format!(
        "{} profile: t/R = {:e}, ≈{:.0} facets, error bars from ≈{:.0}-facet meshes; {}/{} points missing.{}",
        d.profile.name,
        d.profile.thickness_over_radius,
        mean("mesh_facets"),
        mean("coarse_mesh_facets"),
        d.missing,
        d.missing + d.rows.len(),
        if d.profile.name == "quick" {
            " Reduced resolution (--full: the paper's)."
        } else {
            ""
        }
    )
}

fn alpha_color(profile: &SweepProfile, alpha: f64) -> RGBColor {
    let k = profile.alphas.iter().position(|&a| a == alpha).unwrap_or(0);
    PALETTE[k % PALETTE.len()]
}

/// Rows of one (α, φs) curve, in increasing v̄.
pub(super) fn curve(rows: &[Row], alpha: f64, phi: f64) -> Vec<&Row> {
    let mut c: Vec<&Row> = rows
        .iter()
        .filter(|r| r.point.alpha == alpha && r.point.solid_area_fraction == phi)
        .collect();
    c.sort_by(|a, b| a.point.reduced_volume.total_cmp(&b.point.reduced_volume));
    c
}

pub(super) fn find(rows: &[Row], alpha: f64, phi: f64, v: f64) -> Option<&Row> {
    rows.iter().find(|r| {
        r.point.alpha == alpha && r.point.solid_area_fraction == phi && r.point.reduced_volume == v
    })
}

/// Figure 3: `fig3_elastic_energy.csv`, `fig3_mesh_convergence.csv`, the plot, the trend checks and the Legendre
/// check of the tension.
pub(super) fn fig3(opts: &Options, d: &SweepData, report: &mut Report) -> Result<(), XtaskError> {
    let p = &d.profile;
    let mut csv = Csv::new(&[
        "alpha",
        "solid_area_fraction",
        "reduced_volume",
        "facets",
        "energy_over_8pi_b",
        "energy_error_estimate",
    ]);
    let mut conv = Csv::new(&[
        "alpha",
        "solid_area_fraction",
        "reduced_volume",
        "coarse_facets",
        "fine_facets",
        "coarse_energy_over_8pi_b",
        "fine_energy_over_8pi_b",
        "richardson_energy_over_8pi_b",
        "energy_error_estimate",
        "bending_fluid_over_8pi_b",
        "bending_solid_over_8pi_b",
        "strain_over_8pi_b",
    ]);
    for r in &d.rows {
        let q = r.point;
        csv.row(&[
            q.alpha,
            q.solid_area_fraction,
            q.reduced_volume,
            r.get("mesh_facets"),
            r.get("energy_over_8pi_b"),
            r.get("energy_error_estimate"),
        ]);
        conv.row(&[
            q.alpha,
            q.solid_area_fraction,
            q.reduced_volume,
            r.get("coarse_mesh_facets"),
            r.get("mesh_facets"),
            r.get("coarse_energy_over_8pi_b"),
            r.get("energy_over_8pi_b"),
            r.get("energy_richardson_over_8pi_b"),
            r.get("energy_error_estimate"),
            r.get("bending_fluid_over_8pi_b"),
            r.get("bending_solid_over_8pi_b"),
            r.get("strain_over_8pi_b"),
        ]);
    }
    csv.write(&opts.out.join("fig3_elastic_energy.csv"))?;
    conv.write(&opts.out.join("fig3_mesh_convergence.csv"))?;
    let mut panels = Vec::new();
    let mut clipped = false;
    for (k, &phi) in p.solid_area_fractions.iter().enumerate() {
        let values: Vec<(f64, f64)> = d
            .rows
            .iter()
            .filter(|r| r.point.solid_area_fraction == phi)
            .map(|r| (r.get("energy_over_8pi_b"), r.get("energy_error_estimate")))
            .collect();
        let y_range = fig3_y_range(&values);
        clipped |= y_range.is_some_and(|(_, hi)| values.iter().any(|(e, err)| e + err > hi));
        let mut chart = Chart {
            title: format!("Figure 3{}: φs = {phi}", (b'A' + k as u8) as char),
            x_label: "reduced volume v̄".into(),
            y_label: "elastic energy E / 8πB".into(),
            legend_lower_right: false,
            y_range,
            ..Default::default()
        };
        for &alpha in p.alphas {
            let c = curve(&d.rows, alpha, phi);
            let color = alpha_color(p, alpha);
            chart.series.push(Series {
                label: format!("α = {alpha}"),
                points: c
                    .iter()
                    .map(|r| (r.point.reduced_volume, r.get("energy_over_8pi_b")))
                    .collect(),
                color,
                draw: Draw::Line,
            });
            for r in &c {
                let (v, e, err) = (
                    r.point.reduced_volume,
                    r.get("energy_over_8pi_b"),
                    r.get("energy_error_estimate"),
                );
                // Error bar: a vertical segment E ± error.
                chart.series.push(Series {
                    label: String::new(),
                    points: vec![(v, e - err), (v, e + err)],
                    color,
                    draw: Draw::Line,
                });
                chart.series.push(Series {
                    label: String::new(),
                    points: vec![(v, e)],
                    color,
                    draw: Draw::Markers,
                });
            }
        }
        panels.push(chart);
    }
    let mut note = resolution_note(d);
    if clipped {
        note.push_str(
            " The energy axis stops at twice the panel's median energy: the divergence toward v̄ = 1 continues \
             off the top (values in fig3_elastic_energy.csv).",
        );
    }
    Figure { panels, note }.save(&opts.out.join("fig3_elastic_energy"))?;
    report.section(
        "Figure 3: trends checked on the computed energies",
        fig3_trends(d),
    );
    super::legendre_check::legendre_check(opts, d, report)?;
    Ok(())
}

pub(super) fn pass(ok: bool) -> &'static str {
    if ok {
        "PASS"
    } else {
        "FAIL"
    }
}

/// The Figure 3 statements, checked on the data: E falls with α at every v̄; E rises with φs; the steep rise sets
/// in closer to v̄ = 1 for smaller φs (the slope at the top of the v̄ range grows with φs).
fn fig3_trends(d: &SweepData) -> String {
    let p = &d.profile;
    let e = |r: &Row| r.get("energy_over_8pi_b");
    let er = |r: &Row| r.get("energy_error_estimate");
    // (1) E(α) decreasing at each (φs, v̄).
    let (mut pairs, mut strict, mut beyond) = (0, 0, 0);
    let mut worst = 0.0f64;
    for &phi in p.solid_area_fractions {
        for &v in p.reduced_volumes {
            let c: Vec<&Row> = p
                .alphas
                .iter()
                .filter_map(|&a| find(&d.rows, a, phi, v))
                .collect();
            for w in c.windows(2) {
                pairs += 1;
                let rise = e(w[1]) - e(w[0]);
                if rise < 0.0 {
                    strict += 1;
                } else {
                    worst = worst.max(rise);
                    if rise > (er(w[0]).powi(2) + er(w[1]).powi(2)).sqrt() {
                        beyond += 1;
                    }
                }
            }
        }
    }
    let mut s = String::from(
        "| statement (paper, Figure 3) | check | measured | result |\n|---|---|---|---|\n",
    );
    let _ = writeln!(
        s,
        "| E falls with α at every v̄ | consecutive α pairs at equal (φs, v̄) | {strict}/{pairs} pairs decrease; {beyond} \
         rise by more than the combined error (largest rise {worst:.2e}) | {} |",
        pass(pairs > 0 && beyond == 0)
    );
    // (2) E(φs) increasing at each (α, v̄).
    let (mut pairs, mut strict, mut beyond) = (0, 0, 0);
    let mut least = f64::INFINITY;
    for &a in p.alphas {
        for &v in p.reduced_volumes {
            let c: Vec<&Row> = p
                .solid_area_fractions
                .iter()
                .filter_map(|&phi| find(&d.rows, a, phi, v))
                .collect();
            for w in c.windows(2) {
                pairs += 1;
                let rise = e(w[1]) - e(w[0]);
                least = least.min(rise);
                if rise > 0.0 {
                    strict += 1;
                } else if -rise > (er(w[0]).powi(2) + er(w[1]).powi(2)).sqrt() {
                    beyond += 1;
                }
            }
        }
    }
    let _ = writeln!(
        s,
        "| E rises with φs | consecutive φs pairs at equal (α, v̄) | {strict}/{pairs} pairs increase; {beyond} fall by \
         more than the combined error (smallest rise {least:.2e}) | {} |",
        pass(pairs > 0 && beyond == 0)
    );
    // (3) Steep rise toward v̄ = 1: the slope of the last v̄ interval is positive and larger than the first; and it
    // is smaller for smaller φs (the divergence sits closer to 1).
    let slope = |c: &[&Row], i: usize| {
        (e(c[i + 1]) - e(c[i])) / (c[i + 1].point.reduced_volume - c[i].point.reduced_volume)
    };
    let (mut curves, mut steep) = (0, 0);
    let (mut ordered, mut compared) = (0, 0);
    let mut detail = String::new();
    for &a in p.alphas {
        let mut tops = Vec::new();
        for &phi in p.solid_area_fractions {
            let c = curve(&d.rows, a, phi);
            if c.len() < 2 {
                continue;
            }
            let n = c.len() - 1;
            let top = slope(&c, n - 1);
            curves += 1;
            if top > 0.0 && (n < 2 || top > slope(&c, 0)) {
                steep += 1;
            }
            tops.push((phi, top));
        }
        for w in tops.windows(2) {
            compared += 1;
            if w[1].1 > w[0].1 {
                ordered += 1;
            }
        }
        if !tops.is_empty() {
            let list: Vec<String> = tops
                .iter()
                .map(|(phi, t)| format!("φs {phi}: {t:.1}"))
                .collect();
            let _ = write!(detail, "α {a}: {}; ", list.join(", "));
        }
    }
    let _ = writeln!(
        s,
        "| steep rise as v̄ → 1 | slope of the last v̄ interval > 0 and > slope of the first | {steep}/{curves} curves | {} |",
        pass(curves > 0 && steep == curves)
    );
    let _ = writeln!(
        s,
        "| the rise sets in closer to 1 for smaller φs | slope dE/dv̄ at the top of the range grows with φs at each α | \
         {ordered}/{compared} pairs ({detail}) | {} |",
        pass(compared > 0 && ordered == compared)
    );
    s
}

/// Level boundaries between consecutive α of the grid, so that each band of a [`Heatmap`] is one α.
pub(super) fn alpha_levels(alphas: &[f64]) -> Vec<f64> {
    alphas.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

/// Figure 4 A-C (total energy with the line energy; preferred-shape bars) and 4D (preferred α against φs).
pub(super) fn fig4(opts: &Options, d: &SweepData, report: &mut Report) -> Result<(), XtaskError> {
    let p = &d.profile;
    let scale = LineEnergyScale::default();
    let (sel, incomplete) = selections(&d.rows, p.alphas, &scale)?;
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
            let line = morphology::line_energy::line_energy_over_8pi_b(alpha, phi, &scale)
                .map_err(|e| XtaskError::Compute(format!("line energy: {e}")))?;
            let c = curve(&d.rows, alpha, phi);
            for r in &c {
                csv.row(&[
                    alpha,
                    phi,
                    r.point.reduced_volume,
                    r.get("energy_over_8pi_b"),
                    line,
                    r.get("energy_over_8pi_b") + line,
                    r.get("energy_error_estimate"),
                ]);
            }
            chart.series.push(Series {
                label: format!("α = {alpha}"),
                points: c
                    .iter()
                    .map(|r| (r.point.reduced_volume, r.get("energy_over_8pi_b") + line))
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
    // The preferred-shape bars: v̄ across, one row per φs, colour = preferred α, grey markers where the preferred
    // shape cannot be told apart from the runner-up within the error bars.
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
    for s in &sel {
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
    bars.write(&opts.out.join("fig4_preferred_shape.csv"))?;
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
    let bar_chart = Chart {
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
    };
    // 4D: preferred α against φs at fixed v̄ (a few v̄ of the grid), with the continuous optimum α*.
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
    Figure {
        panels: vec![bar_chart, chart_d],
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

/// Figure S4: preferred shape over v̄ and the reduced size R/(B/σ), one panel per φs; and how much of the diagram
/// keeps the preferred shape of D = 30 µm when the size changes by a factor of two either way.
pub(super) fn fig_s4(opts: &Options, d: &SweepData, report: &mut Report) -> Result<(), XtaskError> {
    let p = &d.profile;
    let base = LineEnergyScale::default();
    // log10 R/(B/σ) from 1 to 3.5 (R/(B/σ) = 10 to ~3000; the paper's D = 30 µm is 600).
    let logs: Vec<f64> = (0..=20).map(|k| 1.0 + 0.125 * k as f64).collect();
    let mut csv = Csv::new(&[
        "solid_area_fraction",
        "reduced_volume",
        "reduced_size",
        "preferred_alpha",
        "distinguishable",
    ]);
    let mut per_size: Vec<Vec<Selection>> = Vec::with_capacity(logs.len());
    for &l in &logs {
        let (s, _) = selections(&d.rows, p.alphas, &base.with_reduced_size(10f64.powf(l)))?;
        for x in &s {
            csv.row(&[
                x.solid_area_fraction,
                x.reduced_volume,
                10f64.powf(l),
                x.preferred_alpha,
                if x.distinguishable { 1.0 } else { 0.0 },
            ]);
        }
        per_size.push(s);
    }
    csv.write(&opts.out.join("figS4_state_diagram.csv"))?;
    let mut panels = Vec::new();
    let default_log = base.reduced_size().log10();
    for &phi in p.solid_area_fractions {
        let values: Vec<Vec<Option<f64>>> = p
            .reduced_volumes
            .iter()
            .map(|&v| {
                per_size
                    .iter()
                    .map(|s| {
                        s.iter()
                            .find(|x| x.solid_area_fraction == phi && x.reduced_volume == v)
                            .map(|x| x.preferred_alpha)
                    })
                    .collect()
            })
            .collect();
        let (v0, v1) = (
            p.reduced_volumes[0],
            p.reduced_volumes[p.reduced_volumes.len() - 1],
        );
        panels.push(Chart {
            title: format!("Figure S4: φs = {phi}"),
            x_label: "reduced volume v̄".into(),
            y_label: "log10 R/(B/σ)".into(),
            heatmap: Some(Heatmap {
                x: p.reduced_volumes.to_vec(),
                y: logs.clone(),
                values,
                levels: alpha_levels(p.alphas),
                unit: "(α band)".into(),
            }),
            series: vec![Series {
                label: "D = 30 µm".into(),
                points: vec![(v0, default_log), (v1, default_log)],
                color: RGBColor(255, 255, 255),
                draw: Draw::Dashed,
            }],
            legend_lower_right: true,
            ..Default::default()
        });
    }
    Figure {
        panels,
        note: format!(
            "B = 25 kT, σ = 1 kT/nm; R/(B/σ) = 600 is D = 30 µm (dashed). {}",
            resolution_note(d)
        ),
    }
    .save(&opts.out.join("figS4_state_diagram"))?;
    // Insensitivity: cells that keep the D = 30 µm choice for R/(B/σ) within a factor of two of 600.
    let (at_default, _) = selections(&d.rows, p.alphas, &base)?;
    let (mut same, mut cells) = (0, 0);
    for (s, &l) in per_size.iter().zip(&logs) {
        if (l - default_log).abs() > 2f64.log10() + 1e-9 {
            continue;
        }
        for x in s {
            if let Some(y) = at_default.iter().find(|y| {
                y.solid_area_fraction == x.solid_area_fraction
                    && y.reduced_volume == x.reduced_volume
            }) {
                cells += 1;
                if y.preferred_alpha == x.preferred_alpha {
                    same += 1;
                }
            }
        }
    }
    let compact_all = per_size
        .iter()
        .zip(&logs)
        .filter(|(s, _)| s.iter().all(|x| x.preferred_alpha == p.alphas[0]))
        .map(|(_, l)| 10f64.powf(*l))
        .fold(f64::INFINITY, f64::min);
    report.section(
        "Figure S4: state diagram over v̄ and R/(B/σ)",
        format!(
            "Insensitivity to the vesicle size (the SI): for R/(B/σ) within a factor of two of 600 (D = 15-60 µm), \
             {same}/{cells} (φs, v̄) cells keep the preferred shape of D = 30 µm. The compact shape wins everywhere in \
             the computed (φs, v̄) range from R/(B/σ) = {} on (`figS4_state_diagram.csv`).\n",
            if compact_all.is_finite() {
                format!("{compact_all:.0}")
            } else {
                "(never on this grid)".into()
            }
        ),
    );
    Ok(())
}

/// Figure S3: relaxed meshes (α = 1 and the profile's largest α, 3.5 with `--full`, at φs = 0.08, v̄ = 0.99)
/// coloured by mean and by Gaussian curvature.
pub(super) fn fig_s3(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    let profile = if opts.full { FULL } else { QUICK };
    let settings = PointSettings {
        thickness_over_radius: profile.thickness_over_radius,
        poisson_ratio: POISSON_RATIO,
        coarse_facets: profile.coarse_facets,
    };
    let mut relaxed = Vec::new();
    for alpha in [profile.alphas[0], profile.alphas[profile.alphas.len() - 1]] {
        let point = SweepPoint {
            alpha,
            solid_area_fraction: 0.08,
            reduced_volume: 0.99,
            facets: profile.facets,
        };
        let protocol = Protocol::new(
            mesh::CompositeSpec::new(alpha, 0.08, profile.facets),
            settings.thickness_over_radius,
            settings.poisson_ratio,
            point.reduced_volume,
        );
        let r = relax_composite(&protocol, &mut |_| {})
            .map_err(|e| XtaskError::Compute(format!("Figure S3, α = {alpha}: {e}")))?;
        let mut s = r.mesh.surface.clone();
        let pos: Vec<Vector3<f64>> = r
            .outcome
            .state
            .x
            .chunks_exact(3)
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect();
        s.set_positions(&pos)
            .map_err(|e| XtaskError::Compute(format!("Figure S3: {e}")))?;
        let h = s.mean_curvature_cotangent();
        let deficits = s.angle_deficits();
        let mut star = vec![0.0; s.n_vertices()];
        mesh::geometry::vertex_star_areas(s.positions(), s.topology(), &mut star);
        // Pointwise K = angle deficit / (star area / 3).
        let k: Vec<f64> = deficits
            .iter()
            .zip(&star)
            .map(|(d, a)| if *a > 0.0 { 3.0 * d / a } else { 0.0 })
            .collect();
        let setup = crate::mesh_out::ElasticSetup {
            reference: r.mesh.reference_positions.clone(),
            parameters: elastic::Parameters {
                young_modulus: r.young_modulus,
                poisson_ratio: settings.poisson_ratio,
                ..elastic::Parameters::default()
            },
        };
        let vtu = format!("figS3_alpha{alpha:?}_phi0.08.vtu");
        crate::mesh_out::write(
            &opts.out.join(vtu),
            &r.mesh.surface,
            &r.outcome.state.x,
            &setup,
        )?;
        let l = &r.mesh.boundary_loop;
        let lines: Vec<[u32; 2]> = (0..l.len()).map(|i| [l[i], l[(i + 1) % l.len()]]).collect();
        relaxed.push((alpha, s, h, k, lines, r.report));
    }
    // Colour ranges: the 98th percentile of |field| over both meshes, so a few vertices at the outline do not wash
    // the picture out.
    let h_range = percentile_abs(relaxed.iter().map(|r| r.2.as_slice()), 0.98);
    let k_range = percentile_abs(relaxed.iter().map(|r| r.3.as_slice()), 0.98);
    let view = Rotation3::from_axis_angle(&Vector3::x_axis(), -0.6);
    let mut pictures = Vec::new();
    let mut rows = String::from(
        "| α | facets | E/8πB | ∫_solid K dA | max |H| | max |K| |\n|---|---|---|---|---|---|\n",
    );
    for (alpha, s, h, k, lines, rep) in &relaxed {
        let _ = writeln!(
            rows,
            "| {alpha} | {} | {:.4} | {:.3e} | {:.3} | {:.3} |",
            s.n_facets(),
            rep.energy_over_8pi_b,
            rep.solid_gaussian_curvature,
            h.iter().fold(0.0f64, |m, x| m.max(x.abs())),
            k.iter().fold(0.0f64, |m, x| m.max(x.abs()))
        );
        for (field, range, label, name) in [
            (h, h_range, "mean curvature H (1/R)", "H"),
            (k, k_range, "Gaussian curvature K (1/R²)", "K"),
        ] {
            pictures.push(SurfacePicture {
                positions: s.positions(),
                triangles: s.triangles(),
                field,
                range,
                lines,
                title: format!("α = {alpha}, φs = 0.08, v̄ = 0.99: {name}"),
                field_label: label.into(),
                view,
                wireframe: false,
            });
        }
    }
    save_row(&pictures, &opts.out.join("figS3_curvature"))?;
    report.section(
        "Figure S3: relaxed meshes coloured by curvature",
        format!(
            "`figS3_curvature.png`: {} profile (t/R = {:e}, target {} facets), solid inside the black outline. A \
             spherical cap of the solid's area would carry ∫K dA = 4π φs = {:.3}; the relaxed solids carry {} of \
             it, the rest is expelled into the fluid.\n\n{rows}",
            profile.name,
            profile.thickness_over_radius,
            profile.facets,
            4.0 * std::f64::consts::PI * 0.08,
            relaxed
                .iter()
                .map(|r| format!(
                    "{:.0}% (α = {})",
                    100.0 * r.5.solid_gaussian_curvature / (4.0 * std::f64::consts::PI * 0.08),
                    r.0
                ))
                .collect::<Vec<_>>()
                .join(" and ")
        ),
    );
    Ok(())
}

/// The `q` quantile of |x| over several fields (1 if they are empty).
fn percentile_abs<'a>(fields: impl Iterator<Item = &'a [f64]>, q: f64) -> f64 {
    let mut all: Vec<f64> = fields.flat_map(|f| f.iter().map(|x| x.abs())).collect();
    if all.is_empty() {
        return 1.0;
    }
    all.sort_by(f64::total_cmp);
    all[((q * (all.len() - 1) as f64) as usize).min(all.len() - 1)]
}

#[cfg(test)]
mod tests {
    use super::fig3_y_range;

    #[test]
    fn fig3_axis_keeps_ordinary_panels_whole_and_cuts_the_divergence() {
        // No divergence: the axis covers every error bar.
        let flat = [(1.03, 0.002), (1.02, 0.001), (1.01, 0.003)];
        let (lo, hi) = fig3_y_range(&flat).unwrap();
        assert!(lo < 1.01 && hi >= 1.032, "{lo} {hi}");
        // The compact curve's divergence (E/8πB = 324 at v̄ = 0.999) stops at twice the median.
        let diverging = [
            (1.05, 0.001),
            (1.06, 0.001),
            (1.13, 0.01),
            (2.5, 0.3),
            (324.0, 210.0),
        ];
        let (lo, hi) = fig3_y_range(&diverging).unwrap();
        assert!(
            lo < 1.05 && (2.0 * 1.13..2.0 * 1.13 * 1.1).contains(&hi),
            "{lo} {hi}"
        );
        assert!(fig3_y_range(&[]).is_none());
        assert!(fig3_y_range(&[(f64::NAN, 0.0)]).is_none());
    }
}
