//! What a Surface Evolver run of [`evolver_script`](super::evolver_script) printed, read into an
//! [`EvolverRun`].

use std::f64::consts::PI;

use elastic::evolver::parse;

/// How a Surface Evolver run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum EvolverStatus {
    /// Reached the full-Newton-step tolerance.
    Converged,
    /// Ran its whole Newton budget without reaching the tolerance.
    Budget,
    /// The energy became non-finite or exploded (> 10⁷), or the run printed no final line.
    BlewUp(String),
    /// Exceeded the CPU-time budget (seconds of CPU time) and was stopped.
    Timeout(f64),
    /// Surface Evolver could not be started.
    Failed(String),
}

impl EvolverStatus {
    /// The status in the tables' words.
    pub(super) fn text(&self) -> String {
        match self {
            Self::Converged => "converged".into(),
            Self::Budget => "budget".into(),
            Self::BlewUp(why) => format!("blew up: {why}"),
            Self::Timeout(s) => format!("timeout after {s:.0} s of CPU time"),
            Self::Failed(why) => format!("failed: {why}"),
        }
    }
}

/// The result of one Surface Evolver run.
#[derive(Debug, Clone, PartialEq)]
pub struct EvolverRun {
    /// How it ended.
    pub status: EvolverStatus,
    /// Final `total_energy` / (8πB), when finite.
    pub energy_over_8pi_b: Option<f64>,
    /// Full Newton step of the last iteration (displacement / scale), when defined.
    pub step: Option<f64>,
    /// `last_hessian_scale` of the last iteration.
    pub scale: Option<f64>,
    /// `hessian_seek` iterations over all stages.
    pub newton_total: usize,
    /// `hessian_seek` iterations at the target Y.
    pub newton_final: usize,
    /// Largest relative residual of A_solid, A_fluid, V.
    pub constraint_residual: Option<f64>,
    /// Wall time of the process.
    pub seconds: f64,
    /// Evolver's own CPU clock at the end.
    pub cpu_seconds: Option<f64>,
    /// Lines of Evolver's output containing `WARNING` or `ERROR`.
    pub warnings: usize,
    /// Final vertex positions (flat, 3 per vertex), when every vertex was printed.
    pub positions: Option<Vec<f64>>,
    /// |our energy functional at Evolver's final positions − Evolver's energy| / Evolver's energy:
    /// checks that both programs minimise the same function.
    pub energy_check: Option<f64>,
    /// Strain energy / (8πB) of the final positions, evaluated with our functional.
    pub strain_over_8pi_b: Option<f64>,
    /// `total_energy` / (8πB) before the first move, when the script prints it
    /// ([`cross_start_script`](super::cross_start_script)'s `START` line).
    pub start_energy_over_8pi_b: Option<f64>,
    /// Largest relative residual of A_solid, A_fluid, V before the first move (`START` line).
    pub start_constraint_residual: Option<f64>,
    /// [`cross_start_script`](super::cross_start_script)'s `MOVES` line: the `hessian_seek` iterations that moved the vertices
    /// and the full Newton step of the last of them (`None` if none moved).
    pub moves: Option<(usize, Option<f64>)>,
}

/// `v` when finite.
pub(super) fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl EvolverRun {
    /// A run with `status` and nothing measured.
    pub(super) fn failed(status: EvolverStatus) -> Self {
        Self {
            status,
            energy_over_8pi_b: None,
            step: None,
            scale: None,
            newton_total: 0,
            newton_final: 0,
            constraint_residual: None,
            seconds: 0.0,
            cpu_seconds: None,
            warnings: 0,
            positions: None,
            energy_check: None,
            strain_over_8pi_b: None,
            start_energy_over_8pi_b: None,
            start_constraint_residual: None,
            moves: None,
        }
    }
}

/// Parses the machine-readable lines of [`evolver_script`](super::evolver_script)'s output;
/// `targets` are A_solid, A_fluid, V; the run converged when its last full Newton step is below
/// `step_tolerance`. A number that does not parse counts as missing (never a NaN in a table).
pub fn parse_output(text: &str, targets: [f64; 3], step_tolerance: f64) -> EvolverRun {
    let num = parse::number_or_nan;
    let mut run = EvolverRun::failed(EvolverStatus::BlewUp("no final line printed".into()));
    run.warnings = parse::count_warnings(text);
    let mut last_newton_energy: Option<f64> = None;
    let mut final_seen = false;
    let residual = |values: [&str; 3]| {
        let r = values
            .iter()
            .zip(targets)
            .map(|(v, t)| ((num(v) - t) / t).abs())
            .fold(0.0f64, |m, r| if r.is_nan() { f64::NAN } else { m.max(r) });
        finite(r)
    };
    for line in text.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["NEWTON", _, n, e, _moved, _scale] => {
                run.newton_total = n.parse().unwrap_or(run.newton_total);
                last_newton_energy = Some(num(e));
            }
            ["FINAL", e, step, scale, total, k, blown] => {
                final_seen = true;
                read_final(&mut run, [e, step, scale, total, k, blown], step_tolerance);
            }
            ["CONSTRAINTS", a, b, c] => run.constraint_residual = residual([a, b, c]),
            ["MOVES", k, step] => {
                let step = finite(num(step)).filter(|s| *s < 1e299);
                run.moves = k.parse().ok().map(|k| (k, step));
            }
            ["START", e, a, b, c] => {
                run.start_energy_over_8pi_b = finite(num(e) / (8.0 * PI));
                run.start_constraint_residual = residual([a, b, c]);
            }
            ["CLOCK", c] => run.cpu_seconds = finite(num(c)),
            _ => {}
        }
    }
    run.positions = parse::vertex_rows(text, &["VERTEX"])
        .ok()
        .filter(|v| !v.is_empty())
        .map(|v| v.concat());
    if let (false, Some(e)) = (final_seen, last_newton_energy) {
        run.energy_over_8pi_b = None;
        run.status = EvolverStatus::BlewUp(if e.is_finite() {
            format!("no final line; last E/8πB {:.6}", e / (8.0 * PI))
        } else {
            "no final line; non-finite energy".into()
        });
    }
    run
}

/// The `FINAL energy step scale newton_total newton_final blown` line: the final numbers and the
/// status (blown up when flagged or non-finite, converged when the step is below `step_tolerance`,
/// else out of budget). A step of 10³⁰⁰ or more is the script's "undefined".
fn read_final(run: &mut EvolverRun, words: [&&str; 6], step_tolerance: f64) {
    let num = parse::number_or_nan;
    let [e, step, scale, total, k, blown] = words;
    let (e, step, scale) = (num(e), num(step), num(scale));
    run.newton_total = total.parse().unwrap_or(run.newton_total);
    run.newton_final = k.parse().unwrap_or(0);
    run.energy_over_8pi_b = finite(e / (8.0 * PI));
    run.scale = finite(scale);
    run.step = finite(step).filter(|s| *s < 1e299);
    run.status = if *blown != "0" || run.energy_over_8pi_b.is_none() {
        EvolverStatus::BlewUp(if e.is_finite() {
            format!("energy {:.3e}", e / (8.0 * PI))
        } else {
            "non-finite energy".into()
        })
    } else if run.step.is_some_and(|s| s < step_tolerance) {
        EvolverStatus::Converged
    } else {
        EvolverStatus::Budget
    };
}
