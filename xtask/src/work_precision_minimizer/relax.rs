//! One measured relaxation: our minimiser cold, warm or continued, or Surface Evolver, with its CPU time.

use std::f64::consts::PI;
use std::path::Path;

use mesh::{CompositeSpec, Region};

use super::{Config, GridPoint};
use crate::error::XtaskError;
use crate::evolver_relax::{evolver_script, run_evolver, EvolverStatus, SharedStart};

/// What one relaxation measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Facets of the level's mesh.
    pub facets: usize,
    /// `None` when converged, else why not.
    pub failure: Option<String>,
    /// Newton iterations (ours: over all stages; Evolver: `hessian_seek` over all stages).
    pub iterations: usize,
    /// CPU seconds (user + system) of the relaxation, when `/proc` has them.
    pub cpu_seconds: Option<f64>,
    /// E/(8πB) of the converged state.
    pub energy_over_8pi_b: Option<f64>,
    /// What else happened (a fallback to the cold protocol).
    pub note: String,
}

impl Measured {
    /// A run that did not happen or did not converge.
    pub fn failed(facets: usize, why: String) -> Self {
        Self {
            facets,
            failure: Some(why),
            iterations: 0,
            cpu_seconds: None,
            energy_over_8pi_b: None,
            note: String::new(),
        }
    }
}

/// The spec of refinement `s` of `p` (see [`Config`]).
///
/// ```
/// use xtask::work_precision_minimizer::{level_spec, Config};
/// let c = Config::grid();
/// let spec = level_spec(&c, &c.points[0], 2.0).unwrap();
/// assert_eq!(spec.target_facets, 800);
/// assert!((spec.outline_edge.unwrap() - 0.04).abs() < 1e-12);
/// ```
pub fn level_spec(config: &Config, p: &GridPoint, s: f64) -> Result<CompositeSpec, XtaskError> {
    CompositeSpec::new(p.alpha, p.phi_s, config.base_target_facets)
        .with_outline_edge(config.base_outline_edge)
        .uniformly_refined(s)
        .map_err(|e| XtaskError::Compute(format!("mesh level s = {s}: {e}")))
}

fn protocol(config: &Config, p: &GridPoint, spec: &CompositeSpec) -> minimize::Protocol {
    let mut protocol = minimize::Protocol::new(
        spec.clone(),
        config.thickness_over_radius,
        elastic::DEFAULT_POISSON,
        p.reduced_volume,
    );
    protocol.settings.par = minimize::Par::Seq;
    protocol.stage_settings.par = minimize::Par::Seq;
    protocol
}

/// Facets of the mesh of `spec` (0 if it cannot be meshed: the relaxation's error says why).
fn spec_facets(spec: &CompositeSpec) -> usize {
    mesh::composite_vesicle(spec).map_or(0, |m| m.surface.n_facets())
}

fn cpu_now() -> Option<f64> {
    elastic::evolver::process_cpu_seconds(std::process::id())
}

/// Times `relax` in CPU seconds and turns its result into a [`Measured`]; `facets` counts the mesh of a
/// failure (outside the timing).
fn measure(
    what: &str,
    facets: impl FnOnce() -> usize,
    relax: impl FnOnce() -> Result<minimize::Relaxation, minimize::MinimizeError>,
) -> (Measured, Option<minimize::Relaxation>) {
    let cpu0 = cpu_now();
    let result = relax();
    let cpu_seconds = cpu0.zip(cpu_now()).map(|(a, b)| b - a);
    let (m, r) = match result {
        Ok(r) => {
            let mut note = Vec::new();
            if let Some(why) = &r.continuation_fallback {
                note.push(format!("fell back to the two-cap start: {why}"));
            }
            if let Some(why) = &r.exact_fallback {
                note.push(format!("exact volume-stage Hessian after: {why}"));
            }
            let energy = r.report.energy_over_8pi_b;
            let m = Measured {
                facets: r.mesh.surface.n_facets(),
                failure: (!energy.is_finite()).then(|| "non-finite energy".to_string()),
                iterations: r.iterations,
                cpu_seconds,
                energy_over_8pi_b: energy.is_finite().then_some(energy),
                note: note.join("; "),
            };
            (m, Some(r))
        }
        Err(e) => (
            Measured {
                cpu_seconds,
                ..Measured::failed(facets(), e.to_string())
            },
            None,
        ),
    };
    eprintln!(
        "    {what}: {} facets, {}, {} iterations, {} s CPU, E/8πB = {}{}",
        m.facets,
        m.failure.as_deref().unwrap_or("converged"),
        m.iterations,
        m.cpu_seconds.map_or("?".into(), |c| format!("{c:.2}")),
        m.energy_over_8pi_b
            .map_or("-".into(), |e| format!("{e:.9}")),
        if m.note.is_empty() {
            String::new()
        } else {
            format!(" ({})", m.note)
        }
    );
    (m, r)
}

/// [`minimize::relax_composite`] of `p` on `spec` from the two-cap start; `what` names it on stderr.
pub fn run_cold(
    config: &Config,
    p: &GridPoint,
    spec: &CompositeSpec,
    what: &str,
) -> (Measured, Option<minimize::Relaxation>) {
    let protocol = protocol(config, p, spec);
    measure(
        &format!("{what} v̄ = {}", p.reduced_volume),
        || spec_facets(spec),
        || minimize::relax_composite(&protocol, &mut |_| {}),
    )
}

/// [`minimize::relax_composite_from`] the neighbour's converged state `near` on the same mesh.
pub fn run_warm(
    config: &Config,
    p: &GridPoint,
    spec: &CompositeSpec,
    near: &minimize::Relaxation,
) -> Measured {
    let protocol = protocol(config, p, spec);
    let facets = near.mesh.surface.n_facets();
    measure(
        &format!(
            "warm v̄ = {} from {:.3}",
            p.reduced_volume, near.report.reduced_volume
        ),
        || facets,
        || minimize::relax_composite_from(&protocol, near, &mut |_| {}),
    )
    .0
}

/// A reference level from the relaxed state of the coarser level `coarse` (mesh continuation).
pub fn run_continued(
    config: &Config,
    p: &GridPoint,
    spec: &CompositeSpec,
    coarse: &minimize::Relaxation,
) -> (Measured, Option<minimize::Relaxation>) {
    let protocol = protocol(config, p, spec);
    measure(
        &format!("reference s = {:.3}", spec.refinement),
        || spec_facets(spec),
        || minimize::relax_composite_from(&protocol, coarse, &mut |_| {}),
    )
}

/// Surface Evolver on the mesh of `spec` from the same two-cap start, with `config`'s protocol; its files
/// in `work/<level>/`.
pub fn run_evolver_level(
    config: &Config,
    p: &GridPoint,
    spec: &CompositeSpec,
    s: f64,
    exe: &Path,
    work: &Path,
) -> Result<Measured, XtaskError> {
    let mesh = mesh::composite_vesicle(spec)
        .map_err(|e| XtaskError::Compute(format!("mesh of level s = {s}: {e}")))?;
    let start = minimize::embedding::two_cap_embedding(&mesh, p.reduced_volume);
    let solid_area = mesh.surface.region_area(Region::Solid);
    let fluid_area = mesh.surface.region_area(Region::Fluid);
    let volume = p.reduced_volume * (solid_area + fluid_area).powf(1.5) / (36.0 * PI).sqrt();
    let shared = SharedStart {
        mesh,
        start,
        solid_area,
        fluid_area,
        volume,
    };
    let young = 1.0 / (config.thickness_over_radius * config.thickness_over_radius);
    let ev = &config.evolver_protocol;
    let dir = work.join(format!(
        "a{}_phi{}_v{}_t{:e}_s{s:.4}",
        p.alpha, p.phi_s, p.reduced_volume, config.thickness_over_radius
    ));
    crate::output::prepare_dir(&dir)?;
    let fe = shared.datafile(ev.young_stages(young)[0], elastic::DEFAULT_POISSON)?;
    let run = run_evolver(
        exe,
        &dir,
        &fe,
        &evolver_script(ev, young),
        [shared.solid_area, shared.fluid_area, shared.volume],
        ev.step_tolerance,
        ev.timeout,
    )?;
    let failure = match &run.status {
        EvolverStatus::Converged => None,
        EvolverStatus::Budget => Some("Newton budget used up before the 1e-9 step".to_string()),
        EvolverStatus::BlewUp(why) => Some(format!("blew up: {why}")),
        EvolverStatus::Timeout(c) => Some(format!("timeout after {c:.0} s of CPU time")),
        EvolverStatus::Failed(why) => Some(format!("failed: {why}")),
    };
    let m = Measured {
        facets: shared.mesh.surface.n_facets(),
        // Evolver's energy at the end of its budget is still a number a user gets; the status says so.
        energy_over_8pi_b: run.energy_over_8pi_b.filter(|e| e.is_finite()),
        failure,
        iterations: run.newton_total,
        cpu_seconds: run.cpu_seconds,
        note: String::new(),
    };
    eprintln!(
        "    Surface Evolver: {} facets, {}, {} hessian_seek, {} s CPU, E/8πB = {}",
        m.facets,
        m.failure.as_deref().unwrap_or("converged"),
        m.iterations,
        m.cpu_seconds.map_or("?".into(), |c| format!("{c:.2}")),
        m.energy_over_8pi_b
            .map_or("-".into(), |e| format!("{e:.9}"))
    );
    Ok(m)
}
