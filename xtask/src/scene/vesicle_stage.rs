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
    /// Bending modulus B, k_BT, in (0, 10⁴] (default 25): converts `vesicle.tension_mn_per_m` to τR²/B.
    pub bending_kt: Option<f64>,
}

/// The `"vesicle"` JSON output.
#[derive(Debug, Clone, Serialize)]
pub struct VesicleOutput {
    /// The energies, v̄, φs and the solid's integrated Gaussian curvature: the minimiser's own report, its keys at the
    /// top level of the JSON object (`minimize`'s `serde` feature).
    #[serde(flatten)]
    pub report: VesicleReport,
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
    /// τR²/B: the held one in the tension ensemble, else the v̄ ensemble's from the fluid-area multiplier
    /// (`minimize::Relaxation::reduced_tension`; absent for a fluid vesicle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reduced_tension: Option<f64>,
    /// G/(8πB) = E/(8πB) + τ̃A/(2A₀) in the tension ensemble (`minimize::TensionReport`); absent in the v̄ ensemble.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grand_energy_over_8pi_b: Option<f64>,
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
/// What the minimisation holds: the reduced volume, or a reduced tension τR²/B (tension ensemble).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Held {
    ReducedVolume(f64),
    ReducedTension(f64),
}

/// The reference reduced volume of the tension ensemble (its held volume, and the v̄ of its start state).
const TENSION_START_REDUCED_VOLUME: f64 = 0.995;

pub(crate) struct VesiclePlan {
    phi: f64,
    alpha: f64,
    held: Held,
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
    pub vesicle: Option<&'a super::VesicleSection>,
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
        let e = self.elasticity.cloned().unwrap_or_default();
        let held = self.held(ctx, &e, phi)?;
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
            if let Held::ReducedTension(_) = held {
                return Err(ctx.invalid(
                    "mesh.refinements",
                    listed,
                    "are not run in the tension ensemble: give `vesicle.reduced_volume`, or use a `[prediction]` \
                     scene for two-mesh error estimates at a tension",
                ));
            }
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
            held,
            facets,
            refinements,
            t,
            nu,
            mesh_out,
        })
    }

    /// Exactly one of `vesicle.reduced_volume`, `vesicle.reduced_tension` and `vesicle.tension_mn_per_m`; a tension
    /// in mN/m becomes τR²/B with R = `vesicle.diameter_um`/2 and B = `elasticity.bending_kt`.
    fn held(&self, ctx: &Ctx, e: &ElasticitySection, phi: f64) -> Result<Held, XtaskError> {
        let v = self.vesicle.cloned().unwrap_or_default();
        let given = [
            ("vesicle.reduced_volume", v.reduced_volume),
            ("vesicle.reduced_tension", v.reduced_tension),
            ("vesicle.tension_mn_per_m", v.tension_mn_per_m),
        ];
        let set: Vec<&str> = given
            .iter()
            .filter(|g| g.1.is_some())
            .map(|g| g.0)
            .collect();
        if set.len() > 1 {
            return Err(ctx.invalid(
                set[1],
                "given with ".to_string() + set[0],
                "give exactly one of `reduced_volume`, `reduced_tension` and `tension_mn_per_m`",
            ));
        }
        if let (Some(b), None) = (e.bending_kt, v.tension_mn_per_m) {
            return Err(ctx.invalid(
                "elasticity.bending_kt",
                b,
                "only converts `vesicle.tension_mn_per_m` to τR²/B: remove it",
            ));
        }
        let reduced = match (v.reduced_volume, v.reduced_tension, v.tension_mn_per_m) {
            (Some(x), _, _) => return Ok(Held::ReducedVolume(ctx.in_open("vesicle.reduced_volume", x, 0.0, 1.0)?)),
            (_, Some(t), _) => ctx.in_closed("vesicle.reduced_tension", t, 0.0, 1e8)?,
            (_, _, Some(t)) => {
                let t = ctx.in_closed("vesicle.tension_mn_per_m", t, 0.0, 100.0)?;
                let d = v.diameter_um.ok_or_else(|| {
                    ctx.invalid(
                        "vesicle.diameter_um",
                        "missing",
                        "`vesicle.tension_mn_per_m` needs the diameter (µm, in (0, 10⁴]) for τR²/B",
                    )
                })?;
                let d = ctx.in_closed("vesicle.diameter_um", d, f64::MIN_POSITIVE, 1e4)?;
                let b = ctx.in_closed("elasticity.bending_kt", e.bending_kt.unwrap_or(25.0), f64::MIN_POSITIVE, 1e4)?;
                let reduced = t / morphology::legendre::tension_mn_per_m(1.0, b, 0.5 * d);
                ctx.in_closed("vesicle.tension_mn_per_m (as τR²/B)", reduced, 0.0, 1e8)?
            }
            (None, None, None) => {
                return Err(ctx.invalid(
                    "vesicle.reduced_volume",
                    "missing",
                    "the minimisation needs a target reduced volume in (0, 1), or a held `reduced_tension` (τR²/B) \
                     or `tension_mn_per_m`",
                ))
            }
        };
        if phi == 0.0 {
            return Err(ctx.invalid(
                "domain.solid_area_fraction",
                0,
                "a held tension needs a composite vesicle (φs > 0); give the fluid vesicle a `reduced_volume`",
            ));
        }
        Ok(Held::ReducedTension(reduced))
    }

    /// Runs the minimisation of a validated plan ([`Self::validate`]).
    pub(crate) fn run(&self, ctx: &Ctx, plan: &VesiclePlan) -> Result<VesicleOutput, XtaskError> {
        let start = Instant::now();
        let (relaxed, levels) = match plan.held {
            _ if plan.phi == 0.0 => (relaxed_fluid(plan)?, Vec::new()),
            Held::ReducedTension(t) => (relaxed_at_tension(plan, t)?, Vec::new()),
            Held::ReducedVolume(_) => relaxed_composite(ctx, plan)?,
        };
        let mesh_convergence = mesh_convergence(levels)?;
        if let Some(p) = &plan.mesh_out {
            crate::mesh_out::write(p, &relaxed.surface, &relaxed.x, &relaxed.setup)?;
            eprintln!("[vesicle] wrote the relaxed mesh to {}", p.display());
        }
        let Relaxed {
            surface,
            report,
            outcome,
            iterations,
            exact_fallback,
            reduced_tension,
            grand_energy_over_8pi_b,
            ..
        } = relaxed;
        Ok(VesicleOutput {
            report,
            lowest_eigenvalue: outcome.lowest_eigenvalue,
            newton_step: outcome.state.step,
            constraint_residual: outcome.state.constraint_residual,
            iterations,
            facets: surface.n_facets(),
            seconds: start.elapsed().as_secs_f64(),
            exact_fallback,
            mesh_convergence,
            reduced_tension,
            grand_energy_over_8pi_b,
        })
    }
}

impl VesiclePlan {
    /// The held reduced volume, or the tension ensemble's reference one.
    fn reduced_volume(&self) -> f64 {
        match self.held {
            Held::ReducedVolume(v) => v,
            Held::ReducedTension(_) => TENSION_START_REDUCED_VOLUME,
        }
    }
}

/// The relaxed vesicle of a scene: the mesh, its state and the solver's account.
struct Relaxed {
    surface: mesh::Surface,
    x: Vec<f64>,
    report: VesicleReport,
    outcome: minimize::Outcome,
    iterations: usize,
    exact_fallback: Option<String>,
    reduced_tension: Option<f64>,
    grand_energy_over_8pi_b: Option<f64>,
    setup: crate::mesh_out::ElasticSetup,
}

fn compute_err(e: minimize::MinimizeError) -> XtaskError {
    XtaskError::Compute(format!("vesicle minimisation: {e}"))
}

/// The fluid vesicle of a plan with φs = 0 ([`relax_fluid`]).
fn relaxed_fluid(plan: &VesiclePlan) -> Result<Relaxed, XtaskError> {
    let (surface, problem, outcome) =
        relax_fluid(plan.facets, plan.reduced_volume()).map_err(compute_err)?;
    let report = problem.report(&outcome.state.x).map_err(compute_err)?;
    let setup = crate::mesh_out::ElasticSetup {
        reference: surface.positions().to_vec(),
        parameters: elastic::Parameters::default(),
    };
    Ok(Relaxed {
        x: outcome.state.x.clone(),
        iterations: outcome.iterations,
        surface,
        report,
        outcome,
        exact_fallback: None,
        reduced_tension: None,
        grand_energy_over_8pi_b: None,
        setup,
    })
}

/// The composite vesicle of a plan relaxed in the tension ensemble at τ̃ = `reduced_tension`
/// ([`minimize::relax_tension`]: the v̄ ensemble at [`TENSION_START_REDUCED_VOLUME`], then the continuation in
/// tension at that volume).
fn relaxed_at_tension(plan: &VesiclePlan, reduced_tension: f64) -> Result<Relaxed, XtaskError> {
    let t0 = Instant::now();
    let spec = mesh::CompositeSpec::new(plan.alpha, plan.phi, plan.facets);
    let volume = Protocol::new(spec, plan.t, plan.nu, TENSION_START_REDUCED_VOLUME);
    let protocol = minimize::TensionProtocol::new(volume, reduced_tension);
    let mut observer = |p: minimize::TensionProgress| match p {
        minimize::TensionProgress::Volume(Progress::Stage(s)) => eprintln!(
            "[vesicle] v̄-ensemble start {:?}: converged {} in {} iterations, {:.1} s",
            s.stage, s.converged, s.iterations, s.seconds
        ),
        minimize::TensionProgress::Step(s) => eprintln!(
            "[vesicle] tension τR²/B = {:.4e}: converged {} in {} iterations ({:.1} s)",
            s.reduced_tension,
            s.converged,
            s.iterations,
            t0.elapsed().as_secs_f64()
        ),
        _ => {}
    };
    let r = minimize::relax_tension(&protocol, &mut observer).map_err(|e| {
        XtaskError::Compute(format!(
            "vesicle minimisation at τR²/B = {reduced_tension:e}: {e}"
        ))
    })?;
    let setup = crate::mesh_out::ElasticSetup {
        reference: r.mesh.reference_positions.clone(),
        parameters: elastic::Parameters {
            young_modulus: r.young_modulus,
            poisson_ratio: plan.nu,
            ..elastic::Parameters::default()
        },
    };
    Ok(Relaxed {
        surface: r.mesh.surface.clone(),
        x: r.outcome.state.x.clone(),
        report: r.report.vesicle,
        iterations: r.iterations,
        exact_fallback: None,
        reduced_tension: Some(r.report.reduced_tension),
        grand_energy_over_8pi_b: Some(r.report.grand_energy_over_8pi_b),
        outcome: r.outcome,
        setup,
    })
}

/// The composite vesicle of a plan on its mesh, then on each refined mesh of `mesh.refinements`; a refined level
/// starts from the relaxed state of the level before (mesh continuation: the same branch of minima on every level,
/// and no far-from-equilibrium first stage on the finest meshes). Returns the base level's relaxation and the
/// levels (none without refinements).
fn relaxed_composite(
    ctx: &Ctx,
    plan: &VesiclePlan,
) -> Result<(Relaxed, Vec<MeshLevel>), XtaskError> {
    let spec = mesh::CompositeSpec::new(plan.alpha, plan.phi, plan.facets);
    let h0 = spec
        .resolved_outline_edge()
        .map_err(|e| XtaskError::Compute(format!("vesicle mesh: {e}")))?;
    let level = |r: &minimize::Relaxation, s: f64, seconds: f64| MeshLevel {
        refinement: s,
        outline_edge: h0 / s,
        facets: r.mesh.surface.n_facets(),
        energy_over_8pi_b: r.report.energy_over_8pi_b,
        lowest_eigenvalue: r.full_space_lowest_eigenvalue,
        seconds,
    };
    let mut levels = Vec::new();
    let (r, seconds) = relax_level(plan, spec.clone(), None, "")?;
    if !plan.refinements.is_empty() {
        levels.push(level(&r, 1.0, seconds));
    }
    let mut last: Option<minimize::Relaxation> = None;
    for &s in &plan.refinements {
        let fine = spec
            .uniformly_refined(s)
            .map_err(|e| ctx.invalid("mesh.refinements", s, e.to_string()))?;
        let coarse = last.as_ref().unwrap_or(&r);
        let label = format!(" (refined mesh s = {s})");
        let (rf, seconds) = relax_level(plan, fine, Some(coarse), &label)?;
        levels.push(level(&rf, s, seconds));
        last = Some(rf);
    }
    drop(last);
    let setup = crate::mesh_out::ElasticSetup {
        reference: r.mesh.reference_positions.clone(),
        parameters: elastic::Parameters {
            young_modulus: r.young_modulus,
            poisson_ratio: plan.nu,
            ..elastic::Parameters::default()
        },
    };
    let relaxed = Relaxed {
        surface: r.mesh.surface.clone(),
        x: r.outcome.state.x.clone(),
        exact_fallback: r.exact_fallback.as_ref().map(|e| e.to_string()),
        reduced_tension: r.reduced_tension().ok(),
        grand_energy_over_8pi_b: None,
        report: r.report,
        iterations: r.iterations,
        outcome: r.outcome,
        setup,
    };
    Ok((relaxed, levels))
}

/// One composite relaxation of a plan on the mesh of `spec` (from `coarse`'s relaxed state if given), with its
/// progress on stderr; returns it with its wall time in seconds.
fn relax_level(
    plan: &VesiclePlan,
    spec: mesh::CompositeSpec,
    coarse: Option<&minimize::Relaxation>,
    label: &str,
) -> Result<(minimize::Relaxation, f64), XtaskError> {
    let t0 = Instant::now();
    let protocol = Protocol::new(spec, plan.t, plan.nu, plan.reduced_volume());
    let mut throttle = IterationThrottle::default();
    let mut observer = |p: Progress| match p {
        Progress::Stage(s) => eprintln!(
            "[vesicle{label}] {:?}: converged {} in {} iterations, {:.1} s, E/8πB = {:.6}",
            s.stage, s.converged, s.iterations, s.seconds, s.energy_over_8pi_b
        ),
        Progress::Setup(what) => {
            eprintln!(
                "[vesicle{label}] {what} ({:.1} s)",
                t0.elapsed().as_secs_f64()
            )
        }
        Progress::Iteration(stage, r) => throttle.report(&format!("{label} {stage:?}"), r),
    };
    let r = match coarse {
        Some(c) => minimize::relax_composite_from(&protocol, c, &mut observer),
        None => relax_composite(&protocol, &mut observer),
    }
    .map_err(|e| XtaskError::Compute(format!("vesicle minimisation{label}: {e}")))?;
    if let Some(why) = &r.exact_fallback {
        eprintln!("[vesicle{label}] ran again with the exact volume-stage Hessian after: {why}");
    }
    if let Some(why) = &r.continuation_fallback {
        eprintln!(
            "[vesicle{label}] relaxed from its own start after the continuation from the coarser level failed: {why}"
        );
    }
    Ok((r, t0.elapsed().as_secs_f64()))
}

/// The Richardson estimate over the mesh levels (eq of `minimize::richardson`), none without levels.
fn mesh_convergence(levels: Vec<MeshLevel>) -> Result<Option<MeshConvergenceOutput>, XtaskError> {
    if levels.is_empty() {
        return Ok(None);
    }
    let h: Vec<f64> = levels.iter().map(|l| l.outline_edge).collect();
    let e: Vec<f64> = levels.iter().map(|l| l.energy_over_8pi_b).collect();
    let r = minimize::richardson(&h, &e).map_err(compute_err)?;
    Ok(Some(MeshConvergenceOutput {
        levels,
        observed_order: r.observed_order,
        order: r.order,
        extrapolated_energy_over_8pi_b: r.extrapolated,
        energy_error_estimate: r.error_estimate,
    }))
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
