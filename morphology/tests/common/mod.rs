//! The parent's side of the SIGKILL tests: this test binary run again as a child that sweeps into `file`, killed
//! once the file holds `rows` data lines.

use std::{
    path::Path,
    process::Command,
    time::{Duration, Instant},
};

/// Runs the test `test_name` of this binary as a child with `env_var` = `file` (two rayon threads), waits until
/// `file` holds at least `rows` data lines (60 s at most), kills the child with SIGKILL and reaps it.
pub fn kill_child_after_rows(test_name: &str, env_var: &str, file: &Path, rows: usize) {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", test_name, "--test-threads", "1"])
        .env(env_var, file)
        .env("RAYON_NUM_THREADS", "2")
        .spawn()
        .unwrap();
    let start = Instant::now();
    let data_lines =
        || std::fs::read_to_string(file).map_or(0, |t| t.lines().count().saturating_sub(1));
    while data_lines() < rows {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the child sweep made no progress"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
}
