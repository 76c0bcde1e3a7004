//! Sharded sweeps through the binary: `scene --shard i/n --sweep-output FILE` for each shard of a small sweep, run
//! at the same time as a cluster job array would, then `merge`, then the unsharded scene resumes from the merged file
//! without computing anything and gives the same results file and selection as one unsharded run. `merge` refuses
//! files that are not results files of a composite sweep, and a bad `--shard` is an error naming it (exit code 2).

mod common;

use common::*;

use std::{
    path::{Path, PathBuf},
    process::{Command, Output},
};

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-shards-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn xtask(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_xtask"));
    c.current_dir(dir).args(args);
    c
}

/// Three chains (α ∈ {1, 1.2, 1.4} at φs = 0.08) of two points each, on small meshes of a soft solid.
const SCENE: &str = "[sweep]\nalphas = [1.0, 1.2, 1.4]\nsolid_area_fractions = [0.08]\n\
                     reduced_volumes = [0.985, 0.99]\nfacets = 400\ncoarse_facets = 200\n\
                     thickness_over_radius = 1e-2\noutput = \"sweep.csv\"\n[selection]\n";

/// A results file with its timing columns blanked: header and rows, in file order.
fn without_times(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let timing: Vec<bool> = header.iter().map(|c| c.contains("seconds")).collect();
    assert_eq!(timing.iter().filter(|&&t| t).count(), 2, "{header:?}");
    let mut out = vec![header];
    for l in lines {
        let cells: Vec<String> = l
            .split(',')
            .zip(&timing)
            .map(|(c, &t)| if t { String::new() } else { c.to_string() })
            .collect();
        out.push(cells);
    }
    out
}

fn json(out: &Output) -> serde_json::Value {
    assert_success(out);
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn three_shards_merged_resume_to_the_results_of_one_run() {
    let dir = workdir("merge");
    std::fs::write(dir.join("s.toml"), SCENE).unwrap();
    // The shards at once, each into its own file, as the tasks of a job array.
    let shards: Vec<_> = (0..3)
        .map(|i| {
            let shard = format!("{i}/3");
            let file = format!("shard-{i}.csv");
            xtask(
                &dir,
                &[
                    "scene",
                    "s.toml",
                    "--json",
                    "--shard",
                    &shard,
                    "--sweep-output",
                    &file,
                ],
            )
            .env("RAYON_NUM_THREADS", "1")
            .output_async()
        })
        .collect();
    for (i, child) in shards.into_iter().enumerate() {
        let v = json(&child.wait_with_output().unwrap());
        let points = v["sweep"]["points"].as_array().unwrap();
        assert_eq!(points.len(), 2, "shard {i}: one chain of two points");
        assert_eq!(v["sweep"]["done"], 2, "shard {i}: {v}");
        assert!(points.iter().all(|p| p["alpha"] == [1.0, 1.2, 1.4][i]));
    }
    assert!(
        !dir.join("sweep.csv").exists(),
        "the shards leave `output` alone"
    );
    let merged = xtask(
        &dir,
        &[
            "merge",
            "--out",
            "sweep.csv",
            "shard-2.csv",
            "shard-0.csv",
            "shard-1.csv",
        ],
    )
    .output()
    .unwrap();
    let stderr = assert_success(&merged);
    assert!(stderr.contains("6 rows"), "{stderr}");
    let merged_text = std::fs::read(dir.join("sweep.csv")).unwrap();
    // The unsharded run finds every point and computes nothing.
    let resumed = json(
        &xtask(&dir, &["scene", "s.toml", "--json"])
            .output()
            .unwrap(),
    );
    assert_eq!(resumed["sweep"]["skipped"], 6, "{resumed}");
    assert_eq!(resumed["sweep"]["done"], 0);
    assert_eq!(std::fs::read(dir.join("sweep.csv")).unwrap(), merged_text);
    // One unsharded run from scratch (its rows in the order the points finished; the merged file's in key order).
    let fresh_dir = workdir("merge-fresh");
    std::fs::write(fresh_dir.join("s.toml"), SCENE).unwrap();
    let fresh = json(
        &xtask(&fresh_dir, &["scene", "s.toml", "--json"])
            .env("RAYON_NUM_THREADS", "1")
            .output()
            .unwrap(),
    );
    assert_eq!(fresh["sweep"]["done"], 6, "{fresh}");
    let mut one_run = without_times(&fresh_dir.join("sweep.csv"));
    one_run[1..].sort_by(|a, b| {
        let key =
            |r: &[String]| -> Vec<f64> { r[..4].iter().map(|c| c.parse().unwrap()).collect() };
        key(a).partial_cmp(&key(b)).unwrap()
    });
    assert_eq!(
        without_times(&dir.join("sweep.csv")),
        one_run,
        "the merged file equals one run's, byte for byte but the timings"
    );
    assert_eq!(resumed["selection"], fresh["selection"]);
    for (a, b) in resumed["sweep"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(fresh["sweep"]["points"].as_array().unwrap())
    {
        assert_eq!(a["energy_over_8pi_b"], b["energy_over_8pi_b"]);
        assert_eq!(a["energy_error_estimate"], b["energy_error_estimate"]);
    }
    // Merging again into the merged file (a shard rerun, nothing new) keeps it as it is.
    let again = xtask(&dir, &["merge", "--out", "sweep.csv", "shard-1.csv"])
        .output()
        .unwrap();
    assert_success(&again);
    assert_eq!(std::fs::read(dir.join("sweep.csv")).unwrap(), merged_text);
    let _ = std::fs::remove_dir_all(fresh_dir);
    let _ = std::fs::remove_dir_all(dir);
}

/// Spawning with captured output, for shards that run at the same time.
trait OutputAsync {
    fn output_async(&mut self) -> std::process::Child;
}

impl OutputAsync for Command {
    fn output_async(&mut self) -> std::process::Child {
        self.stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    }
}

/// The header of a composite sweep's results file (the key, the settings, the values), taken from the committed
/// quick-profile fixture.
fn header() -> String {
    let fixture = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/quick_fig3_sweep.csv");
    let text = std::fs::read_to_string(fixture).unwrap();
    text.lines().next().unwrap().to_string()
}

/// A results file with `rows` data lines copied from the fixture (the fixture's first rows, `energy` replacing
/// the first value of the last one when given).
fn results_file(path: &Path, rows: usize, energy: Option<&str>) {
    let fixture = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/quick_fig3_sweep.csv");
    let text = std::fs::read_to_string(fixture).unwrap();
    let mut lines: Vec<String> = text.lines().take(rows + 1).map(String::from).collect();
    if let (Some(e), Some(last)) = (energy, lines.last_mut()) {
        let mut cells: Vec<&str> = last.split(',').collect();
        cells[10] = e;
        *last = cells.join(",");
    }
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

fn refused(dir: &Path, args: &[&str], code: i32, needles: &[&str]) {
    let out = xtask(dir, args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks `{n}`: {err}");
    }
}

#[test]
fn merge_refuses_foreign_and_conflicting_files_and_writes_nothing() {
    let dir = workdir("refuse");
    assert!(header().starts_with("alpha,solid_area_fraction,reduced_volume,facets,"));
    results_file(&dir.join("a.csv"), 2, None);
    results_file(&dir.join("b.csv"), 4, None);
    // Other columns (a sweep without a setting): refused, naming the file and both headers.
    let other = header().replace("coarse_facets,", "");
    std::fs::write(dir.join("other.csv"), format!("{other}\n")).unwrap();
    refused(
        &dir,
        &["merge", "--out", "m.csv", "a.csv", "other.csv"],
        2,
        &["other.csv", "not a results file", "coarse_facets"],
    );
    assert!(!dir.join("m.csv").exists());
    // An output that is not ours is left as it was.
    std::fs::write(dir.join("notes.txt"), "my notes\n").unwrap();
    refused(
        &dir,
        &["merge", "--out", "notes.txt", "a.csv"],
        2,
        &["notes.txt", "left untouched"],
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "my notes\n"
    );
    // A missing shard file.
    refused(
        &dir,
        &["merge", "--out", "m.csv", "a.csv", "missing.csv"],
        2,
        &["missing.csv", "does not exist"],
    );
    // One point with two values: refused, nothing written.
    results_file(&dir.join("c.csv"), 2, Some("9.5"));
    refused(
        &dir,
        &["merge", "--out", "m.csv", "a.csv", "c.csv"],
        2,
        &["different values"],
    );
    assert!(!dir.join("m.csv").exists());
    // A shard file that a sweep is still writing (here: this process holds its lock).
    let lock = morphology::sweep::OutputLock::acquire(&dir.join("b.csv")).unwrap();
    refused(
        &dir,
        &["merge", "--out", "m.csv", "a.csv", "b.csv"],
        2,
        &[
            "b.csv",
            "another run is writing",
            &std::process::id().to_string(),
        ],
    );
    drop(lock);
    assert!(!dir.join("m.csv").exists());
    // No shard file at all: clap's usage error.
    refused(&dir, &["merge", "--out", "m.csv"], 2, &["SHARD_FILES"]);
    // Overlapping shards with equal rows merge to each row once; the output's own rows are kept.
    let ok = xtask(&dir, &["merge", "--out", "m.csv", "a.csv", "b.csv"])
        .output()
        .unwrap();
    assert_success(&ok);
    let m = std::fs::read_to_string(dir.join("m.csv")).unwrap();
    assert_eq!(m.lines().count(), 5, "{m}");
    let ok = xtask(&dir, &["merge", "--out", "m.csv", "a.csv"])
        .output()
        .unwrap();
    assert_success(&ok);
    assert_eq!(std::fs::read_to_string(dir.join("m.csv")).unwrap(), m);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-") || n.ends_with(".lock"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(dir);
}

/// The failures files of the shards are merged beside the results, so the unsharded run reports a failed point
/// without running it again.
#[test]
fn merge_joins_the_shards_failures_files() {
    let dir = workdir("failures");
    results_file(&dir.join("a.csv"), 1, None);
    let key_and_settings: Vec<String> = header().split(',').take(10).map(String::from).collect();
    let fixture = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/quick_fig3_sweep.csv"),
    )
    .unwrap();
    let row: Vec<&str> = fixture
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .take(10)
        .collect();
    std::fs::write(
        dir.join("b.csv.failed.csv"),
        format!(
            "{},error\n{},\"did not converge, twice\"\n",
            key_and_settings.join(","),
            row.join(",")
        ),
    )
    .unwrap();
    std::fs::write(dir.join("b.csv"), format!("{}\n", header())).unwrap();
    let out = xtask(&dir, &["merge", "--out", "m.csv", "a.csv", "b.csv"])
        .output()
        .unwrap();
    let err = assert_success(&out);
    assert!(err.contains("1 failed points"), "{err}");
    let failed = std::fs::read_to_string(dir.join("m.csv.failed.csv")).unwrap();
    assert_eq!(
        failed,
        std::fs::read_to_string(dir.join("b.csv.failed.csv")).unwrap()
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_bad_shard_is_an_error_naming_the_option() {
    let dir = workdir("bad");
    std::fs::write(dir.join("s.toml"), SCENE).unwrap();
    for bad in ["3/3", "1/0", "a/3", "2", "-1/3"] {
        let arg = format!("--shard={bad}");
        for args in [
            vec!["scene", "s.toml", arg.as_str()],
            vec!["reproduce-figures", "--out", "figs", arg.as_str()],
        ] {
            refused(&dir, &args, 2, &["--shard", bad, "0 <= i < n"]);
        }
    }
    assert!(!dir.join("sweep.csv").exists());
    assert!(!dir.join("figs").exists());
    // A scene without a sweep, and a figure list without one.
    std::fs::write(
        dir.join("phase.toml"),
        "[membrane]\ndppc_wt_percent = 50.0\n[phase]\ntemperatures_c = [34.0]\n",
    )
    .unwrap();
    refused(
        &dir,
        &["scene", "phase.toml", "--shard", "0/2"],
        2,
        &["--shard", "[sweep]"],
    );
    refused(
        &dir,
        &[
            "reproduce-figures",
            "--out",
            "figs",
            "--only",
            "fig1b",
            "--shard",
            "0/2",
        ],
        2,
        &["--shard", "fig1b", "runs a sweep"],
    );
    assert!(!dir.join("figs").exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// `reproduce-figures --shard` runs only its chains of the Figure 3 sweep and draws nothing: shard 40/41 of the
/// quick grid's 6 chains is empty, so the run writes the results file's header and no figure.
#[test]
fn a_reproduce_shard_writes_the_sweep_file_and_no_figure() {
    let dir = workdir("reproduce");
    let out = xtask(
        &dir,
        &["reproduce-figures", "--out", "figs", "--shard", "40/41"],
    )
    .output()
    .unwrap();
    let err = assert_success(&out);
    assert!(err.contains("figures not drawn"), "{err}");
    assert!(err.contains("cargo xtask merge"), "{err}");
    let names: Vec<String> = std::fs::read_dir(dir.join("figs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["fig3_sweep.csv"]);
    assert_eq!(
        std::fs::read_to_string(dir.join("figs/fig3_sweep.csv")).unwrap(),
        format!("{}\n", header().split(',').collect::<Vec<_>>().join(","))
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The reproduce-figures end of the workflow: a finished quick sweep (the fixture written by a real run) split into
/// the files of shards 0/3, 1/3 and 2/3 (by chain, as `--shard` splits it), merged into `OUT/fig3_sweep.csv`, gives
/// the figure CSVs of the unsplit file byte for byte, and the drawing run computes no point.
#[test]
fn merged_quick_shards_draw_the_figures_of_one_run() {
    let dir = workdir("figures");
    let fixture = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/quick_fig3_sweep.csv");
    let text = std::fs::read_to_string(&fixture).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap();
    // Chains in grid order (α, then φs) of the quick profile.
    let chains: Vec<(&str, &str)> = ["1", "1.4", "2.1"]
        .iter()
        .flat_map(|a| ["0.02", "0.08"].map(|p| (*a, p)))
        .collect();
    let mut shards = vec![format!("{head}\n"); 3];
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        let chain = chains
            .iter()
            .position(|c| *c == (cells[0], cells[1]))
            .unwrap();
        shards[chain % 3].push_str(&format!("{l}\n"));
    }
    for (i, s) in shards.iter().enumerate() {
        assert_eq!(
            s.lines().count(),
            1 + 8,
            "shard {i}: two chains of four points"
        );
        std::fs::write(dir.join(format!("shard-{i}.csv")), s).unwrap();
    }
    std::fs::create_dir_all(dir.join("merged")).unwrap();
    let out = xtask(
        &dir,
        &[
            "merge",
            "--out",
            "merged/fig3_sweep.csv",
            "shard-0.csv",
            "shard-1.csv",
            "shard-2.csv",
        ],
    )
    .output()
    .unwrap();
    assert_success(&out);
    std::fs::create_dir_all(dir.join("one")).unwrap();
    std::fs::copy(&fixture, dir.join("one/fig3_sweep.csv")).unwrap();
    for out_dir in ["merged", "one"] {
        let out = xtask(
            &dir,
            &[
                "reproduce-figures",
                "--only",
                "fig4,figS4",
                "--out",
                out_dir,
            ],
        )
        .output()
        .unwrap();
        let stderr = assert_success(&out);
        assert!(!stderr.contains("ETA"), "no point was computed: {stderr}");
        let report = std::fs::read_to_string(dir.join(out_dir).join("REPORT.md")).unwrap();
        assert!(
            report.contains("0 points computed, 24 already in the file"),
            "{report}"
        );
    }
    for csv in [
        "fig4_total_energy.csv",
        "fig4_preferred_shape.csv",
        "figS4_state_diagram.csv",
    ] {
        let a = std::fs::read(dir.join("merged").join(csv)).unwrap();
        let b = std::fs::read(dir.join("one").join(csv)).unwrap();
        assert!(!a.is_empty());
        assert!(
            a == b,
            "{csv} differs between the merged shards and one run"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// The library's parser of the reproduce-figures options (`figures::Options::parse`) takes `--shard` under the
/// same rule as the command line.
#[test]
fn the_options_parser_takes_shard_under_the_same_rule() {
    let parse = |args: &[&str]| {
        let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
        xtask::figures::Options::parse(&args)
    };
    assert_eq!(parse(&["--shard", "1/3"]).unwrap().shard, Some((1, 3)));
    assert_eq!(parse(&["--full"]).unwrap().shard, None);
    assert_eq!(
        parse(&["--only", "fig4", "--shard", "0/2"]).unwrap().shard,
        Some((0, 2))
    );
    for bad in [
        &["--shard", "3/3"][..],
        &["--shard"],
        &["--only", "fig1b,fig5", "--shard", "0/2"],
    ] {
        let e = parse(bad).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{bad:?}");
        assert!(e.to_string().contains("`--shard`"), "{bad:?}: {e}");
    }
}

/// `--shard` overrides the scene's `sweep.shard` and `--sweep-output` its `sweep.output`: with one chain, the file's
/// shard 0/2 would compute it, the command line's 1/2 computes nothing and creates its own results file only.
#[test]
fn the_command_line_overrides_the_scenes_shard_and_output() {
    let dir = workdir("override");
    std::fs::write(
        dir.join("s.toml"),
        "[sweep]\nalphas = [1.0]\nsolid_area_fractions = [0.08]\nreduced_volumes = [0.99]\nfacets = 400\n\
         output = \"sweep.csv\"\nshard = \"0/2\"\n",
    )
    .unwrap();
    let v = json(
        &xtask(
            &dir,
            &[
                "scene",
                "s.toml",
                "--json",
                "--shard",
                "1/2",
                "--sweep-output",
                "mine.csv",
            ],
        )
        .output()
        .unwrap(),
    );
    assert_eq!(v["sweep"]["points"].as_array().unwrap().len(), 0, "{v}");
    assert_eq!(v["sweep"]["output"], "mine.csv");
    assert!(!dir.join("sweep.csv").exists());
    assert_eq!(
        std::fs::read_to_string(dir.join("mine.csv")).unwrap(),
        format!("{}\n", header())
    );
    let _ = std::fs::remove_dir_all(dir);
}
