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

/// First sample of the three-point stencil of sample `i` of `n` (centred, one-sided at the ends).
fn stencil_start(i: usize, n: usize) -> usize {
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

    #[test]
    fn unit_conversion() {
        // B = 25 kT, R = 15 µm: B/R² = 25 · 4.11e-21 J / 2.25e-10 m² ≈ 4.6e-10 N/m = 4.6e-7 mN/m.
        let t = tension_mn_per_m(1.0, 25.0, 15.0);
        assert!((t - 4.574e-7).abs() < 1e-9, "{t}");
    }
}
