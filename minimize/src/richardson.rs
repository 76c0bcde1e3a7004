//! Richardson extrapolation of energies computed at two or three mesh sizes, so that each reported
//! energy carries its discretisation error.
//!
//! With E(h) = E∞ + C hᵖ, three levels h₁ > h₂ > h₃ give the observed order p from
//! (E₁ − E₂)/(E₂ − E₃) = (h₁ᵖ − h₂ᵖ)/(h₂ᵖ − h₃ᵖ) (bisection on p ∈ [0.25, 6]) and
//! E∞ = E₃ + (E₃ − E₂) h₃ᵖ/(h₂ᵖ − h₃ᵖ); the error of the finest energy is |E₃ − E∞|.
//! Two levels, or three whose differences change sign or give p outside [0.25, 6] (the
//! levels are not yet asymptotic), extrapolate with p = 2, the order of the discrete
//! bending and strain energies on smooth surfaces, and the error estimate is then the
//! larger of |E_finest − E∞| and the last difference |E_{n−1} − E_n|, so that it is never
//! smaller than what the data show.

use crate::error::MinimizeError;

/// Smallest and largest order accepted as observed.
const ORDERS: (f64, f64) = (0.25, 6.0);

/// The extrapolated energy and the discretisation error of the finest level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Richardson {
    /// The order observed from three levels, when they are monotone with p in [0.25, 6].
    pub observed_order: Option<f64>,
    /// The order of the extrapolation: the observed one, else 2.
    pub order: f64,
    /// E∞.
    pub extrapolated: f64,
    /// The discretisation error of the finest level (see the module documentation).
    pub error_estimate: f64,
}

/// Richardson extrapolation of `energies` at mesh sizes `sizes` (two or three levels,
/// coarse to fine: sizes strictly decreasing and positive, energies finite).
///
/// ```
/// // E(h) = 1 + 0.5 h³ at h = 0.4, 0.2, 0.1: order 3 and E∞ = 1 are recovered
/// let h = [0.4, 0.2, 0.1];
/// let e: Vec<f64> = h.iter().map(|h: &f64| 1.0 + 0.5 * h.powi(3)).collect();
/// let r = minimize::richardson(&h, &e).unwrap();
/// assert!((r.observed_order.unwrap() - 3.0).abs() < 1e-9);
/// assert!((r.extrapolated - 1.0).abs() < 1e-12);
/// assert!((r.error_estimate - 0.5e-3).abs() < 1e-12);
/// ```
pub fn richardson(sizes: &[f64], energies: &[f64]) -> Result<Richardson, MinimizeError> {
    let invalid = |field: &'static str, value: String, expected: &'static str| {
        Err(MinimizeError::InvalidInput {
            field,
            value,
            expected,
        })
    };
    if !(2..=3).contains(&sizes.len()) || energies.len() != sizes.len() {
        return invalid(
            "mesh levels",
            format!("{} sizes, {} energies", sizes.len(), energies.len()),
            "two or three levels, one energy per size",
        );
    }
    if !sizes.iter().all(|h| h.is_finite() && *h > 0.0) || sizes.windows(2).any(|w| w[1] >= w[0]) {
        return invalid(
            "mesh sizes",
            format!("{sizes:?}"),
            "positive and strictly decreasing (coarse to fine)",
        );
    }
    if !energies.iter().all(|e| e.is_finite()) {
        return invalid("energies", format!("{energies:?}"), "finite");
    }
    let n = sizes.len();
    let (h, e) = (sizes, energies);
    let observed_order = if n == 3 {
        observed_order([h[0], h[1], h[2]], [e[0], e[1], e[2]])
    } else {
        None
    };
    let order = observed_order.unwrap_or(2.0);
    let (hc, hf) = (h[n - 2].powf(order), h[n - 1].powf(order));
    let extrapolated = e[n - 1] + (e[n - 1] - e[n - 2]) * hf / (hc - hf);
    let mut error_estimate = (e[n - 1] - extrapolated).abs();
    if observed_order.is_none() {
        error_estimate = error_estimate.max((e[n - 1] - e[n - 2]).abs());
    }
    Ok(Richardson {
        observed_order,
        order,
        extrapolated,
        error_estimate,
    })
}

/// The order p of three levels, if their differences have one sign and p is in [0.25, 6].
fn observed_order(h: [f64; 3], e: [f64; 3]) -> Option<f64> {
    let q = (e[0] - e[1]) / (e[1] - e[2]);
    if !(q.is_finite() && q > 0.0) {
        return None;
    }
    let f = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - q;
    let (mut lo, mut hi) = ORDERS;
    if f(lo) * f(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The two-level Richardson value of a coarse and a fine energy and the error bound of the fine one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLevel {
    /// E∞ = E_f + (E_f − E_c)/(r − 1).
    pub extrapolated: f64,
    /// |E_f − E_c| · max(1, 1/(r − 1)).
    pub error_estimate: f64,
}

/// Two-level Richardson extrapolation in the facet count: with edge length h ∝ N^{-1/2} and a second-order
/// discretisation error, E(N) = E∞ + C/N, so two meshes with the facet ratio r = N_f/N_c > 1 give
///
/// E∞ = E_f + (E_f − E_c)/(r − 1),
///
/// and the error of the fine energy is bounded by |E_f − E_c| · max(1, 1/(r − 1)): |E_f − E_c| bounds
/// |E_f − E∞| = |E_f − E_c|/(r^{p/2} − 1) for every order p ≥ 1 at r ≥ 4 and for p = 2 from r = 2; below r = 2
/// the p = 2 correction itself is the larger. Unlike [`richardson`] (mesh sizes, observed order) the order is
/// fixed at two and the input is the measured facet ratio. `coarse` and `fine` must be finite, `facet_ratio` > 1.
///
/// ```
/// // E(N) = 1 + 40/N at N = 200 and 800: E∞ = 1 is recovered; the bound is the difference itself.
/// let (ec, ef) = (1.0 + 40.0 / 200.0, 1.0 + 40.0 / 800.0);
/// let r = minimize::richardson_two_level(ec, ef, 4.0).unwrap();
/// assert!((r.extrapolated - 1.0).abs() < 1e-15);
/// assert_eq!(r.error_estimate, (ef - ec).abs());
/// // A facet ratio below 2: the p = 2 correction is the bound.
/// let r = minimize::richardson_two_level(1.2, 1.1, 1.5).unwrap();
/// assert!((r.error_estimate - 0.2).abs() < 1e-12);
/// assert!(minimize::richardson_two_level(1.2, 1.1, 1.0).is_err());
/// ```
pub fn richardson_two_level(
    coarse: f64,
    fine: f64,
    facet_ratio: f64,
) -> Result<TwoLevel, MinimizeError> {
    if facet_ratio.is_nan() || facet_ratio <= 1.0 {
        return Err(MinimizeError::InvalidInput {
            field: "facet ratio",
            value: facet_ratio.to_string(),
            expected: "fine over coarse facet count, greater than 1",
        });
    }
    if !(coarse.is_finite() && fine.is_finite()) {
        return Err(MinimizeError::InvalidInput {
            field: "energies",
            value: format!("coarse {coarse}, fine {fine}"),
            expected: "finite",
        });
    }
    Ok(TwoLevel {
        extrapolated: fine + (fine - coarse) / (facet_ratio - 1.0),
        error_estimate: (fine - coarse).abs() * (1.0 / (facet_ratio - 1.0)).max(1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two levels extrapolate with order 2 and report at least the last difference.
    #[test]
    fn two_levels_use_order_two() {
        let h = [0.2, 0.1];
        let e = [1.0 + 0.3 * 0.04, 1.0 + 0.3 * 0.01];
        let r = richardson(&h, &e).unwrap();
        assert_eq!(r.observed_order, None);
        assert_eq!(r.order, 2.0);
        assert!((r.extrapolated - 1.0).abs() < 1e-14);
        assert!((r.error_estimate - (e[1] - e[0]).abs()).abs() < 1e-15);
    }

    /// Non-monotone levels are not asymptotic: no observed order, and the error bar covers
    /// the last difference.
    #[test]
    fn non_monotone_levels_have_no_observed_order() {
        // measured: α = 1.4, φs = 0.02, v̄ = 0.985 at s = 1, 2, 4
        let h = [0.0227, 0.01135, 0.005675];
        let e = [1.03403019, 1.03349332, 1.03363337];
        let r = richardson(&h, &e).unwrap();
        assert_eq!(r.observed_order, None);
        assert!(r.error_estimate >= (e[2] - e[1]).abs());
        // a monotone sequence with an order beyond 6 is not accepted either
        let r = richardson(&[0.4, 0.2, 0.1], &[1.0 + 1e-2, 1.0 + 1e-4, 1.0 + 1e-6]).unwrap();
        assert_eq!(r.observed_order, None);
    }

    #[test]
    fn bad_levels_are_errors() {
        for (h, e, field) in [
            (vec![0.1], vec![1.0], "mesh levels"),
            (vec![0.2, 0.1, 0.05, 0.025], vec![1.0; 4], "mesh levels"),
            (vec![0.2, 0.1], vec![1.0], "mesh levels"),
            (vec![0.1, 0.2], vec![1.0, 1.0], "mesh sizes"),
            (vec![0.2, -0.1], vec![1.0, 1.0], "mesh sizes"),
            (vec![0.2, 0.1], vec![1.0, f64::NAN], "energies"),
        ] {
            let err = richardson(&h, &e).unwrap_err().to_string();
            assert!(err.contains(field), "{h:?}, {e:?}: {err}");
        }
        let err = richardson(&[0.1, 0.2], &[1.0, 1.0])
            .unwrap_err()
            .to_string();
        assert!(err.contains("decreasing"), "{err}");
    }
}
