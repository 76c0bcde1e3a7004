//! A sweep killed with SIGKILL in the middle and restarted finishes with every point present exactly once; the
//! results and failures files, their locks, shards and settings columns.

mod common;

use std::{
    collections::HashMap,
    path::{Path, PathBuf},
    process::Command,
    time::Duration,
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
        settings: vec![
            ("thickness_over_radius".into(), 1e-4),
            ("poisson_ratio".into(), 0.4),
        ],
        shard: (0, 1),
        continuation: Continuation::Inflating,
        retry_failed: false,
    }
}

/// A stand-in solver: a smooth function of the point, and whether it was warm-started.
fn solve(
    delay: Duration,
) -> impl Fn(&SweepPoint, Option<f64>) -> Result<(Vec<f64>, f64), std::io::Error> + Sync {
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
    common::kill_child_after_rows(TEST_NAME, "MORPHOLOGY_SWEEP_CHILD", &file, 6);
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
    assert_eq!(merge(&refs, &merged, &options()).unwrap(), pts.len());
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
    let mut lines = data_lines(&file);
    // Solved along increasing v̄ (the rows are written as the points finish); only the first point of the chain
    // is cold.
    lines.sort_by(|a, b| a.split(',').nth(2).cmp(&b.split(',').nth(2)));
    let v: Vec<f64> = lines
        .iter()
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(v, vec![0.98, 0.99, 0.995]);
    let warm: Vec<&str> = lines.iter().map(|l| l.split(',').nth(7).unwrap()).collect();
    assert_eq!(warm, vec!["0", "1", "1"]);
    assert_eq!(report.counts(), (3, 0, 0));

    let nan_file = dir.join("nan.csv");
    let bad = |_: &SweepPoint, _: Option<f64>| -> Result<(Vec<f64>, f64), std::io::Error> {
        Ok((vec![f64::NAN, 0.0], 0.0))
    };
    let r = run(&pts, &nan_file, &options(), bad, |_| {}).unwrap();
    assert_eq!(r.counts(), (0, 0, 3));
    assert!(r.points.iter().all(|(_, o)| matches!(
        o,
        morphology::sweep::PointOutcome::Failed(morphology::sweep::PointFailure::NonFinite { column, .. })
            if column == "energy_over_8pi_b"
    )));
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
    let e = run(&points(), &file, &options(), solve(Duration::ZERO), |_| {}).unwrap_err();
    assert!(e.is_refusal(), "{e}");
    assert!(e.to_string().contains("is not a results file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A file we did not make is never changed: not a byte is cut (no "torn line" repair), nothing is appended, no
/// failures file is made, and the error says so.
#[test]
fn foreign_files_are_left_untouched_byte_for_byte() {
    let dir = temp_dir("foreign");
    let cases: [(&str, &[u8]); 5] = [
        ("precious.csv", b"my,important,data\n1,2,3\n4,5,6"),
        ("notes.txt", b"a one-line note"),
        ("empty.csv", b""),
        (
            "scene.toml",
            b"[sweep]\nalphas = [1.0]\noutput = \"scene.toml\"",
        ),
        ("binary.csv", &[0xff, 0xfe, 0x00, 0x41]),
    ];
    for (name, bytes) in cases {
        let file = dir.join(name);
        std::fs::write(&file, bytes).unwrap();
        let e = run(&points(), &file, &options(), solve(Duration::ZERO), |_| {}).unwrap_err();
        assert!(e.is_refusal(), "{name}: {e}");
        assert!(e.to_string().contains("left untouched"), "{name}: {e}");
        assert_eq!(std::fs::read(&file).unwrap(), bytes, "{name} unchanged");
        assert!(!morphology::sweep::failures_path(&file).exists());
        assert!(!dir.join(format!("{name}.lock")).exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A rerun with a changed value-affecting setting computes every point again (the old rows stay, unused), and
/// `read_results` returns only the rows of the settings asked for.
#[test]
fn a_changed_setting_is_recomputed_never_served_stale() {
    let dir = temp_dir("settings");
    let file = dir.join("sweep.csv");
    let pts = grid(&[1.0], &[0.02], &[0.98, 0.99], 100);
    let scaled = |factor: f64| {
        move |p: &SweepPoint, _w: Option<()>| -> Result<(Vec<f64>, ()), std::io::Error> {
            Ok((vec![factor * p.reduced_volume, 0.0], ()))
        }
    };
    assert_eq!(
        run(&pts, &file, &options(), scaled(1.0), |_| {})
            .unwrap()
            .counts(),
        (2, 0, 0)
    );
    for (k, name) in ["thickness_over_radius", "poisson_ratio"]
        .iter()
        .enumerate()
    {
        let mut changed = options();
        changed.settings[k].1 *= 0.5;
        let r = run(&pts, &file, &changed, scaled(2.0), |_| {}).unwrap();
        assert_eq!(r.counts(), (2, 0, 0), "{name} changed: computed again");
        let rows = morphology::sweep::read_results(&file, &changed).unwrap();
        assert_eq!(rows.len(), 2);
        assert!(rows.iter().all(|(p, v)| v[0] == 2.0 * p.reduced_volume));
    }
    let original = morphology::sweep::read_results(&file, &options()).unwrap();
    assert!(original.iter().all(|(p, v)| v[0] == p.reduced_volume));
    // Same settings again: nothing to do.
    assert_eq!(
        run(&pts, &file, &options(), scaled(3.0), |_| {})
            .unwrap()
            .counts(),
        (0, 2, 0)
    );
    // A setting the file does not have (another set of columns) is refused, not mixed in.
    let mut more = options();
    more.settings.push(("coarse_facets".into(), 200.0));
    let e = run(&pts, &file, &more, scaled(1.0), |_| {}).unwrap_err();
    assert!(e.is_refusal(), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Two runs on one results file at the same time: the second stops with a message naming the first one's process
/// and the lock file, and every point is in the file exactly once.
#[test]
fn a_second_writer_is_refused_while_the_first_runs() {
    let dir = temp_dir("lock");
    let file = dir.join("shared.csv");
    let pts = points();
    let started = std::sync::atomic::AtomicBool::new(false);
    let second = std::thread::scope(|s| {
        let first = s.spawn(|| {
            let slow = |p: &SweepPoint, w: Option<f64>| {
                started.store(true, std::sync::atomic::Ordering::SeqCst);
                solve(Duration::from_millis(20))(p, w)
            };
            run(&pts, &file, &options(), slow, |_| {}).unwrap()
        });
        while !started.load(std::sync::atomic::Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(2));
        }
        let second = run(&pts, &file, &options(), solve(Duration::ZERO), |_| {});
        assert_eq!(first.join().unwrap().counts(), (pts.len(), 0, 0));
        second
    });
    let e = second.unwrap_err();
    assert!(e.is_refusal(), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains(&format!("process {}", std::process::id())),
        "{msg}"
    );
    assert!(msg.contains("shared.csv.lock"), "{msg}");
    let lines = data_lines(&file);
    let unique: std::collections::HashSet<&String> = lines.iter().collect();
    assert_eq!(lines.len(), pts.len());
    assert_eq!(unique.len(), pts.len());
    assert!(
        !dir.join("shared.csv.lock").exists(),
        "lock removed at the end"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `shared.csv` and `shared.txt` keep their own failures files.
#[test]
fn failures_files_are_named_after_the_full_output_name() {
    let dir = temp_dir("names");
    let fail = |_: &SweepPoint, _: Option<f64>| -> Result<(Vec<f64>, f64), std::io::Error> {
        Err(std::io::Error::other("no"))
    };
    let pts = grid(&[1.0], &[0.02], &[0.98], 100);
    run(&pts, &dir.join("shared.csv"), &options(), fail, |_| {}).unwrap();
    let ok = run(
        &pts,
        &dir.join("shared.txt"),
        &options(),
        solve(Duration::ZERO),
        |_| {},
    )
    .unwrap();
    assert_eq!(
        ok.counts(),
        (1, 0, 0),
        "not skipped for the other file's failure"
    );
    assert!(dir.join("shared.csv.failed.csv").exists());
    assert!(!dir.join("shared.txt.failed.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn failed_points_are_recorded_and_not_rerun_unless_asked() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let dir = temp_dir("failures");
    let file = dir.join("sweep.csv");
    let failures = morphology::sweep::failures_path(&file);
    assert_eq!(failures, dir.join("sweep.csv.failed.csv"));
    let pts = grid(&[1.0, 1.4], &[0.02], &[0.98, 0.99, 0.995], 100);
    let calls = AtomicUsize::new(0);
    // Deterministic failure at v̄ = 0.995, with a message over two lines and commas.
    let solver = |p: &SweepPoint, _warm: Option<()>| -> Result<(Vec<f64>, ()), std::io::Error> {
        calls.fetch_add(1, Ordering::SeqCst);
        if p.reduced_volume == 0.995 {
            Err(std::io::Error::other(
                "continuation stuck, at v̄ = 0.99\nsecond line",
            ))
        } else {
            Ok((vec![1.0 / (1.0 - p.reduced_volume), 0.0], ()))
        }
    };
    let first = run(&pts, &file, &options(), solver, |_| {}).unwrap();
    assert_eq!(first.counts(), (4, 0, 2));
    assert_eq!(calls.load(Ordering::SeqCst), 6);
    // This run's failures keep the solver's typed error, its source chain intact.
    for (p, o) in &first.points {
        if let morphology::sweep::PointOutcome::Failed(f) = o {
            assert_eq!(p.reduced_volume, 0.995);
            let morphology::sweep::PointFailure::Solver(e) = f else {
                panic!("{f:?}")
            };
            assert_eq!(e.kind(), std::io::ErrorKind::Other);
            let source = std::error::Error::source(f).expect("the solver's error as source");
            assert_eq!(source.to_string(), e.to_string());
        }
    }
    let recorded = std::fs::read_to_string(&failures).unwrap();
    let lines: Vec<&str> = recorded.lines().collect();
    assert_eq!(
        lines[0],
        "alpha,solid_area_fraction,reduced_volume,facets,thickness_over_radius,poisson_ratio,error"
    );
    assert_eq!(lines.len(), 3, "{recorded}");
    // The message holds a comma: quoted, so that CSV readers see one field.
    assert!(
        lines[1].ends_with(",\"continuation stuck, at v̄ = 0.99 second line\""),
        "{recorded}"
    );
    // Python's csv module (what pandas follows) reads the same fields back, the message with its comma in one.
    if let Ok(out) = Command::new("python3")
        .args([
            "-c",
            "import csv, sys; rows = list(csv.reader(open(sys.argv[1], encoding='utf-8'))); \
             assert all(len(r) == 7 for r in rows), rows; print(rows[1][6])",
        ])
        .arg(&failures)
        .output()
    {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).trim(),
            "continuation stuck, at v̄ = 0.99 second line"
        );
    }
    // A rerun runs nothing: finished points are skipped, failed ones reported from the record.
    let again = run(&pts, &file, &options(), solver, |_| {}).unwrap();
    assert_eq!(again.counts(), (0, 4, 2));
    assert_eq!(calls.load(Ordering::SeqCst), 6);
    for (_, o) in &again.points {
        if let morphology::sweep::PointOutcome::Failed(f) = o {
            assert!(
                matches!(f, morphology::sweep::PointFailure::Recorded { .. }),
                "{f:?}"
            );
            let m = f.to_string();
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
    let ok = |p: &SweepPoint, _w: Option<()>| -> Result<(Vec<f64>, ()), std::io::Error> {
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
