//! Running (or resuming) a composite-vesicle sweep: along each chain the coarse relaxations in order, each from
//! the previous one's state ([`coarse_state`]), and every point's fine relaxation from its coarse state
//! ([`finish_point`]) as its own parallel task (`morphology::sweep::run_checkpointed`).

use std::path::Path;

use morphology::sweep::{self, Continuation, SweepOptions, SweepPoint, SweepReport};

use super::{
    point::{coarse_state, finish_point, PointError, PointSettings},
    result::VALUE_COLUMNS,
};
use crate::error::XtaskError;

/// The value columns as owned strings (for `SweepOptions`).
pub fn value_columns() -> Vec<String> {
    VALUE_COLUMNS.iter().map(|s| s.to_string()).collect()
}

/// The sweep options of a composite-vesicle sweep: [`VALUE_COLUMNS`], the settings columns of `settings`,
/// continuation along increasing v̄.
///
/// ```
/// let s = xtask::engine::PointSettings { thickness_over_radius: 1e-3, poisson_ratio: 0.4, coarse_facets: 200 };
/// let o = xtask::engine::sweep_options(&s, (1, 3), false);
/// assert_eq!((o.shard, o.value_columns.len()), ((1, 3), 27));
/// assert_eq!(o.settings[0], ("thickness_over_radius".to_string(), 1e-3));
/// ```
pub fn sweep_options(
    settings: &PointSettings,
    shard: (usize, usize),
    retry_failed: bool,
) -> SweepOptions {
    SweepOptions {
        value_columns: value_columns(),
        settings: settings.columns(),
        shard,
        continuation: Continuation::Inflating,
        retry_failed,
    }
}

/// Runs (or resumes) a sweep into `results`, printing a progress line (points done/total, ETA) and every failure
/// on stderr, prefixed by `tag`. The coarse states are kept in `morphology::sweep::states_dir(results)`, so a
/// resumed sweep continues its chains from the states an uninterrupted one would have used.
pub fn run_sweep(
    tag: &str,
    points: &[SweepPoint],
    results: &Path,
    settings: &PointSettings,
    shard: (usize, usize),
    retry_failed: bool,
) -> Result<SweepReport<PointError>, XtaskError> {
    let options = sweep_options(settings, shard, retry_failed);
    let failed = |p: &SweepPoint, e: &PointError| {
        eprintln!(
            "[{tag}] point α = {}, φs = {}, v̄ = {}, {} facets failed: {e}",
            p.alpha, p.solid_area_fraction, p.reduced_volume, p.facets
        );
    };
    let report = sweep::run_checkpointed(
        points,
        results,
        &options,
        |p, warm| coarse_state(p, settings, warm).inspect_err(|e| failed(p, e)),
        |p, coarse| {
            finish_point(p, settings, coarse)
                .map(|v| v.to_row().to_vec())
                .inspect_err(|e| failed(p, e))
        },
        |pr| {
            let eta = pr.eta_s.map_or("?".to_string(), |s| format!("{s:.0} s"));
            eprintln!(
                "[{tag}] {}/{} points, {:.0} s elapsed, ETA {eta}",
                pr.finished, pr.to_run, pr.elapsed_s
            );
        },
    )?;
    Ok(report)
}
