//! Figures 3, 4 (A-D), S3 and S4 and the Legendre check of the tension, on the sweep of [`crate::engine`]: the sweep
//! profiles, the sweep of one run of `reproduce-figures` shared by the figures, and the helpers the figures share.
//!
//! # Tension (Legendre transform)
//! The minimiser's Lagrangian is L = E + Σ ν_k (c_k − target_k), so dE*/d target_k = −ν_k and the fluid tension at
//! fixed V and A_s is τ = −∂E*/∂A_f = ν_fluid (constraint index 1). With B = 1 and A = 4πR² = 4π (R = 1) it is τR²/B
//! directly. `morphology::legendre` gives the same quantity from the energy curves,
//! τR²/B = 3 v̄ ∂e/∂v̄ + 2 φs ∂e/∂φs with e = E/(8πB).

mod fig3;
mod fig4;
mod fig_s3;
mod fig_s4;

use std::{fmt::Write as _, time::Instant};

use morphology::{
    selection::EnergyPoint,
    sweep::{self, PointOutcome, SweepPoint},
};
use plotters::style::RGBColor;

pub(super) use fig3::fig3;
pub(super) use fig4::fig4;
pub(super) use fig_s3::fig_s3;
pub(super) use fig_s4::fig_s4;

use crate::{
    engine::{read_rows, run_sweep, PointResult, PointSettings, Row, POISSON_RATIO},
    error::XtaskError,
    plot::PALETTE,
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

/// The default (quick) profile: the paper's thickness and `--full`'s meshes on a grid of three α, two φs and four
/// v̄ up to 0.999, so that it shows the compact shape's divergence and the switch to petals at φs = 0.08 (Figures 3
/// and 4). α = 3.5 is left out: its points cost several times those of α ≤ 2.1 (its long outline).
///
/// Near v̄ = 1 a closed mesh of N facets with a flat patch reaches its inflation limit, v̄ ≈ 1 − 7.5/N, and there the
/// mesh, not the physics, sets the energy: the error bars of the compact shapes at v̄ = 0.999 (error meshes of
/// 4-5·10³ facets) are a large fraction of their energies, which the REPORT says.
pub const QUICK: SweepProfile = SweepProfile {
    name: "quick",
    alphas: &[1.0, 1.4, 2.1],
    solid_area_fractions: &[0.02, 0.08],
    reduced_volumes: &[0.99, 0.995, 0.997, 0.999],
    facets: 3000,
    coarse_facets: 1500,
    thickness_over_radius: 1e-4,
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

/// The grid of a profile.
fn profile_points(profile: &SweepProfile) -> Vec<SweepPoint> {
    sweep::grid(
        profile.alphas,
        profile.solid_area_fractions,
        profile.reduced_volumes,
        profile.facets,
    )
}

/// The sweep of one run of `reproduce-figures`, shared by the figures that need it.
pub(super) struct SweepData {
    pub(super) profile: SweepProfile,
    pub(super) rows: Vec<Row>,
    /// The results file (its continuation states beside it: `morphology::sweep::states_dir`).
    pub(super) results: std::path::PathBuf,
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
            PointOutcome::Failed(f) => Some((*p, f.to_string())),
            _ => None,
        })
        .collect();
    let rows = read_rows(&results, &points, &settings)?;
    let missing = points.len() - rows.len();
    let per_point = |col: fn(&PointResult) -> f64| {
        if rows.is_empty() {
            0.0
        } else {
            rows.iter().map(|r| col(&r.result)).sum::<f64>() / rows.len() as f64
        }
    };
    let mean_facets = per_point(|r| r.mesh_facets as f64);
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
        per_point(|r| r.coarse_mesh_facets as f64),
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
        per_point(|r| r.seconds),
        per_point(|r| r.coarse_seconds),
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
        results,
        missing,
    })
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
    let stats = |rs: &[&Row], col: fn(&PointResult) -> f64| {
        let v: Vec<f64> = rs.iter().map(|r| col(&r.result)).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (mean, v.iter().copied().fold(0.0, f64::max))
    };
    for a in &alphas {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.point.alpha == *a).collect();
        let (fine, fine_max) = stats(&rs, |r| r.seconds);
        let (coarse, coarse_max) = stats(&rs, |r| r.coarse_seconds);
        let _ = writeln!(
            out,
            "| {a} | {} | {:.0} / {:.0} | {fine:.1} / {fine_max:.1} | {coarse:.1} / {coarse_max:.1} | {:.0} |",
            rs.len(),
            stats(&rs, |r| r.mesh_facets as f64).0,
            stats(&rs, |r| r.coarse_mesh_facets as f64).0,
            stats(&rs, |r| r.iterations as f64).0,
        );
    }
    let total: f64 = rows
        .iter()
        .map(|r| r.result.seconds + r.result.coarse_seconds)
        .sum();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let fine_mean = rows.iter().map(|r| r.result.seconds).sum::<f64>() / rows.len() as f64;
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
    let mean = |col: fn(&PointResult) -> f64| {
        d.rows.iter().map(|r| col(&r.result)).sum::<f64>() / d.rows.len().max(1) as f64
    };
    format!(
        "{} profile: t/R = {:e}, ≈{:.0} facets, error bars from ≈{:.0}-facet meshes; {}/{} points missing.{}",
        d.profile.name,
        d.profile.thickness_over_radius,
        mean(|r| r.mesh_facets as f64),
        mean(|r| r.coarse_mesh_facets as f64),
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

/// Whether a point's error mesh is at its inflation limit: a closed mesh of N facets with a flat patch cannot
/// inflate beyond about v̄ ≈ 1 − 7.5/N (docs/measurements/toward-full-inflation.md), so from v̄ ≥ 1 − 9/N (the
/// prediction scene's flag) the error mesh's energy is the mesh's, and |E_f − E_c| is no error estimate.
pub(super) fn error_mesh_at_inflation_limit(r: &Row) -> bool {
    r.point.reduced_volume >= 1.0 - 9.0 / r.result.coarse_mesh_facets as f64
}

/// The result of a check that holds on the fine energies but whose error bars come from error meshes at their
/// inflation limit ([`error_mesh_at_inflation_limit`]): undecided at this resolution, not passed.
pub(super) const MESH_LIMITED: &str =
    "MESH-LIMITED (holds on the fine energies; the error bars come from error meshes at their inflation limit)";

pub(super) fn pass(ok: bool) -> &'static str {
    if ok {
        "PASS"
    } else {
        "FAIL"
    }
}

/// Level boundaries between consecutive α of the grid, so that each band of a [`Heatmap`] is one α.
pub(super) fn alpha_levels(alphas: &[f64]) -> Vec<f64> {
    alphas.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}
