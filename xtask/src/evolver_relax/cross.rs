//! `--cross-start`: each program from the other's final state.

use std::f64::consts::PI;
use std::path::Path;
use std::time::{Duration, Instant};

use super::parse::{finite, EvolverRun, EvolverStatus};
use super::points::{Point, SharedStart};
use super::process::run_evolver;
use super::runs::{energy_check, Row};
use super::scripts::{cross_start_script, EvolverProtocol};
use super::tables::{opt, sci};
use crate::{error::XtaskError, output::prepare_dir};

/// Two final energies count as the same minimum when they differ by at most this, relative.
pub const SAME_MINIMUM: f64 = 1e-6;

/// Iteration budget of our final stage from Evolver's state: the protocol's final settings have 200,
/// enough from a converged stiffness stage (3 iterations in the smoke run) but not from a state whose
/// strain is unrelaxed (measured on the smoke point: 257 iterations to the 10⁻⁹ step).
pub const CROSS_START_ITERATIONS: usize = 1000;

/// Our final stage started from another program's final state (`--cross-start` step 2).
#[derive(Debug, Clone, PartialEq)]
pub struct OursFromEvolver {
    /// `None` when converged, else the typed error's message.
    pub error: Option<String>,
    /// E/(8πB) of the start (Evolver's final positions), with our functional.
    pub start_energy_over_8pi_b: Option<f64>,
    /// E/(8πB) of the converged state, or of the last accepted state when `error` is set.
    pub energy_over_8pi_b: Option<f64>,
    /// Last full Newton step (infinity norm).
    pub step: Option<f64>,
    /// Lowest eigenvalue of the constrained Hessian (saddle check) of the converged state.
    pub lowest_eigenvalue: Option<f64>,
    /// Strain energy / (8πB) of the final state.
    pub strain_over_8pi_b: Option<f64>,
    /// Newton iterations (saddle escapes included).
    pub iterations: usize,
    /// Wall time.
    pub seconds: f64,
}

/// Flat coordinates (3 per vertex) as positions.
fn vectors(x: &[f64]) -> Vec<nalgebra::Vector3<f64>> {
    x.chunks(3)
        .map(|c| nalgebra::Vector3::new(c[0], c[1], c[2]))
        .collect()
}

/// Our final stage on the mesh of `shared` from the positions `x` (flat, 3 per vertex): the
/// problem of the protocol at the target Y (B = R = 1, ν = 0.4, targets A_solid, A_fluid and V of
/// `shared`), full space with normal-only fluid steps and the solid's rigid motion held
/// ([`minimize::StepMode::NormalFluidSolidGauge`]), the protocol's final [`minimize::Settings`]
/// (10⁻⁹ step, saddle check, SI section 4 step 5) with [`CROSS_START_ITERATIONS`] iterations.
pub fn run_ours_from(p: &Point, shared: &SharedStart, x: &[f64]) -> OursFromEvolver {
    let t0 = Instant::now();
    let mut run = OursFromEvolver {
        error: None,
        start_energy_over_8pi_b: None,
        energy_over_8pi_b: None,
        step: None,
        lowest_eigenvalue: None,
        strain_over_8pi_b: None,
        iterations: 0,
        seconds: 0.0,
    };
    let result = ours_from(p, shared, x, &mut run);
    if let Err(e) = result {
        run.error = Some(e);
    }
    run.seconds = t0.elapsed().as_secs_f64();
    run
}

/// The problem of our final stage on the mesh of `shared` from the positions `x`, its targets
/// checked against the shared start's.
fn cross_problem(
    p: &Point,
    shared: &SharedStart,
    x: &[f64],
) -> Result<minimize::VesicleProblem, String> {
    let n = shared.mesh.surface.n_vertices();
    if x.len() != 3 * n {
        return Err(format!(
            "start has {} coordinates, the mesh {} vertices",
            x.len(),
            n
        ));
    }
    let mut surface = shared.mesh.surface.clone();
    surface
        .set_positions(&vectors(x))
        .map_err(|e| format!("start positions: {e}"))?;
    let params = elastic::Parameters {
        young_modulus: 1.0 / (p.thickness_over_radius * p.thickness_over_radius),
        poisson_ratio: elastic::DEFAULT_POISSON,
        ..elastic::Parameters::default()
    };
    let mut problem = minimize::VesicleProblem::with_step_mode(
        &surface,
        &shared.mesh.reference_positions,
        &params,
        p.reduced_volume,
        minimize::StepMode::NormalFluidSolidGauge,
    )
    .map_err(|e| e.to_string())?;
    problem
        .set_fluid_area(shared.fluid_area, p.reduced_volume)
        .map_err(|e| e.to_string())?;
    // The same targets as Evolver's and our protocol's (constraints: solid area, fluid area,
    // volume, then the gauge).
    let targets = [shared.solid_area, shared.fluid_area, shared.volume];
    for (c, t) in problem.problem.constraints().iter().zip(targets) {
        let close = ((c.target - t) / t).abs() < 1e-12;
        if !close {
            return Err(format!(
                "constraint `{}` has target {:e}, the shared start {t:e}",
                c.name, c.target
            ));
        }
    }
    Ok(problem)
}

/// [`run_ours_from`]'s run, filling `run` as it goes (an error is the minimiser's message).
fn ours_from(
    p: &Point,
    shared: &SharedStart,
    x: &[f64],
    run: &mut OursFromEvolver,
) -> Result<(), String> {
    let problem = cross_problem(p, shared, x)?;
    let protocol = minimize::Protocol::new(
        p.spec(),
        p.thickness_over_radius,
        elastic::DEFAULT_POISSON,
        p.reduced_volume,
    );
    run.start_energy_over_8pi_b = problem
        .report(x)
        .ok()
        .and_then(|r| finite(r.energy_over_8pi_b));
    let settings = minimize::Settings {
        max_iterations: CROSS_START_ITERATIONS,
        ..protocol.settings.clone()
    };
    let mut solver =
        minimize::Minimizer::new(&problem.problem, settings).map_err(|e| e.to_string())?;
    let mut last_print = Instant::now();
    let result = solver.minimize_with(&problem.problem, x, &mut |r| {
        run.iterations = run.iterations.max(r.iteration);
        if last_print.elapsed() > Duration::from_secs(10) {
            last_print = Instant::now();
            eprintln!(
                "    ours from Evolver: iteration {}, E/8πB = {:.10}, step {:.1e}",
                r.iteration,
                r.energy / (8.0 * PI),
                r.newton_step
            );
        }
    });
    match result {
        Ok(out) => {
            let report = problem.report(&out.state.x).map_err(|e| e.to_string())?;
            run.iterations = out.iterations;
            run.energy_over_8pi_b = finite(report.energy_over_8pi_b);
            run.step = finite(out.state.step);
            run.lowest_eigenvalue = out.lowest_eigenvalue.and_then(finite);
            run.strain_over_8pi_b = finite(report.strain_over_8pi_b);
            Ok(())
        }
        Err(e) => {
            if let Some(last) = e.last_state() {
                run.energy_over_8pi_b = finite(last.energy / (8.0 * PI));
                run.step = finite(last.step);
                run.strain_over_8pi_b = problem
                    .report(&last.x)
                    .ok()
                    .and_then(|r| finite(r.strain_over_8pi_b));
            }
            Err(e.to_string())
        }
    }
}

/// Surface Evolver's final stage ([`cross_start_script`]) from the positions `x` (flat, 3 per
/// vertex) on the mesh of `shared` at the target Y; files in `dir`. The final positions are
/// re-scored with our functional ([`EvolverRun::energy_check`]).
pub fn run_evolver_from(
    p: &Point,
    shared: &SharedStart,
    x: &[f64],
    exe: &Path,
    protocol: &EvolverProtocol,
    dir: &Path,
) -> Result<EvolverRun, XtaskError> {
    if x.len() != 3 * shared.mesh.surface.n_vertices() {
        return Ok(EvolverRun::failed(EvolverStatus::Failed(format!(
            "start has {} coordinates, the mesh {} vertices",
            x.len(),
            shared.mesh.surface.n_vertices()
        ))));
    }
    let young = 1.0 / (p.thickness_over_radius * p.thickness_over_radius);
    prepare_dir(dir)?;
    let fe = shared.datafile_at(&vectors(x), young, elastic::DEFAULT_POISSON)?;
    let mut run = run_evolver(
        exe,
        dir,
        &fe,
        &cross_start_script(protocol, young),
        [shared.solid_area, shared.fluid_area, shared.volume],
        protocol.step_tolerance,
        protocol.timeout,
    )?;
    if let Some((check, strain)) = energy_check(shared, &run, young) {
        run.energy_check = Some(check);
        run.strain_over_8pi_b = Some(strain);
    }
    Ok(run)
}

/// How Evolver's cross-start run ended, in the table's words.
pub(super) fn cross_status(e: &EvolverRun) -> String {
    match (&e.status, e.moves) {
        (EvolverStatus::Converged, _) => "10⁻⁹ step".into(),
        (EvolverStatus::Budget, Some((k, _))) if k < e.newton_final => {
            format!("no descent at iteration {}", k + 1)
        }
        (status, _) => status.text(),
    }
}

/// One row of the cross-start table: the comparison run of a point and both cross-starts.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossRow {
    /// The comparison run (positions dropped).
    pub row: Row,
    /// Step 1, Evolver from our minimum (`None` when ours did not converge).
    pub evolver_from_ours: Option<EvolverRun>,
    /// Step 2, ours from Evolver's final state (`None` when Evolver printed no final positions).
    pub ours_from_evolver: Option<OursFromEvolver>,
}

/// (a − b) / |b| when both exist.
fn rel(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b != 0.0 => finite((a - b) / b.abs()),
        _ => None,
    }
}

impl CrossRow {
    /// (Evolver's `total_energy` at our minimum − our energy) / ours: the same functional.
    pub fn evolver_start_diff(&self) -> Option<f64> {
        let e = self.evolver_from_ours.as_ref()?;
        rel(e.start_energy_over_8pi_b, self.row.ours.energy_over_8pi_b)
    }

    /// (Evolver's final energy from our minimum − ours) / ours.
    pub fn evolver_final_diff(&self) -> Option<f64> {
        let e = self.evolver_from_ours.as_ref()?;
        rel(e.energy_over_8pi_b, self.row.ours.energy_over_8pi_b)
    }

    /// Evolver met its 10⁻⁹ step from our minimum and stayed within [`SAME_MINIMUM`] of it.
    pub fn evolver_stays(&self) -> bool {
        self.evolver_from_ours
            .as_ref()
            .is_some_and(|e| e.status == EvolverStatus::Converged)
            && self
                .evolver_final_diff()
                .is_some_and(|d| d.abs() <= SAME_MINIMUM)
    }

    /// (our final energy from Evolver's state − our minimum) / our minimum.
    pub fn ours_final_diff(&self) -> Option<f64> {
        let o = self.ours_from_evolver.as_ref()?;
        rel(o.energy_over_8pi_b, self.row.ours.energy_over_8pi_b)
    }

    /// Ours converged from Evolver's state to within [`SAME_MINIMUM`] of our minimum.
    pub fn ours_reaches(&self) -> bool {
        self.ours_from_evolver
            .as_ref()
            .is_some_and(|o| o.error.is_none())
            && self
                .ours_final_diff()
                .is_some_and(|d| d.abs() <= SAME_MINIMUM)
    }

    /// Where Evolver's run from our minimum ended, relative to it: `yes` ([`Self::evolver_stays`]),
    /// `stays, no descent` (within [`SAME_MINIMUM`], stopped because `hessian_seek` found no lower
    /// energy), `lower` / `higher` (by more than [`SAME_MINIMUM`]), `no` (no final energy).
    pub fn evolver_verdict(&self) -> &'static str {
        let stuck = self
            .evolver_from_ours
            .as_ref()
            .is_some_and(|e| cross_status(e).starts_with("no descent"));
        verdict(self.evolver_final_diff(), self.evolver_stays(), stuck)
    }

    /// Where our run from Evolver's state ended, relative to our minimum: `yes`
    /// ([`Self::ours_reaches`]), `lower` / `higher` (converged, by more than [`SAME_MINIMUM`]), `no`
    /// (not converged).
    pub fn ours_verdict(&self) -> &'static str {
        let converged = self
            .ours_from_evolver
            .as_ref()
            .is_some_and(|o| o.error.is_none());
        if !converged {
            return "no";
        }
        verdict(self.ours_final_diff(), self.ours_reaches(), false)
    }
}

/// The verdict of a run that ended `diff` (relative) from the other's minimum.
pub(super) fn verdict(diff: Option<f64>, same: bool, stuck: bool) -> &'static str {
    match diff {
        _ if same => "yes",
        Some(d) if d.abs() <= SAME_MINIMUM && stuck => "stays, no descent",
        Some(d) if d < -SAME_MINIMUM => "lower",
        Some(d) if d > SAME_MINIMUM => "higher",
        _ => "no",
    }
}

/// Runs both cross-starts of `row` (the comparison of `p` on `shared`), Evolver's files in
/// `work/<point>/from_ours/`.
pub fn cross_point(
    p: &Point,
    shared: &SharedStart,
    mut row: Row,
    exe: &Path,
    protocol: &EvolverProtocol,
    work: &Path,
) -> Result<CrossRow, XtaskError> {
    let evolver_from_ours = match (&row.ours.error, &row.ours.positions) {
        (None, Some(x)) => {
            eprintln!("  cross-start 1: Surface Evolver's final stage from our minimum");
            let dir = work.join(p.label()).join("from_ours");
            let run = run_evolver_from(p, shared, x, exe, protocol, &dir)?;
            eprintln!(
                "  Evolver from ours: {}, start E/8πB = {}, final {}, step {}, {} hessian_seek, {:.1} s",
                run.status.text(),
                opt(run.start_energy_over_8pi_b, 12),
                opt(run.energy_over_8pi_b, 12),
                sci(run.step),
                run.newton_total,
                run.seconds
            );
            Some(run)
        }
        _ => None,
    };
    let ours_from_evolver = row.evolver.positions.as_ref().map(|x| {
        eprintln!("  cross-start 2: our final stage from Surface Evolver's final state");
        let run = run_ours_from(p, shared, x);
        eprintln!(
            "  ours from Evolver: {}, start E/8πB = {}, final {}, step {}, {} iterations, {:.1} s",
            run.error.as_deref().unwrap_or("converged"),
            opt(run.start_energy_over_8pi_b, 12),
            opt(run.energy_over_8pi_b, 12),
            sci(run.step),
            run.iterations,
            run.seconds
        );
        run
    });
    row.ours.positions = None;
    row.evolver.positions = None;
    Ok(CrossRow {
        row,
        evolver_from_ours: evolver_from_ours.map(|mut e| {
            e.positions = None;
            e
        }),
        ours_from_evolver,
    })
}
