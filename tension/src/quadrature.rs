//! Gauss-Legendre quadrature nodes and weights (computed once by Newton iteration).

use std::sync::OnceLock;

/// Nodes and weights of the n-point Gauss-Legendre rule on [-1, 1].
pub(crate) fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

/// The 10-point rule, cached.
pub(crate) fn gauss_legendre_10() -> &'static (Vec<f64>, Vec<f64>) {
    static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre(10))
}

/// ∫_a^b f with the 10-point Gauss-Legendre rule on pieces of length at most `max_piece`.
pub(crate) fn integrate<E>(
    a: f64,
    b: f64,
    max_piece: f64,
    mut f: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, E> {
    if a == b {
        return Ok(0.0);
    }
    let (x, w) = gauss_legendre_10();
    let n = ((b - a).abs() / max_piece).ceil().max(1.0) as usize;
    let h = (b - a) / n as f64;
    let mut sum = 0.0;
    for k in 0..n {
        let mid = a + (k as f64 + 0.5) * h;
        for (xi, wi) in x.iter().zip(w) {
            sum += wi * f(mid + 0.5 * h * xi)?;
        }
    }
    Ok(0.5 * h * sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ten_point_rule_is_exact_for_degree_19() {
        let r: Result<f64, ()> = integrate(0.0, 2.0, 10.0, |x| Ok(x.powi(19)));
        assert!((r.unwrap() - 2f64.powi(20) / 20.0).abs() < 1e-9);
        let (_, w) = gauss_legendre(10);
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
    }
}
