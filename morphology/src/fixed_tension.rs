//! Shape selection at fixed membrane tension: each shape at its own inflation.
//!
//! On the time scale of crystal growth a vesicle keeps its volume V, and its membrane, whose area stretches
//! elastically (K_a ≫ τ), is held at the tension τ the cooling program sets. What the membrane minimises is then
//! the free energy
//!
//! G = E_el + σP + τA   at fixed V and solid area A_s,
//!
//! and every shape α takes the area, hence the reduced volume v̄_α, that minimises its own G. The comparison at
//! one shared v̄ ([`crate::processing::predict_shape`]) is the v̄ ensemble of the paper's Figure 4; this module is
//! its Legendre partner.
//!
//! # Units and sign conventions
//! Lengths are in R = D/2, the radius of the sphere of the vesicle's volume (V = 4πR³/3, held), energies in 8πB.
//! With v̄ = √(36π) V/A^{3/2} the area is A = 4πR² v̄^{-2/3}, so with the reduced tension τ̃ = τR²/B
//!
//! g(v̄) = G/(8πB) = e(v̄) + σP/(8πB) + (τ̃/2) (v̄^{-2/3} − 1),
//!
//! the constant −τ̃/2 (the area of the sphere of volume V) taken out so that g stays of the size of the elastic
//! energies. g is stationary where 3 v̄ e′(v̄) = τ̃ v̄^{-2/3}: the Legendre tension of the curve
//! ([`crate::legendre::tension_along_curve`], τ in units of B over the square of the *area* radius, as in the
//! minimiser) equals the held tension, which fixes v̄_α. Of several stationary points the highest one on a rising
//! stretch of τ(v̄) v̄^{2/3} is the stable one (g″ > 0), as in the v̄ mode.
//!
//! The curves are swept at fixed φs and t/R, so the φs ∂e/∂φs part of the tension and the 10⁻⁴-level change of
//! φs and t/R with A are left out, as [`crate::legendre::tension_along_curve`] leaves them out.
//!
//! # Between the samples
//! e(v̄) is interpolated by cubic Hermite polynomials on the three-point derivatives, the same derivatives that
//! give τ, so the v̄_α found from τ and the energy taken there belong to one interpolant. The error estimate of g
//! is that of e, interpolated linearly: g is stationary in v̄ at v̄_α, so an error in v̄_α moves g only to second
//! order.
//!
//! # No clamping
//! A tension outside the range a shape's curve reaches is an error naming the shape and the reachable range
//! ([`MorphologyError::TensionNotComputed`]): the cell is not computed, never replaced by the nearest computed
//! state.

use mesh::outline::{shape_class, ShapeClass};

use crate::{
    error::{MorphologyError, Result},
    legendre,
    processing::{critical_line_energy, EnergyCurve, EnergyLandscape},
    selection::{select, EnergyPoint, Selection},
    LineEnergyScale,
};

/// One shape's state at the held tension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionState {
    /// Outline ratio α.
    pub alpha: f64,
    /// The reduced volume v̄_α the shape takes at the tension.
    pub reduced_volume: f64,
    /// Its elastic energy e(v̄_α) = E_el/(8πB).
    pub elastic_energy_over_8pi_b: f64,
    /// g without the line energy: e(v̄_α) + (τ̃/2)(v̄_α^{-2/3} − 1) (module docs).
    pub free_energy_over_8pi_b: f64,
    /// Error estimate of both energies.
    pub energy_error_estimate: f64,
}

/// The reduced volume v̄ at which the curve's Legendre tension balances `reduced_tension` = τR²/B (R the volume
/// radius), with the energies there (module docs); [`MorphologyError::TensionNotComputed`] if the curve does not
/// reach it.
///
/// ```
/// use morphology::{fixed_tension::state_at_tension, processing::EnergyCurve};
/// // e = 1 + 10⁻³/(1 − v̄): τ grows without bound toward v̄ = 1.
/// let v: Vec<f64> = (0..8).map(|i| 0.98 + 0.0025 * i as f64).collect();
/// let curve = EnergyCurve { energies: v.iter().map(|x| 1.0 + 1e-3 / (1.0 - x)).collect(),
///                           errors: vec![1e-5; 8], reduced_volumes: v };
/// let s = state_at_tension(1.0, &curve, 0.02, 20.0).unwrap();
/// assert!(s.reduced_volume > 0.98 && s.reduced_volume < 0.9975);
/// // Far above every computed tension: not computed, never clamped.
/// assert!(state_at_tension(1.0, &curve, 0.02, 1e9).is_err());
/// ```
pub fn state_at_tension(
    alpha: f64,
    curve: &EnergyCurve,
    solid_area_fraction: f64,
    reduced_tension: f64,
) -> Result<TensionState> {
    let v = &curve.reduced_volumes;
    let e = &curve.energies;
    let de = legendre::derivative_nonuniform(v, e)?;
    // The held tension in the curve's units: τ_L(v̄) v̄^{2/3} = τ̃ at the stationary point.
    let balance: Vec<f64> = v
        .iter()
        .zip(&de)
        .map(|(&x, &d)| {
            legendre::reduced_tension(x, solid_area_fraction, d, 0.0) * x.powf(2.0 / 3.0)
        })
        .collect();
    let (lo, hi) = balance
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
    let found = crate::processing::stable_crossing(&balance, reduced_tension);
    let Some((i, s)) = found.filter(|_| reduced_tension.is_finite()) else {
        return Err(MorphologyError::TensionNotComputed {
            alpha,
            solid_area_fraction,
            reduced_tension,
            reachable: (lo, hi),
            reduced_volumes: (v[0], v[v.len() - 1]),
        });
    };
    let h = v[i + 1] - v[i];
    let x = v[i] + s * h;
    let energy = hermite(s, h, (e[i], e[i + 1]), (de[i], de[i + 1]));
    let error = curve.errors[i] + s * (curve.errors[i + 1] - curve.errors[i]);
    Ok(TensionState {
        alpha,
        reduced_volume: x,
        elastic_energy_over_8pi_b: energy,
        free_energy_over_8pi_b: energy + 0.5 * reduced_tension * (x.powf(-2.0 / 3.0) - 1.0),
        energy_error_estimate: error,
    })
}

/// Cubic Hermite interpolant at fraction `s` of an interval of width `h` with end values `y` and slopes `d`.
fn hermite(s: f64, h: f64, y: (f64, f64), d: (f64, f64)) -> f64 {
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * y.0
        + (s3 - 2.0 * s2 + s) * h * d.0
        + (-2.0 * s3 + 3.0 * s2) * y.1
        + (s3 - s2) * h * d.1
}

/// The predicted shape at fixed tension.
#[derive(Debug, Clone, PartialEq)]
pub struct TensionPrediction {
    /// Solid area fraction φs.
    pub solid_area_fraction: f64,
    /// Membrane tension τ, mN/m (the input).
    pub tension_mn_per_m: f64,
    /// τR²/B with R = D/2 the volume radius.
    pub reduced_tension: f64,
    /// Every shape at its own v̄, in increasing α.
    pub states: Vec<TensionState>,
    /// The selection by g = free energy + line energy (each α at its own v̄; `selection.reduced_volume` is the
    /// most compact shape's).
    pub selection: Selection,
    /// The shape class of the preferred α.
    pub shape_class: ShapeClass,
    /// σ*, k_BT/nm: below it some non-compact shape has the lower g than the most compact one. `None` if none has
    /// a lower free energy.
    pub critical_line_energy_kt_per_nm: Option<f64>,
}

/// Predicts the crystal shape at solid area fraction `phi` on a vesicle of diameter `scale.diameter_um` held at
/// membrane tension `tension_mn_per_m`, every shape at its own reduced volume (module docs).
///
/// ```
/// use morphology::{fixed_tension::predict_shape_at_tension, processing::EnergyLandscape,
///                  selection::EnergyPoint, LineEnergyScale};
/// // A compact shape whose energy diverges toward v̄ = 1 and a star that inflates further at less cost.
/// let mut pts = vec![];
/// for (alpha, k) in [(1.0, 2e-3), (1.4, 1e-3)] {
///     for i in 0..8 {
///         let v = 0.98 + 0.0025 * i as f64;
///         pts.push(EnergyPoint { alpha, solid_area_fraction: 0.05, reduced_volume: v,
///             energy_over_8pi_b: 1.0 + k / (1.0 - v), energy_error_estimate: 1e-5 });
///     }
/// }
/// let land = EnergyLandscape::new(&pts).unwrap();
/// let scale = LineEnergyScale::default();
/// let unit = morphology::legendre::tension_mn_per_m(1.0, scale.bending_kt, 0.5 * scale.diameter_um);
/// let p = predict_shape_at_tension(&land, 0.05, 20.0 * unit, &scale).unwrap();
/// // Under one tension the star sits closer to the sphere than the compact shape.
/// assert!(p.states[1].reduced_volume > p.states[0].reduced_volume);
/// ```
pub fn predict_shape_at_tension(
    landscape: &EnergyLandscape,
    solid_area_fraction: f64,
    tension_mn_per_m: f64,
    scale: &LineEnergyScale,
) -> Result<TensionPrediction> {
    let phi = solid_area_fraction;
    let curves = crate::processing::curves_at(landscape, phi)?;
    if !(tension_mn_per_m.is_finite() && tension_mn_per_m >= 0.0) {
        return Err(MorphologyError::OutOfRange {
            field: "tension_mn_per_m",
            value: tension_mn_per_m.to_string(),
            valid: "must be finite and >= 0".into(),
        });
    }
    let reduced_tension = tension_mn_per_m
        / legendre::tension_mn_per_m(1.0, scale.bending_kt, 0.5 * scale.diameter_um);
    let states = curves
        .iter()
        .map(|(alpha, c)| state_at_tension(*alpha, c, phi, reduced_tension))
        .collect::<Result<Vec<_>>>()?;
    // One group for the selection: every shape keyed at the reference shape's v̄.
    let key = states[0].reduced_volume;
    let points: Vec<EnergyPoint> = states
        .iter()
        .map(|s| EnergyPoint {
            alpha: s.alpha,
            solid_area_fraction: phi,
            reduced_volume: key,
            energy_over_8pi_b: s.free_energy_over_8pi_b,
            energy_error_estimate: s.energy_error_estimate,
        })
        .collect();
    let selection =
        select(&points, scale)?
            .into_iter()
            .next()
            .ok_or_else(|| MorphologyError::OutOfRange {
                field: "alphas",
                value: format!("{:?}", landscape.alphas()),
                valid: "at least one shape with a curve at this φs".into(),
            })?;
    let critical = critical_line_energy(&points, states[0].alpha, scale)?;
    Ok(TensionPrediction {
        solid_area_fraction: phi,
        tension_mn_per_m,
        reduced_tension,
        shape_class: shape_class(selection.preferred_alpha),
        states,
        selection,
        critical_line_energy_kt_per_nm: critical,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// e = 1 + k/(1 − v̄) sampled finely: the closed-form stationary point of g.
    fn curve(k: f64, n: usize) -> EnergyCurve {
        let v: Vec<f64> = (0..n)
            .map(|i| 0.98 + 0.019 * i as f64 / (n - 1) as f64)
            .collect();
        EnergyCurve {
            energies: v.iter().map(|x| 1.0 + k / (1.0 - x)).collect(),
            errors: vec![1e-6; n],
            reduced_volumes: v,
        }
    }

    /// The stationary point of g(v̄) = 1 + k/(1 − v̄) + (τ̃/2)(v̄^{-2/3} − 1), found by bisection on g′.
    fn exact(k: f64, tau: f64) -> (f64, f64) {
        let dg = |v: f64| k / ((1.0 - v) * (1.0 - v)) - tau / 3.0 * v.powf(-5.0 / 3.0);
        let (mut a, mut b) = (0.98, 0.999);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if dg(m) < 0.0 {
                a = m
            } else {
                b = m
            }
        }
        let v = 0.5 * (a + b);
        (
            v,
            1.0 + k / (1.0 - v) + 0.5 * tau * (v.powf(-2.0 / 3.0) - 1.0),
        )
    }

    #[test]
    fn stationary_point_matches_the_closed_form() {
        for tau in [20.0, 100.0, 1000.0] {
            let s = state_at_tension(1.0, &curve(2e-3, 400), 0.0, tau).unwrap();
            let (v, g) = exact(2e-3, tau);
            assert!(
                (s.reduced_volume - v).abs() < 2e-6,
                "τ̃ = {tau}: {s:?} vs {v}"
            );
            assert!(
                (s.free_energy_over_8pi_b - g).abs() < 1e-6 * g,
                "τ̃ = {tau}: {s:?} vs {g}"
            );
        }
    }

    /// g at the found v̄ is the minimum of g over the curve's samples (to the interpolation error): the state is
    /// the one the tension ensemble would pick.
    #[test]
    fn the_state_minimises_the_free_energy_over_the_curve() {
        let c = curve(1e-3, 200);
        let tau = 30.0;
        let s = state_at_tension(1.0, &c, 0.0, tau).unwrap();
        let sampled = c
            .reduced_volumes
            .iter()
            .zip(&c.energies)
            .map(|(&v, &e)| e + 0.5 * tau * (v.powf(-2.0 / 3.0) - 1.0))
            .fold(f64::INFINITY, f64::min);
        assert!(
            s.free_energy_over_8pi_b <= sampled + 1e-9,
            "{s:?} vs {sampled}"
        );
        assert!(sampled - s.free_energy_over_8pi_b < 1e-4);
    }

    #[test]
    fn a_tension_out_of_reach_names_the_shape_and_the_range() {
        let c = curve(1e-3, 20);
        for tau in [1e9, -1.0, f64::NAN] {
            let e = state_at_tension(2.1, &c, 0.08, tau).unwrap_err();
            let text = e.to_string();
            assert!(
                text.contains("α = 2.1") && text.contains("φs = 0.08"),
                "{text}"
            );
            assert!(matches!(e, MorphologyError::TensionNotComputed { .. }));
        }
    }

    /// At equal tension the shape whose energy rises less steeply sits at the higher v̄ and saves τΔA: at a high
    /// enough tension it wins although it loses at the compact shape's v̄.
    #[test]
    fn fixed_tension_favours_the_shape_that_inflates_further() {
        let mut pts = vec![];
        for (alpha, base, k) in [(1.0, 1.0, 2e-3), (1.4, 1.2, 5e-4)] {
            for i in 0..200 {
                let v = 0.98 + 0.019 * i as f64 / 199.0;
                pts.push(EnergyPoint {
                    alpha,
                    solid_area_fraction: 0.05,
                    reduced_volume: v,
                    energy_over_8pi_b: base + k / (1.0 - v),
                    energy_error_estimate: 1e-6,
                });
            }
        }
        let land = EnergyLandscape::new(&pts).unwrap();
        let scale = LineEnergyScale {
            line_energy_kt_per_nm: 0.0,
            ..LineEnergyScale::default()
        };
        let unit = legendre::tension_mn_per_m(1.0, scale.bending_kt, 0.5 * scale.diameter_um);
        let slack = predict_shape_at_tension(&land, 0.05, 20.0 * unit, &scale).unwrap();
        assert_eq!(slack.selection.preferred_alpha, 1.0, "{slack:?}");
        let taut = predict_shape_at_tension(&land, 0.05, 1000.0 * unit, &scale).unwrap();
        assert_eq!(taut.selection.preferred_alpha, 1.4, "{taut:?}");
        assert!(taut.states[1].reduced_volume > taut.states[0].reduced_volume);
        // The same tension read in the v̄ mode: both shapes at the compact one's v̄.
        let shared = crate::processing::predict_shape(&land, 0.05, 1000.0 * unit, &scale).unwrap();
        let g = |s: &TensionState| s.free_energy_over_8pi_b;
        assert!(g(&taut.states[1]) < g(&taut.states[0]));
        assert!(shared.reduced_volume < taut.states[1].reduced_volume);
    }
}
