//! The rows of a sweep results file as typed results, and the shape selection on them (Figure 4).

use std::{collections::BTreeMap, path::Path};

use morphology::{
    selection::{select, EnergyPoint, Selection},
    sweep::SweepPoint,
    LineEnergyScale,
};

use super::{point::PointSettings, result::PointResult, sweep::sweep_options};
use crate::error::XtaskError;

/// One line of a sweep results file: the key and the point's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The key.
    pub point: SweepPoint,
    /// The values.
    pub result: PointResult,
}

impl Row {
    /// The fine energy and its error estimate at the row's point, for the selection.
    pub fn energy_point(&self) -> EnergyPoint {
        EnergyPoint {
            alpha: self.point.alpha,
            solid_area_fraction: self.point.solid_area_fraction,
            reduced_volume: self.point.reduced_volume,
            energy_over_8pi_b: self.result.energy_over_8pi_b,
            energy_error_estimate: self.result.energy_error_estimate,
        }
    }
}

/// Reads a results file and keeps the rows of `settings` whose key is one of `points`, in the order of `points`.
/// A row whose values are not a [`PointResult`] is an error naming the file, the point and the column.
pub fn read_rows(
    results: &Path,
    points: &[SweepPoint],
    settings: &PointSettings,
) -> Result<Vec<Row>, XtaskError> {
    let options = sweep_options(settings, (0, 1), false);
    let by_key: BTreeMap<String, Vec<f64>> = morphology::sweep::read_results(results, &options)?
        .into_iter()
        .map(|(p, v)| (p.key(), v))
        .collect();
    points
        .iter()
        .filter_map(|p| by_key.get(&p.key()).map(|v| (p, v)))
        .map(|(p, v)| {
            let result = PointResult::from_row(v).map_err(|e| XtaskError::Io {
                path: results.display().to_string(),
                message: format!("point {}: {e}", p.key()),
            })?;
            Ok(Row { point: *p, result })
        })
        .collect()
}

/// Selection at every (φs, v̄) of `rows` at which every α of `alphas` has an energy (Figure 4). A (φs, v̄) with a
/// failed or missing α is left out, not decided among the remaining shapes; its count is returned.
pub fn selections(
    rows: &[Row],
    alphas: &[f64],
    scale: &LineEnergyScale,
) -> Result<(Vec<Selection>, usize), XtaskError> {
    let mut count: BTreeMap<(u64, u64), usize> = BTreeMap::new();
    for r in rows {
        *count
            .entry((
                r.point.solid_area_fraction.to_bits(),
                r.point.reduced_volume.to_bits(),
            ))
            .or_default() += 1;
    }
    let complete = |r: &Row| {
        count[&(
            r.point.solid_area_fraction.to_bits(),
            r.point.reduced_volume.to_bits(),
        )] == alphas.len()
    };
    let incomplete = count.values().filter(|&&n| n != alphas.len()).count();
    let pts: Vec<EnergyPoint> = rows
        .iter()
        .filter(|r| complete(r))
        .map(Row::energy_point)
        .collect();
    let sel = select(&pts, scale).map_err(|e| XtaskError::Compute(format!("selection: {e}")))?;
    Ok((sel, incomplete))
}
