//! The typed result of one sweep point and its value columns in the results file.

use thiserror::Error;

/// Columns of a sweep results file after the key columns (`morphology::sweep::KEY_COLUMNS`) and the settings, in
/// the order of [`PointResult::to_row`].
pub const VALUE_COLUMNS: [&str; 27] = [
    "energy_over_8pi_b",
    "energy_error_estimate",
    "energy_richardson_over_8pi_b",
    "coarse_energy_over_8pi_b",
    "bending_fluid_over_8pi_b",
    "bending_solid_over_8pi_b",
    "strain_over_8pi_b",
    "reduced_volume_reached",
    "solid_area_fraction_reached",
    "solid_gaussian_curvature",
    "lowest_eigenvalue",
    "saddle_checked",
    "step",
    "gradient",
    "constraint_residual",
    "iterations",
    "seconds",
    "solid_area_multiplier",
    "fluid_area_multiplier",
    "volume_multiplier",
    "coarse_fluid_area_multiplier",
    "mesh_facets",
    "coarse_mesh_facets",
    "coarse_iterations",
    "coarse_seconds",
    "coarse_start",
    "fine_start",
];

/// Where a relaxation of a sweep point started (columns `coarse_start` and `fine_start`: 0, 1, 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// 0: from the protocol's own two-cap start at a soft solid.
    Cold,
    /// 1: from a relaxed state: the coarse mesh from the previous point of its chain, the fine mesh from this
    /// point's coarse state (mesh continuation), each at full stiffness.
    Carried,
    /// 2: the run from the relaxed state failed, and the protocol ran again from its own start.
    FellBack,
}

impl Start {
    /// The column value.
    pub fn code(self) -> f64 {
        match self {
            Self::Cold => 0.0,
            Self::Carried => 1.0,
            Self::FellBack => 2.0,
        }
    }

    /// The start of a column value.
    pub fn from_code(code: f64) -> Option<Self> {
        [Self::Cold, Self::Carried, Self::FellBack]
            .into_iter()
            .find(|s| s.code() == code)
    }
}

/// One sweep point relaxed at both resolutions: the fine mesh's energy and diagnostics, the coarse mesh's energy,
/// and the two-level error estimate (energies in units of 8πB, B = R = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointResult {
    /// E/(8πB) on the fine mesh.
    pub energy_over_8pi_b: f64,
    /// Error estimate of the fine energy, |E_f − E_c| · max(1, 1/(r − 1)).
    pub energy_error_estimate: f64,
    /// Two-level Richardson value E∞/(8πB).
    pub energy_richardson_over_8pi_b: f64,
    /// E/(8πB) on the coarse mesh.
    pub coarse_energy_over_8pi_b: f64,
    /// Bending energy of the fluid, / 8πB.
    pub bending_fluid_over_8pi_b: f64,
    /// Bending energy of the solid, / 8πB.
    pub bending_solid_over_8pi_b: f64,
    /// Strain energy of the solid, / 8πB.
    pub strain_over_8pi_b: f64,
    /// Reduced volume of the relaxed fine mesh.
    pub reduced_volume_reached: f64,
    /// Solid area fraction of the relaxed fine mesh.
    pub solid_area_fraction_reached: f64,
    /// ∫ K dA over the solid (fine mesh).
    pub solid_gaussian_curvature: f64,
    /// Lowest eigenvalue of the saddle check, if it ran (columns `lowest_eigenvalue`, 0 when absent, and
    /// `saddle_checked`, 1 or 0).
    pub lowest_eigenvalue: Option<f64>,
    /// Last step length of the fine run.
    pub step: f64,
    /// Last gradient norm of the fine run.
    pub gradient: f64,
    /// Last constraint residual of the fine run.
    pub constraint_residual: f64,
    /// Newton iterations of the fine run.
    pub iterations: usize,
    /// Wall time of the fine run, s.
    pub seconds: f64,
    /// Multiplier of the solid-area constraint (fine).
    pub solid_area_multiplier: f64,
    /// Multiplier of the fluid-area constraint (fine): τR²/B.
    pub fluid_area_multiplier: f64,
    /// Multiplier of the volume constraint (fine).
    pub volume_multiplier: f64,
    /// Multiplier of the fluid-area constraint (coarse).
    pub coarse_fluid_area_multiplier: f64,
    /// Facets of the fine mesh.
    pub mesh_facets: usize,
    /// Facets of the coarse mesh.
    pub coarse_mesh_facets: usize,
    /// Newton iterations of the coarse run.
    pub coarse_iterations: usize,
    /// Wall time of the coarse run, s.
    pub coarse_seconds: f64,
    /// Where the coarse run started.
    pub coarse_start: Start,
    /// Where the fine run started.
    pub fine_start: Start,
}

/// A row of values that is not a [`PointResult`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RowError {
    /// Another number of values than [`VALUE_COLUMNS`].
    #[error("{found} values, expected {} ({})", VALUE_COLUMNS.len(), VALUE_COLUMNS.join(", "))]
    Width {
        /// Values found.
        found: usize,
    },
    /// A count column holds a value that is not a non-negative integer.
    #[error("`{column}` = {value} is not a count (a non-negative integer)")]
    NotACount {
        /// The column.
        column: &'static str,
        /// The value.
        value: f64,
    },
    /// `saddle_checked` is neither 0 nor 1.
    #[error("`saddle_checked` = {0} is not 0 or 1")]
    NotAFlag(f64),
    /// A start column holds a value that is no [`Start`] code.
    #[error("`{column}` = {value} is not a start (0 cold, 1 carried, 2 fell back)")]
    NotAStart {
        /// The column.
        column: &'static str,
        /// The value.
        value: f64,
    },
}

impl PointResult {
    /// The values of [`VALUE_COLUMNS`], in that order (counts and the flag as exact floats).
    ///
    /// ```
    /// use xtask::engine::{PointResult, VALUE_COLUMNS};
    /// let mut values = [0.5; 27];
    /// let (flag, count) = (11, 15);
    /// values[flag] = 1.0;
    /// values[count] = 12.0;
    /// for k in [21, 22, 23] { values[k] = 800.0; }
    /// values[25] = 0.0;
    /// values[26] = 1.0;
    /// let r = PointResult::from_row(&values).unwrap();
    /// assert_eq!(r.lowest_eigenvalue, Some(0.5));
    /// assert_eq!((r.iterations, VALUE_COLUMNS[count]), (12, "iterations"));
    /// assert_eq!(r.to_row(), values);
    /// ```
    pub fn to_row(&self) -> [f64; 27] {
        [
            self.energy_over_8pi_b,
            self.energy_error_estimate,
            self.energy_richardson_over_8pi_b,
            self.coarse_energy_over_8pi_b,
            self.bending_fluid_over_8pi_b,
            self.bending_solid_over_8pi_b,
            self.strain_over_8pi_b,
            self.reduced_volume_reached,
            self.solid_area_fraction_reached,
            self.solid_gaussian_curvature,
            self.lowest_eigenvalue.unwrap_or(0.0),
            if self.lowest_eigenvalue.is_some() {
                1.0
            } else {
                0.0
            },
            self.step,
            self.gradient,
            self.constraint_residual,
            self.iterations as f64,
            self.seconds,
            self.solid_area_multiplier,
            self.fluid_area_multiplier,
            self.volume_multiplier,
            self.coarse_fluid_area_multiplier,
            self.mesh_facets as f64,
            self.coarse_mesh_facets as f64,
            self.coarse_iterations as f64,
            self.coarse_seconds,
            self.coarse_start.code(),
            self.fine_start.code(),
        ]
    }

    /// The result of a row of [`VALUE_COLUMNS`] values (the inverse of [`Self::to_row`]).
    pub fn from_row(values: &[f64]) -> Result<Self, RowError> {
        let v: &[f64; 27] = values.try_into().map_err(|_| RowError::Width {
            found: values.len(),
        })?;
        let count = |k: usize| {
            let x = v[k];
            if x >= 0.0 && x.fract() == 0.0 && x <= usize::MAX as f64 {
                Ok(x as usize)
            } else {
                Err(RowError::NotACount {
                    column: VALUE_COLUMNS[k],
                    value: x,
                })
            }
        };
        let start = |k: usize| {
            Start::from_code(v[k]).ok_or(RowError::NotAStart {
                column: VALUE_COLUMNS[k],
                value: v[k],
            })
        };
        let lowest_eigenvalue = match v[11] {
            1.0 => Some(v[10]),
            0.0 => None,
            other => return Err(RowError::NotAFlag(other)),
        };
        Ok(Self {
            energy_over_8pi_b: v[0],
            energy_error_estimate: v[1],
            energy_richardson_over_8pi_b: v[2],
            coarse_energy_over_8pi_b: v[3],
            bending_fluid_over_8pi_b: v[4],
            bending_solid_over_8pi_b: v[5],
            strain_over_8pi_b: v[6],
            reduced_volume_reached: v[7],
            solid_area_fraction_reached: v[8],
            solid_gaussian_curvature: v[9],
            lowest_eigenvalue,
            step: v[12],
            gradient: v[13],
            constraint_residual: v[14],
            iterations: count(15)?,
            seconds: v[16],
            solid_area_multiplier: v[17],
            fluid_area_multiplier: v[18],
            volume_multiplier: v[19],
            coarse_fluid_area_multiplier: v[20],
            mesh_facets: count(21)?,
            coarse_mesh_facets: count(22)?,
            coarse_iterations: count(23)?,
            coarse_seconds: v[24],
            coarse_start: start(25)?,
            fine_start: start(26)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every column is its own field: a distinct value per column survives the round trip in place, and the
    /// names of the columns match the fields they are written from.
    #[test]
    fn each_column_round_trips_in_its_place() {
        let mut values: Vec<f64> = (0..27).map(|k| k as f64 + 0.25).collect();
        values[11] = 1.0;
        values[25] = 2.0;
        values[26] = 1.0;
        for k in [15, 21, 22, 23] {
            values[k] = 1000.0 + k as f64;
        }
        let r = PointResult::from_row(&values).unwrap();
        assert_eq!(r.to_row().to_vec(), values);
        assert_eq!(r.energy_over_8pi_b, values[0]);
        assert_eq!(r.coarse_seconds, values[24]);
        assert_eq!(
            (r.coarse_start, r.fine_start),
            (Start::FellBack, Start::Carried)
        );
        assert_eq!(r.mesh_facets, 1021);
        assert_eq!(r.fluid_area_multiplier, values[18]);
        assert_eq!(VALUE_COLUMNS[18], "fluid_area_multiplier");
        values[11] = 0.0;
        let unchecked = PointResult::from_row(&values).unwrap();
        assert_eq!(unchecked.lowest_eigenvalue, None);
        assert_eq!(unchecked.to_row()[10], 0.0);
    }

    #[test]
    fn bad_rows_name_the_column() {
        let mut values = vec![1.0; 27];
        assert_eq!(
            PointResult::from_row(&values[..26]),
            Err(RowError::Width { found: 26 })
        );
        values[22] = 1.5;
        let e = PointResult::from_row(&values).unwrap_err().to_string();
        assert!(e.contains("coarse_mesh_facets") && e.contains("1.5"), "{e}");
        values[22] = 1.0;
        values[11] = 0.5;
        assert_eq!(PointResult::from_row(&values), Err(RowError::NotAFlag(0.5)));
        values[11] = 1.0;
        values[26] = 3.0;
        let e = PointResult::from_row(&values).unwrap_err().to_string();
        assert!(e.contains("fine_start") && e.contains('3'), "{e}");
    }
}
