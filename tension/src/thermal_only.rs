//! A membrane that never crystallises (φs ≡ 0): the "thermal contractions only" curve of Figure 5.

use crate::membrane::{PhaseError, SolidFraction};

/// φs ≡ 0 at every temperature (the blue-gray curve of Figure 5).
///
/// ```
/// use tension::{SolidFraction, ThermalOnly};
/// assert_eq!(ThermalOnly.solid_area_fraction(22.0).unwrap(), 0.0);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ThermalOnly;

impl SolidFraction for ThermalOnly {
    fn solid_area_fraction(&self, _temperature_c: f64) -> Result<f64, PhaseError> {
        Ok(0.0)
    }
    fn d_solid_area_fraction_dt(&self, _temperature_c: f64) -> Result<f64, PhaseError> {
        Ok(0.0)
    }
    fn liquidus_temperature_c(&self) -> f64 {
        f64::NEG_INFINITY
    }
    fn breakpoints_c(&self) -> Vec<f64> {
        Vec::new()
    }
    fn valid_range_c(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }
}
