//! The command line and its inputs and outputs as a user meets them: `--version`, per-command `--help`, `--out=DIR`,
//! a scene on standard input, a reader that stops early, a full disk, scenes that leave out what they do not use,
//! inconsistent keys, liquidus files from spreadsheets, and output files that are not ours.

mod common;

use common::*;

use std::{
    io::Write,
    path::{Path, PathBuf},
    process::{Command, Output, Stdio},
};

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

/// A fresh folder per test.
fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `scene FILE --json` on `text` written to `dir/name`, from `dir`.
fn run_scene(dir: &Path, name: &str, text: &[u8]) -> Output {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    xtask()
        .current_dir(dir)
        .arg("scene")
        .arg(&file)
        .arg("--json")
        .output()
        .unwrap()
}

#[track_caller]
fn assert_bad(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(out.stdout.is_empty(), "no output on stdout");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
}

const PHASE_SCENE: &str = "[membrane]\ndppc_wt_percent = 50.0\n[phase]\ntemperatures_c = [34.0]\n";

#[test]
fn version_help_and_usage_errors() {
    let v = xtask().arg("--version").output().unwrap();
    assert_success(&v);
    assert_eq!(
        String::from_utf8_lossy(&v.stdout).trim(),
        format!("xtask {}", env!("CARGO_PKG_VERSION"))
    );
    let h = xtask().args(["scene", "--help"]).output().unwrap();
    assert_success(&h);
    let help = String::from_utf8_lossy(&h.stdout);
    for needle in ["--json", "--mesh-out", "standard input"] {
        assert!(help.contains(needle), "{needle}: {help}");
    }
    let top = xtask().arg("--help").output().unwrap();
    assert_success(&top);
    assert_ne!(top.stdout, h.stdout, "each command has its own help");
    let rh = xtask().args(["reproduce-figures", "-h"]).output().unwrap();
    assert!(String::from_utf8_lossy(&rh.stdout).contains("--retry-failed"));
    for args in [
        &["frobnicate"][..],
        &["scene"],
        &["scene", "a.toml", "--colour"],
        &["compare-minimizer", "--points", "huge"],
        &[],
    ] {
        let out = xtask().args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

/// `--out=DIR` and `--out DIR` are the same option.
#[test]
fn out_takes_both_spellings() {
    let dir = workdir("out");
    for (i, spelling) in ["--out=A", "--out"].iter().enumerate() {
        let mut c = xtask();
        c.current_dir(&dir)
            .args(["reproduce-figures", "--only", "fig1b", spelling]);
        if i == 1 {
            c.arg("B");
        }
        assert_success(&c.output().unwrap());
    }
    for sub in ["A", "B"] {
        assert!(dir.join(sub).join("REPORT.md").exists(), "{sub}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `scene -` reads the scene from standard input; its relative paths are relative to the current directory.
#[test]
fn scene_from_standard_input() {
    let dir = workdir("stdin");
    std::fs::write(
        dir.join("liq.csv"),
        "dppc_mole_fraction,t_liquidus_c\n0.1,18\n0.25,26\n0.4,32.5\n0.55,36.5\n0.7,38.5\n0.9,40.5\n",
    )
    .unwrap();
    let text = PHASE_SCENE.replace("[phase]", "liquidus_csv = \"liq.csv\"\n[phase]");
    let mut child = xtask()
        .current_dir(&dir)
        .args(["scene", "-", "--json"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        v["phase"]["points"][0]["solid_area_fraction"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A reader that stops early ends the program quietly; a full disk is an error with a message, never a panic.
#[test]
fn broken_pipe_is_quiet_and_a_full_disk_is_an_error() {
    let dir = workdir("pipe");
    let file = dir.join("phase.toml");
    std::fs::write(&file, PHASE_SCENE).unwrap();
    let mut child = xtask()
        .args(["scene"])
        .arg(&file)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader is gone before anything is written
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        matches!(out.status.code(), Some(0) | Some(141)),
        "{:?}: {err}",
        out.status
    );
    assert!(!err.contains("panicked"), "{err}");
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = xtask()
            .args(["scene"])
            .arg(&file)
            .arg("--json")
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("standard output") && err.contains("No space"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Sections are needed only by the stages that use them; a scene with no stage, or with keys no stage reads, is an
/// error naming them.
#[test]
fn scenes_need_only_what_they_use() {
    let dir = workdir("sections");
    assert_bad(
        &run_scene(
            &dir,
            "only-membrane.toml",
            b"[membrane]\ndppc_wt_percent = 50.0\n",
        ),
        &["asks for no computation", "[phase]", "[cooling]", "[sweep]"],
    );
    assert_bad(
        &run_scene(
            &dir,
            "phase-no-membrane.toml",
            b"[phase]\ntemperatures_c = [34.0]\n",
        ),
        &["`membrane`", "[phase] needs"],
    );
    assert_bad(
        &run_scene(
            &dir,
            "diameter.toml",
            b"[vesicle]\nreduced_volume = 0.9\ndiameter_um = -5.0\n[mesh]\nfacets = 500\n",
        ),
        &["vesicle.diameter_um", "-5", "tension stage"],
    );
    // A fluid minimisation with no [membrane]: runs.
    let out = run_scene(
        &dir,
        "fluid.toml",
        b"[vesicle]\nreduced_volume = 0.95\n[mesh]\nfacets = 500\n",
    );
    assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["vesicle"]["reduced_volume"].as_f64().unwrap() - 0.95).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Values in range alone that do not fit together, and cooling keys that contradict each other, are range errors
/// naming the keys (and the row of a table), before anything is computed.
#[test]
fn inconsistent_keys_are_errors_naming_them() {
    let dir = workdir("keys");
    assert_bad(
        &run_scene(
            &dir,
            "outline.toml",
            b"[vesicle]\nreduced_volume = 0.99\n[domain]\nalpha = 3.5\nsolid_area_fraction = 0.3\n",
        ),
        &[
            "domain.solid_area_fraction with domain.alpha",
            "0.3 with 3.5",
            "must be below about",
        ],
    );
    assert_bad(
        &run_scene(
            &dir,
            "sweep-outline.toml",
            b"[sweep]\nalphas = [1.0, 3.5]\nsolid_area_fractions = [0.3]\nreduced_volumes = [0.99]\nfacets = 800\noutput = \"s.csv\"\n",
        ),
        &["sweep.solid_area_fractions[0] with sweep.alphas[1]"],
    );
    assert!(!dir.join("s.csv").exists());
    let tension = "[membrane]\ndppc_wt_percent = 50.0\n[vesicle]\ndiameter_um = 30.0\n[cooling]\n";
    let cases: [(&str, &[&str]); 7] = [
        (
            "table = [[0.0, 40.0], [600.0, 35.0, 1.0]]\n",
            &["cooling.table[1]", "3 fields"],
        ),
        (
            "table = [[0.0, 40.0], [600.0, 35.0]]\nhold_minutes = 5.0\n",
            &[
                "cooling.hold_minutes",
                "cannot be combined with `cooling.table`",
            ],
        ),
        (
            "table = [[0.0, 40.0], [600.0, 35.0]]\ntail_minutes = 5.0\n",
            &["cooling.tail_minutes", "cooling.table"],
        ),
        (
            "hold_c = 30.0\nhold_minutes = 5.0\ntail_time_constant_minutes = 2.0\n",
            &["cooling.hold_minutes", "tail_time_constant_minutes"],
        ),
        (
            "table = [[0.0, 40.0], [600.0, 35.0], [300.0, 30.0]]\n",
            &["cooling.table[2].time_s", "300", "strictly increasing"],
        ),
        (
            "table = [[0.0, 40.0], [600.0, 350.0]]\n",
            &["cooling.table[1].temperature_c", "350", "[-20, 100]"],
        ),
        (
            "table = [[0.0, 30.0], [600.0, 40.0]]\n",
            &[
                "`cooling.table[1].temperature_c` = 40",
                "at most the previous row's 30",
            ],
        ),
    ];
    for (i, (body, needles)) in cases.iter().enumerate() {
        assert_bad(
            &run_scene(
                &dir,
                &format!("cool{i}.toml"),
                format!("{tension}{body}").as_bytes(),
            ),
            needles,
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A scene that is not UTF-8 is a schema error with its line; `--mesh-out` into a missing folder fails before
/// anything is computed and leaves no temporary file.
#[test]
fn unreadable_scene_and_missing_mesh_folder() {
    let dir = workdir("bytes");
    let mut bytes = b"[membrane]\ndppc_wt_percent = 5".to_vec();
    bytes.extend([0xff, 0xfe]);
    bytes.extend(b"\n[phase]\ntemperatures_c = [34.0]\n");
    assert_bad(
        &run_scene(&dir, "latin1.toml", &bytes),
        &["latin1.toml", "line 2, column 20", "not UTF-8"],
    );
    let file = dir.join("fluid.toml");
    std::fs::write(
        &file,
        "[vesicle]\nreduced_volume = 0.95\n[mesh]\nfacets = 500\n",
    )
    .unwrap();
    let out = xtask()
        .current_dir(&dir)
        .arg("scene")
        .arg(&file)
        .args(["--mesh-out", "missing/relaxed.vtu"])
        .output()
        .unwrap();
    assert_bad(&out, &["--mesh-out", "missing", "does not exist"]);
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("[vesicle"),
        "nothing computed"
    );
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains(".tmp-"), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Liquidus files: a spreadsheet's byte-order mark and quoted header are read (with a warning); every bad file exits
/// 2 naming `membrane.liquidus_csv`, the line and the problem.
#[test]
fn liquidus_files_from_users() {
    let dir = workdir("liquidus");
    let scene = "[membrane]\ndppc_wt_percent = 50.0\nliquidus_csv = \"liq.csv\"\n[phase]\ntemperatures_c = [34.0]\n";
    let rows = "0.1,18\n0.25,26\n0.4,32.5\n0.55,36.5\n0.7,38.5\n0.9,40.5\n";
    std::fs::write(
        dir.join("liq.csv"),
        format!("\u{feff}\"dppc_mole_fraction\",\"t_liquidus_c\"\n{rows}"),
    )
    .unwrap();
    let out = run_scene(&dir, "ok.toml", scene.as_bytes());
    let err = assert_success(&out);
    assert!(
        err.contains("warning") && err.contains("byte-order mark"),
        "{err}"
    );
    let head = "dppc_mole_fraction,t_liquidus_c\n";
    let cases: [(String, &str); 8] = [
        (
            format!("{head}0.1,18\n0.4,16\n0.7,38\n"),
            "line 3: t_liquidus_c must increase",
        ),
        (
            format!("{head}0.1,18\n0.1,20\n0.7,38\n"),
            "line 3: dppc_mole_fraction 0.1 appears twice",
        ),
        (format!("{head}0.1,18\n"), "1 data rows"),
        (
            format!("{head}0.1,18\n0.4,NaN\n0.7,38\n"),
            "line 3, column `t_liquidus_c`: NaN",
        ),
        (
            format!("{head}-0.1,18\n0.4,30\n0.7,38\n"),
            "line 2, column `dppc_mole_fraction`: -0.1",
        ),
        (
            format!("{head}0.1,18,3\n0.4,30\n0.7,38\n"),
            "line 2: 3 fields",
        ),
        (String::new(), "empty"),
        (
            format!("{head}0.1,18\n0.4,30\n0.4x,38\n"),
            "line 4, column `dppc_mole_fraction`",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        std::fs::write(dir.join("liq.csv"), text).unwrap();
        assert_bad(
            &run_scene(&dir, &format!("bad{i}.toml"), scene.as_bytes()),
            &["membrane.liquidus_csv", "liq.csv", needle],
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

const SWEEP: &str = "[sweep]\nalphas = [1.0]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99]\nfacets = 800\n";

/// An existing file that a sweep did not make is never touched: exit 2 before anything is computed or written, the
/// file the same byte for byte.
#[test]
fn sweep_output_that_is_not_ours_is_left_untouched() {
    let dir = workdir("foreign");
    let cases: [(&str, &[u8]); 2] = [
        ("precious.csv", b"my,important,data\n1,2,3\n4,5,6"),
        ("notes.txt", b"one line of notes"),
    ];
    for (name, bytes) in cases {
        std::fs::write(dir.join(name), bytes).unwrap();
        let out = run_scene(
            &dir,
            "s.toml",
            format!("{SWEEP}output = \"{name}\"\n").as_bytes(),
        );
        assert_bad(&out, &[name, "left untouched"]);
        assert_eq!(std::fs::read(dir.join(name)).unwrap(), bytes, "{name}");
        assert!(!dir.join(format!("{name}.failed.csv")).exists());
        assert!(!dir.join(format!("{name}.lock")).exists());
    }
    let scene = format!("{SWEEP}output = \"self.toml\"\n");
    let out = run_scene(&dir, "self.toml", scene.as_bytes());
    assert_bad(&out, &["self.toml", "left untouched"]);
    assert_eq!(
        std::fs::read_to_string(dir.join("self.toml")).unwrap(),
        scene
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// While another run holds the results file, a sweep stops with exit 2 naming that run's process and the lock.
#[test]
fn a_second_writer_is_refused_with_the_holder_named() {
    let dir = workdir("lock");
    let lock = morphology::sweep::OutputLock::acquire(&dir.join("s.csv")).unwrap();
    let out = run_scene(
        &dir,
        "s.toml",
        format!("{SWEEP}output = \"s.csv\"\n").as_bytes(),
    );
    assert_bad(
        &out,
        &[
            "another run is writing",
            &format!("process {}", std::process::id()),
            "s.csv.lock",
        ],
    );
    drop(lock);
    std::fs::remove_dir_all(&dir).unwrap();
}
