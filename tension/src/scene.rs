//! Scene support: the `[vesicle]`, `[cooling]` and `[tension]` tables of a scene file as one
//! value, turned into a problem and solved into the `"tension"` JSON summary.
//!
//! ```toml
//! [vesicle]
//! diameter_um = 30.0
//! [cooling]
//! rate_c_per_min = 0.3
//! start_c = 40.0
//! end_c = 22.0
//! # hold_c = 38.0  hold_minutes = 30.0       (ramp then hold)
//! # tail_time_constant_minutes = 5.0        (ramp with an exponential tail to end_c/hold_c)
//! [tension]
//! rtol = 1e-8
//! ```

use crate::cooling::CoolingProgram;
use crate::error::TensionError;
use crate::integrator::Method;
use crate::membrane::Membrane;
use crate::problem::{ModelOptions, TensionProblem};
use crate::properties::PhysicalProperties;
use crate::solution::SolverOptions;
use crate::summary::TensionSummary;

/// The tension part of a scene (keys as in the scene file; the lead's parser fills it).
#[derive(Debug, Clone, PartialEq)]
pub struct TensionScene {
    /// `[vesicle] diameter_um`.
    pub diameter_um: f64,
    /// `[cooling] rate_c_per_min` (default 0.3).
    pub rate_c_per_min: f64,
    /// `[cooling] start_c` (default 40).
    pub start_c: f64,
    /// `[cooling] end_c` (default 22).
    pub end_c: f64,
    /// `[cooling] hold_c`: ramp to this temperature, then hold for `hold_minutes`.
    pub hold_c: Option<f64>,
    /// `[cooling] hold_minutes` (with `hold_c`; with a tail, the tail's duration). Default 60.
    pub hold_minutes: Option<f64>,
    /// `[cooling] tail_time_constant_minutes`: exponential tail instead of a sharp stop.
    pub tail_time_constant_minutes: Option<f64>,
    /// `[cooling] table`: (time_s, temperature_c) points; overrides the ramp keys.
    pub table: Option<Vec<(f64, f64)>>,
    /// `[tension] rtol` (default 1e-8).
    pub rtol: f64,
    /// `[tension] output_points` (default 181).
    pub output_points: usize,
    /// Physical properties (Table 1 defaults).
    pub properties: PhysicalProperties,
    /// Model switches (paper defaults).
    pub model: ModelOptions,
}

impl Default for TensionScene {
    fn default() -> Self {
        Self {
            diameter_um: 30.0,
            rate_c_per_min: 0.3,
            start_c: 40.0,
            end_c: 22.0,
            hold_c: None,
            hold_minutes: None,
            tail_time_constant_minutes: None,
            table: None,
            rtol: 1e-8,
            output_points: 181,
            properties: PhysicalProperties::default(),
            model: ModelOptions::default(),
        }
    }
}

impl TensionScene {
    /// The cooling program these keys describe.
    pub fn cooling(&self) -> Result<CoolingProgram, TensionError> {
        if let Some(t) = &self.table {
            return CoolingProgram::table(t);
        }
        let target = self.hold_c.unwrap_or(self.end_c);
        match (self.tail_time_constant_minutes, self.hold_c) {
            (Some(tau), _) => CoolingProgram::ramp_tail(
                self.start_c,
                target,
                self.rate_c_per_min,
                tau,
                self.hold_minutes.unwrap_or(60.0),
            ),
            (None, Some(h)) => CoolingProgram::ramp_hold(
                self.start_c,
                h,
                self.rate_c_per_min,
                self.hold_minutes.unwrap_or(60.0),
            ),
            (None, None) => {
                CoolingProgram::linear_ramp(self.start_c, self.end_c, self.rate_c_per_min)
            }
        }
    }

    /// The solver: the convolution solver for the paper's model (constant k''), RODAS4 when a
    /// model switch makes k'' time-dependent.
    pub fn method(&self) -> Method {
        if self.model.constant_relaxation() {
            Method::Convolution
        } else {
            Method::Rodas4
        }
    }

    /// Build the problem for `membrane` and solve it into the scene summary.
    ///
    /// ```
    /// use tension::{scene::TensionScene, Membrane};
    /// let s = TensionScene::default().solve(Membrane::from_wt_percent(70.0).unwrap()).unwrap();
    /// assert!(s.peak_tension_mn_per_m.unwrap() > s.tension_at_entry_mn_per_m.unwrap());
    /// ```
    pub fn solve(&self, membrane: Membrane) -> Result<TensionSummary, TensionError> {
        let problem = TensionProblem::for_membrane(
            membrane,
            self.diameter_um,
            self.cooling()?,
            self.properties,
            self.model,
        )?;
        let opts = SolverOptions {
            rtol: self.rtol,
            output_points: self.output_points,
            ..SolverOptions::default()
        };
        let sol = self.method().solve(&problem, &opts)?;
        Ok(TensionSummary::new(&problem, &sol))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_keys_map_to_programs() {
        let s = TensionScene {
            hold_c: Some(38.0),
            hold_minutes: Some(30.0),
            ..Default::default()
        };
        let c = s.cooling().unwrap();
        assert!((c.end_time_s() - (2.0 / 0.3 * 60.0 + 1800.0)).abs() < 1e-9);
        let bad = TensionScene {
            rate_c_per_min: -1.0,
            ..Default::default()
        };
        assert!(bad
            .cooling()
            .unwrap_err()
            .to_string()
            .contains("rate_c_per_min"));
    }
}
