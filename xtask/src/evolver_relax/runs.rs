//! One point: our minimiser and Surface Evolver from the same start.

use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

use super::parse::{finite, EvolverRun};
use super::points::{Point, SharedStart};
use super::process::run_evolver;
use super::scripts::{evolver_script, EvolverProtocol};
use super::tables::{opt, sci};
use crate::{error::XtaskError, output::prepare_dir};

/// The result of our minimiser on one point.
#[derive(Debug, Clone, PartialEq)]
pub struct OursRun {
    /// `None` when converged, else the typed error's message.
    pub error: Option<String>,
    /// E/(8πB) of the converged state.
    pub energy_over_8pi_b: Option<f64>,
    /// Last full Newton step (infinity norm).
    pub step: Option<f64>,
    /// Largest relative constraint residual.
    pub constraint_residual: Option<f64>,
    /// Lowest eigenvalue of the constrained Hessian (saddle check).
    pub lowest_eigenvalue: Option<f64>,
    /// Integrated Gaussian curvature of the solid interior.
    pub solid_gaussian_curvature: Option<f64>,
    /// Strain energy / (8πB) of the converged state.
    pub strain_over_8pi_b: Option<f64>,
    /// Newton iterations over all stages (of a failed run: up to the failure).
    pub iterations: usize,
    /// Wall time over all stages, mesh included.
    pub seconds: f64,
    /// CPU time (user + system, all threads of this process) over the same run; `None` without
    /// `/proc`.
    pub cpu_seconds: Option<f64>,
    /// Final vertex positions (flat, 3 per vertex) of the converged state.
    pub positions: Option<Vec<f64>>,
    /// The converged state to continue from (a warm start of the next v̄ on the same mesh).
    pub carried: Option<minimize::CarriedState>,
}

/// Runs [`minimize::relax_composite`] on `p` and checks that it minimised the mesh of `shared`.
pub fn run_ours(p: &Point, shared: &SharedStart) -> OursRun {
    let protocol = protocol_of(p);
    measure_ours(shared, "ours", |observer| {
        minimize::relax_composite(&protocol, observer)
    })
    .0
}

/// Our run of `p` warm from the converged state `carried` of the point at v̄ =
/// `from_reduced_volume` on the same mesh ([`minimize::relax_composite_carried`]: the
/// coordinates taken as they are, the volume stage moving v̄ at the neighbour's Young modulus),
/// measured as [`run_ours`] measures the cold run.
pub fn run_ours_warm(
    p: &Point,
    shared: &SharedStart,
    from_reduced_volume: f64,
    carried: &minimize::CarriedState,
) -> WarmRun {
    let protocol = protocol_of(p);
    let (mut run, fallback) = measure_ours(shared, "warm", |observer| {
        minimize::relax_composite_carried(&protocol, carried, observer)
    });
    run.carried = None;
    WarmRun {
        from_reduced_volume,
        run,
        fallback,
    }
}

/// Our warm run of a point from its neighbour's converged state ([`run_ours_warm`]).
#[derive(Debug, Clone, PartialEq)]
pub struct WarmRun {
    /// v̄ of the neighbour (same α, φs, t/R and mesh) whose converged state is the start.
    pub from_reduced_volume: f64,
    /// The run (its `carried` dropped).
    pub run: OursRun,
    /// Why the run left the carried state and relaxed from the two-cap start instead
    /// ([`minimize::Relaxation::continuation_fallback`]); `None` when it did not.
    pub fallback: Option<String>,
}

/// The protocol of `p` (its mesh spec, t/R, ν = 0.4 and v̄).
fn protocol_of(p: &Point) -> minimize::Protocol {
    minimize::Protocol::new(
        p.spec(),
        p.thickness_over_radius,
        elastic::DEFAULT_POISSON,
        p.reduced_volume,
    )
}

/// Runs `relax` with an observer echoing its stages (prefixed `label`), measures its wall and CPU
/// time (user + system of this process around the call) and checks that it minimised the mesh of
/// `shared`; returns the run and its continuation fallback, if any.
fn measure_ours(
    shared: &SharedStart,
    label: &str,
    relax: impl FnOnce(
        &mut dyn FnMut(minimize::Progress),
    ) -> Result<minimize::Relaxation, minimize::MinimizeError>,
) -> (OursRun, Option<String>) {
    let t0 = Instant::now();
    let cpu0 = elastic::evolver::process_cpu_seconds(std::process::id());
    let mut stage_iterations = 0;
    let result = relax(&mut |progress| {
        if let minimize::Progress::Stage(s) = progress {
            stage_iterations += s.iterations;
            eprintln!(
                "    {label} stage {:?}: {}, {} iterations, {:.1} s, E/8πB = {:.9}",
                s.stage,
                if s.converged { "converged" } else { "failed" },
                s.iterations,
                s.seconds,
                s.energy_over_8pi_b
            );
        }
    });
    let seconds = t0.elapsed().as_secs_f64();
    let cpu_seconds = cpu0
        .zip(elastic::evolver::process_cpu_seconds(std::process::id()))
        .map(|(a, b)| b - a);
    match result {
        Ok(r) => {
            let same = r.mesh.surface.triangles() == shared.mesh.surface.triangles()
                && r.mesh.reference_positions == shared.mesh.reference_positions;
            let s = &r.outcome.state;
            let run = OursRun {
                error: (!same).then(|| "minimised a different mesh than Evolver's".to_string()),
                energy_over_8pi_b: finite(r.report.energy_over_8pi_b),
                step: finite(s.step),
                constraint_residual: finite(s.constraint_residual),
                lowest_eigenvalue: r.outcome.lowest_eigenvalue.and_then(finite),
                solid_gaussian_curvature: finite(r.report.solid_gaussian_curvature),
                strain_over_8pi_b: finite(r.report.strain_over_8pi_b),
                iterations: r.iterations,
                seconds: r.seconds,
                cpu_seconds,
                positions: Some(s.x.clone()),
                carried: same.then(|| minimize::CarriedState::of(&r)),
            };
            (run, r.continuation_fallback.map(|e| e.to_string()))
        }
        Err(e) => {
            let last = e.last_state();
            let run = OursRun {
                error: Some(e.to_string()),
                energy_over_8pi_b: None,
                step: last.and_then(|s| finite(s.step)),
                constraint_residual: last.and_then(|s| finite(s.constraint_residual)),
                lowest_eigenvalue: None,
                solid_gaussian_curvature: None,
                strain_over_8pi_b: None,
                iterations: stage_iterations,
                seconds,
                cpu_seconds,
                positions: None,
                carried: None,
            };
            (run, None)
        }
    }
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The point.
    pub point: Point,
    /// Facets of the mesh.
    pub facets: usize,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Our minimiser.
    pub ours: OursRun,
    /// Surface Evolver.
    pub evolver: EvolverRun,
    /// Ours warm from the converged state of the point of the next lower v̄ at equal α, φs, t/R
    /// and mesh (`None` where the run has no such point, or its run did not converge).
    pub warm: Option<WarmRun>,
}

impl Row {
    /// (ours − Evolver) / |Evolver| of E/8πB, when both are finite (ours converged).
    pub fn rel_diff(&self) -> Option<f64> {
        match (self.ours.energy_over_8pi_b, self.evolver.energy_over_8pi_b) {
            (Some(a), Some(b)) if b != 0.0 => finite((a - b) / b.abs()),
            _ => None,
        }
    }

    /// Evolver's CPU time over our cold run's (ours converged).
    pub fn cpu_ratio(&self) -> Option<f64> {
        ratio(&self.ours, self.evolver.cpu_seconds)
    }

    /// Evolver's CPU time (cold, two-cap start) over our warm run's (warm converged).
    pub fn warm_cpu_ratio(&self) -> Option<f64> {
        ratio(&self.warm.as_ref()?.run, self.evolver.cpu_seconds)
    }

    /// (warm − cold) / |cold| of our E/8πB, when both converged.
    pub fn warm_rel_diff(&self) -> Option<f64> {
        let warm = self.warm.as_ref()?.run.energy_over_8pi_b?;
        let cold = self.ours.energy_over_8pi_b?;
        (cold != 0.0).then(|| finite((warm - cold) / cold.abs()))?
    }
}

/// `evolver_cpu` over the CPU time of `ours`, when ours converged.
fn ratio(ours: &OursRun, evolver_cpu: Option<f64>) -> Option<f64> {
    match (
        ours.error.is_none() && ours.energy_over_8pi_b.is_some(),
        evolver_cpu,
        ours.cpu_seconds,
    ) {
        (true, Some(e), Some(o)) if o > 0.0 => finite(e / o),
        _ => None,
    }
}

/// Our energy functional (star_perp bending, strain with Y, ν = 0.4) at Evolver's final positions:
/// its difference from Evolver's final energy (relative) and its strain part / (8πB).
pub(super) fn energy_check(
    shared: &SharedStart,
    run: &EvolverRun,
    young: f64,
) -> Option<(f64, f64)> {
    use elastic::Functional as _;
    let x = run.positions.as_ref()?;
    let e = run.energy_over_8pi_b? * 8.0 * PI;
    if x.len() != 3 * shared.mesh.surface.n_vertices() {
        return None;
    }
    let params = elastic::Parameters {
        young_modulus: young,
        poisson_ratio: elastic::DEFAULT_POISSON,
        ..elastic::Parameters::default()
    };
    let model = elastic::Model::new(
        &shared.mesh.surface,
        &shared.mesh.reference_positions,
        &params,
    )
    .ok()?;
    let ours = model.energy.value(x).ok()?;
    let strain = model.strain.value(x).ok()?;
    Some((
        finite(((ours - e) / e).abs())?,
        finite(strain / (8.0 * PI))?,
    ))
}

/// Runs both programs on `p`, Evolver's files in `work`.
pub fn compare_point(
    p: &Point,
    exe: &Path,
    protocol: &EvolverProtocol,
    work: &Path,
) -> Result<Row, XtaskError> {
    compare_on(p, &SharedStart::new(p)?, exe, protocol, work)
}

/// [`compare_point`] on the mesh and start `shared` of `p`.
pub fn compare_on(
    p: &Point,
    shared: &SharedStart,
    exe: &Path,
    protocol: &EvolverProtocol,
    work: &Path,
) -> Result<Row, XtaskError> {
    let young = 1.0 / (p.thickness_over_radius * p.thickness_over_radius);
    let stages = protocol.young_stages(young);
    let dir = work.join(p.label());
    prepare_dir(&dir)?;
    let fe = shared.datafile(stages[0], elastic::DEFAULT_POISSON)?;
    let script = evolver_script(protocol, young);
    eprintln!(
        "  {} facets, {} vertices; Surface Evolver ({} stiffness stages, budget {} s):",
        shared.mesh.surface.n_facets(),
        shared.mesh.surface.n_vertices(),
        stages.len(),
        protocol.timeout.as_secs()
    );
    let evolver = run_evolver(
        exe,
        &dir,
        &fe,
        &script,
        [shared.solid_area, shared.fluid_area, shared.volume],
        protocol.step_tolerance,
        protocol.timeout,
    )?;
    let mut evolver = evolver;
    if let Some((check, strain)) = energy_check(shared, &evolver, young) {
        evolver.energy_check = Some(check);
        evolver.strain_over_8pi_b = Some(strain);
    }
    eprintln!(
        "  Surface Evolver: {}, E/8πB = {}, {} hessian_seek, {:.1} s; ours:",
        evolver.status.text(),
        opt(evolver.energy_over_8pi_b, 10),
        evolver.newton_total,
        evolver.seconds
    );
    let ours = run_ours(p, shared);
    eprintln!(
        "  ours: {}, E/8πB = {}, step {}, {} iterations, {:.1} s",
        ours.error.as_deref().unwrap_or("converged"),
        opt(ours.energy_over_8pi_b, 10),
        sci(ours.step),
        ours.iterations,
        ours.seconds
    );
    Ok(Row {
        point: *p,
        facets: shared.mesh.surface.n_facets(),
        vertices: shared.mesh.surface.n_vertices(),
        ours,
        evolver,
        warm: None,
    })
}
