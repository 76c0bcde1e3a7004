//! A lever-rule membrane with a straight liquidus line, the model behind eqs 8-9.
//!
//! x_A(T) = z_A − (T_liq − T)/S_liq below T_liq, and φs from the lever rule of eq S1
//! ([`phase::LeverRule`], the one implementation) with the fluid's depletion
//! z_A − x_A = (T_liq − T)/S_liq. Useful as an analytic membrane in tests and for systems whose
//! phase diagram is only known by its liquidus slope.

use crate::error::{finite, positive, TensionError};
use crate::membrane::{PhaseError, SolidFraction};
use phase::LeverRule;

/// φs(T) for a straight liquidus of slope `slope_k` (K per unit mole fraction) through
/// (z_A, T_liq).
///
/// ```
/// use tension::{LinearLiquidus, SolidFraction};
/// let m = LinearLiquidus::new(0.5, 0.95, 46.4 / 69.6, 35.0, 20.0).unwrap();
/// assert_eq!(m.solid_area_fraction(36.0).unwrap(), 0.0);
/// assert!(m.solid_area_fraction(34.0).unwrap() > 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearLiquidus {
    z: f64,
    lever: LeverRule,
    t_liq: f64,
    slope: f64,
}

impl LinearLiquidus {
    /// z_A, y_A (solidus), c = A_S/A_L, T_liq (°C) and S_liq = dT/dx_A (K).
    pub fn new(
        dppc_mole_fraction: f64,
        solidus_mole_fraction: f64,
        molar_area_ratio: f64,
        liquidus_temperature_c: f64,
        slope_k: f64,
    ) -> Result<Self, TensionError> {
        let z = positive("dppc_mole_fraction", dppc_mole_fraction)?;
        let lever = LeverRule::try_new(solidus_mole_fraction, molar_area_ratio)?;
        if z >= lever.solidus_mole_fraction() {
            return Err(TensionError::InvalidParameter {
                field: "dppc_mole_fraction",
                value: z,
                valid: "in (0, solidus_mole_fraction) with solidus_mole_fraction <= 1",
            });
        }
        Ok(Self {
            z,
            lever,
            t_liq: finite("liquidus_temperature_c", liquidus_temperature_c)?,
            slope: positive("slope_k", slope_k)?,
        })
    }

    /// Lowest valid temperature: where the liquidus composition reaches 0.
    fn t_min(&self) -> f64 {
        self.t_liq - self.slope * self.z * 0.999
    }

    fn check(&self, t: f64) -> Result<(), PhaseError> {
        if t.is_finite() && t >= self.t_min() {
            Ok(())
        } else {
            Err(PhaseError::OutOfRange {
                field: "temperature_c",
                value: t,
                valid: format!(
                    "must be >= {} °C (straight liquidus reaches x_A = 0)",
                    self.t_min()
                ),
            })
        }
    }

    /// The fluid's depletion z_A − x_A = (T_liq − T)/S_liq (>= 0 at and below the liquidus).
    fn depletion(&self, t: f64) -> f64 {
        (self.t_liq - t) / self.slope
    }
}

impl SolidFraction for LinearLiquidus {
    fn solid_area_fraction(&self, t: f64) -> Result<f64, PhaseError> {
        self.check(t)?;
        if t > self.t_liq {
            return Ok(0.0);
        }
        Ok(self
            .lever
            .solid_area_fraction_of_depletion(self.z, self.depletion(t)))
    }

    fn d_solid_area_fraction_dt(&self, t: f64) -> Result<f64, PhaseError> {
        self.check(t)?;
        if t > self.t_liq {
            return Ok(0.0);
        }
        // dx_A/dT = 1/S_liq
        Ok(self
            .lever
            .d_solid_area_fraction_d_fluid_of_depletion(self.z, self.depletion(t))
            / self.slope)
    }

    fn liquidus_temperature_c(&self) -> f64 {
        self.t_liq
    }

    fn breakpoints_c(&self) -> Vec<f64> {
        vec![self.t_liq]
    }

    fn valid_range_c(&self) -> (f64, f64) {
        (self.t_min(), f64::INFINITY)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_matches_finite_difference() {
        let m = LinearLiquidus::new(0.517, 0.95, 46.4 / 69.6, 36.0, 30.0).unwrap();
        for t in [35.5, 33.0, 28.0] {
            let h = 1e-5;
            let fd = (m.solid_area_fraction(t + h).unwrap()
                - m.solid_area_fraction(t - h).unwrap())
                / (2.0 * h);
            let an = m.d_solid_area_fraction_dt(t).unwrap();
            assert!(
                (fd - an).abs() < 1e-8 * an.abs().max(1e-3),
                "{t}: {fd} vs {an}"
            );
        }
    }

    /// eq S1 near the liquidus: dφs/dT → c/((z − y) S_liq), the linearisation behind eq 9.
    #[test]
    fn entry_slope_is_lever_rule_linearisation() {
        let m = LinearLiquidus::new(0.7, 0.95, 0.6667, 38.0, 12.0).unwrap();
        let d = m.d_solid_area_fraction_dt(38.0).unwrap();
        assert!((d - 0.6667 / ((0.7 - 0.95) * 12.0)).abs() < 1e-12);
    }
}
