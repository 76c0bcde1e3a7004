//! The paper's liquidus model: a sixth-order least-squares polynomial x_A = f(T) (SI section 2).

use nalgebra::{DMatrix, DVector};

use super::{failing_runs, FitDiagnostics, LiquidusModel};
use crate::{error::PhaseError, LiquidusTable};

/// The paper's sixth-order polynomial fit of the fluid composition against temperature, x_A = f(T) (SI section 2).
///
/// The fit is computed in the Chebyshev basis on the data's temperature range mapped to [−1, 1] and solved by SVD,
/// never by normal equations on a raw Vandermonde matrix (whose condition number at degree six on 17-41 °C is
/// astronomically large). The fit is not monotone by construction: on the shipped table it oscillates and dips
/// below x_A = 0 near 19-20 °C. [`FitDiagnostics::valid_range_c`] is the largest interval, ending at the hottest
/// datum, on which it is monotone and inside 0..1; evaluating it outside returns an error.
///
/// ```
/// use phase::{LiquidusTable, liquidus::{LiquidusModel, PaperPolynomial}};
/// let p = PaperPolynomial::fit(&LiquidusTable::embedded()).unwrap();
/// let (lo, _) = p.valid_range_c();
/// assert!(lo > 17.0);                              // not valid down to the coldest datum
/// assert!(p.fluid_mole_fraction(16.95).is_err());  // so evaluating there is an error
/// ```
#[derive(Debug, Clone)]
pub struct PaperPolynomial {
    /// Chebyshev coefficients c_0..c_6.
    coefficients: Vec<f64>,
    /// Temperature mapping: s = (T − centre) / half_width.
    centre: f64,
    half_width: f64,
    diagnostics: FitDiagnostics,
}

/// Degree of the paper's polynomial.
pub const PAPER_DEGREE: usize = 6;

impl PaperPolynomial {
    /// Least-squares fit of degree six (the paper's) to the table.
    pub fn fit(table: &LiquidusTable) -> Result<Self, PhaseError> {
        Self::fit_degree(table, PAPER_DEGREE)
    }

    /// Least-squares fit of the given degree; needs more data points than coefficients.
    pub fn fit_degree(table: &LiquidusTable, degree: usize) -> Result<Self, PhaseError> {
        let name = "paper-polynomial";
        let ts = table.temperatures_c();
        let xs = table.mole_fractions();
        let n = ts.len();
        if n <= degree + 1 {
            return Err(PhaseError::Fit {
                model: name.into(),
                message: format!(
                    "a degree-{degree} least-squares fit needs more than {} data points; the table has {n}",
                    degree + 1
                ),
            });
        }
        let (tmin, tmax) = (ts[0], ts[n - 1]);
        let centre = 0.5 * (tmin + tmax);
        let half_width = 0.5 * (tmax - tmin);
        let design = DMatrix::from_fn(n, degree + 1, |i, k| {
            chebyshev(k, (ts[i] - centre) / half_width).0
        });
        let svd = design.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let smin = svd.singular_values.min();
        if smin <= f64::EPSILON * smax {
            return Err(PhaseError::Fit {
                model: name.into(),
                message: "the design matrix is rank deficient (repeated temperatures?)".into(),
            });
        }
        let rhs = DVector::from_vec(xs.clone());
        let coefficients = svd
            .solve(&rhs, 0.0)
            .map_err(|e| PhaseError::Fit {
                model: name.into(),
                message: e.to_string(),
            })?
            .iter()
            .copied()
            .collect::<Vec<_>>();
        let mut model = Self {
            coefficients,
            centre,
            half_width,
            diagnostics: FitDiagnostics {
                model: name.into(),
                residuals: vec![],
                rms_residual: 0.0,
                condition_number: Some(smax / smin),
                data_range_c: (tmin, tmax),
                valid_range_c: (tmin, tmax),
                non_monotone_ranges_c: vec![],
                out_of_unit_ranges_c: vec![],
            },
        };
        let residuals: Vec<f64> = ts
            .iter()
            .zip(&xs)
            .map(|(&t, &x)| x - model.raw(t).0)
            .collect();
        let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / n as f64).sqrt();
        const SAMPLES: usize = 24_000;
        let non_monotone = failing_runs((tmin, tmax), SAMPLES, |t| model.raw(t).1 > 0.0);
        let out_of_unit = failing_runs((tmin, tmax), SAMPLES, |t| {
            let x = model.raw(t).0;
            (0.0..=1.0).contains(&x)
        });
        let ok = |t: f64| {
            let (x, dx) = model.raw(t);
            dx > 0.0 && (0.0..=1.0).contains(&x)
        };
        let valid = valid_interval_ending_at_top((tmin, tmax), SAMPLES, ok).ok_or_else(|| {
            PhaseError::Fit {
                model: name.into(),
                message: "the fit is nowhere monotone and inside 0..1".into(),
            }
        })?;
        model.diagnostics.residuals = residuals;
        model.diagnostics.rms_residual = rms;
        model.diagnostics.non_monotone_ranges_c = non_monotone;
        model.diagnostics.out_of_unit_ranges_c = out_of_unit;
        model.diagnostics.valid_range_c = valid;
        Ok(model)
    }

    /// f(T) and df/dT with no range check.
    fn raw(&self, t: f64) -> (f64, f64) {
        let s = (t - self.centre) / self.half_width;
        let mut f = 0.0;
        let mut df = 0.0;
        for (k, c) in self.coefficients.iter().enumerate() {
            let (tk, dtk) = chebyshev(k, s);
            f += c * tk;
            df += c * dtk;
        }
        (f, df / self.half_width)
    }

    fn check(&self, t: f64) -> Result<(), PhaseError> {
        let (lo, hi) = self.diagnostics.valid_range_c;
        if t.is_finite() && t >= lo && t <= hi {
            return Ok(());
        }
        let (dlo, dhi) = self.diagnostics.data_range_c;
        let reason = if t >= dlo && t <= dhi {
            "; the sixth-order fit is not monotone or leaves 0..1 below the valid range (see its diagnostics)"
        } else {
            "; outside the temperature range of the data"
        };
        Err(PhaseError::TemperatureOutsideModel {
            model: self.diagnostics.model.clone(),
            temperature_c: t,
            valid_min_c: lo,
            valid_max_c: hi,
            reason: reason.into(),
        })
    }

    /// Chebyshev coefficients of the fit (argument scaled to [−1, 1] over the data range).
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }
}

/// Chebyshev polynomial T_k(s) and its derivative dT_k/ds, by the three-term recurrence.
fn chebyshev(k: usize, s: f64) -> (f64, f64) {
    let (mut t0, mut t1) = (1.0, s);
    let (mut d0, mut d1) = (0.0, 1.0);
    if k == 0 {
        return (t0, d0);
    }
    for _ in 1..k {
        let t2 = 2.0 * s * t1 - t0;
        let d2 = 2.0 * t1 + 2.0 * s * d1 - d0;
        (t0, t1, d0, d1) = (t1, t2, d1, d2);
    }
    (t1, d1)
}

/// The largest interval [a, range.1] on which `ok` holds, found on a grid and refined by bisection; if `ok` fails
/// at the top, the longest interval where it holds.
fn valid_interval_ending_at_top(
    range: (f64, f64),
    samples: usize,
    ok: impl Fn(f64) -> bool,
) -> Option<(f64, f64)> {
    let grid: Vec<f64> = (0..=samples)
        .map(|i| range.0 + (range.1 - range.0) * i as f64 / samples as f64)
        .collect();
    let flags: Vec<bool> = grid.iter().map(|&t| ok(t)).collect();
    // Maximal runs of true flags.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut i = 0;
    while i <= samples {
        if flags[i] {
            let s = i;
            while i < samples && flags[i + 1] {
                i += 1;
            }
            runs.push((s, i));
        }
        i += 1;
    }
    let &(s, e) = runs
        .iter()
        .find(|r| r.1 == samples)
        .or_else(|| runs.iter().max_by_key(|r| r.1 - r.0))?;
    let refine = |mut good: f64, mut bad: f64| {
        for _ in 0..60 {
            let mid = 0.5 * (good + bad);
            if ok(mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        good
    };
    let lo = if s == 0 {
        grid[0]
    } else {
        refine(grid[s], grid[s - 1])
    };
    let hi = if e == samples {
        grid[samples]
    } else {
        refine(grid[e], grid[e + 1])
    };
    Some((lo, hi))
}

impl LiquidusModel for PaperPolynomial {
    fn name(&self) -> &str {
        &self.diagnostics.model
    }

    fn fluid_mole_fraction(&self, temperature_c: f64) -> Result<f64, PhaseError> {
        self.check(temperature_c)?;
        Ok(self.raw(temperature_c).0)
    }

    fn d_fluid_mole_fraction_dt(&self, temperature_c: f64) -> Result<f64, PhaseError> {
        self.check(temperature_c)?;
        Ok(self.raw(temperature_c).1)
    }

    fn liquidus_temperature_c(&self, composition: f64) -> Result<f64, PhaseError> {
        let (lo, hi) = self.diagnostics.valid_range_c;
        let (xlo, xhi) = (self.raw(lo).0, self.raw(hi).0);
        if !(composition >= xlo && composition <= xhi) {
            return Err(PhaseError::CompositionOutsideModel {
                model: self.diagnostics.model.clone(),
                composition,
                min: xlo,
                max: xhi,
            });
        }
        // f is strictly increasing on the valid range: bisection, then Newton polish.
        let (mut a, mut b) = (lo, hi);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if self.raw(m).0 < composition {
                a = m;
            } else {
                b = m;
            }
            if b - a < 1e-13 {
                break;
            }
        }
        Ok(0.5 * (a + b))
    }

    fn valid_range_c(&self) -> (f64, f64) {
        self.diagnostics.valid_range_c
    }

    fn knots_c(&self) -> Vec<f64> {
        Vec::new()
    }

    fn diagnostics(&self) -> &FitDiagnostics {
        &self.diagnostics
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit() -> PaperPolynomial {
        PaperPolynomial::fit(&LiquidusTable::embedded()).unwrap()
    }

    /// The guide's known fact: the sixth-order polynomial on the shipped table swings to x_A < 0 near 19-20 °C.
    #[test]
    fn paper_polynomial_detects_negative_fraction_near_19_to_20_c() {
        let p = fit();
        let d = p.diagnostics();
        assert!(!d.is_valid_on_whole_data_range());
        assert!(
            d.out_of_unit_ranges_c
                .iter()
                .any(|&(a, b)| a < 20.5 && b > 18.5),
            "{:?}",
            d.out_of_unit_ranges_c
        );
        assert!(p.raw(19.5).0 < 0.0 || p.raw(19.0).0 < 0.0 || p.raw(20.0).0 < 0.0);
        let (lo, hi) = d.valid_range_c;
        assert!(lo > 19.0 && hi == 40.9, "{lo} {hi}");
    }

    #[test]
    fn evaluation_outside_the_valid_range_is_an_error_naming_it() {
        let p = fit();
        let e = p.fluid_mole_fraction(19.5).unwrap_err().to_string();
        assert!(
            e.contains("19.5") && e.contains("valid from") && e.contains("not monotone"),
            "{e}"
        );
        let e = p.fluid_mole_fraction(45.0).unwrap_err().to_string();
        assert!(
            e.contains("outside the temperature range of the data"),
            "{e}"
        );
        assert!(p.d_fluid_mole_fraction_dt(f64::NAN).is_err());
    }

    #[test]
    fn chebyshev_basis_is_well_conditioned_and_fits_the_data() {
        let d = fit().diagnostics().clone();
        // A raw Vandermonde matrix in T on 17-41 °C at degree 6 has a condition number of order 1e12 and more.
        assert!(
            d.condition_number.unwrap() < 100.0,
            "{:?}",
            d.condition_number
        );
        assert!(d.rms_residual < 0.02, "{}", d.rms_residual);
        assert_eq!(d.residuals.len(), 10);
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let p = fit();
        for t in [25.0, 30.0, 34.0, 38.0, 40.0] {
            let h = 1e-5;
            let fd = (p.raw(t + h).0 - p.raw(t - h).0) / (2.0 * h);
            assert!(
                (fd - p.raw(t).1).abs() < 1e-7 * (1.0 + fd.abs()),
                "{t}: {fd} vs {}",
                p.raw(t).1
            );
        }
    }

    #[test]
    fn liquidus_temperature_inverts_the_fit() {
        let p = fit();
        for z in [0.45, 0.517, 0.7, 0.9] {
            let t = p.liquidus_temperature_c(z).unwrap();
            assert!((p.fluid_mole_fraction(t).unwrap() - z).abs() < 1e-10);
        }
        assert!(p.liquidus_temperature_c(0.99).is_err());
    }
}
