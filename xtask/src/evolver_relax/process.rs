//! Running Surface Evolver on one point through the shared driver ([`elastic::evolver::Evolver`]).

use std::f64::consts::PI;
use std::path::Path;
use std::time::Duration;

use elastic::evolver::{parse, Evolver, EvolverError, Job};

use super::parse::{parse_output, EvolverRun, EvolverStatus};
use crate::error::XtaskError;

/// Runs `exe` on `datafile` with `script` (files in `dir`, see [`elastic::evolver::Job`]), at most
/// `timeout` of its CPU time (and ten times that of wall time), echoes its `STAGE` lines to stderr
/// while it runs, and parses the output (kept in `dir/evolver.log`). A run that cannot be started
/// or exceeds its budget is a row with that status ([`EvolverStatus::Failed`],
/// [`EvolverStatus::Timeout`]), not an error.
pub fn run_evolver(
    exe: &Path,
    dir: &Path,
    datafile: &str,
    script: &str,
    targets: [f64; 3],
    step_tolerance: f64,
    timeout: Duration,
) -> Result<EvolverRun, XtaskError> {
    let evolver = Evolver {
        exe: exe.to_path_buf(),
    };
    let job = Job {
        dir,
        datafile,
        script,
        cpu_budget: Some(timeout),
    };
    let mut printed = 0usize;
    let result = evolver.run_watching(&job, &mut |text| printed = echo_stages(text, printed));
    let (finished, timed_out) = match result {
        Ok(finished) => (finished, None),
        Err(EvolverError::Timeout {
            cpu_seconds,
            partial,
            ..
        }) => (*partial, Some(cpu_seconds)),
        Err(e @ EvolverError::Spawn { .. }) => {
            return Ok(EvolverRun::failed(EvolverStatus::Failed(e.to_string())))
        }
        Err(e) => return Err(e.into()),
    };
    let mut run = parse_output(&finished.text, targets, step_tolerance);
    run.seconds = finished.seconds;
    if let Some(cpu) = timed_out {
        run.status = EvolverStatus::Timeout(cpu);
    }
    Ok(run)
}

/// Prints the `STAGE y energy newton` lines of `text` after the first `already` ones to stderr;
/// returns the count.
fn echo_stages(text: &str, already: usize) -> usize {
    let stages: Vec<Vec<&str>> = parse::tagged(text, &["STAGE"]).map(|(w, _)| w).collect();
    for w in stages.iter().skip(already) {
        if let [y, e, k] = w.as_slice() {
            eprintln!(
                "    evolver stage Y = {y}: E/8πB = {:.9}, {k} hessian_seek",
                parse::number_or_nan(e) / (8.0 * PI)
            );
        }
    }
    stages.len().max(already)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_are_counted_once() {
        let text = "STAGE 1e4 2.6e1 3\nNEWTON 1e4 1 2.6e1 1e-3 1\nSTAGE 3.16e4 2.6e1 2\n";
        assert_eq!(echo_stages(text, 0), 2);
        assert_eq!(echo_stages(text, 2), 2);
        assert_eq!(echo_stages("", 2), 2);
    }

    #[test]
    fn an_executable_that_cannot_start_is_a_failed_row() {
        let dir = std::env::temp_dir().join(format!("xtask-run-evolver-{}", std::process::id()));
        let run = run_evolver(
            &dir.join("no-such-evolver"),
            &dir,
            "",
            "",
            [1.0; 3],
            1e-9,
            Duration::from_secs(1),
        )
        .unwrap();
        assert!(
            matches!(&run.status, EvolverStatus::Failed(why) if why.contains("no-such-evolver")),
            "{:?}",
            run.status
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
