//! The Legendre check of the tension: the tension read off the Figure 3 energy curves,
//! τR²/B = 3 v̄ ∂e/∂v̄ + 2 φs ∂e/∂φs (`morphology::legendre`), against the fluid-area multiplier ν of each
//! minimisation (τ = −∂E*/∂A_f = ν from L = E + Σ ν (c − c₀)).
//!
//! # Branches
//! Neighbouring v̄ of a curve can end on different branches of minima (each point's relaxation moves from its
//! neighbour's state, or from its own start) (measured at α = 1.4, φs = 0.02 on the full grid: the solid's integrated Gaussian curvature jumps from
//! 6.6·10⁻³ to 1.03·10⁻² between v̄ = 0.983 and 0.985). A finite difference across two minima is the derivative of
//! neither. The discrete first law measures it: on one branch E(v̄₂) − E(v̄₁) is the integral of ∂e/∂v̄ = −ν_V/6
//! (the volume multiplier; the envelope theorem on a fixed mesh) up to the trapezoid's truncation
//! ([`legendre::first_law_residuals`]). It is reported as a diagnosis, not used as a filter (measured on the full
//! grid: the ratio is 0.5-35, median 12, over the stencils of the points that miss, and median 3.7 where the curve
//! agrees).
//!
//! Where the curve's tension misses the multiplier (or, when nothing misses, at the point with the largest
//! difference relative to its estimate, so that this path always runs), the point's fine mesh is relaxed again from
//! the coarse state the sweep wrote (deterministic: the same state, checked on its energy to 10⁻⁹ relative) and its
//! tension is taken
//! along its own branch ([`minimize::Relaxation::fluid_tension_along_branch`]: re-converged energies at
//! A_f (1 ± h), (1 ± 2h) with V and A_s held). That is the Legendre transform of the state itself; it is compared
//! with the state's multiplier within its truncation plus the multiplier's discretisation error |ν_f − ν_c|.

use std::{fmt::Write as _, time::Instant};

use morphology::{legendre, sweep::read_checkpoint};
use rayon::prelude::*;

use super::{
    morphology_figures::{curve, find, pass, SweepData},
    Options,
};
use crate::{
    engine::{
        coarse_state, fine_relaxation, point_protocol, sweep_options, CoarseState, PointError,
        PointSettings, POISSON_RATIO,
    },
    error::XtaskError,
    output::Csv,
    report::Report,
};

/// Largest relative energy change for a point relaxed again to count as the sweep's state: far below the 10⁻⁵ that
/// separates distinct minima from different paths on one mesh (measured), far above the last-digit changes a
/// different summation order gives (the full sweep's 12 misses reproduced exactly).
const SAME_STATE: f64 = 1e-9;

/// Relative fluid-area step of the branch tension (v̄ changes by 1.5 h: far inside the grid's spacing and the
/// distance to v̄ = 1 of the most inflated point, 10⁻³).
const BRANCH_STEP: f64 = 5e-5;

/// Newton iterations of each re-converged minimum of the branch tension: the stiffest states of the quick grid
/// (α = 1, φs = 0.08, v̄ = 0.997, τR²/B ≈ 7·10³) creep to the 10⁻⁹ step and used up the protocol's 200 (measured).
const BRANCH_ITERATIONS: usize = 1000;

/// One point of the curve check.
struct CurvePoint {
    alpha: f64,
    phi: f64,
    v: f64,
    facets: usize,
    legendre: f64,
    dv_term: f64,
    dphi_term: f64,
    multiplier: f64,
    coarse: f64,
    estimate: f64,
    energy: f64,
    /// Largest first-law ratio over the intervals of the point's v̄ stencil, with that interval.
    first_law: (f64, f64, f64),
}

impl CurvePoint {
    fn difference(&self) -> f64 {
        self.legendre - self.multiplier
    }
    fn within(&self) -> bool {
        self.difference().abs() <= self.estimate
    }
}

/// The tension of one re-relaxed point along its branch.
struct BranchPoint {
    /// |E_again − E_sweep| / E_sweep.
    energy_change: f64,
    tension: f64,
    estimate: f64,
    multiplier_resolved: f64,
    state_multiplier: f64,
    seconds: f64,
}

fn compute(e: impl std::fmt::Display) -> XtaskError {
    XtaskError::Compute(format!("Legendre check: {e}"))
}

/// The curve's tension at every point of the sweep, with its error estimate and first-law diagnosis.
fn curve_points(d: &SweepData) -> Result<Vec<CurvePoint>, XtaskError> {
    let p = &d.profile;
    let mut out = Vec::new();
    for &alpha in p.alphas {
        for &phi in p.solid_area_fractions {
            let c = curve(&d.rows, alpha, phi);
            if c.len() < 3 {
                continue;
            }
            let v: Vec<f64> = c.iter().map(|r| r.point.reduced_volume).collect();
            let e: Vec<f64> = c.iter().map(|r| r.result.energy_over_8pi_b).collect();
            // Signed discretisation error of each energy: its derivative along v̄ is the error of the Legendre
            // tension when the error varies smoothly (as it does between meshes of the same construction).
            let err: Vec<f64> = c
                .iter()
                .map(|r| {
                    let d = r.result.energy_over_8pi_b - r.result.coarse_energy_over_8pi_b;
                    d.signum() * r.result.energy_error_estimate
                })
                .collect();
            // ∂e/∂v̄ at fixed areas from the volume multiplier: ∂E/∂V = −ν_V and E = 8π e, ∂v̄/∂V = v̄/V with
            // V = v̄ 4π/3 (A = 4π), so ∂e/∂v̄ = −ν_V/6.
            let de_mult: Vec<f64> = c
                .iter()
                .map(|r| -r.result.volume_multiplier / 6.0)
                .collect();
            let de = legendre::derivative_nonuniform(&v, &e).map_err(compute)?;
            let de_err = legendre::derivative_nonuniform(&v, &err).map_err(compute)?;
            // Truncation error of the three-point v̄ derivative itself (needs 4 v̄; zero with 3).
            let de_trunc = if v.len() >= 4 {
                legendre::derivative_truncation_nonuniform(&v, &e).map_err(compute)?
            } else {
                vec![0.0; v.len()]
            };
            let first_law = legendre::first_law_residuals(&v, &e, &de_mult).map_err(compute)?;
            for (i, r) in c.iter().enumerate() {
                let dphi = dphi(d, alpha, phi, v[i]);
                let i0 = legendre::stencil_start(i, v.len());
                let worst = (i0..i0 + 2)
                    .map(|k| (first_law[k].ratio(), v[k], v[k + 1]))
                    .fold(
                        (0.0, v[i0], v[i0 + 1]),
                        |a, b| if b.0 > a.0 { b } else { a },
                    );
                let multiplier = r.result.fluid_area_multiplier;
                let coarse = r.result.coarse_fluid_area_multiplier;
                out.push(CurvePoint {
                    alpha,
                    phi,
                    v: v[i],
                    facets: r.point.facets,
                    legendre: legendre::reduced_tension(v[i], phi, de[i], dphi),
                    dv_term: 3.0 * v[i] * de[i],
                    dphi_term: 2.0 * phi * dphi,
                    multiplier,
                    coarse,
                    estimate: (multiplier - coarse).abs()
                        + 3.0 * v[i] * (de_err[i].abs() + de_trunc[i].abs()),
                    energy: r.result.energy_over_8pi_b,
                    first_law: worst,
                });
            }
        }
    }
    Ok(out)
}

/// ∂e/∂φs at (α, v̄) from the neighbouring φs of the grid (three-point with three or more, two-point with two).
fn dphi(d: &SweepData, alpha: f64, phi: f64, v: f64) -> f64 {
    let pts: Vec<(f64, f64)> = d
        .profile
        .solid_area_fractions
        .iter()
        .filter_map(|&q| find(&d.rows, alpha, q, v).map(|r| (q, r.result.energy_over_8pi_b)))
        .collect();
    let Some(i) = pts.iter().position(|x| x.0 == phi) else {
        return 0.0;
    };
    match pts.len() {
        0 | 1 => 0.0,
        2 => (pts[1].1 - pts[0].1) / (pts[1].0 - pts[0].0),
        _ => {
            let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            legendre::derivative_nonuniform(&x, &y).map_or(0.0, |dv| dv[i])
        }
    }
}

/// Why a point could not be relaxed again or its branch tension not taken.
#[derive(Debug, thiserror::Error)]
enum BranchError {
    /// The relaxation of the point failed.
    #[error(transparent)]
    Point(#[from] PointError),
    /// The tension along the branch failed.
    #[error("branch tension: {0}")]
    Tension(#[source] minimize::MinimizeError),
}

/// Relaxes the point's fine mesh again from the coarse state the sweep wrote (the sweep's own fine state; from a
/// cold coarse relaxation if the state file is gone) and takes its tension along its branch.
fn branch_point(
    c: &CurvePoint,
    settings: &PointSettings,
    results: &std::path::Path,
) -> Result<BranchPoint, BranchError> {
    let start = Instant::now();
    let point = morphology::sweep::SweepPoint {
        alpha: c.alpha,
        solid_area_fraction: c.phi,
        reduced_volume: c.v,
        facets: c.facets,
    };
    let protocol = point_protocol(&point, c.facets, settings)?;
    let options = sweep_options(settings, (0, 1), false);
    let coarse = match read_checkpoint::<CoarseState>(results, &options, &point) {
        Some(s) => s,
        None => coarse_state(&point, settings, None)?,
    };
    let (mut r, _) = fine_relaxation(&point, settings, &coarse)?;
    let t = r
        .fluid_tension_along_branch(
            &minimize::Settings {
                max_iterations: BRANCH_ITERATIONS,
                ..protocol.settings.clone()
            },
            BRANCH_STEP,
        )
        .map_err(BranchError::Tension)?;
    Ok(BranchPoint {
        energy_change: (r.report.energy_over_8pi_b - c.energy).abs() / c.energy.abs(),
        tension: t.tension,
        estimate: t.error_estimate,
        multiplier_resolved: t.multiplier,
        state_multiplier: t.state_multiplier,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Tension from the energy curves against the fluid-area multiplier of the minimiser; where they disagree, the
/// tension along the point's own branch.
pub(super) fn legendre_check(
    opts: &Options,
    d: &SweepData,
    report: &mut Report,
) -> Result<(), XtaskError> {
    let points = curve_points(d)?;
    let mut csv = Csv::new(&[
        "alpha",
        "solid_area_fraction",
        "reduced_volume",
        "tension_legendre_reduced",
        "legendre_dv_term",
        "legendre_dphi_term",
        "tension_multiplier_reduced",
        "tension_multiplier_coarse_reduced",
        "difference",
        "error_estimate",
        "first_law_ratio",
    ]);
    let mut table = String::from(
        "τR²/B (B = 1, A = 4πR²) from 3 v̄ ∂e/∂v̄ + 2 φs ∂e/∂φs (three-point derivatives of the fine energies, \
         `morphology::legendre`; ∂e/∂φs from the neighbouring φs curves, one-sided with two) against the fluid-area \
         multiplier ν₁ of the fine minimisation (τ = −∂E/∂A_f = ν₁ from L = E + Σ ν (c − c₀)). Error estimate: \
         |ν₁(fine) − ν₁(coarse)| plus 3 v̄ (|∂δ/∂v̄| + |T|), δ the signed discretisation error of the energies and T \
         the truncation error of the three-point ∂e/∂v̄ (`legendre::derivative_truncation_nonuniform`, from the third \
         divided difference; zero on curves of 3 points). The φs derivative's truncation is not estimated (3 φs). \
         First law: the largest ratio, over the intervals of the point's v̄ stencil, of |E(v̄₂) − E(v̄₁) − ∫ ∂e/∂v̄| \
         (∂e/∂v̄ = −ν_V/6 from the volume multipliers, trapezoid) to the trapezoid's truncation \
         (`legendre::first_law_residuals`): of order one when the stencil's points lie on one branch of minima.\n\n\
         | α | φs | v̄ | Legendre | multiplier | difference | error estimate | within | first law |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let (mut within, mut sign_ok, mut tight) = (0, 0, 0);
    let mut tight_worst = (0.0f64, 0.0f64);
    for c in &points {
        let diff = c.difference();
        within += usize::from(c.within());
        sign_ok += usize::from(c.legendre.signum() == c.multiplier.signum());
        if c.estimate < c.multiplier.abs() {
            tight += 1;
            tight_worst.0 = tight_worst.0.max(diff.abs());
            tight_worst.1 = tight_worst.1.max(diff.abs() / c.multiplier.abs());
        }
        csv.row(&[
            c.alpha,
            c.phi,
            c.v,
            c.legendre,
            c.dv_term,
            c.dphi_term,
            c.multiplier,
            c.coarse,
            diff,
            c.estimate,
            c.first_law.0,
        ]);
        let _ = writeln!(
            table,
            "| {} | {} | {} | {:.3} | {:.3} | {diff:+.3} | {:.3} | {} | {:.1} |",
            c.alpha,
            c.phi,
            c.v,
            c.legendre,
            c.multiplier,
            c.estimate,
            if c.within() { "yes" } else { "no" },
            c.first_law.0
        );
    }
    csv.write(&opts.out.join("fig3_legendre_tension.csv"))?;
    let n = points.len();
    let _ = write!(
        table,
        "\n{within}/{n} points agree within the error estimate along the curve; {sign_ok}/{n} have the same sign; \
         {tight}/{n} have an error estimate below |τ| (a sharp test), and there the largest |difference| is {:.3} \
         (largest relative {:.1}%).\n",
        tight_worst.0,
        100.0 * tight_worst.1,
    );
    let branch_ok = branch_section(d, &points, &mut table)?;
    let _ = write!(
        table,
        "\nCheck (the tension agrees with the multiplier to the discretisation error at every point: along the \
         curve, or where the curve's stencil misses, along the point's own branch): **{}**\n",
        pass(n > 0 && branch_ok)
    );
    report.section("Tension as the Legendre transform of the energy", table);
    Ok(())
}

/// The branch tension of the points the curve misses (or of the worst point when none does); writes its table and
/// returns whether every point now agrees.
fn branch_section(
    d: &SweepData,
    points: &[CurvePoint],
    table: &mut String,
) -> Result<bool, XtaskError> {
    let misses: Vec<&CurvePoint> = points.iter().filter(|c| !c.within()).collect();
    let chosen: Vec<&CurvePoint> = if misses.is_empty() {
        points
            .iter()
            .max_by(|a, b| {
                let r = |c: &CurvePoint| c.difference().abs() / c.estimate.max(f64::MIN_POSITIVE);
                r(a).total_cmp(&r(b))
            })
            .into_iter()
            .collect()
    } else {
        misses.clone()
    };
    let settings = PointSettings {
        thickness_over_radius: d.profile.thickness_over_radius,
        poisson_ratio: POISSON_RATIO,
        coarse_facets: d.profile.coarse_facets,
    };
    eprintln!(
        "[fig3] Legendre check: {} point(s) relaxed again for the tension along their branch",
        chosen.len()
    );
    let results: Vec<Result<BranchPoint, BranchError>> = chosen
        .par_iter()
        .map(|c| branch_point(c, &settings, &d.results))
        .collect();
    let _ = write!(
        table,
        "\n### Along each state's own branch\n\n{}: each relaxed again with the sweep's settings (`reproduced`: the \
         same energy to 10⁻⁹ relative, with the change) and its tension taken along its branch, −∂E/∂A_f from re-converged minima at \
         A_f (1 ± h), (1 ± 2h), h = {BRANCH_STEP:e}, with V and A_s held, Richardson-extrapolated \
         (`Relaxation::fluid_tension_along_branch`). It agrees when |branch − ν₁| is within the branch estimate plus \
         |ν₁(fine) − ν₁(coarse)|. `ν re-converged`: the multiplier of the same state re-converged in the \
         differences' parametrisation (the envelope theorem holds exactly for it).\n\n\
         | α | φs | v̄ | curve | first law | branch | estimate | ν₁ | ν re-converged | reproduced | agrees | s |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
        if misses.is_empty() {
            "No point misses; the one with the largest |difference|/estimate"
        } else {
            "The points whose curve tension misses the multiplier"
        }
    );
    let mut all_ok = true;
    let mut agree = 0;
    for (c, r) in chosen.iter().zip(&results) {
        match r {
            Ok(b) => {
                let reproduced = b.energy_change <= SAME_STATE;
                let ok = reproduced
                    && (b.tension - c.multiplier).abs()
                        <= b.estimate + (c.multiplier - c.coarse).abs();
                agree += usize::from(ok);
                all_ok &= ok;
                let _ = writeln!(
                    table,
                    "| {} | {} | {} | {:.4} | {:.0} ({}-{}) | {:.6} | {:.1e} | {:.6} | {:.6} | {} | {} | {:.0} |",
                    c.alpha,
                    c.phi,
                    c.v,
                    c.legendre,
                    c.first_law.0,
                    c.first_law.1,
                    c.first_law.2,
                    b.tension,
                    b.estimate,
                    b.state_multiplier,
                    b.multiplier_resolved,
                    if reproduced {
                        format!("yes ({:.0e})", b.energy_change)
                    } else {
                        format!("no ({:.0e})", b.energy_change)
                    },
                    if ok { "yes" } else { "no" },
                    b.seconds
                );
            }
            Err(e) => {
                all_ok = false;
                let _ = writeln!(
                    table,
                    "| {} | {} | {} | {:.4} | {:.0} | failed: {e} | | | | | no | |",
                    c.alpha, c.phi, c.v, c.legendre, c.first_law.0
                );
            }
        }
    }
    let ratios: Vec<f64> = misses.iter().map(|c| c.first_law.0).collect();
    let (lo, hi) = ratios.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| {
        (lo.min(r), hi.max(r))
    });
    let others: Vec<f64> = points
        .iter()
        .filter(|c| c.within())
        .map(|c| c.first_law.0)
        .collect();
    // "none" rather than NaN when every point misses.
    let median = |mut x: Vec<f64>| {
        x.sort_by(f64::total_cmp);
        x.get(x.len() / 2)
            .map_or("none".to_string(), |m| format!("{m:.1}"))
    };
    let _ = write!(
        table,
        "\n{agree}/{} agree along their branch.{}\n",
        chosen.len(),
        if misses.is_empty() {
            String::new()
        } else {
            format!(
                " First-law ratios of the {} misses' stencils: {lo:.1} to {hi:.1} (median {}); of the points \
                 that agree along the curve: median {}.",
                misses.len(),
                median(ratios),
                median(others)
            )
        }
    );
    Ok(all_ok)
}
