//! The `[sweep]`/`[selection]` scene stage through the binary: the example
//! scene runs and resumes, bad keys fail with exit code 2 and a message naming them, and a sweep killed with SIGKILL
//! in the middle and restarted ends with every point in the results file exactly once.

mod common;

use common::*;

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    time::{Duration, Instant},
};

/// A fresh working folder per test (the sweep's relative `output` lands there).
fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scene(dir: &Path, file: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_xtask"));
    c.current_dir(dir).arg("scene").arg(file).arg("--json");
    c
}

/// Data lines of a results file, keyed by their four key cells, with their multiplicity.
fn keys(csv: &Path) -> BTreeMap<String, usize> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut out = BTreeMap::new();
    for line in text.lines().skip(1) {
        let key: Vec<&str> = line.split(',').take(4).collect();
        *out.entry(key.join(",")).or_insert(0) += 1;
    }
    out
}

/// The README's selection example runs, writes one line per point with an error estimate, selects a shape at every
/// (φs, v̄), and a second run skips every point (resumable sweep).
#[test]
fn selection_sweep_example_runs_and_resumes() {
    let dir = workdir("example");
    let file = scenes_dir().join("selection-sweep.toml");
    let out = scene(&dir, &file).output().unwrap();
    assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let sweep = &v["sweep"];
    let n = sweep["points"].as_array().unwrap().len();
    assert_eq!(n, 2);
    assert_eq!(
        sweep["done"].as_u64().unwrap() + sweep["failed"].as_u64().unwrap(),
        2
    );
    for p in sweep["points"].as_array().unwrap() {
        if p["status"] == "done" {
            let e = p["energy_over_8pi_b"].as_f64().unwrap();
            let err = p["energy_error_estimate"].as_f64().unwrap();
            // Figure 3: a composite vesicle at v̄ = 0.99 costs about one fluid sphere's bending energy.
            assert!(e > 0.9 && e < 2.0, "{e}");
            assert!((0.0..0.2).contains(&err), "{err}");
        }
    }
    let sel = v["selection"].as_array().unwrap();
    assert_eq!(sel.len(), 1, "one (φs, v̄)");
    let alpha = sel[0]["preferred_alpha"].as_f64().unwrap();
    assert!(alpha == 1.0 || alpha == 1.4);
    assert!(sel[0]["distinguishable"].is_boolean());
    let csv = dir.join("selection-sweep.csv");
    let header = std::fs::read_to_string(&csv).unwrap();
    // The key, then every setting that changes a value (a rerun with another one computes again), then the values.
    assert!(
        header.starts_with(
            "alpha,solid_area_fraction,reduced_volume,facets,thickness_over_radius,poisson_ratio,young_modulus,\
             coarse_facets,protocol_version,protocol_fingerprint,energy_over_8pi_b,energy_error_estimate,"
        ),
        "{header}"
    );
    for row in header.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        let version = xtask::engine::SWEEP_PROTOCOL_VERSION.to_string();
        assert_eq!(
            cells[4..9],
            ["0.01", "0.4", "10000", "200", version.as_str()]
        );
    }
    let done = sweep["done"].as_u64().unwrap() as usize;
    assert_eq!(keys(&csv).len(), done);
    // Rerun: every finished point is skipped, nothing is appended.
    let again = scene(&dir, &file).output().unwrap();
    assert!(again.status.success());
    let w: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(w["sweep"]["skipped"].as_u64().unwrap() as usize, done);
    let total: u64 = ["done", "skipped", "failed"]
        .iter()
        .map(|k| w["sweep"][k].as_u64().unwrap())
        .sum();
    assert_eq!(total, 2);
    assert!(keys(&csv).values().all(|&c| c == 1));
    let _ = std::fs::remove_dir_all(dir);
}

const HEAD: &str = "[membrane]\ndppc_wt_percent = 50.0\n";

fn bad(name: &str, body: &str, needles: &[&str]) {
    let dir = workdir(name);
    let file = dir.join("bad.toml");
    std::fs::write(&file, format!("{HEAD}{body}")).unwrap();
    let out = scene(&dir, &file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(out.stdout.is_empty(), "no output on stdout");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
    // Nothing was computed, so no results file was created.
    assert!(!dir.join("s.csv").exists());
    let _ = std::fs::remove_dir_all(dir);
}

const GOOD: &str = "alphas = [1.0]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99]\nfacets = 800\noutput = \"s.csv\"\n";

/// Every `[sweep]`/`[selection]` key is checked: an unknown key, out-of-range values, v̄ ≥ 1, φs above the mesh's
/// range, a malformed shard, NaN, and `[selection]` without a sweep each give exit code 2 and name the key.
#[test]
fn bad_sweep_keys_fail_with_exit_2_and_name_the_key() {
    bad(
        "unknown",
        &format!("[sweep]\n{GOOD}alpha = 1.0\n"),
        &["unknown field `alpha`"],
    );
    bad(
        "vbar",
        "[sweep]\nalphas = [1.0]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99, 1.0]\nfacets = 800\noutput = \"s.csv\"\n",
        &["sweep.reduced_volumes[1]", "(0, 1)"],
    );
    bad(
        "phi",
        "[sweep]\nalphas = [1.0]\nsolid_area_fractions = [0.5]\nreduced_volumes = [0.99]\nfacets = 800\noutput = \"s.csv\"\n",
        &["sweep.solid_area_fractions[0]", "0.5"],
    );
    bad(
        "alpha-range",
        "[sweep]\nalphas = [1.0, 4.0]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99]\nfacets = 800\noutput = \"s.csv\"\n",
        &["sweep.alphas[1]", "[1, 3.5]"],
    );
    bad(
        "nan",
        "[sweep]\nalphas = [nan]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99]\nfacets = 800\noutput = \"s.csv\"\n",
        &["sweep.alphas[0]", "NaN"],
    );
    bad(
        "shard",
        &format!("[sweep]\n{GOOD}shard = \"2/2\"\n"),
        &["sweep.shard", "\"2/2\""],
    );
    bad(
        "coarse",
        &format!("[sweep]\n{GOOD}coarse_facets = 800\n"),
        &["sweep.coarse_facets", "800"],
    );
    bad(
        "type",
        "[sweep]\nalphas = 1.0\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99]\nfacets = 800\noutput = \"s.csv\"\n",
        &["alphas", "line 4"],
    );
    bad(
        "selection-alone",
        "[selection]\ndiameter_um = 30.0\n",
        &["`selection`", "[sweep]"],
    );
    bad(
        "selection-negative",
        &format!("[sweep]\n{GOOD}[selection]\ndiameter_um = -30.0\n"),
        &["selection.diameter_um", "-30"],
    );
}

/// A sweep killed with SIGKILL after its first point and restarted ends with every point exactly once (no torn or
/// duplicated line) and with the same values as an uninterrupted run, through the CLI as a user would do it (the
/// mechanism behind a killed and restarted `reproduce-figures --full`, whose figure CSVs are built from this file).
#[test]
fn sweep_killed_with_sigkill_resumes_every_point_exactly_once() {
    let dir = workdir("kill");
    let file = dir.join("kill.toml");
    std::fs::write(
        &file,
        format!(
            "{HEAD}[sweep]\nalphas = [1.0, 1.1]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.985, 0.99, 0.995]\n\
             facets = 800\ncoarse_facets = 200\nthickness_over_radius = 1e-2\noutput = \"kill.csv\"\n"
        ),
    )
    .unwrap();
    let csv = dir.join("kill.csv");
    let mut child = scene(&dir, &file)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut killed_with = None;
    while start.elapsed() < Duration::from_secs(600) {
        std::thread::sleep(Duration::from_millis(50));
        if csv.exists() {
            let n: usize = keys(&csv).values().sum();
            if n >= 1 {
                child.kill().unwrap(); // SIGKILL on Unix
                killed_with = Some(n);
                break;
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the sweep ended ({status}) before it could be killed");
        }
    }
    let _ = child.wait();
    let killed_with = killed_with.expect("a first point within 600 s");
    assert!(killed_with < 6, "killed in the middle, not at the end");
    let out = scene(&dir, &file).output().unwrap();
    assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let skipped = v["sweep"]["skipped"].as_u64().unwrap() as usize;
    let failed = v["sweep"]["failed"].as_u64().unwrap() as usize;
    assert!(
        skipped >= killed_with,
        "the points of the killed run are kept"
    );
    let k = keys(&csv);
    assert!(k.values().all(|&c| c == 1), "every point once: {k:?}");
    assert_eq!(k.len() + failed, 6, "{k:?}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.ends_with('\n'));
    // The interrupted-and-resumed results equal an uninterrupted run's byte for byte but the timings: each chain
    // continues from the coarse states the killed run wrote (`kill.csv.states/`), so every relaxation starts
    // from the same state as in one uninterrupted run.
    assert!(
        morphology::sweep::states_dir(&csv).is_dir(),
        "the continuation states are kept beside the results"
    );
    let fresh_dir = workdir("kill-fresh");
    let fresh_file = fresh_dir.join("kill.toml");
    std::fs::copy(&file, &fresh_file).unwrap();
    let out = scene(&fresh_dir, &fresh_file).output().unwrap();
    assert!(out.status.success());
    let rows = |path: &Path| -> (Vec<String>, BTreeMap<String, Vec<String>>) {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let body = lines
            .map(|l| {
                let cells: Vec<String> = l.split(',').map(String::from).collect();
                (cells[..4].join(","), cells)
            })
            .collect();
        (header, body)
    };
    let (header, resumed) = rows(&csv);
    let (header_fresh, fresh) = rows(&fresh_dir.join("kill.csv"));
    assert_eq!(header, header_fresh);
    assert_eq!(
        resumed.keys().collect::<Vec<_>>(),
        fresh.keys().collect::<Vec<_>>()
    );
    let mut warm = 0;
    for (key, a) in &resumed {
        let b = &fresh[key];
        for (col, (x, y)) in header.iter().zip(a.iter().zip(b)) {
            if col.contains("seconds") {
                continue;
            }
            assert_eq!(x, y, "{key} {col}: resumed vs uninterrupted");
            if col == "coarse_start" && x == "1" {
                warm += 1;
            }
        }
    }
    assert!(warm >= 2, "the chains' later points start warm: {warm}");
    let _ = std::fs::remove_dir_all(fresh_dir);
    let _ = std::fs::remove_dir_all(dir);
}

/// A rerun after changing any value-affecting setting computes the point again instead of reporting the old value,
/// and the old setting's row is still found when it is asked for again.
#[test]
fn a_changed_setting_is_recomputed_not_served_stale() {
    let dir = workdir("settings");
    let file = dir.join("s.toml");
    let base = [
        ("thickness_over_radius", "1e-2"),
        ("poisson_ratio", "0.4"),
        ("coarse_facets", "200"),
    ];
    let run = |settings: &[(&str, &str)]| -> serde_json::Value {
        let mut text =
            "[sweep]\nalphas = [1.0]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99]\n\
                        facets = 400\noutput = \"s.csv\"\n"
                .to_string();
        for (k, v) in settings {
            text.push_str(&format!("{k} = {v}\n"));
        }
        std::fs::write(&file, text).unwrap();
        let out = scene(&dir, &file).output().unwrap();
        assert_success(&out);
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let counts = |v: &serde_json::Value| {
        let s = &v["sweep"];
        (
            s["done"].as_u64().unwrap() + s["failed"].as_u64().unwrap(),
            s["skipped"].as_u64().unwrap(),
        )
    };
    assert_eq!(counts(&run(&base)), (1, 0));
    for (k, changed) in [(0, "2e-2"), (1, "0.3"), (2, "250")] {
        let mut s = base;
        s[k].1 = changed;
        assert_eq!(
            counts(&run(&s)),
            (1, 0),
            "{} = {changed}: computed again",
            s[k].0
        );
    }
    assert_eq!(
        counts(&run(&base)),
        (0, 1),
        "the original settings' row is still there"
    );
    let _ = std::fs::remove_dir_all(dir);
}
