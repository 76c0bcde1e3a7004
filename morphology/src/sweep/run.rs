//! Running a sweep: the chains in parallel, each chain's continuation states in order, and every point's
//! finishing computation as its own parallel task ([`run_checkpointed`]); [`run`] for a solver of one closure.

use std::{
    collections::{BTreeMap, HashSet},
    path::{Path, PathBuf},
    sync::{Arc, Mutex},
    time::Instant,
};

use rayon::prelude::*;

use crate::error::{MorphologyError, Result};

use super::{
    check_options, check_results_file, failures_layout, failures_path, identity_cells, results,
    results::Layout, results_layout, states, Checkpoint, Continuation, OutputLock, PointFailure,
    PointOutcome, Progress, SweepOptions, SweepPoint, SweepReport,
};

/// Runs the sweep: every point of the shard not yet in `results` is minimised by `solve` and appended.
///
/// `solve(point, warm)` receives the state returned for the previous point of the same chain (or `None`) and
/// returns the values of `options.value_columns` and the state to pass on, or its typed error (kept in
/// [`PointFailure::Solver`]; its text goes to the failures file). Values must be finite: a non-finite
/// value turns the point into a failure, so that no NaN reaches the file. `observe` is called after every point.
/// The states are kept in memory only: a point after one that an earlier run finished starts with `None`
/// ([`run_checkpointed`] writes them to disk and resumes from them).
///
/// ```
/// use morphology::sweep::{grid, run, SweepOptions, Continuation};
/// let dir = std::env::temp_dir().join(format!("sweep-doc-{}", std::process::id()));
/// let file = dir.join("sweep.csv");
/// let points = grid(&[1.0, 1.4], &[0.02], &[0.98, 0.99], 100);
/// let opts = SweepOptions { value_columns: vec!["energy_over_8pi_b".into()],
///                           settings: vec![("thickness_over_radius".into(), 1e-4)], shard: (0, 1),
///                           continuation: Continuation::Inflating, retry_failed: false };
/// let solve = |p: &morphology::sweep::SweepPoint, _warm: Option<f64>|
///     -> Result<(Vec<f64>, f64), std::convert::Infallible> {
///     Ok((vec![1.0 / (1.0 - p.reduced_volume)], p.reduced_volume))
/// };
/// let first = run(&points, &file, &opts, solve, |_| {}).unwrap();
/// assert_eq!(first.counts(), (4, 0, 0));
/// let again = run(&points, &file, &opts, solve, |_| {}).unwrap();
/// assert_eq!(again.counts(), (0, 4, 0)); // resumed: nothing to do
/// let thinner = SweepOptions { settings: vec![("thickness_over_radius".into(), 1e-5)], ..opts.clone() };
/// let changed = run(&points, &file, &thinner, solve, |_| {}).unwrap();
/// assert_eq!(changed.counts(), (4, 0, 0)); // another setting: computed again, not served stale
/// std::fs::remove_dir_all(dir).unwrap();
/// ```
pub fn run<S, E, F, O>(
    points: &[SweepPoint],
    results: &Path,
    options: &SweepOptions,
    solve: F,
    observe: O,
) -> Result<SweepReport<E>>
where
    S: Send + Sync + Clone,
    E: std::error::Error + Send + Sync + 'static,
    F: Fn(&SweepPoint, Option<S>) -> std::result::Result<(Vec<f64>, S), E> + Sync,
    O: Fn(Progress) + Sync,
{
    run_checkpointed(
        points,
        results,
        options,
        |p, warm: Option<&InMemory<(Vec<f64>, S)>>| {
            solve(p, warm.map(|w| w.0 .1.clone())).map(InMemory)
        },
        |_, state| Ok(state.0 .0.clone()),
        observe,
    )
}

/// A state that is not written to disk.
struct InMemory<T>(T);

impl<T> Checkpoint for InMemory<T> {
    const WRITTEN: bool = false;
    fn to_values(&self) -> Vec<f64> {
        Vec::new()
    }
    fn from_values(_: &SweepPoint, _: &[f64]) -> Option<Self> {
        None
    }
}

/// Runs the sweep in two stages per point, with the chains' states written to disk.
///
/// - `step(point, warm)` computes the point's continuation state from the state of the previous point of its
///   chain (`None` for the first point, or after a point whose step failed). The chains run in parallel, the
///   steps of one chain in order.
/// - As soon as a point's state exists it is written atomically to [`states_dir`](super::states_dir) (one `.npy`
///   file per point, [`Checkpoint`]), and `finish(point, state)` runs as its own parallel task (rayon), while the
///   chain goes on: the points of one chain finish in parallel, so the cores stay busy until the last point, not
///   the last chain.
/// - `finish` returns the values of `options.value_columns` (finite, or the point fails), appended as one row.
///
/// A resumed run continues every chain from the written states: a point whose state was written but whose
/// row was not (killed in flight) finishes from that state without a new step, and the point after a finished
/// one steps from the finished one's state. Because a state read back is the state that was written
/// ([`Checkpoint`]), a killed and resumed sweep computes every point from the same start as an uninterrupted
/// one. A step that fails is recorded (failures file) and the chain goes on from `None`.
///
/// ```
/// use morphology::sweep::{grid, run_checkpointed, states_dir, SweepOptions, Continuation, SweepPoint};
/// let dir = std::env::temp_dir().join(format!("sweep-ck-doc-{}", std::process::id()));
/// let file = dir.join("sweep.csv");
/// let points = grid(&[1.0], &[0.02], &[0.98, 0.99], 100);
/// let opts = SweepOptions { value_columns: vec!["steps".into()], settings: vec![], shard: (0, 1),
///                           continuation: Continuation::Inflating, retry_failed: false };
/// // The state counts the steps along the chain.
/// let step = |_: &SweepPoint, warm: Option<&f64>| -> Result<f64, std::io::Error> { Ok(warm.map_or(1.0, |w| w + 1.0)) };
/// let finish = |_: &SweepPoint, s: &f64| -> Result<Vec<f64>, std::io::Error> { Ok(vec![*s]) };
/// let r = run_checkpointed(&points, &file, &opts, step, finish, |_| {}).unwrap();
/// assert_eq!(r.counts(), (2, 0, 0));
/// assert_eq!(std::fs::read_dir(states_dir(&file)).unwrap().count(), 2);
/// // The rows are written as the points finish, in parallel: in any order.
/// assert!(std::fs::read_to_string(&file).unwrap().contains("0.99,100,2\n"));
/// std::fs::remove_dir_all(dir).unwrap();
/// ```
pub fn run_checkpointed<S, E, Step, Finish, O>(
    points: &[SweepPoint],
    results: &Path,
    options: &SweepOptions,
    step: Step,
    finish: Finish,
    observe: O,
) -> Result<SweepReport<E>>
where
    S: Checkpoint + Send + Sync,
    E: std::error::Error + Send + Sync + 'static,
    Step: Fn(&SweepPoint, Option<&S>) -> std::result::Result<S, E> + Sync,
    Finish: Fn(&SweepPoint, &S) -> std::result::Result<Vec<f64>, E> + Sync,
    O: Fn(Progress) + Sync,
{
    let (shard_i, shard_n) = options.shard;
    if shard_n == 0 || shard_i >= shard_n {
        return Err(MorphologyError::OutOfRange {
            field: "shard",
            value: format!("{shard_i}/{shard_n}"),
            valid: "i/n with n >= 1 and 0 <= i < n".into(),
        });
    }
    for p in points {
        check_point(p)?;
    }
    check_options(options)?;
    check_results_file(results, options)?;
    let _lock = OutputLock::acquire(results)?;
    let layout = results_layout(options);
    let (results_file, done) = results::open_results(results, &layout)?;
    let failures = failures_path(results);
    if options.retry_failed && failures.exists() {
        std::fs::remove_file(&failures).map_err(|e| MorphologyError::ResultsFile {
            path: failures.display().to_string(),
            message: format!("cannot remove to retry its points: {e}"),
        })?;
    }
    let failures_layout = failures_layout(options);
    let failed_before = results::read_failures(&failures, &failures_layout)?;
    let chains = shard_chains(points, options);
    let shared = Shared {
        points,
        options,
        results,
        write_states: S::WRITTEN,
        failures,
        failures_layout,
        done,
        failed_before,
        file: Mutex::new(results_file),
        failures_file: Mutex::new(None),
        outcomes: Mutex::new(Vec::new()),
        first_error: Mutex::new(None),
        finished: Mutex::new(0),
        to_run: 0,
        start: Instant::now(),
        observe: &observe,
    };
    let to_run = chains
        .iter()
        .flatten()
        .filter(|&&i| shared.to_compute(i))
        .count();
    let shared = Shared { to_run, ..shared };
    rayon::scope(|scope| {
        chains
            .par_iter()
            .for_each(|chain| shared.run_chain(chain, &step, &finish, scope));
    });
    if let Some(e) = lock(&shared.first_error).take() {
        return Err(e);
    }
    let mut by_index: BTreeMap<usize, PointOutcome<E>> =
        std::mem::take(&mut *lock(&shared.outcomes))
            .into_iter()
            .collect();
    let mut report = Vec::with_capacity(by_index.len());
    for (i, p) in points.iter().enumerate() {
        if let Some(o) = by_index.remove(&i) {
            report.push((*p, o));
        }
    }
    Ok(SweepReport { points: report })
}

/// The continuation state that a run with `options` wrote for `point` beside `results`, if there is one (and it
/// is a state of type `S`): the very state the point's finish and the next point's step started from.
///
/// ```
/// use morphology::sweep::{grid, read_checkpoint, run_checkpointed, SweepOptions, Continuation, SweepPoint};
/// let dir = std::env::temp_dir().join(format!("sweep-read-doc-{}", std::process::id()));
/// let file = dir.join("sweep.csv");
/// let points = grid(&[1.0], &[0.02], &[0.98, 0.99], 100);
/// let opts = SweepOptions { value_columns: vec!["v".into()], settings: vec![], shard: (0, 1),
///                           continuation: Continuation::Inflating, retry_failed: false };
/// let step = |p: &SweepPoint, _: Option<&f64>| -> Result<f64, std::io::Error> { Ok(p.reduced_volume * 2.0) };
/// run_checkpointed(&points, &file, &opts, step, |_, s| Ok(vec![*s]), |_| {}).unwrap();
/// assert_eq!(read_checkpoint::<f64>(&file, &opts, &points[1]), Some(1.98));
/// std::fs::remove_dir_all(dir).unwrap();
/// ```
pub fn read_checkpoint<S: Checkpoint>(
    results: &Path,
    options: &SweepOptions,
    point: &SweepPoint,
) -> Option<S> {
    S::from_values(
        point,
        &states::read_state(&state_file(results, options, point))?,
    )
}

/// The state file of `point` in the states folder of `results`.
fn state_file(results: &Path, options: &SweepOptions, point: &SweepPoint) -> PathBuf {
    states::state_path(
        &states::states_dir(results),
        point,
        &identity_cells(point, options).join(","),
    )
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// What the chains and the finishing tasks of one run share.
struct Shared<'a, E> {
    points: &'a [SweepPoint],
    options: &'a SweepOptions,
    results: &'a Path,
    /// Whether the state type is written to the states folder.
    write_states: bool,
    failures: PathBuf,
    failures_layout: Layout,
    done: HashSet<String>,
    failed_before: BTreeMap<String, String>,
    file: Mutex<std::fs::File>,
    failures_file: Mutex<Option<std::fs::File>>,
    outcomes: Mutex<Vec<(usize, PointOutcome<E>)>>,
    /// The first I/O error of any task; the chains stop at their next point.
    first_error: Mutex<Option<MorphologyError>>,
    finished: Mutex<usize>,
    to_run: usize,
    start: Instant,
    observe: &'a (dyn Fn(Progress) + Sync),
}

/// The state a chain's next step starts from.
enum Warm<S> {
    None,
    /// Computed in this run.
    Kept(Arc<S>),
    /// Of a point that an earlier run finished: read from its file when needed.
    OnDisk(usize),
}

impl<E: std::error::Error + Send + Sync + 'static> Shared<'_, E> {
    fn id(&self, i: usize) -> String {
        identity_cells(&self.points[i], self.options).join(",")
    }

    fn to_compute(&self, i: usize) -> bool {
        let k = self.id(i);
        !self.done.contains(&k) && !self.failed_before.contains_key(&k)
    }

    fn state_file(&self, i: usize) -> Option<PathBuf> {
        self.write_states
            .then(|| state_file(self.results, self.options, &self.points[i]))
    }

    fn load<S: Checkpoint>(&self, i: usize) -> Option<S> {
        self.write_states
            .then(|| read_checkpoint(self.results, self.options, &self.points[i]))?
    }

    fn fail(&self, e: MorphologyError) {
        lock(&self.first_error).get_or_insert(e);
    }

    fn stopped(&self) -> bool {
        lock(&self.first_error).is_some()
    }

    /// The steps of one chain in order, each point's finish spawned as its own task.
    fn run_chain<'s, S, Step, Finish>(
        &'s self,
        chain: &[usize],
        step: &Step,
        finish: &'s Finish,
        scope: &rayon::Scope<'s>,
    ) where
        S: Checkpoint + Send + Sync + 's,
        Step: Fn(&SweepPoint, Option<&S>) -> std::result::Result<S, E> + Sync,
        Finish: Fn(&SweepPoint, &S) -> std::result::Result<Vec<f64>, E> + Sync,
    {
        let mut warm: Warm<S> = Warm::None;
        for &i in chain {
            if self.stopped() {
                return;
            }
            let key = self.id(i);
            if self.done.contains(&key) {
                warm = Warm::OnDisk(i);
                self.push(i, PointOutcome::Skipped);
                continue;
            }
            if let Some(message) = self.failed_before.get(&key) {
                // A point whose finish failed has a state; one whose step failed has none.
                warm = Warm::OnDisk(i);
                self.push(
                    i,
                    PointOutcome::Failed(PointFailure::Recorded {
                        message: message.clone(),
                        failures_file: self.failures.clone(),
                    }),
                );
                continue;
            }
            let from: Option<Arc<S>> = match std::mem::replace(&mut warm, Warm::None) {
                Warm::None => None,
                Warm::Kept(s) => Some(s),
                Warm::OnDisk(k) => self.load(k).map(Arc::new),
            };
            let state = match self.load::<S>(i) {
                Some(s) => s,
                None => match step(&self.points[i], from.as_deref()) {
                    Ok(s) => {
                        if let Some(path) = self.state_file(i) {
                            if let Err(e) = states::write_state(&path, &s.to_values()) {
                                return self.fail(e);
                            }
                        }
                        s
                    }
                    Err(e) => {
                        self.conclude(i, PointOutcome::Failed(PointFailure::Solver(e)));
                        continue;
                    }
                },
            };
            let state = Arc::new(state);
            warm = Warm::Kept(state.clone());
            scope.spawn(move |_| {
                if !self.stopped() {
                    let outcome = self.finish_point(i, finish(&self.points[i], &state));
                    self.conclude(i, outcome);
                }
            });
        }
    }

    /// The outcome of a finish: its values checked and appended, or the failure.
    fn finish_point(&self, i: usize, values: std::result::Result<Vec<f64>, E>) -> PointOutcome<E> {
        let columns = &self.options.value_columns;
        match values {
            Ok(values) if values.len() != columns.len() => {
                PointOutcome::Failed(PointFailure::ValueCount {
                    returned: values.len(),
                    expected: columns.len(),
                })
            }
            Ok(values) => match values.iter().position(|v| !v.is_finite()) {
                Some(k) => PointOutcome::Failed(PointFailure::NonFinite {
                    column: columns[k].clone(),
                    value: values[k],
                }),
                None => {
                    let mut cells = identity_cells(&self.points[i], self.options);
                    cells.extend(values.iter().map(f64::to_string));
                    let mut f = lock(&self.file);
                    match results::append(&mut f, self.results, &cells) {
                        Ok(()) => PointOutcome::Done(values),
                        Err(e) => {
                            drop(f);
                            self.fail(e);
                            PointOutcome::Skipped
                        }
                    }
                }
            },
            Err(e) => PointOutcome::Failed(PointFailure::Solver(e)),
        }
    }

    /// Records a computed point's outcome (a failure in the failures file) and reports progress.
    fn conclude(&self, i: usize, outcome: PointOutcome<E>) {
        if self.stopped() {
            return;
        }
        if let PointOutcome::Failed(failure) = &outcome {
            let mut cells = identity_cells(&self.points[i], self.options);
            cells.push(failure.to_string().replace(['\n', '\r'], " "));
            if let Err(e) = self.record_failure(&cells) {
                return self.fail(e);
            }
        }
        self.push(i, outcome);
        let n = {
            let mut f = lock(&self.finished);
            *f += 1;
            *f
        };
        let elapsed_s = self.start.elapsed().as_secs_f64();
        (self.observe)(Progress {
            finished: n,
            to_run: self.to_run,
            elapsed_s,
            eta_s: Some(elapsed_s / n as f64 * self.to_run.saturating_sub(n) as f64),
        });
    }

    fn push(&self, i: usize, outcome: PointOutcome<E>) {
        lock(&self.outcomes).push((i, outcome));
    }

    /// Appends one failure record (opening the file on the first one), in one write flushed to disk.
    fn record_failure(&self, cells: &[String]) -> Result<()> {
        let mut guard = lock(&self.failures_file);
        let f = match guard.as_mut() {
            Some(f) => f,
            None => guard.insert(results::open_failures(
                &self.failures,
                &self.failures_layout,
            )?),
        };
        results::append(f, &self.failures, cells)
    }
}

/// The chains of this shard (indices into `points`), in a deterministic order (first appearance), each ordered
/// along v̄ in the direction of `options.continuation`.
fn shard_chains(points: &[SweepPoint], options: &SweepOptions) -> Vec<Vec<usize>> {
    let mut chains: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    let mut first_seen: Vec<(u64, u64, usize)> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let ck = p.chain_key();
        let idx = first_seen.iter().position(|k| *k == ck).unwrap_or_else(|| {
            first_seen.push(ck);
            first_seen.len() - 1
        });
        chains.entry(idx).or_default().push(i);
    }
    chains
        .into_iter()
        .filter(|(idx, _)| idx % options.shard.1 == options.shard.0)
        .map(|(_, mut members)| {
            members.sort_by(|&a, &b| {
                points[a]
                    .reduced_volume
                    .total_cmp(&points[b].reduced_volume)
            });
            if options.continuation == Continuation::Deflating {
                members.reverse();
            }
            members
        })
        .collect()
}

fn check_point(p: &SweepPoint) -> Result<()> {
    let bad = |field: &'static str, value: f64, valid: &str| MorphologyError::OutOfRange {
        field,
        value: value.to_string(),
        valid: valid.into(),
    };
    if !(p.alpha.is_finite() && (1.0..=3.5).contains(&p.alpha)) {
        return Err(bad(
            "alpha",
            p.alpha,
            "must be in [1, 3.5] (eq M1 with 0 <= a <= 1)",
        ));
    }
    if !(p.solid_area_fraction.is_finite()
        && p.solid_area_fraction >= 0.0
        && p.solid_area_fraction < 0.5)
    {
        return Err(bad(
            "solid_area_fraction",
            p.solid_area_fraction,
            "must be in [0, 0.5)",
        ));
    }
    if !(p.reduced_volume.is_finite() && p.reduced_volume > 0.0 && p.reduced_volume < 1.0) {
        return Err(bad("reduced_volume", p.reduced_volume, "must be in (0, 1)"));
    }
    Ok(())
}
