//! Resumable, parallel sweeps of minimisations over (α, φs, v̄, facets).
//!
//! A sweep is a list of [`SweepPoint`]s grouped into *chains* of equal (α, φs, facets), each chain ordered along
//! v̄ so that every point can start from the previous one's relaxed state (continuation). Chains run in parallel
//! (rayon); the points of one chain run in order.
//!
//! Every finished point is appended to the results file as one CSV line, written with a single `write` and
//! flushed to disk before the next point starts, so a run that is killed loses at most the points in flight. A
//! rerun reads the file, repairs a torn last line (a line without its newline is dropped), and skips every point
//! already present. A point whose solver fails is recorded, with its message, in a second file next to the results
//! ([`failures_path`], written the same way) and is not run again unless [`SweepOptions::retry_failed`] is set.
//! `shard = (i, n)` keeps every n-th chain starting at i, so that n independent jobs (a cluster
//! job array) cover the sweep between them; [`merge`] joins their files.
//!
//! The sweep knows nothing about meshes or solvers: the caller passes a closure that minimises one point, given
//! the warm-start state of the previous point of its chain, and returns the extra columns and the state.

use std::{
    collections::{BTreeMap, HashSet},
    fs::OpenOptions,
    io::Write,
    path::{Path, PathBuf},
    sync::Mutex,
    time::Instant,
};

use rayon::prelude::*;

use crate::error::{MorphologyError, Result};

/// The key columns of every results file, in this order.
pub const KEY_COLUMNS: [&str; 4] = ["alpha", "solid_area_fraction", "reduced_volume", "facets"];

/// One point of a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    /// Diameter-to-core ratio α of the outline (eq M1).
    pub alpha: f64,
    /// Solid area fraction φs.
    pub solid_area_fraction: f64,
    /// Reduced volume v̄ = √(36π) V / A^{3/2}.
    pub reduced_volume: f64,
    /// Target facet count of the mesh.
    pub facets: usize,
}

impl SweepPoint {
    /// The key as it is written in the results file (shortest round-trip decimal forms).
    pub fn key(&self) -> String {
        format!(
            "{},{},{},{}",
            self.alpha, self.solid_area_fraction, self.reduced_volume, self.facets
        )
    }

    fn chain_key(&self) -> (u64, u64, usize) {
        (
            self.alpha.to_bits(),
            self.solid_area_fraction.to_bits(),
            self.facets,
        )
    }
}

/// The full grid α × φs × v̄ at one facet count.
pub fn grid(
    alphas: &[f64],
    solid_area_fractions: &[f64],
    reduced_volumes: &[f64],
    facets: usize,
) -> Vec<SweepPoint> {
    let mut out =
        Vec::with_capacity(alphas.len() * solid_area_fractions.len() * reduced_volumes.len());
    for &alpha in alphas {
        for &solid_area_fraction in solid_area_fractions {
            for &reduced_volume in reduced_volumes {
                out.push(SweepPoint {
                    alpha,
                    solid_area_fraction,
                    reduced_volume,
                    facets,
                });
            }
        }
    }
    out
}

/// Order of the points along v̄ within a chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Continuation {
    /// From the most deflated point toward v̄ = 1.
    #[default]
    Inflating,
    /// From the most inflated point downward.
    Deflating,
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Names of the columns the solver returns, after the key columns.
    pub value_columns: Vec<String>,
    /// `(i, n)`: run only chains whose index modulo n is i. `(0, 1)` runs everything.
    pub shard: (usize, usize),
    /// Order along v̄.
    pub continuation: Continuation,
    /// Run the points that an earlier run recorded as failed ([`failures_path`]) again. Without it they are
    /// reported as failed with their recorded message and not run: a deterministic failure costs its full
    /// solve time on every rerun otherwise (measured: 10 min for the three of the full Figure 3 sweep).
    pub retry_failed: bool,
}

/// What happened to one point.
#[derive(Debug, Clone, PartialEq)]
pub enum PointOutcome {
    /// Computed in this run; the values in column order.
    Done(Vec<f64>),
    /// Already in the results file.
    Skipped,
    /// The solver failed; its message.
    Failed(String),
}

/// Progress of a running sweep, passed to the observer after every point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Points finished in this run (done or failed).
    pub finished: usize,
    /// Points this run has to compute (not counting skipped ones).
    pub to_run: usize,
    /// Seconds since the run started.
    pub elapsed_s: f64,
    /// Estimated seconds left (elapsed / finished × remaining), `None` before the first point.
    pub eta_s: Option<f64>,
}

/// The result of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// Every point of this shard with its outcome, in input order.
    pub points: Vec<(SweepPoint, PointOutcome)>,
}

impl SweepReport {
    /// Count of (done, skipped, failed).
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for (_, o) in &self.points {
            match o {
                PointOutcome::Done(_) => c.0 += 1,
                PointOutcome::Skipped => c.1 += 1,
                PointOutcome::Failed(_) => c.2 += 1,
            }
        }
        c
    }
}

/// Reads the keys present in a results file, repairing a torn last line. Creates the file with its header if it
/// does not exist; checks the header if it does.
pub fn open_results(path: &Path, value_columns: &[String]) -> Result<HashSet<String>> {
    let header = header_line(value_columns);
    let err = |message: String| MorphologyError::ResultsFile {
        path: path.display().to_string(),
        message,
    };
    if !path.exists() {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| err(format!("cannot create the folder: {e}")))?;
        }
        let mut f = OpenOptions::new()
            .create_new(true)
            .write(true)
            .open(path)
            .map_err(|e| err(format!("cannot create: {e}")))?;
        f.write_all(header.as_bytes())
            .and_then(|_| f.sync_all())
            .map_err(|e| err(format!("cannot write the header: {e}")))?;
        return Ok(HashSet::new());
    }
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let keep = cut_torn_line(path, &text)?;
    if keep < text.len() {
        if keep == 0 {
            std::fs::remove_file(path).map_err(|e| err(format!("cannot repair: {e}")))?;
        }
        return open_results(path, value_columns);
    }
    let mut lines = text.lines();
    let found = lines.next().unwrap_or("");
    if format!("{found}\n") != header {
        return Err(err(format!(
            "the header `{found}` does not match this sweep's columns `{}`; use another output file",
            header.trim_end()
        )));
    }
    let ncols = KEY_COLUMNS.len() + value_columns.len();
    let mut keys = HashSet::new();
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != ncols {
            return Err(err(format!(
                "line {}: {} fields, expected {ncols}",
                i + 2,
                cells.len()
            )));
        }
        keys.insert(cells[..KEY_COLUMNS.len()].join(","));
    }
    Ok(keys)
}

/// The file where [`run`] records failed points: `NAME.failed.csv` next to `NAME.csv` (columns: the key columns
/// and `error`, the solver's message on one line).
///
/// ```
/// use std::path::Path;
/// let f = morphology::sweep::failures_path(Path::new("out/fig3_sweep.csv"));
/// assert_eq!(f, Path::new("out/fig3_sweep.failed.csv"));
/// ```
pub fn failures_path(results: &Path) -> PathBuf {
    let stem = results
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
    results.with_file_name(format!("{stem}.failed.csv"))
}

const FAILURES_HEADER: &str = "alpha,solid_area_fraction,reduced_volume,facets,error\n";

/// The failures recorded by earlier runs (key → message); none if the file does not exist. A torn last line
/// (an interrupted write) is ignored; it is overwritten by the next record.
fn read_failures(path: &Path) -> Result<BTreeMap<String, String>> {
    let err = |message: String| MorphologyError::ResultsFile {
        path: path.display().to_string(),
        message,
    };
    if !path.exists() {
        return Ok(BTreeMap::new());
    }
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let complete = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
    let mut lines = complete.lines();
    if let Some(found) = lines.next() {
        if format!("{found}\n") != FAILURES_HEADER {
            return Err(err(format!(
                "the header `{found}` is not `{}`",
                FAILURES_HEADER.trim_end()
            )));
        }
    }
    let mut out = BTreeMap::new();
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.splitn(KEY_COLUMNS.len() + 1, ',').collect();
        if cells.len() != KEY_COLUMNS.len() + 1 {
            return Err(err(format!(
                "line {}: expected the key and a message",
                i + 2
            )));
        }
        out.insert(
            cells[..KEY_COLUMNS.len()].join(","),
            cells[KEY_COLUMNS.len()].to_string(),
        );
    }
    Ok(out)
}

/// Opens the failures file for appending (created with its header; a torn last line cut off).
fn open_failures(path: &Path) -> Result<std::fs::File> {
    let err = |message: String| MorphologyError::ResultsFile {
        path: path.display().to_string(),
        message,
    };
    let text = if path.exists() {
        std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?
    } else {
        String::new()
    };
    let keep = cut_torn_line(path, &text)?;
    let mut f = OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|e| err(format!("cannot open for appending: {e}")))?;
    if keep == 0 {
        f.write_all(FAILURES_HEADER.as_bytes())
            .and_then(|_| f.sync_data())
            .map_err(|e| err(format!("cannot write the header: {e}")))?;
    }
    Ok(f)
}

/// Cuts a torn last line (an interrupted write: text after the last newline) off the file whose contents are
/// `text`, flushed to disk; returns the length kept (`text.len()` when nothing was torn).
fn cut_torn_line(path: &Path, text: &str) -> Result<usize> {
    let keep = text.rfind('\n').map_or(0, |i| i + 1);
    if keep < text.len() {
        OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|f| f.set_len(keep as u64).and_then(|_| f.sync_all()))
            .map_err(|e| MorphologyError::ResultsFile {
                path: path.display().to_string(),
                message: format!("cannot repair: {e}"),
            })?;
    }
    Ok(keep)
}

fn header_line(value_columns: &[String]) -> String {
    let mut cols: Vec<&str> = KEY_COLUMNS.to_vec();
    cols.extend(value_columns.iter().map(String::as_str));
    format!("{}\n", cols.join(","))
}

/// Runs the sweep: every point of the shard not yet in `results` is minimised by `solve` and appended.
///
/// `solve(point, warm)` receives the state returned for the previous point of the same chain (or `None`) and
/// returns the values of `options.value_columns` and the state to pass on. Values must be finite: a non-finite
/// value turns the point into a failure, so that no NaN reaches the file. `observe` is called after every point.
///
/// ```
/// use morphology::sweep::{grid, run, SweepOptions, Continuation};
/// let dir = std::env::temp_dir().join(format!("sweep-doc-{}", std::process::id()));
/// let file = dir.join("sweep.csv");
/// let points = grid(&[1.0, 1.4], &[0.02], &[0.98, 0.99], 100);
/// let opts = SweepOptions { value_columns: vec!["energy_over_8pi_b".into()], shard: (0, 1),
///                           continuation: Continuation::Inflating, retry_failed: false };
/// let solve = |p: &morphology::sweep::SweepPoint, _warm: Option<f64>| -> Result<(Vec<f64>, f64), String> {
///     Ok((vec![1.0 / (1.0 - p.reduced_volume)], p.reduced_volume))
/// };
/// let first = run(&points, &file, &opts, solve, |_| {}).unwrap();
/// assert_eq!(first.counts(), (4, 0, 0));
/// let again = run(&points, &file, &opts, solve, |_| {}).unwrap();
/// assert_eq!(again.counts(), (0, 4, 0)); // resumed: nothing to do
/// std::fs::remove_dir_all(dir).unwrap();
/// ```
pub fn run<S, F, O>(
    points: &[SweepPoint],
    results: &Path,
    options: &SweepOptions,
    solve: F,
    observe: O,
) -> Result<SweepReport>
where
    S: Send,
    F: Fn(&SweepPoint, Option<S>) -> std::result::Result<(Vec<f64>, S), String> + Sync,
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
    let done = open_results(results, &options.value_columns)?;
    let failures = failures_path(results);
    if options.retry_failed && failures.exists() {
        std::fs::remove_file(&failures).map_err(|e| MorphologyError::ResultsFile {
            path: failures.display().to_string(),
            message: format!("cannot remove to retry its points: {e}"),
        })?;
    }
    let failed_before = read_failures(&failures)?;
    let failures_file: Mutex<Option<std::fs::File>> = Mutex::new(None);
    // Chains in a deterministic order (first appearance), points along v̄.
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
    let chains: Vec<Vec<usize>> = chains
        .into_iter()
        .filter(|(idx, _)| idx % shard_n == shard_i)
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
        .collect();
    let to_run = chains
        .iter()
        .flatten()
        .filter(|&&i| {
            let k = points[i].key();
            !done.contains(&k) && !failed_before.contains_key(&k)
        })
        .count();
    let file = Mutex::new(OpenOptions::new().append(true).open(results).map_err(|e| {
        MorphologyError::ResultsFile {
            path: results.display().to_string(),
            message: format!("cannot open for appending: {e}"),
        }
    })?);
    let finished = Mutex::new(0usize);
    let start = Instant::now();
    let outcomes: Vec<Vec<(usize, PointOutcome)>> = chains
        .par_iter()
        .map(|chain| -> Result<Vec<(usize, PointOutcome)>> {
            let mut warm: Option<S> = None;
            let mut out = Vec::with_capacity(chain.len());
            for &i in chain {
                let p = &points[i];
                if done.contains(&p.key()) {
                    warm = None;
                    out.push((i, PointOutcome::Skipped));
                    continue;
                }
                if let Some(message) = failed_before.get(&p.key()) {
                    warm = None;
                    out.push((
                        i,
                        PointOutcome::Failed(format!(
                            "{message} (recorded by an earlier run in {}; retry_failed runs it again)",
                            failures.display()
                        )),
                    ));
                    continue;
                }
                let outcome = match solve(p, warm.take()) {
                    Ok((values, state)) => {
                        if values.len() != options.value_columns.len() {
                            PointOutcome::Failed(format!(
                                "the solver returned {} values for {} columns",
                                values.len(),
                                options.value_columns.len()
                            ))
                        } else if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                            PointOutcome::Failed(format!(
                                "non-finite value {} for column `{}`",
                                values[k], options.value_columns[k]
                            ))
                        } else {
                            let mut line = p.key();
                            for v in &values {
                                line.push(',');
                                line.push_str(&format!("{v}"));
                            }
                            line.push('\n');
                            append_line(&file, results, &line)?;
                            warm = Some(state);
                            PointOutcome::Done(values)
                        }
                    }
                    Err(message) => PointOutcome::Failed(message),
                };
                if let PointOutcome::Failed(message) = &outcome {
                    record_failure(&failures_file, &failures, &p.key(), message)?;
                }
                out.push((i, outcome));
                let n = {
                    let mut f = finished.lock().unwrap_or_else(|e| e.into_inner());
                    *f += 1;
                    *f
                };
                let elapsed_s = start.elapsed().as_secs_f64();
                observe(Progress {
                    finished: n,
                    to_run,
                    elapsed_s,
                    eta_s: Some(elapsed_s / n as f64 * (to_run - n) as f64),
                });
            }
            Ok(out)
        })
        .collect::<Result<_>>()?;
    let mut by_index: BTreeMap<usize, PointOutcome> = outcomes.into_iter().flatten().collect();
    let mut report = Vec::with_capacity(by_index.len());
    for (i, p) in points.iter().enumerate() {
        if let Some(o) = by_index.remove(&i) {
            report.push((*p, o));
        }
    }
    Ok(SweepReport { points: report })
}

/// Appends one failure record (opening the file on the first one), in one write flushed to disk.
fn record_failure(
    file: &Mutex<Option<std::fs::File>>,
    path: &Path,
    key: &str,
    message: &str,
) -> Result<()> {
    let mut guard = file.lock().unwrap_or_else(|e| e.into_inner());
    let f = match guard.as_mut() {
        Some(f) => f,
        None => guard.insert(open_failures(path)?),
    };
    let one_line: String = message
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect();
    f.write_all(format!("{key},{one_line}\n").as_bytes())
        .and_then(|_| f.sync_data())
        .map_err(|e| MorphologyError::ResultsFile {
            path: path.display().to_string(),
            message: format!("cannot record a failure: {e}"),
        })
}

fn append_line(file: &Mutex<std::fs::File>, path: &Path, line: &str) -> Result<()> {
    let mut f = file.lock().unwrap_or_else(|e| e.into_inner());
    f.write_all(line.as_bytes())
        .and_then(|_| f.sync_data())
        .map_err(|e| MorphologyError::ResultsFile {
            path: path.display().to_string(),
            message: format!("cannot append a result: {e}"),
        })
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

/// Joins the results files of several shards into one, sorted by key, each point once. Two files that disagree
/// on a point's values are an error; identical duplicates are kept once. Written atomically.
pub fn merge(inputs: &[&Path], output: &Path) -> Result<usize> {
    let mut header: Option<String> = None;
    let mut rows: BTreeMap<Vec<u64>, String> = BTreeMap::new();
    for path in inputs {
        let err = |message: String| MorphologyError::ResultsFile {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let mut lines: Vec<&str> = text.lines().collect();
        if !text.ends_with('\n') {
            // A torn last line from an interrupted run is not a result.
            lines.pop();
        }
        let h = lines.first().copied().unwrap_or("").to_string();
        match &header {
            None => header = Some(h),
            Some(h0) if *h0 != h => return Err(err(format!("header `{h}` differs from `{h0}`"))),
            _ => {}
        }
        for (i, line) in lines.iter().skip(1).enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() < KEY_COLUMNS.len() {
                return Err(err(format!("line {}: too few fields", i + 2)));
            }
            let mut sort_key = Vec::with_capacity(4);
            for c in &cells[..KEY_COLUMNS.len()] {
                let v: f64 = c
                    .parse()
                    .map_err(|_| err(format!("line {}: `{c}` is not a number", i + 2)))?;
                // Order-preserving bit pattern for non-negative floats.
                sort_key.push(v.to_bits());
            }
            if let Some(prev) = rows.insert(sort_key, line.to_string()) {
                if prev != *line {
                    return Err(err(format!(
                        "line {}: point {} has different values in another file",
                        i + 2,
                        cells[..4].join(",")
                    )));
                }
            }
        }
    }
    let header = header.ok_or_else(|| MorphologyError::ResultsFile {
        path: output.display().to_string(),
        message: "no input files".into(),
    })?;
    let mut text = format!("{header}\n");
    for line in rows.values() {
        text.push_str(line);
        text.push('\n');
    }
    let tmp = output.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::write(&tmp, &text)
        .and_then(|_| std::fs::rename(&tmp, output))
        .map_err(|e| MorphologyError::ResultsFile {
            path: output.display().to_string(),
            message: format!("cannot write: {e}"),
        })?;
    Ok(rows.len())
}
