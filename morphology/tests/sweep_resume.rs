//! A sweep killed with SIGKILL in the middle and restarted finishes with every point present exactly once
//! (issue: morphology, acceptance "killed and restarted").

use std::{
    collections::HashMap,
    path::{Path, PathBuf},
    process::Command,
    time::{Duration, Instant},
};

use morphology::sweep::{grid, merge, run, Continuation, SweepOptions, SweepPoint};

const TEST_NAME: &str = "sigkill_mid_sweep_then_restart_gives_each_point_once";

fn points() -> Vec<SweepPoint> {
    grid(
        &[1.0, 1.2, 1.7, 3.5],
        &[0.02, 0.08],
        &[0.98, 0.985, 0.99, 0.995, 0.998],
        500,
    )
}

fn options() -> SweepOptions {
    SweepOptions {
        value_columns: vec!["energy_over_8pi_b".into(), "warm_started".into()],
        shard: (0, 1),
        continuation: Continuation::Inflating,
        retry_failed: false,
    }
}

/// A stand-in solver: a smooth function of the point, and whether it was warm-started.
fn solve(
    delay: Duration,
) -> impl Fn(&SweepPoint, Option<f64>) -> Result<(Vec<f64>, f64), String> + Sync {
    move |p, warm| {
        std::thread::sleep(delay);
        let e = 1.0 + p.solid_area_fraction / (1.0 - p.reduced_volume) / p.alpha;
        Ok((vec![e, if warm.is_some() { 1.0 } else { 0.0 }], e))
    }
}

fn data_lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("morphology-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn sigkill_mid_sweep_then_restart_gives_each_point_once() {
    if let Ok(file) = std::env::var("MORPHOLOGY_SWEEP_CHILD") {
        // The child: a slow sweep that the parent kills.
        run(
            &points(),
            Path::new(&file),
            &options(),
            solve(Duration::from_millis(40)),
            |_| {},
        )
        .unwrap();
        return;
    }
    let dir = temp_dir("kill");
    let file = dir.join("sweep.csv");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", TEST_NAME, "--test-threads", "1"])
        .env("MORPHOLOGY_SWEEP_CHILD", &file)
        .env("RAYON_NUM_THREADS", "2")
        .spawn()
        .unwrap();
    let start = Instant::now();
    while data_lines(&file).len() < 6 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the child sweep made no progress"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    let before = data_lines(&file).len();
    let total = points().len();
    assert!(
        before >= 6 && before < total,
        "killed in the middle: {before} of {total}"
    );

    let report = run(&points(), &file, &options(), solve(Duration::ZERO), |_| {}).unwrap();
    let (done, skipped, failed) = report.counts();
    assert_eq!(failed, 0);
    assert_eq!(done + skipped, total);
    assert!(skipped >= before - 1, "finished points are not recomputed");
    let mut seen: HashMap<String, usize> = HashMap::new();
    for line in data_lines(&file) {
        let key = line.split(',').take(4).collect::<Vec<_>>().join(",");
        *seen.entry(key).or_default() += 1;
    }
    assert_eq!(seen.len(), total, "every point present");
    assert!(
        seen.values().all(|&n| n == 1),
        "every point exactly once: {seen:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn torn_last_line_is_repaired_and_recomputed() {
    let dir = temp_dir("torn");
    let file = dir.join("sweep.csv");
    let pts = points();
    run(&pts[..3], &file, &options(), solve(Duration::ZERO), |_| {}).unwrap();
    // Simulate a write cut short by a crash.
    let mut text = std::fs::read_to_string(&file).unwrap();
    text.push_str("3.5,0.08,0.99");
    std::fs::write(&file, text).unwrap();
    let report = run(&pts, &file, &options(), solve(Duration::ZERO), |_| {}).unwrap();
    assert_eq!(report.counts(), (pts.len() - 3, 3, 0));
    assert_eq!(data_lines(&file).len(), pts.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shards_cover_the_sweep_and_merge_into_one_file() {
    let dir = temp_dir("shard");
    let pts = points();
    let n = 3;
    let mut files = Vec::new();
    for i in 0..n {
        let f = dir.join(format!("shard{i}.csv"));
        let opts = SweepOptions {
            shard: (i, n),
            ..options()
        };
        run(&pts, &f, &opts, solve(Duration::ZERO), |_| {}).unwrap();
        files.push(f);
    }
    let merged = dir.join("merged.csv");
    let refs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    assert_eq!(merge(&refs, &merged).unwrap(), pts.len());
    // Same content as an unsharded run (up to order).
    let single = dir.join("single.csv");
    run(&pts, &single, &options(), solve(Duration::ZERO), |_| {}).unwrap();
    let mut a = data_lines(&merged);
    let mut b = data_lines(&single);
    a.sort();
    b.sort();
    assert_eq!(a, b);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn continuation_warm_starts_along_reduced_volume_and_rejects_nan() {
    let dir = temp_dir("warm");
    let file = dir.join("sweep.csv");
    let pts = grid(&[1.4], &[0.04], &[0.99, 0.98, 0.995], 200);
    let report = run(&pts, &file, &options(), solve(Duration::ZERO), |_| {}).unwrap();
    let lines = data_lines(&file);
    // Written along increasing v̄; only the first point of the chain is cold.
    let v: Vec<f64> = lines
        .iter()
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(v, vec![0.98, 0.99, 0.995]);
    let warm: Vec<&str> = lines.iter().map(|l| l.split(',').nth(5).unwrap()).collect();
    assert_eq!(warm, vec!["0", "1", "1"]);
    assert_eq!(report.counts(), (3, 0, 0));

    let nan_file = dir.join("nan.csv");
    let bad = |_: &SweepPoint, _: Option<f64>| -> Result<(Vec<f64>, f64), String> {
        Ok((vec![f64::NAN, 0.0], 0.0))
    };
    let r = run(&pts, &nan_file, &options(), bad, |_| {}).unwrap();
    assert_eq!(r.counts(), (0, 0, 3));
    assert!(data_lines(&nan_file).is_empty(), "no NaN reaches the file");
    // Out-of-range points are rejected before anything runs.
    let e = run(
        &grid(&[1.0], &[0.02], &[1.0], 10),
        &dir.join("x.csv"),
        &options(),
        solve(Duration::ZERO),
        |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("reduced_volume") && e.contains("(0, 1)"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn header_mismatch_is_an_error_not_a_mixed_file() {
    let dir = temp_dir("header");
    let file = dir.join("sweep.csv");
    std::fs::write(
        &file,
        "alpha,solid_area_fraction,reduced_volume,facets,other\n",
    )
    .unwrap();
    let e = run(&points(), &file, &options(), solve(Duration::ZERO), |_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not match"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn failed_points_are_recorded_and_not_rerun_unless_asked() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let dir = temp_dir("failures");
    let file = dir.join("sweep.csv");
    let failures = morphology::sweep::failures_path(&file);
    assert_eq!(failures, dir.join("sweep.failed.csv"));
    let pts = grid(&[1.0, 1.4], &[0.02], &[0.98, 0.99, 0.995], 100);
    let calls = AtomicUsize::new(0);
    // Deterministic failure at v̄ = 0.995, with a message over two lines and commas.
    let solver = |p: &SweepPoint, _warm: Option<()>| -> Result<(Vec<f64>, ()), String> {
        calls.fetch_add(1, Ordering::SeqCst);
        if p.reduced_volume == 0.995 {
            Err("continuation stuck, at v̄ = 0.99\nsecond line".into())
        } else {
            Ok((vec![1.0 / (1.0 - p.reduced_volume), 0.0], ()))
        }
    };
    let first = run(&pts, &file, &options(), solver, |_| {}).unwrap();
    assert_eq!(first.counts(), (4, 0, 2));
    assert_eq!(calls.load(Ordering::SeqCst), 6);
    let recorded = std::fs::read_to_string(&failures).unwrap();
    let lines: Vec<&str> = recorded.lines().collect();
    assert_eq!(
        lines[0],
        "alpha,solid_area_fraction,reduced_volume,facets,error"
    );
    assert_eq!(lines.len(), 3, "{recorded}");
    assert!(lines[1].ends_with(",continuation stuck, at v̄ = 0.99 second line"));
    // A rerun runs nothing: finished points are skipped, failed ones reported from the record.
    let again = run(&pts, &file, &options(), solver, |_| {}).unwrap();
    assert_eq!(again.counts(), (0, 4, 2));
    assert_eq!(calls.load(Ordering::SeqCst), 6);
    for (_, o) in &again.points {
        if let morphology::sweep::PointOutcome::Failed(m) = o {
            assert!(m.contains("recorded by an earlier run"), "{m}");
            assert!(m.contains("continuation stuck"), "{m}");
        }
    }
    assert_eq!(std::fs::read_to_string(&failures).unwrap(), recorded);
    // A torn last record (killed mid-write) is cut off before the next one is appended.
    std::fs::write(&failures, format!("{recorded}1,0.02,0.9")).unwrap();
    let retry = SweepOptions {
        retry_failed: true,
        ..options()
    };
    let third = run(&pts, &file, &retry, solver, |_| {}).unwrap();
    assert_eq!(third.counts(), (0, 4, 2));
    assert_eq!(calls.load(Ordering::SeqCst), 8, "retried both");
    // The same records, header first; the two chains run in parallel, so their order may differ.
    let sorted = |text: &str| {
        let mut l: Vec<String> = text.lines().map(str::to_string).collect();
        l[1..].sort();
        l
    };
    assert_eq!(
        sorted(&std::fs::read_to_string(&failures).unwrap()),
        sorted(&recorded)
    );
    std::fs::write(&failures, format!("{recorded}1,0.02,0.9")).unwrap();
    let ok = |p: &SweepPoint, _w: Option<()>| -> Result<(Vec<f64>, ()), String> {
        Ok((vec![p.reduced_volume, 0.0], ()))
    };
    // Without retry, the torn record is ignored on reading.
    assert_eq!(
        run(&pts, &file, &options(), ok, |_| {}).unwrap().counts(),
        (0, 4, 2)
    );
    // With retry, the points now succeed and the record is gone.
    assert_eq!(
        run(&pts, &file, &retry, ok, |_| {}).unwrap().counts(),
        (2, 4, 0)
    );
    assert!(!failures.exists());
    assert_eq!(data_lines(&file).len(), 6);
    let _ = std::fs::remove_dir_all(&dir);
}
