//! Resumable, parallel sweeps of minimisations over (α, φs, v̄, facets).
//!
//! A sweep is a list of [`SweepPoint`]s grouped into *chains* of equal (α, φs, facets), each chain ordered along
//! v̄ so that every point can start from the previous one's relaxed state (continuation). Chains run in parallel
//! (rayon); the continuation steps of one chain run in order, and with [`run_checkpointed`] each point's finishing
//! computation is a parallel task of its own.
//!
//! Every finished point is appended to the results file as one CSV record (the `csv` crate: quoted where a field
//! needs it), written with a single `write` and flushed to disk before the next point starts, so a run that is
//! killed loses at most the points in flight. A row is identified by its key (α, φs, v̄, facets) *and* the sweep's
//! settings ([`SweepOptions::settings`]: every setting that changes a value, written as columns after the key), so a
//! rerun with a changed setting computes its points again instead of serving the old values; a rerun with the same
//! settings skips every point already present.
//!
//! The results file is ours or it is left alone: an existing file whose first line is not this sweep's header is
//! refused before anything is written ([`MorphologyError::ForeignFile`]); only in a file of ours is a torn last line
//! (an interrupted write) cut off. While a sweep runs it holds [`OutputLock`] (`NAME.lock`), so a second run on the
//! same file stops with a message naming the first one's process instead of computing every point twice.
//!
//! A point whose solver fails is recorded, with its message, in a second file ([`failures_path`], written the same
//! way) and is not run again unless [`SweepOptions::retry_failed`] is set. `shard = (i, n)` keeps every n-th chain
//! starting at i, so that n independent jobs (a cluster job array) cover the sweep between them; [`merge`] joins
//! their files.
//!
//! The sweep knows nothing about meshes or solvers. With [`run`] the caller passes one closure that minimises a
//! point, given the warm-start state of the previous point of its chain, and returns the extra columns and the
//! state, or its own typed error (kept as [`PointFailure::Solver`] in the report). With [`run_checkpointed`] a
//! point has two stages: a *step* along the chain (the continuation state, written to [`states_dir`] as a NumPy
//! file per point, so a resumed sweep continues from the same states) and a *finish* from that state, which runs
//! as its own parallel task: the points of one chain finish in parallel, and the cores stay busy to the end.

mod lock;
mod results;
mod run;
mod states;

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
};

use crate::error::{MorphologyError, Result};

pub use lock::OutputLock;
use results::Layout;
pub use run::{read_checkpoint, run, run_checkpointed};
pub use states::{fingerprint, states_dir, Checkpoint};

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
    /// Names of the columns the solver returns, after the key columns and the settings.
    pub value_columns: Vec<String>,
    /// Every setting that changes a value (name and value, e.g. `("thickness_over_radius", 1e-4)`): written as
    /// columns after the key columns and part of each row's identity, so a row computed with other settings is
    /// neither skipped nor returned by [`read_results`]. The names are part of the header.
    pub settings: Vec<(String, f64)>,
    /// `(i, n)`: run only chains whose index modulo n is i. `(0, 1)` runs everything.
    pub shard: (usize, usize),
    /// Order along v̄.
    pub continuation: Continuation,
    /// Run the points that an earlier run recorded as failed ([`failures_path`]) again. Without it they are
    /// reported as failed with their recorded message and not run: a deterministic failure costs its full
    /// solve time on every rerun otherwise (measured: 10 min for the three of the full Figure 3 sweep).
    pub retry_failed: bool,
}

/// What happened to one point; `E` is the error type of the solve closure ([`run`]).
#[derive(Debug, Clone, PartialEq)]
pub enum PointOutcome<E> {
    /// Computed in this run; the values in column order.
    Done(Vec<f64>),
    /// Already in the results file.
    Skipped,
    /// No row: the solver failed, returned unusable values, or failed in an earlier run.
    Failed(PointFailure<E>),
}

/// Why a point has no row. Its text (`Display`) is what the failures file records.
///
/// ```
/// use morphology::sweep::PointFailure;
/// let f: PointFailure<std::io::Error> = PointFailure::NonFinite { column: "energy".into(), value: f64::NAN };
/// assert_eq!(f.to_string(), "non-finite value NaN for column `energy`");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum PointFailure<E> {
    /// The solve closure's own error, kept as its typed value.
    Solver(E),
    /// The solver returned another number of values than there are value columns.
    ValueCount {
        /// Values returned.
        returned: usize,
        /// Value columns of the sweep.
        expected: usize,
    },
    /// A value is NaN or infinite (no such value reaches the results file).
    NonFinite {
        /// The column of the value.
        column: String,
        /// The value.
        value: f64,
    },
    /// An earlier run recorded the point as failed and [`SweepOptions::retry_failed`] is off.
    Recorded {
        /// The recorded message.
        message: String,
        /// The failures file holding it.
        failures_file: PathBuf,
    },
}

impl<E: std::fmt::Display> std::fmt::Display for PointFailure<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Solver(e) => write!(f, "{e}"),
            Self::ValueCount { returned, expected } => write!(
                f,
                "the solver returned {returned} values for {expected} columns"
            ),
            Self::NonFinite { column, value } => {
                write!(f, "non-finite value {value} for column `{column}`")
            }
            Self::Recorded {
                message,
                failures_file,
            } => write!(
                f,
                "{message} (recorded by an earlier run in {}; retry_failed runs it again)",
                failures_file.display()
            ),
        }
    }
}

impl<E: std::error::Error + 'static> std::error::Error for PointFailure<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Solver(e) => Some(e),
            _ => None,
        }
    }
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
pub struct SweepReport<E> {
    /// Every point of this shard with its outcome, in input order.
    pub points: Vec<(SweepPoint, PointOutcome<E>)>,
}

impl<E> SweepReport<E> {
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

/// The file where [`run`] records failed points: `NAME.failed.csv` after the full name `NAME` of the results
/// file, so that `shared.csv` and `shared.txt` have their own (columns: the key columns, the settings and `error`,
/// the solver's message, quoted where it holds commas or quotes).
///
/// ```
/// use std::path::Path;
/// let f = morphology::sweep::failures_path(Path::new("out/fig3_sweep.csv"));
/// assert_eq!(f, Path::new("out/fig3_sweep.csv.failed.csv"));
/// ```
pub fn failures_path(results: &Path) -> PathBuf {
    results::sibling(results, ".failed.csv")
}

/// The columns of the results file: key, settings, values.
fn results_layout(options: &SweepOptions) -> Layout {
    let mut columns: Vec<String> = KEY_COLUMNS.iter().map(|c| c.to_string()).collect();
    columns.extend(options.settings.iter().map(|(name, _)| name.clone()));
    let identity_width = columns.len();
    columns.extend(options.value_columns.iter().cloned());
    Layout {
        columns,
        identity_width,
    }
}

/// The columns of the failures file: key, settings, `error`.
fn failures_layout(options: &SweepOptions) -> Layout {
    let mut l = results_layout(options);
    l.columns.truncate(l.identity_width);
    l.columns.push("error".into());
    l
}

/// The identity cells of a point under `options`' settings.
fn identity_cells(p: &SweepPoint, options: &SweepOptions) -> Vec<String> {
    let mut cells = vec![
        p.alpha.to_string(),
        p.solid_area_fraction.to_string(),
        p.reduced_volume.to_string(),
        p.facets.to_string(),
    ];
    cells.extend(options.settings.iter().map(|(_, v)| v.to_string()));
    cells
}

fn check_options(options: &SweepOptions) -> Result<()> {
    for (name, value) in &options.settings {
        if !value.is_finite() {
            return Err(MorphologyError::OutOfRange {
                field: "settings",
                value: format!("{name} = {value}"),
                valid: "every setting must be a finite number".into(),
            });
        }
        let clash = KEY_COLUMNS.contains(&name.as_str())
            || options.value_columns.contains(name)
            || options.settings.iter().filter(|(n, _)| n == name).count() > 1;
        if clash || name.is_empty() {
            return Err(MorphologyError::OutOfRange {
                field: "settings",
                value: format!("`{name}`"),
                valid: "setting names must be non-empty and differ from each other and from every column".into(),
            });
        }
    }
    Ok(())
}

/// Checks, before anything is computed or written, that `results` (and its failures file) are files of this
/// sweep or do not exist yet: an existing file whose header is not this sweep's is a
/// [`MorphologyError::ForeignFile`]. Reads only.
///
/// ```
/// use morphology::sweep::{check_results_file, SweepOptions, Continuation};
/// let dir = std::env::temp_dir().join(format!("check-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let notes = dir.join("notes.txt");
/// std::fs::write(&notes, "my notes").unwrap();
/// let opts = SweepOptions { value_columns: vec!["energy".into()], settings: vec![], shard: (0, 1),
///                           continuation: Continuation::Inflating, retry_failed: false };
/// assert!(check_results_file(&notes, &opts).unwrap_err().is_refusal());
/// assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my notes");
/// std::fs::remove_dir_all(dir).unwrap();
/// ```
pub fn check_results_file(results: &Path, options: &SweepOptions) -> Result<()> {
    check_options(options)?;
    let header = results_layout(options).header_line()?;
    results::read_ours(results, &header, "results file")?;
    let failures = failures_path(results);
    results::read_ours(
        &failures,
        &failures_layout(options).header_line()?,
        "failures file",
    )?;
    Ok(())
}

/// The rows of a results file computed with `options`' settings, in file order (a point computed twice, by runs
/// that did not see each other's line, is given once, its last line). Rows of other settings are not returned; a
/// torn last line is ignored. The file must be one of this sweep's ([`check_results_file`]).
pub fn read_results(results: &Path, options: &SweepOptions) -> Result<Vec<(SweepPoint, Vec<f64>)>> {
    check_options(options)?;
    let layout = results_layout(options);
    let header = layout.header_line()?;
    let text = results::read_ours(results, &header, "results file")?.unwrap_or_default();
    let settings: Vec<String> = options
        .settings
        .iter()
        .map(|(_, v)| v.to_string())
        .collect();
    let err = |line: usize, message: String| MorphologyError::ResultsFile {
        path: results.display().to_string(),
        message: format!("line {line}: {message}"),
    };
    let mut out: Vec<(SweepPoint, Vec<f64>)> = Vec::new();
    let mut index: BTreeMap<String, usize> = BTreeMap::new();
    for (line, cells) in results::records(results, &text, layout.columns.len())? {
        if cells[KEY_COLUMNS.len()..layout.identity_width] != settings[..] {
            continue;
        }
        let num = |c: &str| {
            c.parse::<f64>()
                .map_err(|e| err(line, format!("`{c}`: {e}")))
        };
        let point = SweepPoint {
            alpha: num(&cells[0])?,
            solid_area_fraction: num(&cells[1])?,
            reduced_volume: num(&cells[2])?,
            facets: cells[3]
                .parse()
                .map_err(|e| err(line, format!("facets `{}`: {e}", cells[3])))?,
        };
        let values = cells[layout.identity_width..]
            .iter()
            .map(|c| num(c))
            .collect::<Result<Vec<f64>>>()?;
        let id = cells[..layout.identity_width].join(",");
        match index.get(&id) {
            Some(&k) => out[k] = (point, values),
            None => {
                index.insert(id, out.len());
                out.push((point, values));
            }
        }
    }
    Ok(out)
}

/// Joins the results files of several shards of one sweep (`options`' columns and settings) into one, sorted by
/// key, each row once. Two files that disagree on a row's values are an error; identical duplicates are kept once.
/// Written atomically; an existing `output` must be a results file of this sweep (it is replaced). The shards'
/// continuation states ([`states_dir`]) are copied beside the output, so that a run on the merged file continues
/// from them.
pub fn merge(inputs: &[&Path], output: &Path, options: &SweepOptions) -> Result<usize> {
    check_options(options)?;
    let layout = results_layout(options);
    let header = layout.header_line()?;
    results::read_ours(output, &header, "results file")?;
    let mut rows: BTreeMap<Vec<u64>, Vec<String>> = BTreeMap::new();
    for path in inputs {
        let err = |message: String| MorphologyError::ResultsFile {
            path: path.display().to_string(),
            message,
        };
        let text = results::read_ours(path, &header, "results file")?
            .ok_or_else(|| err("no such file".into()))?;
        for (line, cells) in results::records(path, &text, layout.columns.len())? {
            let mut sort_key = Vec::with_capacity(layout.identity_width);
            for c in &cells[..layout.identity_width] {
                let v: f64 = c
                    .parse()
                    .map_err(|_| err(format!("line {line}: `{c}` is not a number")))?;
                // Order-preserving bit pattern for non-negative floats.
                sort_key.push(v.to_bits());
            }
            if let Some(prev) = rows.insert(sort_key, cells.clone()) {
                if prev != cells {
                    return Err(err(format!(
                        "line {line}: point {} has different values in another file",
                        cells[..layout.identity_width].join(",")
                    )));
                }
            }
        }
    }
    let mut text = header;
    for cells in rows.values() {
        text.push_str(&results::record_line(cells, output)?);
    }
    for path in inputs {
        states::copy_states(&states_dir(path), &states_dir(output))?;
    }
    let tmp = results::sibling(output, &format!(".tmp-{}", std::process::id()));
    std::fs::write(&tmp, &text)
        .and_then(|_| std::fs::rename(&tmp, output))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            MorphologyError::ResultsFile {
                path: output.display().to_string(),
                message: format!("cannot write: {e}"),
            }
        })?;
    Ok(rows.len())
}
