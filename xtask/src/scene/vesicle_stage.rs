//! The `[domain]`, `[mesh]` and `[elasticity]` sections (with `[vesicle] reduced_volume`): one constrained
//! minimisation of a composite vesicle, or of a fluid vesicle when `solid_area_fraction = 0`.

use std::{path::Path, time::Instant};

use serde::{Deserialize, Serialize};

use minimize::{
    relax_composite, Minimizer, Progress, Protocol, Settings, StepMode, VesicleProblem,
    VesicleReport,
};

use super::Ctx;
use crate::error::XtaskError;

/// `[domain]`: the solid's outline (eq M1) and area fraction.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSection {
    /// Diameter-to-core ratio α, [1, 3.5] (ignored when φs = 0).
    pub alpha: Option<f64>,
    /// Solid area fraction φs, [0, 0.3]; 0 is a fluid vesicle.
    pub solid_area_fraction: Option<f64>,
}

/// `[mesh]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSection {
    /// Target (background) facet count, [500, 200000].
    pub facets: Option<usize>,
    /// Uniform refinement factors s of extra levels for a Richardson error estimate (one or two,
    /// each in (1, 5], increasing; composite vesicles only): every edge target of the mesh divided
    /// by s ([`mesh::CompositeSpec::uniformly_refined`]), each level started from the relaxed
    /// state of the level before ([`minimize::relax_composite_from`]).
    pub refinements: Option<Vec<f64>>,
}

/// `[elasticity]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticitySection {
    /// t/R = √(B/Y)/R, [1e-6, 0.1] (paper: 1e-4).
    pub thickness_over_radius: Option<f64>,
    /// Poisson ratio ν, (−1, 0.5) (paper: 0.4).
    pub poisson_ratio: Option<f64>,
}

/// The `"vesicle"` JSON output.
#[derive(Debug, Clone, Serialize)]
pub struct VesicleOutput {
    /// Total elastic energy / (8πB).
    pub energy_over_8pi_b: f64,
    /// Fluid bending energy / (8πB).
    pub bending_fluid_over_8pi_b: f64,
    /// Solid bending energy / (8πB).
    pub bending_solid_over_8pi_b: f64,
    /// Strain energy / (8πB).
    pub strain_over_8pi_b: f64,
    /// Reduced volume reached.
    pub reduced_volume: f64,
    /// Solid area fraction.
    pub solid_area_fraction: f64,
    /// Integrated Gaussian curvature of the solid interior (≈ 0 for a developable solid).
    pub solid_gaussian_curvature: f64,
    /// Lowest eigenvalue of the Hessian of the Lagrangian on the constraint tangent space (null if not computed).
    pub lowest_eigenvalue: Option<f64>,
    /// Final Newton step (infinity norm).
    pub newton_step: f64,
    /// Largest relative constraint residual.
    pub constraint_residual: f64,
    /// Newton/gradient iterations over all continuation stages.
    pub iterations: usize,
    /// Facets of the mesh.
    pub facets: usize,
    /// Wall time, seconds (all levels).
    pub seconds: f64,
    /// Why the composite protocol ran a second time with the exact volume-stage Hessian (the
    /// first attempt's error; `minimize::Relaxation::exact_fallback`); absent if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_fallback: Option<String>,
    /// The Richardson estimate over the base mesh and the `mesh.refinements` levels (absent without them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh_convergence: Option<MeshConvergenceOutput>,
}

/// One mesh level of `mesh_convergence`.
#[derive(Debug, Clone, Serialize)]
pub struct MeshLevel {
    /// Uniform refinement factor s (1 for the base mesh).
    pub refinement: f64,
    /// Edge target at the outline, h0/s: the level's mesh size.
    pub outline_edge: f64,
    /// Facets of the level's mesh.
    pub facets: usize,
    /// E/(8πB) of the level.
    pub energy_over_8pi_b: f64,
    /// Full-space lowest constrained eigenvalue of the level (null if not computed).
    pub lowest_eigenvalue: Option<f64>,
    /// Wall time of the level, seconds.
    pub seconds: f64,
}

/// Richardson extrapolation over the levels ([`minimize::richardson`]).
#[derive(Debug, Clone, Serialize)]
pub struct MeshConvergenceOutput {
    /// The levels, coarse to fine.
    pub levels: Vec<MeshLevel>,
    /// The order observed from three monotone levels (null: two levels, or not asymptotic).
    pub observed_order: Option<f64>,
    /// The order used (the observed one, else 2).
    pub order: f64,
    /// E∞/(8πB).
    pub extrapolated_energy_over_8pi_b: f64,
    /// Discretisation error of the finest level's energy.
    pub energy_error_estimate: f64,
}

/// The validated inputs of the minimisation.
pub(crate) struct VesiclePlan {
    phi: f64,
    alpha: f64,
    v: f64,
    facets: usize,
    refinements: Vec<f64>,
    t: f64,
    nu: f64,
    /// The resolved `--mesh-out` file (`.vtu` appended where no known extension was given).
    mesh_out: Option<std::path::PathBuf>,
}

pub(crate) struct VesicleInputs<'a> {
    pub domain: Option<&'a DomainSection>,
    pub mesh: Option<&'a MeshSection>,
    pub elasticity: Option<&'a ElasticitySection>,
    pub reduced_volume: Option<f64>,
    pub mesh_out: Option<&'a Path>,
}

impl VesicleInputs<'_> {
    /// Checks every key (and that the solid outline fits on the vesicle) without computing.
    pub(crate) fn validate(&self, ctx: &Ctx) -> Result<VesiclePlan, XtaskError> {
        let d = self.domain.cloned().unwrap_or_default();
        let phi = ctx.in_closed(
            "domain.solid_area_fraction",
            d.solid_area_fraction.unwrap_or(0.0),
            0.0,
            0.3,
        )?;
        let alpha = ctx.in_closed("domain.alpha", d.alpha.unwrap_or(1.0), 1.0, 3.5)?;
        if phi > 0.0 {
            check_outline_fits(
                ctx,
                ("domain.alpha", alpha),
                ("domain.solid_area_fraction", phi),
            )?;
        }
        let v = self.reduced_volume.ok_or_else(|| {
            ctx.invalid(
                "vesicle.reduced_volume",
                "missing",
                "the minimisation needs a target reduced volume in (0, 1)",
            )
        })?;
        let v = ctx.in_open("vesicle.reduced_volume", v, 0.0, 1.0)?;
        let facets = self.mesh.and_then(|m| m.facets).unwrap_or(2500);
        if !(500..=200_000).contains(&facets) {
            return Err(ctx.invalid("mesh.facets", facets, "must be in [500, 200000]"));
        }
        let refinements = self
            .mesh
            .and_then(|m| m.refinements.clone())
            .unwrap_or_default();
        if !refinements.is_empty() {
            let listed = format!("{refinements:?}");
            if phi == 0.0 {
                return Err(ctx.invalid(
                    "mesh.refinements",
                    listed,
                    "needs a composite vesicle (domain.solid_area_fraction > 0): the fluid sphere's mesh has no \
                     outline band to refine",
                ));
            }
            let increasing = refinements.windows(2).all(|w| w[1] > w[0]);
            if refinements.len() > 2
                || !increasing
                || !refinements.iter().all(|s| *s > 1.0 && *s <= 5.0)
            {
                return Err(ctx.invalid(
                    "mesh.refinements",
                    listed,
                    "one or two factors, each in (1, 5], increasing",
                ));
            }
            let finest = refinements[refinements.len() - 1];
            if facets as f64 * finest * finest > 200_000.0 {
                return Err(ctx.invalid(
                    "mesh.refinements",
                    listed,
                    "must keep mesh.facets · s² at most 200000",
                ));
            }
        }
        let e = self.elasticity.cloned().unwrap_or_default();
        let t = ctx.in_closed(
            "elasticity.thickness_over_radius",
            e.thickness_over_radius.unwrap_or(1e-4),
            1e-6,
            0.1,
        )?;
        let nu = ctx.in_open(
            "elasticity.poisson_ratio",
            e.poisson_ratio.unwrap_or(0.4),
            -1.0,
            0.5,
        )?;
        let mesh_out =
            match self.mesh_out {
                Some(p) => Some(crate::mesh_out::resolve(p).ok_or_else(|| {
                    ctx.invalid("--mesh-out", p.display(), crate::mesh_out::VALID)
                })?),
                None => None,
            };
        Ok(VesiclePlan {
            phi,
            alpha,
            v,
            facets,
            refinements,
            t,
            nu,
            mesh_out,
        })
    }

    /// Runs the minimisation of a validated plan ([`Self::validate`]).
    pub(crate) fn run(&self, ctx: &Ctx, plan: &VesiclePlan) -> Result<VesicleOutput, XtaskError> {
        let VesiclePlan {
            phi,
            alpha,
            v,
            facets,
            ref refinements,
            t,
            nu,
            ref mesh_out,
        } = *plan;
        let start = Instant::now();
        let compute =
            |e: minimize::MinimizeError| XtaskError::Compute(format!("vesicle minimisation: {e}"));
        let mut levels = Vec::new();
        let (surface, x, report, outcome, iterations, exact_fallback, setup) = if phi == 0.0 {
            let (surface, problem, outcome) = relax_fluid(facets, v).map_err(compute)?;
            let report = problem.report(&outcome.state.x).map_err(compute)?;
            let it = outcome.iterations;
            let setup = crate::mesh_out::ElasticSetup {
                reference: surface.positions().to_vec(),
                parameters: elastic::Parameters::default(),
            };
            (
                surface,
                outcome.state.x.clone(),
                report,
                outcome,
                it,
                None,
                setup,
            )
        } else {
            let spec = mesh::CompositeSpec::new(alpha, phi, facets);
            let h0 = spec
                .resolved_outline_edge()
                .map_err(|e| XtaskError::Compute(format!("vesicle mesh: {e}")))?;
            // A refined level starts from the relaxed state of the level before (mesh
            // continuation: the same branch of minima on every level, and no far-from-equilibrium
            // first stage on the finest meshes).
            let relax = |spec: mesh::CompositeSpec,
                         coarse: Option<&minimize::Relaxation>,
                         label: &str| {
                let t0 = Instant::now();
                let protocol = Protocol::new(spec, t, nu, v);
                let mut throttle = IterationThrottle::default();
                let mut observer = |p: Progress| {
                    match p {
                    Progress::Stage(s) => eprintln!(
                        "[vesicle{label}] {:?}: converged {} in {} iterations, {:.1} s, E/8πB = {:.6}",
                        s.stage, s.converged, s.iterations, s.seconds, s.energy_over_8pi_b
                    ),
                    Progress::Setup(what) => {
                        eprintln!("[vesicle{label}] {what} ({:.1} s)", t0.elapsed().as_secs_f64())
                    }
                    Progress::Iteration(stage, r) => throttle.report(&format!("{label} {stage:?}"), r),
                }
                };
                let r = match coarse {
                    Some(c) => minimize::relax_composite_from(&protocol, c, &mut observer),
                    None => relax_composite(&protocol, &mut observer),
                }
                .map_err(|e| XtaskError::Compute(format!("vesicle minimisation{label}: {e}")))?;
                if let Some(why) = &r.exact_fallback {
                    eprintln!(
                        "[vesicle{label}] ran again with the exact volume-stage Hessian after: {why}"
                    );
                }
                if let Some(why) = &r.continuation_fallback {
                    eprintln!(
                        "[vesicle{label}] relaxed from its own start after the continuation from the coarser level failed: {why}"
                    );
                }
                Ok::<_, XtaskError>((r, t0.elapsed().as_secs_f64()))
            };
            let level = |r: &minimize::Relaxation, s: f64, seconds: f64| MeshLevel {
                refinement: s,
                outline_edge: h0 / s,
                facets: r.mesh.surface.n_facets(),
                energy_over_8pi_b: r.report.energy_over_8pi_b,
                lowest_eigenvalue: r.full_space_lowest_eigenvalue,
                seconds,
            };
            let (r, seconds) = relax(spec.clone(), None, "")?;
            if !refinements.is_empty() {
                levels.push(level(&r, 1.0, seconds));
            }
            let mut last: Option<minimize::Relaxation> = None;
            for &s in refinements {
                let fine = spec
                    .uniformly_refined(s)
                    .map_err(|e| ctx.invalid("mesh.refinements", s, e.to_string()))?;
                let coarse = last.as_ref().unwrap_or(&r);
                let (rf, seconds) = relax(fine, Some(coarse), &format!(" (refined mesh s = {s})"))?;
                levels.push(level(&rf, s, seconds));
                last = Some(rf);
            }
            drop(last);
            let x = r.outcome.state.x.clone();
            let fallback = r.exact_fallback.as_ref().map(|e| e.to_string());
            let setup = crate::mesh_out::ElasticSetup {
                reference: r.mesh.reference_positions.clone(),
                parameters: elastic::Parameters {
                    young_modulus: r.young_modulus,
                    poisson_ratio: nu,
                    ..elastic::Parameters::default()
                },
            };
            (
                r.mesh.surface.clone(),
                x,
                r.report,
                r.outcome,
                r.iterations,
                fallback,
                setup,
            )
        };
        let mesh_convergence = if levels.is_empty() {
            None
        } else {
            let h: Vec<f64> = levels.iter().map(|l| l.outline_edge).collect();
            let e: Vec<f64> = levels.iter().map(|l| l.energy_over_8pi_b).collect();
            let r = minimize::richardson(&h, &e).map_err(compute)?;
            Some(MeshConvergenceOutput {
                levels,
                observed_order: r.observed_order,
                order: r.order,
                extrapolated_energy_over_8pi_b: r.extrapolated,
                energy_error_estimate: r.error_estimate,
            })
        };
        if let Some(p) = mesh_out {
            crate::mesh_out::write(p, &surface, &x, &setup)?;
            eprintln!("[vesicle] wrote the relaxed mesh to {}", p.display());
        }
        let VesicleReport {
            energy_over_8pi_b,
            bending_fluid_over_8pi_b,
            bending_solid_over_8pi_b,
            strain_over_8pi_b,
            reduced_volume,
            solid_area_fraction,
            solid_gaussian_curvature,
        } = report;
        Ok(VesicleOutput {
            energy_over_8pi_b,
            bending_fluid_over_8pi_b,
            bending_solid_over_8pi_b,
            strain_over_8pi_b,
            reduced_volume,
            solid_area_fraction,
            solid_gaussian_curvature,
            lowest_eigenvalue: outcome.lowest_eigenvalue,
            newton_step: outcome.state.step,
            constraint_residual: outcome.state.constraint_residual,
            iterations,
            facets: surface.n_facets(),
            seconds: start.elapsed().as_secs_f64(),
            exact_fallback,
            mesh_convergence,
        })
    }
}

/// A fluid vesicle on a geodesic sphere, stretched into an ellipsoid below the target v̄ and relaxed with normal-only
/// fluid steps.
fn relax_fluid(
    facets: usize,
    reduced_volume: f64,
) -> Result<(mesh::Surface, VesicleProblem, minimize::Outcome), minimize::MinimizeError> {
    let frequency = ((facets as f64 / 20.0).sqrt().round() as u32).max(2);
    let mesh_err = minimize::MinimizeError::Mesh;
    let t0 = Instant::now();
    eprintln!("[vesicle] meshing");
    let mut surface = mesh::geodesic_sphere(frequency).map_err(mesh_err)?;
    for p in surface.positions_mut() {
        p.z *= 1.25;
        p.x *= 0.95;
    }
    let reference = surface.positions().to_vec();
    eprintln!(
        "[vesicle] energy terms and constraints ({:.1} s)",
        t0.elapsed().as_secs_f64()
    );
    let problem = VesicleProblem::with_step_mode(
        &surface,
        &reference,
        &elastic::Parameters::default(),
        reduced_volume,
        StepMode::NormalFluid,
    )?;
    let x0 = problem.initial_coordinates();
    eprintln!(
        "[vesicle] Hessian pattern and symbolic factorisation ({:.1} s)",
        t0.elapsed().as_secs_f64()
    );
    let mut solver = Minimizer::new(&problem.problem, Settings::default())?;
    let mut throttle = IterationThrottle::default();
    let outcome = solver.minimize_with(&problem.problem, &x0, &mut |r| throttle.report("", r))?;
    let mut relaxed = surface.clone();
    relaxed
        .set_positions(&unflatten(&outcome.state.x))
        .map_err(mesh_err)?;
    Ok((relaxed, problem, outcome))
}

/// Prints the first iteration of a run and then one every 10 s at most (progress on fine meshes).
#[derive(Default)]
struct IterationThrottle(Option<Instant>);

impl IterationThrottle {
    fn report(&mut self, label: &str, r: &minimize::IterationRecord) {
        if self.0.is_some_and(|t| t.elapsed().as_secs_f64() < 10.0) {
            return;
        }
        self.0 = Some(Instant::now());
        eprintln!(
            "[vesicle{label}] iteration {}: E/8πB = {:.8}, Newton step {:.2e}, residual {:.1e}, {:.1} s",
            r.iteration,
            r.energy / (8.0 * std::f64::consts::PI),
            r.newton_step,
            r.constraint_residual,
            r.seconds
        );
    }
}

/// Vertex positions from flat coordinates (the inverse of `elastic::flatten`).
fn unflatten(x: &[f64]) -> Vec<nalgebra::Vector3<f64>> {
    x.chunks_exact(3)
        .map(|c| nalgebra::Vector3::new(c[0], c[1], c[2]))
        .collect()
}

/// The solid outline of (α, φs) must fit on the composite vesicle's flat top: checked by building its mesh at the
/// coarsest target (the fit depends on α and φs only, `mesh::composite_vesicle`), so that a pair of values that are
/// each in range but do not fit together is a range error naming both keys, before anything is computed.
pub(crate) fn check_outline_fits(
    ctx: &Ctx,
    (alpha_key, alpha): (&str, f64),
    (phi_key, phi): (&str, f64),
) -> Result<(), XtaskError> {
    let fits = |phi: f64| {
        !matches!(
            mesh::composite_vesicle(&mesh::CompositeSpec::new(alpha, phi, 200)),
            Err(mesh::MeshError::OutlineDoesNotFit { .. })
        )
    };
    if fits(phi) {
        return Ok(());
    }
    // The largest φs that fits at this α (bisection on the same check), for the message.
    let (mut lo, mut hi) = (0.001, phi);
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Err(ctx.invalid(
        &format!("{phi_key} with {alpha_key}"),
        format!("{phi} with {alpha}"),
        format!(
            "the solid outline does not fit on the vesicle: at {alpha_key} = {alpha}, {phi_key} must be below about \
             {lo:.3}; reduce either value"
        ),
    ))
}
