//! Membrane tension as the Legendre transform of the elastic energy (the paper: "tension is the reduced-volume
//! derivative of the bending energies of Figure 3").
//!
//! # Derivation
//! With A = A_s + A_f = 4πR², v̄ = √(36π) V/A^{3/2}, φs = A_s/A and a scale-invariant energy
//! E = 8πB e(v̄, φs), the fluid tension at fixed V and A_s is τ = −∂E/∂A_f. Since ∂v̄/∂A = −(3/2) v̄/A and
//! ∂φs/∂A = −φs/A,
//!
//! τ = (8πB/A) [ (3/2) v̄ ∂e/∂v̄ + φs ∂e/∂φs ] = 3 v̄ (B/R²) ∂e/∂v̄ + 2 φs (B/R²) ∂e/∂φs.
//!
//! The line energy σP does not enter: P is that of the fixed solid reference.

use crate::error::{MorphologyError, Result};

/// τ R²/B from the partial derivatives of e = E/(8πB): 3 v̄ ∂e/∂v̄ + 2 φs ∂e/∂φs.
///
/// ```
/// // A sphere-like energy that only depends on v̄: τ R²/B = 3 v̄ e'(v̄).
/// let t = morphology::legendre::reduced_tension(0.99, 0.02, 10.0, 0.0);
/// assert!((t - 29.7).abs() < 1e-12);
/// ```
pub fn reduced_tension(
    reduced_volume: f64,
    solid_area_fraction: f64,
    de_dv: f64,
    de_dphi: f64,
) -> f64 {
    3.0 * reduced_volume * de_dv + 2.0 * solid_area_fraction * de_dphi
}

/// Derivative of sampled y(x) at every sample by the three-point formula for non-uniform grids (second order;
/// one-sided at the ends). Needs at least 3 strictly increasing abscissae.
pub fn derivative_nonuniform(x: &[f64], y: &[f64]) -> Result<Vec<f64>> {
    check_samples(x, y, 3)?;
    let n = x.len();
    let d3 = |i0: usize, i: usize| {
        let (x0, x1, x2) = (x[i0], x[i0 + 1], x[i0 + 2]);
        let (y0, y1, y2) = (y[i0], y[i0 + 1], y[i0 + 2]);
        let t = x[i];
        // Derivative of the Lagrange quadratic through the three points, at t.
        y0 * (2.0 * t - x1 - x2) / ((x0 - x1) * (x0 - x2))
            + y1 * (2.0 * t - x0 - x2) / ((x1 - x0) * (x1 - x2))
            + y2 * (2.0 * t - x0 - x1) / ((x2 - x0) * (x2 - x1))
    };
    Ok((0..n).map(|i| d3(stencil_start(i, n), i)).collect())
}

/// At least `min` strictly increasing abscissae, one ordinate each.
fn check_samples(x: &[f64], y: &[f64], min: usize) -> Result<()> {
    let n = x.len();
    if n < min
        || y.len() != n
        || x.windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(MorphologyError::OutOfRange {
            field: "reduced_volumes",
            value: format!("{n} points"),
            valid: format!("at least {min} strictly increasing values with one energy each"),
        });
    }
    Ok(())
}

/// First sample of the three-point stencil of sample `i` of `n` (centred, one-sided at the ends) that
/// [`derivative_nonuniform`] uses; needs n ≥ 3.
///
/// ```
/// use morphology::legendre::stencil_start;
/// assert_eq!((stencil_start(0, 5), stencil_start(2, 5), stencil_start(4, 5)), (0, 1, 2));
/// ```
pub fn stencil_start(i: usize, n: usize) -> usize {
    i.clamp(1, n - 2) - 1
}

/// Leading truncation error of [`derivative_nonuniform`] at every sample, signed so that
/// `derivative + truncation` estimates y'(x): for the quadratic through the stencil {x_a, x_b, x_c} ∋ x_i the error of
/// its derivative at x_i is (y'''/6) Π_{j ≠ i}(x_i − x_j), and y'''/6 is estimated by the third divided difference of
/// the stencil and its next sample (exact for cubics). Needs at least 4 strictly increasing abscissae.
///
/// ```
/// use morphology::legendre::{derivative_nonuniform, derivative_truncation_nonuniform};
/// let x = [0.98, 0.985, 0.99, 0.993, 0.996];
/// let y: Vec<f64> = x.iter().map(|v| v * v * v).collect();
/// let d = derivative_nonuniform(&x, &y).unwrap();
/// let t = derivative_truncation_nonuniform(&x, &y).unwrap();
/// for i in 0..x.len() {
///     assert!((d[i] + t[i] - 3.0 * x[i] * x[i]).abs() < 1e-9);
/// }
/// ```
pub fn derivative_truncation_nonuniform(x: &[f64], y: &[f64]) -> Result<Vec<f64>> {
    check_samples(x, y, 4)?;
    let n = x.len();
    let divided = |i0: usize| {
        // Third divided difference y[x_i0, …, x_i0+3] = y'''/6 for a cubic.
        let mut c: Vec<f64> = y[i0..i0 + 4].to_vec();
        for order in 1..4 {
            for k in (order..4).rev() {
                c[k] = (c[k] - c[k - 1]) / (x[i0 + k] - x[i0 + k - order]);
            }
        }
        c[3]
    };
    Ok((0..n)
        .map(|i| {
            let i0 = stencil_start(i, n);
            let third = divided(i0.min(n - 4));
            let omega: f64 = (i0..i0 + 3)
                .filter(|&j| j != i)
                .map(|j| x[i] - x[j])
                .product();
            third * omega
        })
        .collect())
}

/// The discrete first law on one interval of a sampled curve: how far the change of y
/// departs from the trapezoid integral of its sampled derivative, against the
/// trapezoid's own truncation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstLawResidual {
    /// y\_{i+1} − y\_i − (x\_{i+1} − x\_i)(y'\_i + y'\_{i+1})/2.
    pub residual: f64,
    /// (h³/12)|y'''| with y''' the second divided difference of y' over the three-sample
    /// stencils that contain the interval (the smaller of the two where there are two:
    /// an interval next to a jump inflates only one of them), plus the rounding of y
    /// (4 ε max |y|), so that it is positive for any nonzero energies.
    pub truncation: f64,
}

impl FirstLawResidual {
    /// |residual| / truncation (infinite when the truncation is zero and the residual
    /// is not): of order one on one smooth branch; large where the two ends lie on
    /// different branches of minima.
    pub fn ratio(&self) -> f64 {
        if self.residual == 0.0 {
            0.0
        } else {
            self.residual.abs() / self.truncation
        }
    }
}

/// The discrete first law along a curve of minimum energies y(x) whose derivative y'
/// is known at every sample from the constraint multipliers (for the curves of Figure 3,
/// ∂e/∂v̄ = −ν\_V/6 with ν\_V the volume multiplier, B = R = 1): on one smooth branch of
/// minima the energy change over an interval is the integral of y' (envelope theorem), so
/// the residual is the trapezoid's truncation; a residual far above it says the two ends
/// are different states, and no finite difference across the interval is a derivative of
/// either. One entry per interval; needs at least 3 strictly increasing abscissae.
///
/// ```
/// use morphology::legendre::first_law_residuals;
/// // One branch, y = x³: residual = −h³/12 · y''' exactly, and the estimate finds it.
/// let x = [0.98, 0.985, 0.99, 0.993];
/// let y: Vec<f64> = x.iter().map(|v| v * v * v).collect();
/// let dy: Vec<f64> = x.iter().map(|v| 3.0 * v * v).collect();
/// for r in first_law_residuals(&x, &y, &dy).unwrap() {
///     assert!((r.ratio() - 1.0).abs() < 1e-6);
/// }
/// ```
pub fn first_law_residuals(x: &[f64], y: &[f64], dy: &[f64]) -> Result<Vec<FirstLawResidual>> {
    check_samples(x, y, 3)?;
    if dy.len() != x.len() {
        return Err(MorphologyError::OutOfRange {
            field: "derivatives",
            value: format!("{} values", dy.len()),
            valid: format!("one per sample ({})", x.len()),
        });
    }
    let n = x.len();
    // |y'''| from the second divided difference of y' over samples i0, i0+1, i0+2.
    let third = |i0: usize| {
        let s1 = (dy[i0 + 1] - dy[i0]) / (x[i0 + 1] - x[i0]);
        let s2 = (dy[i0 + 2] - dy[i0 + 1]) / (x[i0 + 2] - x[i0 + 1]);
        (2.0 * (s2 - s1) / (x[i0 + 2] - x[i0])).abs()
    };
    Ok((0..n - 1)
        .map(|i| {
            let h = x[i + 1] - x[i];
            let left = (i >= 1).then(|| third(i - 1));
            let right = (i + 2 < n).then(|| third(i));
            let y3 = match (left, right) {
                (Some(a), Some(b)) => a.min(b),
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => 0.0,
            };
            // The energies' own rounding bounds how small a residual can be measured.
            let rounding = 4.0 * f64::EPSILON * y[i].abs().max(y[i + 1].abs());
            FirstLawResidual {
                residual: y[i + 1] - y[i] - h * (dy[i] + dy[i + 1]) / 2.0,
                truncation: h * h * h / 12.0 * y3 + rounding,
            }
        })
        .collect())
}

/// τ R²/B along one curve e(v̄) of Figure 3 at fixed φs and α, ignoring ∂e/∂φs (which needs neighbouring φs
/// curves; pass it through [`reduced_tension`] when it is available).
pub fn tension_along_curve(
    reduced_volumes: &[f64],
    energies: &[f64],
    solid_area_fraction: f64,
) -> Result<Vec<f64>> {
    let d = derivative_nonuniform(reduced_volumes, energies)?;
    Ok(reduced_volumes
        .iter()
        .zip(d)
        .map(|(&v, de)| reduced_tension(v, solid_area_fraction, de, 0.0))
        .collect())
}

/// Converts a reduced tension τR²/B into mN/m for bending modulus B (k_BT, at 25 °C) and radius R (µm).
pub fn tension_mn_per_m(reduced: f64, bending_kt: f64, radius_um: f64) -> f64 {
    const KT_J: f64 = 1.380_649e-23 * 298.15;
    let b = bending_kt * KT_J;
    let r = radius_um * 1e-6;
    reduced * b / (r * r) * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_is_exact_for_quadratics_on_nonuniform_grids() {
        let x = [0.98, 0.985, 0.99, 0.993, 0.996, 0.998];
        let y: Vec<f64> = x.iter().map(|v| 3.0 * v * v - 2.0 * v + 1.0).collect();
        let d = derivative_nonuniform(&x, &y).unwrap();
        for (xi, di) in x.iter().zip(d) {
            assert!((di - (6.0 * xi - 2.0)).abs() < 1e-8, "{di}");
        }
        assert!(derivative_nonuniform(&x[..2], &y[..2]).is_err());
    }

    /// Second-order convergence of the derivative for a divergent energy like Figure 3's, e = 1/(1 − v̄).
    #[test]
    fn derivative_converges_second_order() {
        let err = |h: f64| {
            // Stencil centred on a fixed v̄ = 0.99, non-uniform (spacings h and 1.5h).
            let x: Vec<f64> = vec![
                0.99 - 2.5 * h,
                0.99 - 1.5 * h,
                0.99,
                0.99 + h,
                0.99 + 2.5 * h,
            ];
            let y: Vec<f64> = x.iter().map(|v| 1.0 / (1.0 - v)).collect();
            let d = derivative_nonuniform(&x, &y).unwrap();
            (d[2] - 1.0 / (1.0 - x[2]).powi(2)).abs()
        };
        let order = (err(2e-3) / err(1e-3)).log2();
        assert!((order - 2.0).abs() < 0.2, "{order}");
    }

    /// On Figure 3's kind of divergent energy the estimate captures the actual error of the three-point derivative
    /// (the full grid's v̄ spacing; the ends of the stencil are the worst case).
    #[test]
    fn truncation_estimate_tracks_the_actual_error() {
        let x = [0.98, 0.983, 0.985, 0.987, 0.99, 0.992, 0.994, 0.995];
        let y: Vec<f64> = x.iter().map(|v| 1.0 / (1.0 - v)).collect();
        let d = derivative_nonuniform(&x, &y).unwrap();
        let t = derivative_truncation_nonuniform(&x, &y).unwrap();
        for i in 0..x.len() {
            let actual = 1.0 / (1.0 - x[i]).powi(2) - d[i];
            let ratio = t[i] / actual;
            assert!(
                (0.3..3.0).contains(&ratio),
                "v̄ = {}: {} against {}",
                x[i],
                t[i],
                actual
            );
            assert!(
                (d[i] + t[i] - 1.0 / (1.0 - x[i]).powi(2)).abs() < actual.abs(),
                "the estimate improves it"
            );
        }
        assert!(derivative_truncation_nonuniform(&x[..3], &y[..3]).is_err());
    }

    /// Two branches of minima crossing: the energy along a sweep that jumps from one to
    /// the other mid-way. Intervals on one branch have ratios of order one; the interval
    /// across the jump stands out, by orders of magnitude.
    #[test]
    fn first_law_flags_a_switch_between_branches() {
        let x = [0.98, 0.983, 0.985, 0.987, 0.99, 0.992, 0.994];
        // Energies of Figure 3's size (e ≈ 1, steps of 10⁻³-10⁻²); the lower branch is
        // 3·10⁻⁴ below with a slightly different slope.
        let f1 = |v: f64| 1.0 + 2.0 * (v - 0.98).powi(2) + 30.0 * (v - 0.98).powi(3);
        let d1 = |v: f64| 4.0 * (v - 0.98) + 90.0 * (v - 0.98).powi(2);
        let f2 = |v: f64| f1(v) - 3e-4 - 0.002 * (v - 0.98);
        let d2 = |v: f64| d1(v) - 0.002;
        // Branch 1 for the first four samples, branch 2 after.
        let (y, dy): (Vec<f64>, Vec<f64>) = x
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                if i < 4 {
                    (f1(v), d1(v))
                } else {
                    (f2(v), d2(v))
                }
            })
            .unzip();
        let r = first_law_residuals(&x, &y, &dy).unwrap();
        for (i, ri) in r.iter().enumerate() {
            if i == 3 {
                assert!(ri.ratio() > 100.0, "the switch: {ri:?}");
            } else {
                assert!(ri.ratio() < 3.0, "interval {i}: {ri:?}");
            }
        }
        assert!(first_law_residuals(&x, &y, &dy[..3]).is_err());
        assert!(first_law_residuals(&x[..2], &y[..2], &dy[..2]).is_err());
    }

    #[test]
    fn unit_conversion() {
        // B = 25 kT, R = 15 µm: B/R² = 25 · 4.11e-21 J / 2.25e-10 m² ≈ 4.6e-10 N/m = 4.6e-7 mN/m.
        let t = tension_mn_per_m(1.0, 25.0, 15.0);
        assert!((t - 4.574e-7).abs() < 1e-9, "{t}");
    }
}
