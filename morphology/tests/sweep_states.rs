//! The continuation states of `run_checkpointed`: written beside the results, so that a sweep killed with SIGKILL
//! and resumed continues every chain from the same states and ends with the same rows as an uninterrupted run; a
//! state whose row is missing finishes without a new step; a failed step restarts its chain cold.

mod common;

use std::{
    path::{Path, PathBuf},
    sync::atomic::{AtomicUsize, Ordering},
    time::Duration,
};

use morphology::sweep::{
    grid, run_checkpointed, states_dir, Checkpoint, Continuation, SweepOptions, SweepPoint,
};

const TEST_NAME: &str = "killed_and_resumed_chains_continue_from_the_written_states";

/// A chain state that depends on the whole history of its chain (so a resumed chain that did not start from the
/// written state would give other rows), and on whether it was warm-started.
#[derive(Debug, Clone, PartialEq)]
struct Chain {
    value: f64,
    warm: bool,
}

impl Checkpoint for Chain {
    fn to_values(&self) -> Vec<f64> {
        vec![self.value, f64::from(u8::from(self.warm))]
    }
    fn from_values(_: &SweepPoint, values: &[f64]) -> Option<Self> {
        match values {
            [value, w] if *w == 0.0 || *w == 1.0 => Some(Self {
                value: *value,
                warm: *w == 1.0,
            }),
            _ => None,
        }
    }
}

fn points() -> Vec<SweepPoint> {
    grid(&[1.0, 1.7, 3.5], &[0.02], &[0.98, 0.985, 0.99, 0.995], 500)
}

fn options() -> SweepOptions {
    SweepOptions {
        value_columns: vec!["value".into(), "warm".into()],
        settings: vec![("thickness_over_radius".into(), 1e-4)],
        shard: (0, 1),
        continuation: Continuation::Inflating,
        retry_failed: false,
    }
}

fn step(p: &SweepPoint, warm: Option<&Chain>) -> Chain {
    let kick = (p.reduced_volume * 1e3).sin() / 7.0 + p.alpha;
    match warm {
        None => Chain {
            value: kick,
            warm: false,
        },
        Some(w) => Chain {
            value: w.value * 1.1 + kick,
            warm: true,
        },
    }
}

fn finish(s: &Chain) -> Vec<f64> {
    vec![s.value, f64::from(u8::from(s.warm))]
}

fn sorted_rows(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rows: Vec<String> = text.lines().skip(1).map(str::to_string).collect();
    rows.sort();
    rows
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("morphology-states-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_plain(file: &Path, steps: &AtomicUsize) -> (usize, usize, usize) {
    run_checkpointed(
        &points(),
        file,
        &options(),
        |p, w: Option<&Chain>| -> Result<Chain, std::io::Error> {
            steps.fetch_add(1, Ordering::SeqCst);
            Ok(step(p, w))
        },
        |_, s| Ok(finish(s)),
        |_| {},
    )
    .unwrap()
    .counts()
}

#[test]
fn killed_and_resumed_chains_continue_from_the_written_states() {
    if let Ok(file) = std::env::var("MORPHOLOGY_STATES_CHILD") {
        // The child: steps and finishes slow enough to be killed in the middle.
        run_checkpointed(
            &points(),
            Path::new(&file),
            &options(),
            |p, w: Option<&Chain>| -> Result<Chain, std::io::Error> {
                std::thread::sleep(Duration::from_millis(30));
                Ok(step(p, w))
            },
            |_, s| {
                std::thread::sleep(Duration::from_millis(90));
                Ok(finish(s))
            },
            |_| {},
        )
        .unwrap();
        return;
    }
    let dir = temp_dir("kill");
    let file = dir.join("sweep.csv");
    common::kill_child_after_rows(TEST_NAME, "MORPHOLOGY_STATES_CHILD", &file, 4);
    let before = sorted_rows(&file).len();
    assert!(before < points().len(), "killed in the middle: {before}");
    let states = std::fs::read_dir(states_dir(&file)).unwrap().count();
    assert!(states >= before, "a state for every finished row");

    let steps = AtomicUsize::new(0);
    let (done, skipped, failed) = run_plain(&file, &steps);
    assert_eq!((done + skipped, failed), (points().len(), 0));
    assert_eq!(skipped, before);
    assert!(
        steps.load(Ordering::SeqCst) <= points().len() - states,
        "written states are not stepped again"
    );
    let fresh = dir.join("fresh.csv");
    run_plain(&fresh, &AtomicUsize::new(0));
    assert_eq!(
        sorted_rows(&file),
        sorted_rows(&fresh),
        "resumed = uninterrupted"
    );
    let warm = sorted_rows(&fresh)
        .iter()
        .filter(|r| r.ends_with(",1"))
        .count();
    assert_eq!(
        warm,
        points().len() - 3,
        "every point but the chains' first is warm"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A point whose state was written but whose row was not (killed between the two) finishes from its state
/// without a new step; a point after one whose state file is gone starts its step cold.
#[test]
fn a_state_without_its_row_finishes_without_a_new_step() {
    let dir = temp_dir("row");
    let file = dir.join("sweep.csv");
    run_plain(&file, &AtomicUsize::new(0));
    let full = sorted_rows(&file);
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let dropped = lines.pop().unwrap().to_string();
    std::fs::write(&file, lines.join("\n") + "\n").unwrap();
    let steps = AtomicUsize::new(0);
    assert_eq!(run_plain(&file, &steps), (1, points().len() - 1, 0));
    assert_eq!(
        steps.load(Ordering::SeqCst),
        0,
        "finished from the written state"
    );
    assert_eq!(sorted_rows(&file), full);
    assert!(std::fs::read_to_string(&file)
        .unwrap()
        .ends_with(&format!("{dropped}\n")));

    // Drop the state and row of every chain's third and fourth point: the third is stepped from the second's
    // written state (warm, the same row), the fourth from the third.
    let keep: Vec<String> = full
        .iter()
        .filter(|r| !(r.contains(",0.99,") || r.contains(",0.995,")))
        .cloned()
        .collect();
    let header = text.lines().next().unwrap();
    std::fs::write(&file, format!("{header}\n{}\n", keep.join("\n"))).unwrap();
    for e in std::fs::read_dir(states_dir(&file)).unwrap() {
        let path = e.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.contains("_v0.99_") || name.contains("_v0.995_") {
            std::fs::remove_file(path).unwrap();
        }
    }
    let steps = AtomicUsize::new(0);
    assert_eq!(run_plain(&file, &steps).0, 6);
    assert_eq!(steps.load(Ordering::SeqCst), 6);
    assert_eq!(sorted_rows(&file), full);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A step that fails is recorded and the chain goes on cold, in the first run and when resumed.
#[test]
fn a_failed_step_restarts_its_chain_cold() {
    let dir = temp_dir("fail");
    let file = dir.join("sweep.csv");
    let go = |file: &Path| {
        run_checkpointed(
            &points(),
            file,
            &options(),
            |p, w: Option<&Chain>| {
                if p.alpha == 1.7 && p.reduced_volume == 0.985 {
                    return Err(std::io::Error::other("stuck"));
                }
                Ok(step(p, w))
            },
            |_, s| Ok(finish(s)),
            |_| {},
        )
        .unwrap()
        .counts()
    };
    assert_eq!(go(&file), (11, 0, 1));
    let rows = sorted_rows(&file);
    let after = rows
        .iter()
        .find(|r| r.starts_with("1.7,0.02,0.99,"))
        .unwrap();
    assert!(after.ends_with(",0"), "cold after the failure: {after}");
    assert!(dir.join("sweep.csv.failed.csv").exists());
    // Resumed with the 0.99 point's row and state gone: it is stepped cold again.
    let text = std::fs::read_to_string(&file).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("1.7,0.02,0.99,"))
        .collect();
    std::fs::write(&file, kept.join("\n") + "\n").unwrap();
    for e in std::fs::read_dir(states_dir(&file)).unwrap() {
        let path = e.unwrap().path();
        if path.to_string_lossy().contains("a1.7_phi0.02_v0.99_") {
            std::fs::remove_file(path).unwrap();
        }
    }
    assert_eq!(go(&file), (1, 10, 1));
    assert_eq!(sorted_rows(&file), rows);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Merging the shards' results also brings their states beside the merged file: every point's state is found
/// there and equals the one its shard wrote.
#[test]
fn merged_shards_keep_their_states() {
    let dir = temp_dir("merge");
    let mut files = Vec::new();
    for i in 0..2 {
        let f = dir.join(format!("shard-{i}.csv"));
        let opts = SweepOptions {
            shard: (i, 2),
            ..options()
        };
        run_checkpointed(
            &points(),
            &f,
            &opts,
            |p, w: Option<&Chain>| -> Result<Chain, std::io::Error> { Ok(step(p, w)) },
            |_, s| Ok(finish(s)),
            |_| {},
        )
        .unwrap();
        files.push(f);
    }
    let merged = dir.join("merged.csv");
    let refs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    assert_eq!(
        morphology::sweep::merge(&refs, &merged, &options()).unwrap(),
        points().len()
    );
    for p in points() {
        let from_merged = morphology::sweep::read_checkpoint::<Chain>(&merged, &options(), &p);
        let from_shard = files
            .iter()
            .find_map(|f| morphology::sweep::read_checkpoint::<Chain>(f, &options(), &p));
        assert!(from_merged.is_some() && from_merged == from_shard, "{p:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
