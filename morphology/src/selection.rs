//! Shape selection (Figure 4): total energy = elastic + line, the preferred α at each (φs, v̄), whether it can be
//! told apart from the runner-up within the energies' error bars, and a continuous optimum α*.

use std::collections::BTreeMap;

use crate::{
    error::{MorphologyError, Result},
    line_energy::{line_energy_over_8pi_b, LineEnergyScale},
};

/// One minimised state: elastic energy E/(8πB) with its error estimate (discretisation + convergence).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyPoint {
    /// Outline ratio α.
    pub alpha: f64,
    /// Solid area fraction φs.
    pub solid_area_fraction: f64,
    /// Reduced volume v̄.
    pub reduced_volume: f64,
    /// Elastic energy E_elastic/(8πB).
    pub energy_over_8pi_b: f64,
    /// Error estimate of `energy_over_8pi_b` (≥ 0).
    pub energy_error_estimate: f64,
}

/// The selection at one (φs, v̄).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Selection {
    /// Solid area fraction φs.
    pub solid_area_fraction: f64,
    /// Reduced volume v̄.
    pub reduced_volume: f64,
    /// The α of lowest total energy among the computed ones.
    pub preferred_alpha: f64,
    /// Its total energy (E_elastic + σP)/(8πB).
    pub total_energy_over_8pi_b: f64,
    /// The α with the next lowest total energy, if there is one.
    pub runner_up_alpha: Option<f64>,
    /// Total-energy gap to the runner-up, in 8πB.
    pub margin_over_8pi_b: Option<f64>,
    /// True if the gap exceeds the combined error √(e₁² + e₂²) of the two energies; false means the two shapes
    /// cannot be told apart at this resolution.
    pub distinguishable: bool,
    /// Continuous optimum α* of a natural cubic spline of the total energy over α (needs ≥ 3 α values).
    pub continuous_alpha: Option<f64>,
    /// The α interval on which the interpolated total energy is within the error of its minimum: the uncertainty
    /// of α*.
    pub continuous_alpha_range: Option<(f64, f64)>,
    /// Total energy of each α, in increasing α.
    pub totals: Vec<(f64, f64)>,
}

/// Selects the preferred shape at every (φs, v̄) present in `points`.
///
/// ```
/// use morphology::{selection::{select, EnergyPoint}, LineEnergyScale};
/// // Elastic energies that fall with α by less than the line energy rises: the compact shape wins.
/// let pts: Vec<EnergyPoint> = [1.0, 1.4, 2.1].iter().map(|&a| EnergyPoint {
///     alpha: a, solid_area_fraction: 0.02, reduced_volume: 0.99,
///     energy_over_8pi_b: 1.5 - 0.01 * a, energy_error_estimate: 1e-3 }).collect();
/// let s = select(&pts, &LineEnergyScale::default()).unwrap();
/// assert_eq!(s[0].preferred_alpha, 1.0);
/// assert!(s[0].distinguishable);
/// ```
pub fn select(points: &[EnergyPoint], scale: &LineEnergyScale) -> Result<Vec<Selection>> {
    // (φs, v̄) bit patterns -> [(α, total energy, error)]
    type Group = Vec<(f64, f64, f64)>;
    let mut groups: BTreeMap<(u64, u64), Group> = BTreeMap::new();
    for p in points {
        if !(p.energy_over_8pi_b.is_finite()
            && p.energy_error_estimate.is_finite()
            && p.energy_error_estimate >= 0.0)
        {
            return Err(MorphologyError::OutOfRange {
                field: "energy_over_8pi_b",
                value: format!("{} ± {}", p.energy_over_8pi_b, p.energy_error_estimate),
                valid: "energies and error estimates must be finite, errors >= 0".into(),
            });
        }
        let line = line_energy_over_8pi_b(p.alpha, p.solid_area_fraction, scale)?;
        groups
            .entry((p.solid_area_fraction.to_bits(), p.reduced_volume.to_bits()))
            .or_default()
            .push((p.alpha, p.energy_over_8pi_b + line, p.energy_error_estimate));
    }
    let mut out = Vec::with_capacity(groups.len());
    for ((phi_bits, v_bits), mut g) in groups {
        g.sort_by(|a, b| a.0.total_cmp(&b.0));
        g.dedup_by(|a, b| a.0 == b.0);
        let mut order: Vec<usize> = (0..g.len()).collect();
        order.sort_by(|&i, &j| g[i].1.total_cmp(&g[j].1));
        let best = g[order[0]];
        let runner = order.get(1).map(|&i| g[i]);
        let margin = runner.map(|r| r.1 - best.1);
        let distinguishable = match runner {
            Some(r) => r.1 - best.1 > (best.2 * best.2 + r.2 * r.2).sqrt(),
            None => true,
        };
        let (continuous_alpha, continuous_alpha_range) = continuous_optimum(&g);
        out.push(Selection {
            solid_area_fraction: f64::from_bits(phi_bits),
            reduced_volume: f64::from_bits(v_bits),
            preferred_alpha: best.0,
            total_energy_over_8pi_b: best.1,
            runner_up_alpha: runner.map(|r| r.0),
            margin_over_8pi_b: margin,
            distinguishable,
            continuous_alpha,
            continuous_alpha_range,
            totals: g.iter().map(|x| (x.0, x.1)).collect(),
        });
    }
    Ok(out)
}

/// Minimum of a natural cubic spline through (α, E) on a fine grid, and the α interval where the spline is within
/// the error (interpolated linearly) of that minimum. A spline, not a monotone interpolant: a shape-preserving
/// interpolant puts every extremum on a grid point and could not find an optimum between them.
fn continuous_optimum(g: &[(f64, f64, f64)]) -> (Option<f64>, Option<(f64, f64)>) {
    if g.len() < 3 {
        return (None, None);
    }
    let xs: Vec<f64> = g.iter().map(|p| p.0).collect();
    let ys: Vec<f64> = g.iter().map(|p| p.1).collect();
    let es: Vec<f64> = g.iter().map(|p| p.2).collect();
    let m = natural_spline_second_derivatives(&xs, &ys);
    let n = 4000;
    let (lo, hi) = (xs[0], xs[xs.len() - 1]);
    let samples: Vec<(f64, f64, f64)> = (0..=n)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / n as f64;
            let (y, e) = eval(&xs, &ys, &m, &es, x);
            (x, y, e)
        })
        .collect();
    let (xmin, ymin, emin) = samples
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("non-empty samples");
    let within: Vec<f64> = samples
        .iter()
        .filter(|s| s.1 - ymin <= (s.2 * s.2 + emin * emin).sqrt())
        .map(|s| s.0)
        .collect();
    let range = (
        within.iter().copied().fold(f64::INFINITY, f64::min),
        within.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    (Some(xmin), Some(range))
}

/// Second derivatives of the natural cubic spline through (x, y) (tridiagonal solve, Thomas algorithm).
fn natural_spline_second_derivatives(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    // Unknowns m[1..n-1]; rows i = 1..n-2: h[i-1] m[i-1] + 2(h[i-1]+h[i]) m[i] + h[i] m[i+1] = rhs.
    let k = n - 2;
    let mut diag = vec![0.0; k];
    let mut rhs = vec![0.0; k];
    for r in 0..k {
        let i = r + 1;
        diag[r] = 2.0 * (h[i - 1] + h[i]);
        rhs[r] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
    }
    for r in 1..k {
        let w = h[r] / diag[r - 1];
        diag[r] -= w * h[r];
        rhs[r] -= w * rhs[r - 1];
    }
    for r in (0..k).rev() {
        let next = if r + 1 < k { m[r + 2] } else { 0.0 };
        m[r + 1] = (rhs[r] - h[r + 1] * next) / diag[r];
    }
    m
}

fn eval(x: &[f64], y: &[f64], m: &[f64], e: &[f64], t: f64) -> (f64, f64) {
    let i = x.partition_point(|&xi| xi <= t).clamp(1, x.len() - 1) - 1;
    let h = x[i + 1] - x[i];
    let a = (x[i + 1] - t) / h;
    let b = (t - x[i]) / h;
    let value = a * y[i]
        + b * y[i + 1]
        + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0;
    (value, e[i] + b * (e[i + 1] - e[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(energies: &[(f64, f64)], err: f64) -> Vec<EnergyPoint> {
        energies
            .iter()
            .map(|&(alpha, e)| EnergyPoint {
                alpha,
                solid_area_fraction: 0.04,
                reduced_volume: 0.995,
                energy_over_8pi_b: e,
                energy_error_estimate: err,
            })
            .collect()
    }

    /// When the elastic energy falls with α faster than the line energy rises, a petaled shape wins.
    #[test]
    fn steep_elastic_gain_selects_a_flower() {
        let s = LineEnergyScale::default();
        let line = |a| line_energy_over_8pi_b(a, 0.04, &s).unwrap();
        let alphas = [1.0, 1.2, 1.7, 2.1, 3.5];
        // elastic = 10 − 2 (line(α) − line(1)) has its total minimum at the largest α.
        let e: Vec<(f64, f64)> = alphas
            .iter()
            .map(|&a| (a, 10.0 - 2.0 * (line(a) - line(1.0))))
            .collect();
        let sel = select(&pts(&e, 1e-4), &s).unwrap();
        assert_eq!(sel.len(), 1);
        assert_eq!(sel[0].preferred_alpha, 3.5);
        assert!(sel[0].distinguishable);
        let a_star = sel[0].continuous_alpha.unwrap();
        assert!((a_star - 3.5).abs() < 1e-9);
    }

    /// Two shapes closer than their errors are reported as indistinguishable, not silently picked.
    #[test]
    fn indistinguishable_within_error() {
        let s = LineEnergyScale::default();
        let line = |a| line_energy_over_8pi_b(a, 0.04, &s).unwrap();
        // totals equal up to 1e-4 for α = 1.0 and 1.1
        let e = vec![
            (1.0, 5.0 - line(1.0)),
            (1.1, 5.0 + 1e-4 - line(1.1)),
            (1.4, 6.0 - line(1.4)),
        ];
        let sel = select(&pts(&e, 5e-3), &s).unwrap();
        assert_eq!(sel[0].preferred_alpha, 1.0);
        assert_eq!(sel[0].runner_up_alpha, Some(1.1));
        assert!(!sel[0].distinguishable);
        let (lo, hi) = sel[0].continuous_alpha_range.unwrap();
        let a = sel[0].continuous_alpha.unwrap();
        assert!(lo <= a && a <= hi && hi - lo > 0.05, "{lo} {a} {hi}");
    }

    /// A smooth interior minimum is found between grid points.
    #[test]
    fn continuous_optimum_between_grid_points() {
        let s = LineEnergyScale::default();
        let line = |a| line_energy_over_8pi_b(a, 0.04, &s).unwrap();
        let alphas = [1.0, 1.2, 1.4, 1.7, 2.1, 2.6, 3.5];
        let e: Vec<(f64, f64)> = alphas
            .iter()
            .map(|&a: &f64| (a, (a - 1.55).powi(2) - line(a)))
            .collect();
        let sel = select(&pts(&e, 0.0), &s).unwrap();
        let a = sel[0].continuous_alpha.unwrap();
        assert!((a - 1.55).abs() < 0.05, "{a}");
    }

    #[test]
    fn nan_energy_is_rejected() {
        let e = pts(&[(1.0, f64::NAN)], 0.0);
        assert!(select(&e, &LineEnergyScale::default()).is_err());
    }
}
