//! Finding Surface Evolver, writing a datafile and a command script to a work directory, running
//! them in batch mode (`-x -f script datafile`) with a CPU-time budget, and capturing the output.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::error::EvolverError;

/// Name of the datafile a [`Job`] writes in its directory.
pub const DATAFILE: &str = "start.fe";
/// Name of the command script a [`Job`] writes in its directory.
pub const SCRIPT: &str = "commands.cmd";
/// Name of the log (standard output and standard error, merged) a [`Job`] leaves in its directory.
pub const LOG: &str = "evolver.log";

/// The longest pause between two looks at a running process.
const MAX_POLL: Duration = Duration::from_millis(250);

/// A Surface Evolver executable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Evolver {
    /// Path of the executable.
    pub exe: PathBuf,
}

/// One batch run: the datafile and the command script, written to `dir` as [`DATAFILE`] and
/// [`SCRIPT`]; the output goes to [`LOG`] there.
#[derive(Debug, Clone, Copy)]
pub struct Job<'a> {
    /// Work directory (created if missing; files of earlier runs are replaced).
    pub dir: &'a Path,
    /// Text of the datafile.
    pub datafile: &'a str,
    /// Text of the command script; it should end with `quit`.
    pub script: &'a str,
    /// CPU-time budget (user + system time of the process, so that other jobs on the machine do
    /// not cut it short); ten times as much wall time also stops it. `None`: no limit.
    pub cpu_budget: Option<Duration>,
}

/// What a finished run printed.
#[derive(Debug, Clone, PartialEq)]
pub struct Finished {
    /// Standard output and standard error, merged in the order they were written.
    pub text: String,
    /// Wall time of the process.
    pub seconds: f64,
    /// Exit code (`None` when stopped by a signal).
    pub exit_code: Option<i32>,
    /// The log file holding `text`.
    pub log: PathBuf,
}

impl Finished {
    /// The last `n` lines of the output, joined by ` | ` (for error messages).
    pub fn tail(&self, n: usize) -> String {
        super::parse::tail(&self.text, n)
    }
}

impl Evolver {
    /// `$EVOLVER` if set (it must name a file), else `evolver-nox-d` found on `PATH`.
    ///
    /// ```
    /// use elastic::evolver::{Evolver, EvolverError};
    /// match Evolver::find() {
    ///     Ok(ev) => assert!(ev.exe.is_file()),
    ///     Err(e) => assert!(matches!(e, EvolverError::NotFound { .. })),
    /// }
    /// ```
    pub fn find() -> Result<Self, EvolverError> {
        if let Some(p) = std::env::var_os("EVOLVER") {
            let exe = PathBuf::from(&p);
            return if exe.is_file() {
                Ok(Self { exe })
            } else {
                Err(EvolverError::NotFound {
                    looked_for: format!("EVOLVER = {} is not a file", exe.display()),
                })
            };
        }
        std::env::var_os("PATH")
            .and_then(|paths| {
                std::env::split_paths(&paths)
                    .map(|d| d.join("evolver-nox-d"))
                    .find(|p| p.is_file())
            })
            .map(|exe| Self { exe })
            .ok_or_else(|| EvolverError::NotFound {
                looked_for: "no evolver-nox-d on PATH".into(),
            })
    }

    /// Runs `job` (see [`Self::run_watching`]).
    pub fn run(&self, job: &Job) -> Result<Finished, EvolverError> {
        self.run_watching(job, &mut |_| {})
    }

    /// Writes the job's files, runs `exe -x -f SCRIPT DATAFILE` in the job's directory with its
    /// standard input closed, and returns what it printed. While it runs, `watch` is called with
    /// the output so far every few hundred milliseconds (and once at the end); a run over its
    /// budget is stopped (this process's own child, by its handle) and reported as
    /// [`EvolverError::Timeout`] with its partial output.
    pub fn run_watching(
        &self,
        job: &Job,
        watch: &mut dyn FnMut(&str),
    ) -> Result<Finished, EvolverError> {
        let (fe, cmd, log) = write_job(job)?;
        let log_file = std::fs::File::create(&log).map_err(|e| io(&log, e))?;
        let err_file = log_file.try_clone().map_err(|e| io(&log, e))?;
        let t0 = Instant::now();
        let mut child = Command::new(&self.exe)
            .arg("-x")
            .arg("-f")
            .arg(&cmd)
            .arg(&fe)
            .stdin(Stdio::null())
            .stdout(log_file)
            .stderr(err_file)
            .spawn()
            .map_err(|e| EvolverError::Spawn {
                exe: self.exe.clone(),
                message: e.to_string(),
            })?;
        let (exit_code, timed_out) = wait(&mut child, &self.exe, job.cpu_budget, t0, &log, watch)?;
        let seconds = t0.elapsed().as_secs_f64();
        let mut text = String::new();
        std::fs::File::open(&log)
            .and_then(|mut f| f.read_to_string(&mut text))
            .map_err(|e| io(&log, e))?;
        watch(&text);
        let finished = Finished {
            text,
            seconds,
            exit_code,
            log,
        };
        match (timed_out, job.cpu_budget) {
            (Some(cpu_seconds), Some(budget)) => Err(EvolverError::Timeout {
                cpu_seconds,
                budget_seconds: budget.as_secs_f64(),
                partial: Box::new(finished),
            }),
            _ => Ok(finished),
        }
    }
}

/// Writes the datafile and the script of `job` (each through a temporary file renamed into place);
/// returns the paths of the datafile, the script and the log.
fn write_job(job: &Job) -> Result<(PathBuf, PathBuf, PathBuf), EvolverError> {
    std::fs::create_dir_all(job.dir).map_err(|e| io(job.dir, e))?;
    let fe = job.dir.join(DATAFILE);
    let cmd = job.dir.join(SCRIPT);
    write_replacing(&fe, job.datafile)?;
    write_replacing(&cmd, job.script)?;
    Ok((fe, cmd, job.dir.join(LOG)))
}

/// Writes `text` to `path` through `path.tmp-PID`, so that `path` is never half written.
fn write_replacing(path: &Path, text: &str) -> Result<(), EvolverError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp-{}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(path, e)
    })
}

/// Waits for `child`, calling `watch` with the log so far between looks. Returns its exit code and,
/// when it was stopped for exceeding `budget`, the CPU seconds it had used.
fn wait(
    child: &mut Child,
    exe: &Path,
    budget: Option<Duration>,
    t0: Instant,
    log: &Path,
    watch: &mut dyn FnMut(&str),
) -> Result<(Option<i32>, Option<f64>), EvolverError> {
    let mut pause = Duration::from_millis(5);
    loop {
        if let Some(status) = child.try_wait().map_err(|e| io(exe, e))? {
            return Ok((status.code(), None));
        }
        if let Some(budget) = budget {
            // Without /proc (not Linux) the budget falls back to wall time.
            let cpu = process_cpu_seconds(child.id()).unwrap_or_else(|| t0.elapsed().as_secs_f64());
            if cpu > budget.as_secs_f64() || t0.elapsed() > 10 * budget {
                // Our own child, by its handle.
                let _ = child.kill();
                let status = child.wait().map_err(|e| io(exe, e))?;
                return Ok((status.code(), Some(cpu)));
            }
        }
        std::thread::sleep(pause);
        pause = (2 * pause).min(MAX_POLL);
        if let Ok(text) = std::fs::read_to_string(log) {
            watch(&text);
        }
    }
}

/// User + system CPU seconds of a running process from `/proc/PID/stat` (fields 14 and 15, in the
/// kernel's USER_HZ = 100 ticks per second on Linux); `None` where that file does not exist.
///
/// ```
/// let me = elastic::evolver::process_cpu_seconds(std::process::id());
/// assert!(me.map_or(true, |s| s >= 0.0));
/// ```
pub fn process_cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may contain spaces: count from after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k)?.parse::<f64>().ok();
    // After ')': state is field 3, so utime (14) and stime (15) are at offsets 11 and 12.
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

fn io(path: &Path, e: std::io::Error) -> EvolverError {
    EvolverError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_seconds_of_a_running_process_grow_with_its_work() {
        // This test process: its CPU time grows while it computes (one 10 ms tick at least; the
        // wall-clock cap only stops a broken reader from spinning forever).
        let me = std::process::id();
        let before = process_cpu_seconds(me).expect("Linux /proc");
        let t = Instant::now();
        let (mut x, mut after) = (0.0f64, before);
        while after <= before && t.elapsed() < Duration::from_secs(60) {
            for _ in 0..100_000 {
                x = (x + 1.0).sqrt();
            }
            after = process_cpu_seconds(me).unwrap();
        }
        assert!(x > 1.0);
        assert!(after > before, "{before} -> {after}");
        assert!(process_cpu_seconds(u32::MAX).is_none());
    }

    /// A stand-in for Surface Evolver: a shell script with `body`, called with the same arguments.
    fn fake_evolver(dir: &Path, body: &str) -> Evolver {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::create_dir_all(dir).unwrap();
        let exe = dir.join("fake-evolver");
        std::fs::write(&exe, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
        Evolver { exe }
    }

    fn scratch(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("elastic-driver-{}-{name}", std::process::id()))
    }

    #[test]
    fn a_job_writes_its_files_and_captures_both_streams() {
        let dir = scratch("capture");
        let ev = fake_evolver(
            &dir,
            "echo \"ARGS $1 $2 $3 $4\"; cat \"$3\"; echo \"WARNING x\" >&2; exit 3",
        );
        let work = dir.join("work");
        let job = Job {
            dir: &work,
            datafile: "vertices\n",
            script: "quit\n",
            cpu_budget: Some(Duration::from_secs(20)),
        };
        let mut seen = 0;
        let out = ev.run_watching(&job, &mut |_| seen += 1).unwrap();
        let args = format!(
            "ARGS -x -f {} {}",
            work.join(SCRIPT).display(),
            work.join(DATAFILE).display()
        );
        assert!(out.text.contains(&args), "{}", out.text);
        assert!(out.text.contains("quit") && out.text.contains("WARNING x"));
        assert_eq!(out.exit_code, Some(3));
        assert!(seen >= 1);
        assert_eq!(
            std::fs::read_to_string(work.join(DATAFILE)).unwrap(),
            "vertices\n"
        );
        assert_eq!(std::fs::read_to_string(&out.log).unwrap(), out.text);
        assert!(out.tail(1).contains("WARNING x"), "{}", out.tail(1));
        for e in std::fs::read_dir(&work).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            assert!(!name.contains(".tmp-"), "{name}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_over_its_budget_is_stopped_with_its_partial_output() {
        let dir = scratch("budget");
        // Busy (CPU time grows) after printing one line.
        let ev = fake_evolver(&dir, "echo STARTED; while :; do :; done");
        let job = Job {
            dir: &dir.join("work"),
            datafile: "",
            script: "",
            cpu_budget: Some(Duration::from_millis(300)),
        };
        match ev.run(&job) {
            Err(EvolverError::Timeout {
                cpu_seconds,
                budget_seconds,
                partial,
            }) => {
                assert!(cpu_seconds > 0.0 && budget_seconds == 0.3, "{cpu_seconds}");
                assert!(partial.text.contains("STARTED"), "{}", partial.text);
            }
            other => panic!("{other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_executable_is_a_spawn_error_naming_it() {
        let dir = scratch("spawn");
        let ev = Evolver {
            exe: dir.join("no-such-evolver"),
        };
        let job = Job {
            dir: &dir,
            datafile: "",
            script: "",
            cpu_budget: None,
        };
        let e = ev.run(&job).unwrap_err();
        assert!(matches!(e, EvolverError::Spawn { .. }), "{e:?}");
        assert!(e.to_string().contains("no-such-evolver"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
