//! Shards of a composite-vesicle sweep from the command line: the `--shard i/n` text and `cargo xtask merge`, which
//! joins the results files of the shards into the one an unsharded run resumes from.
//!
//! A shard `(i, n)` runs the chains (equal α, φs, facets; `morphology::sweep`) whose index modulo n is i, so n jobs
//! of a cluster job array cover the sweep between them, each into its own results file (a file is written by one
//! process at a time: its `OUTPUT.lock`). [`merge`] joins those files with `morphology::sweep::merge`, and their
//! failures files the same way, so that the unsharded run that draws the figures finds every point either computed
//! or recorded as failed and computes nothing new (docs/cluster.md).

use std::path::{Path, PathBuf};

use morphology::{
    sweep::{self, Continuation, OutputLock, SweepOptions},
    MorphologyError,
};

use crate::{
    engine::{value_columns, PointSettings, POISSON_RATIO},
    error::XtaskError,
};

/// The rule a shard's text must follow, as the error messages state it.
pub const SHARD_RULE: &str = "must be \"i/n\" with integers n >= 1 and 0 <= i < n";

/// Parses `"i/n"` (integers, 0 ≤ i < n); `None` for any other text.
///
/// ```
/// use xtask::shard::parse_shard;
/// assert_eq!(parse_shard("2/3"), Some((2, 3)));
/// assert_eq!(parse_shard(" 0 / 1 "), Some((0, 1)));
/// for bad in ["3/3", "1/0", "-1/2", "1", "a/b", "1/2/3", ""] {
///     assert_eq!(parse_shard(bad), None, "{bad}");
/// }
/// ```
pub fn parse_shard(text: &str) -> Option<(usize, usize)> {
    let (i, n) = text.split_once('/')?;
    let i: usize = i.trim().parse().ok()?;
    let n: usize = n.trim().parse().ok()?;
    (n >= 1 && i < n).then_some((i, n))
}

/// Parses the value of the command-line option `--shard`; the error names the option, the value and the rule
/// (exit code 2).
///
/// ```
/// let e = xtask::shard::shard_option("3/3").unwrap_err();
/// assert_eq!(e.exit_code(), 2);
/// assert!(e.to_string().contains("`--shard` = \"3/3\""), "{e}");
/// ```
pub fn shard_option(text: &str) -> Result<(usize, usize), XtaskError> {
    parse_shard(text).ok_or_else(|| {
        XtaskError::Usage(format!("`--shard` = \"{text}\" is invalid: {SHARD_RULE}"))
    })
}

/// What [`merge`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeSummary {
    /// Rows in the merged results file.
    pub rows: usize,
    /// Rows in the merged failures file (`OUTPUT.failed.csv`), 0 if no shard recorded a failure.
    pub failures: usize,
    /// Whether the output existed before (its rows were merged in, none lost).
    pub output_existed: bool,
}

/// The columns of a composite sweep's results file: the key, the settings of `PointSettings::columns`, the values.
/// Only the names matter to a merge (a file holds rows of any settings); the values here are the defaults.
fn composite_options(value_columns: Vec<String>) -> SweepOptions {
    let settings = PointSettings {
        thickness_over_radius: 1e-4,
        poisson_ratio: POISSON_RATIO,
        coarse_facets: 200,
    };
    SweepOptions {
        value_columns,
        settings: settings.columns(),
        shard: (0, 1),
        continuation: Continuation::Inflating,
        retry_failed: false,
    }
}

/// A merge error from `morphology::sweep::merge`: unusable shard contents (bad CSV, a point with different values
/// in two files) are bad input (exit 2); a failure to read or write a file stays an I/O failure (exit 1).
fn merge_error(e: MorphologyError) -> XtaskError {
    match &e {
        MorphologyError::ResultsFile { message, .. } if !message.starts_with("cannot ") => {
            XtaskError::Usage(format!(
                "merge: {e} (the shard files must hold rows of one sweep, each point computed by one shard)"
            ))
        }
        _ => XtaskError::Sweep(e),
    }
}

/// Joins the results files `inputs` of the shards of one composite sweep (a scene's `[sweep]` or the Figure 3 sweep
/// of `reproduce-figures`) into `output`, sorted by key, each row once, and their failures files
/// (`INPUT.failed.csv`) into `OUTPUT.failed.csv`.
///
/// Nothing is written unless every input exists and is a results file of a composite sweep (its header: a file
/// with other columns is refused naming both headers), and `output` is either new or such a results file itself,
/// whose rows are then kept (merged in; two values for one point are an error). Every file is locked against a
/// sweep still writing it (`OutputLock`), and each output is written to a temporary name and renamed into place.
pub fn merge(inputs: &[PathBuf], output: &Path) -> Result<MergeSummary, XtaskError> {
    if inputs.is_empty() {
        return Err(XtaskError::Usage(
            "merge needs at least one shard results file after `--out FILE`".into(),
        ));
    }
    if output.as_os_str().is_empty() || output.is_dir() {
        return Err(XtaskError::Usage(format!(
            "`--out` = {} is invalid: must be a file name (the merged results file)",
            output.display()
        )));
    }
    let results = composite_options(value_columns());
    let failures = composite_options(vec!["error".into()]);
    let mut files: Vec<PathBuf> = Vec::new();
    for input in inputs {
        if !input.is_file() {
            return Err(XtaskError::Usage(format!(
                "merge: the shard results file {} does not exist (or is not a file)",
                input.display()
            )));
        }
        sweep::check_results_file(input, &results)?;
        if !files.iter().any(|f| same_path(f, input)) {
            files.push(input.clone());
        }
    }
    sweep::check_results_file(output, &results)?;
    let output_existed = output.exists();
    if output_existed && !files.iter().any(|f| same_path(f, output)) {
        files.insert(0, output.to_path_buf());
    }
    // Held until the merged files are in place: no sweep appends to a file while it is read or replaced.
    let mut locks = vec![OutputLock::acquire(output)?];
    for f in files.iter().filter(|f| !same_path(f, output)) {
        locks.push(OutputLock::acquire(f)?);
    }
    let refs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let rows = sweep::merge(&refs, output, &results).map_err(merge_error)?;
    let mut failure_files: Vec<PathBuf> = files.iter().map(|f| sweep::failures_path(f)).collect();
    let output_failures = sweep::failures_path(output);
    if !failure_files.iter().any(|f| same_path(f, &output_failures)) {
        failure_files.insert(0, output_failures.clone());
    }
    failure_files.retain(|f| f.is_file());
    let failure_count = if failure_files.is_empty() {
        0
    } else {
        let refs: Vec<&Path> = failure_files.iter().map(PathBuf::as_path).collect();
        sweep::merge(&refs, &output_failures, &failures).map_err(merge_error)?
    };
    drop(locks);
    Ok(MergeSummary {
        rows,
        failures: failure_count,
        output_existed,
    })
}

/// Whether two paths name the same file (compared canonically when both exist).
fn same_path(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
