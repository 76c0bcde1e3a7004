//! A liquidus model that is monotone by construction: a piecewise-cubic Hermite interpolant of T(x_A) with
//! Fritsch-Carlson (PCHIP) slopes, inverted to x_A(T).

use super::{FitDiagnostics, LiquidusModel};
use crate::{error::PhaseError, LiquidusTable};

/// Monotone piecewise-cubic Hermite interpolant (PCHIP) of the liquidus temperature against composition, T(x_A),
/// inverted to give x_A(T).
///
/// The interpolant passes through every data point and, for strictly increasing data, is strictly increasing
/// (Fritsch & Carlson 1980), so its inverse exists and x_A(T) can never leave the data's composition range.
/// It is C¹: dx_A/dT is continuous everywhere, but its derivative jumps at the knots, which
/// [`LiquidusModel::knots_c`] lists so that ODE integrators can restart there. Valid on the data's temperature range.
///
/// ```
/// use phase::{LiquidusTable, liquidus::{LiquidusModel, MonotoneCubic}};
/// let m = MonotoneCubic::fit(&LiquidusTable::embedded()).unwrap();
/// let x = m.fluid_mole_fraction(34.0).unwrap();
/// assert!((x - 0.432).abs() < 0.005); // SI section 2: x_A = 0.432 at 34 °C
/// ```
#[derive(Debug, Clone)]
pub struct MonotoneCubic {
    x: Vec<f64>,
    t: Vec<f64>,
    /// Slopes dT/dx at the knots.
    slope: Vec<f64>,
    diagnostics: FitDiagnostics,
}

impl MonotoneCubic {
    /// Builds the interpolant on the table (which is validated to be strictly increasing).
    pub fn fit(table: &LiquidusTable) -> Result<Self, PhaseError> {
        let x = table.mole_fractions();
        let t = table.temperatures_c();
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|i| (t[i + 1] - t[i]) / h[i]).collect();
        let mut slope = vec![0.0; n];
        if n == 2 {
            slope = vec![delta[0]; 2];
        } else {
            for i in 1..n - 1 {
                // Weighted harmonic mean (Fritsch-Butland / scipy PCHIP); all deltas are positive here.
                let w1 = 2.0 * h[i] + h[i - 1];
                let w2 = h[i] + 2.0 * h[i - 1];
                slope[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
            }
            slope[0] = end_slope(h[0], h[1], delta[0], delta[1]);
            slope[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
        }
        if slope.iter().any(|s| s.is_nan() || *s <= 0.0) {
            return Err(PhaseError::Fit {
                model: "monotone".into(),
                message: "an end slope of the interpolant is not positive; the table is too flat at its ends".into(),
            });
        }
        let range = (t[0], t[n - 1]);
        Ok(Self {
            diagnostics: FitDiagnostics {
                model: "monotone".into(),
                residuals: vec![0.0; n],
                rms_residual: 0.0,
                condition_number: None,
                data_range_c: range,
                valid_range_c: range,
                non_monotone_ranges_c: vec![],
                out_of_unit_ranges_c: vec![],
            },
            x,
            t,
            slope,
        })
    }

    /// Segment index i with t[i] <= temperature <= t[i+1].
    fn segment_by_temperature(&self, temperature_c: f64) -> Result<usize, PhaseError> {
        let (lo, hi) = self.diagnostics.valid_range_c;
        if !(temperature_c.is_finite() && temperature_c >= lo && temperature_c <= hi) {
            return Err(PhaseError::TemperatureOutsideModel {
                model: "monotone".into(),
                temperature_c,
                valid_min_c: lo,
                valid_max_c: hi,
                reason: "; outside the temperature range of the liquidus data".into(),
            });
        }
        let i = self.t.partition_point(|&tk| tk <= temperature_c);
        Ok(i.clamp(1, self.t.len() - 1) - 1)
    }

    /// T(x) and dT/dx on segment i.
    fn hermite(&self, i: usize, x: f64) -> (f64, f64) {
        let h = self.x[i + 1] - self.x[i];
        let s = (x - self.x[i]) / h;
        let (t0, t1) = (self.t[i], self.t[i + 1]);
        let (m0, m1) = (self.slope[i] * h, self.slope[i + 1] * h);
        let s2 = s * s;
        let s3 = s2 * s;
        let value = (2.0 * s3 - 3.0 * s2 + 1.0) * t0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * t1
            + (s3 - s2) * m1;
        let dds = (6.0 * s2 - 6.0 * s) * t0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * t1
            + (3.0 * s2 - 2.0 * s) * m1;
        (value, dds / h)
    }

    /// Inverts T(x) = temperature on segment i (monotone there) by safeguarded Newton.
    fn invert(&self, i: usize, temperature_c: f64) -> f64 {
        let (mut a, mut b) = (self.x[i], self.x[i + 1]);
        let mut x = a + (b - a) * (temperature_c - self.t[i]) / (self.t[i + 1] - self.t[i]);
        for _ in 0..100 {
            let (tv, dt) = self.hermite(i, x);
            let r = tv - temperature_c;
            if r == 0.0 {
                return x;
            }
            if r < 0.0 {
                a = x;
            } else {
                b = x;
            }
            let mut next = x - r / dt;
            if !(next > a && next < b) {
                next = 0.5 * (a + b);
            }
            if (next - x).abs() <= 1e-15 * (1.0 + x.abs()) {
                return next;
            }
            x = next;
        }
        x
    }

    /// Slopes dT/dx at the knots (K per unit mole fraction).
    pub fn knot_slopes(&self) -> &[f64] {
        &self.slope
    }

    /// dT/dx of the interpolant at composition x (the liquidus slope S_liq of eq 9).
    pub fn slope_at_composition(&self, composition: f64) -> Result<f64, PhaseError> {
        let t = self.liquidus_temperature_c(composition)?;
        Ok(1.0 / self.d_fluid_mole_fraction_dt(t)?)
    }
}

/// Shape-preserving three-point end slope (scipy's PCHIP end condition).
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if d.signum() != d0.signum() {
        0.0
    } else if d0.signum() != d1.signum() && d.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        d
    }
}

impl LiquidusModel for MonotoneCubic {
    fn name(&self) -> &str {
        "monotone"
    }

    fn fluid_mole_fraction(&self, temperature_c: f64) -> Result<f64, PhaseError> {
        let i = self.segment_by_temperature(temperature_c)?;
        Ok(self.invert(i, temperature_c))
    }

    fn d_fluid_mole_fraction_dt(&self, temperature_c: f64) -> Result<f64, PhaseError> {
        let i = self.segment_by_temperature(temperature_c)?;
        let x = self.invert(i, temperature_c);
        Ok(1.0 / self.hermite(i, x).1)
    }

    fn liquidus_temperature_c(&self, composition: f64) -> Result<f64, PhaseError> {
        let n = self.x.len();
        if !(composition >= self.x[0] && composition <= self.x[n - 1]) {
            return Err(PhaseError::CompositionOutsideModel {
                model: "monotone".into(),
                composition,
                min: self.x[0],
                max: self.x[n - 1],
            });
        }
        let i = self
            .x
            .partition_point(|&xk| xk <= composition)
            .clamp(1, n - 1)
            - 1;
        Ok(self.hermite(i, composition).0)
    }

    fn valid_range_c(&self) -> (f64, f64) {
        self.diagnostics.valid_range_c
    }

    fn knots_c(&self) -> Vec<f64> {
        self.t[1..self.t.len() - 1].to_vec()
    }

    fn diagnostics(&self) -> &FitDiagnostics {
        &self.diagnostics
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn model() -> MonotoneCubic {
        MonotoneCubic::fit(&LiquidusTable::embedded()).unwrap()
    }

    #[test]
    fn interpolates_the_data() {
        let m = model();
        for p in LiquidusTable::embedded().points() {
            let x = m.fluid_mole_fraction(p.t_liquidus_c).unwrap();
            assert!((x - p.dppc_mole_fraction).abs() < 1e-12);
            let t = m.liquidus_temperature_c(p.dppc_mole_fraction).unwrap();
            assert!((t - p.t_liquidus_c).abs() < 1e-12);
        }
    }

    #[test]
    fn outside_the_data_is_an_error() {
        let m = model();
        let e = m.fluid_mole_fraction(10.0).unwrap_err().to_string();
        assert!(
            e.contains("10") && e.contains("16.900") && e.contains("40.900"),
            "{e}"
        );
        assert!(m.liquidus_temperature_c(0.99).is_err());
    }

    /// The liquidus slopes the data README quotes for eq 9: about 10.6 K per unit mole fraction at 70 wt% and about
    /// 50 at 30 wt%. The interpolant's local slopes are within 25% of them.
    #[test]
    fn liquidus_slopes_near_eq9_values() {
        let m = model();
        let s70 = m.slope_at_composition(0.7142).unwrap();
        let s30 = m.slope_at_composition(0.3146).unwrap();
        assert!((s70 - 10.6).abs() < 0.25 * 10.6, "{s70}");
        assert!((s30 - 50.0).abs() < 0.25 * 50.0, "{s30}");
    }

    proptest! {
        #[test]
        fn monotone_and_derivative_consistent(t in 16.9f64..40.9) {
            let m = model();
            let x = m.fluid_mole_fraction(t).unwrap();
            let x2 = m.fluid_mole_fraction((t + 1e-3).min(40.9)).unwrap();
            prop_assert!(x2 >= x);
            prop_assert!(x > 0.0 && x < 1.0);
            let d = m.d_fluid_mole_fraction_dt(t).unwrap();
            prop_assert!(d > 0.0);
            let h = 1e-6;
            if t - h > 16.9 && t + h < 40.9 {
                let fd = (m.fluid_mole_fraction(t + h).unwrap() - m.fluid_mole_fraction(t - h).unwrap()) / (2.0 * h);
                prop_assert!((fd - d).abs() < 1e-5 * d.max(1e-3), "{} {}", fd, d);
            }
            let back = m.liquidus_temperature_c(x).unwrap();
            prop_assert!((back - t).abs() < 1e-9);
        }
    }
}
