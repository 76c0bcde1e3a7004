//! The predicted processing space (Figure 2): which crystal shape the membrane tension of a cooling program selects.
//!
//! The paper pairs the tension model (eq 5, Figures 2 and 5) with the energy curves of Figure 3 qualitatively:
//! "tension is the Legendre transform of the bending energy", so a tenser vesicle is a more inflated one, and more
//! inflation favours petals (Figure 4). This module makes that pairing quantitative, without free parameters:
//!
//! 1. **Tension → inflation.** The tension model gives τ when the crystal reaches φs on a vesicle of diameter D.
//!    The landscape gives, along each energy curve e(v̄) = E/(8πB) at fixed (α, φs), the Legendre tension
//!    τR²/B = 3 v̄ ∂e/∂v̄ ([`crate::legendre::tension_along_curve`]). On the curve of the most compact α of the
//!    landscape (the crystal nucleates compact, and the tension model knows no shape) the reduced volume whose
//!    tension equals τR²/B is the inflation of the vesicle: the highest crossing on a rising stretch of τ(v̄) (a state
//!    whose tension falls as it inflates is unstable at given tension). A tension above every computed one maps to the
//!    most inflated computed state and is flagged [`Inflation::AboveSweep`]: the vesicle is more inflated than any
//!    minimisation reached, so the prediction there understates the elastic drive to petal (e grows steeply as
//!    v̄ → 1).
//! 2. **Selection.** At that (φs, v̄) the shapes are compared by total energy e + σP/(8πB) with
//!    [`crate::selection::select`] (Figure 4), so the prediction carries the same error bars and "cannot tell apart"
//!    flag as Figure 4.
//! 3. **How far from a change.** The critical line energy σ*: at the same (φs, v̄), below σ* some non-compact shape
//!    has the lower total energy than the compact one. Comparing σ* with the membrane's σ (the paper: 1 k_BT/nm)
//!    says how robust a "compact" prediction is.
//!
//! Between the swept φs values the energies are interpolated linearly in φs on the v̄ samples the two neighbouring
//! curves share; outside the swept range there is no prediction (an error, not an extrapolation).

use std::collections::BTreeMap;

use mesh::outline::{shape_class, ShapeClass};

use crate::{
    error::{MorphologyError, Result},
    legendre,
    line_energy::{reduced_perimeter, LineEnergyScale},
    selection::{select, EnergyPoint, Selection},
};

/// One energy curve e(v̄) at fixed (α, φs), v̄ strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyCurve {
    /// Reduced volumes v̄ (strictly increasing).
    pub reduced_volumes: Vec<f64>,
    /// E/(8πB) at each v̄.
    pub energies: Vec<f64>,
    /// Error estimate of each energy.
    pub errors: Vec<f64>,
}

impl EnergyCurve {
    /// Energy and error at `v`, linear between samples (`v` inside the sampled range).
    fn at(&self, v: f64) -> (f64, f64) {
        let x = &self.reduced_volumes;
        let i = x.partition_point(|&xi| xi <= v).clamp(1, x.len() - 1) - 1;
        let t = ((v - x[i]) / (x[i + 1] - x[i])).clamp(0.0, 1.0);
        let lerp = |y: &[f64]| y[i] + t * (y[i + 1] - y[i]);
        (lerp(&self.energies), lerp(&self.errors))
    }
}

/// The energy landscape of a sweep: E/(8πB) over (α, φs, v̄) with error estimates (Figure 3 data).
#[derive(Debug, Clone)]
pub struct EnergyLandscape {
    alphas: Vec<f64>,
    fractions: Vec<f64>,
    curves: BTreeMap<(u64, u64), EnergyCurve>,
}

impl EnergyLandscape {
    /// Groups minimised states into curves. Every energy and error must be finite (errors ≥ 0); a curve needs at
    /// least 3 distinct v̄ for its tension and is left out otherwise.
    pub fn new(points: &[EnergyPoint]) -> Result<Self> {
        // (α, φs) bit patterns -> [(v̄, e, error)]
        type Samples = Vec<(f64, f64, f64)>;
        let mut groups: BTreeMap<(u64, u64), Samples> = BTreeMap::new();
        for p in points {
            let finite = [
                p.alpha,
                p.solid_area_fraction,
                p.reduced_volume,
                p.energy_over_8pi_b,
                p.energy_error_estimate,
            ]
            .iter()
            .all(|x| x.is_finite());
            if !finite || p.energy_error_estimate < 0.0 {
                return Err(MorphologyError::OutOfRange {
                    field: "energy_over_8pi_b",
                    value: format!(
                        "{} ± {} at (α {}, φs {}, v̄ {})",
                        p.energy_over_8pi_b,
                        p.energy_error_estimate,
                        p.alpha,
                        p.solid_area_fraction,
                        p.reduced_volume
                    ),
                    valid: "finite coordinates and energies, errors >= 0".into(),
                });
            }
            groups
                .entry((p.alpha.to_bits(), p.solid_area_fraction.to_bits()))
                .or_default()
                .push((
                    p.reduced_volume,
                    p.energy_over_8pi_b,
                    p.energy_error_estimate,
                ));
        }
        let mut curves = BTreeMap::new();
        for (key, mut g) in groups {
            g.sort_by(|a, b| a.0.total_cmp(&b.0));
            g.dedup_by(|a, b| a.0 == b.0);
            if g.len() >= 3 {
                curves.insert(
                    key,
                    EnergyCurve {
                        reduced_volumes: g.iter().map(|x| x.0).collect(),
                        energies: g.iter().map(|x| x.1).collect(),
                        errors: g.iter().map(|x| x.2).collect(),
                    },
                );
            }
        }
        let sorted = |f: fn(&(u64, u64)) -> u64| {
            let mut v: Vec<f64> = curves.keys().map(|k| f64::from_bits(f(k))).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let alphas = sorted(|k| k.0);
        let fractions = sorted(|k| k.1);
        if fractions.is_empty() {
            return Err(MorphologyError::OutOfRange {
                field: "reduced_volumes",
                value: format!("{} points", points.len()),
                valid: "at least one (α, φs) curve with 3 or more reduced volumes".into(),
            });
        }
        Ok(Self {
            alphas,
            fractions,
            curves,
        })
    }

    /// The α values with at least one curve, increasing.
    pub fn alphas(&self) -> &[f64] {
        &self.alphas
    }

    /// The swept φs values, increasing.
    pub fn solid_area_fractions(&self) -> &[f64] {
        &self.fractions
    }

    /// Whether `phi` lies in the swept φs range (where [`predict_shape`] predicts).
    pub fn covers(&self, phi: f64) -> bool {
        phi >= self.fractions[0] && phi <= self.fractions[self.fractions.len() - 1]
    }

    /// The curve of `alpha` at `phi`: a swept curve, or the linear interpolation in φs of the two neighbouring swept
    /// curves on the v̄ samples they share. `None` if a needed curve is missing or they share fewer than 3 v̄.
    pub fn curve(&self, alpha: f64, phi: f64) -> Option<EnergyCurve> {
        if !self.covers(phi) {
            return None;
        }
        let get = |p: f64| self.curves.get(&(alpha.to_bits(), p.to_bits()));
        let j = self.fractions.partition_point(|&f| f < phi);
        if self.fractions[j] == phi {
            return get(phi).cloned();
        }
        let (p0, p1) = (self.fractions[j - 1], self.fractions[j]);
        let (c0, c1) = (get(p0)?, get(p1)?);
        let w = (phi - p0) / (p1 - p0);
        let mut out = EnergyCurve {
            reduced_volumes: vec![],
            energies: vec![],
            errors: vec![],
        };
        for (i, &v) in c0.reduced_volumes.iter().enumerate() {
            if let Some(k) = c1.reduced_volumes.iter().position(|&x| x == v) {
                out.reduced_volumes.push(v);
                out.energies
                    .push((1.0 - w) * c0.energies[i] + w * c1.energies[k]);
                out.errors.push((1.0 - w) * c0.errors[i] + w * c1.errors[k]);
            }
        }
        (out.reduced_volumes.len() >= 3).then_some(out)
    }
}

/// Where the tension put the vesicle relative to the computed reduced volumes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inflation {
    /// The tension is reached on the computed curve.
    Within,
    /// The tension exceeds every computed state's: the vesicle is more inflated than the sweep; the most inflated
    /// computed state stands in for it.
    AboveSweep,
    /// The tension is below every computed state's: the vesicle is less inflated than the sweep.
    BelowSweep,
}

impl Inflation {
    /// A short label for tables and CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Inflation::Within => "within",
            Inflation::AboveSweep => "above_sweep",
            Inflation::BelowSweep => "below_sweep",
        }
    }
}

/// The reduced volume at which a curve's reduced tension equals `target` (step 1 of the module docs).
///
/// ```
/// use morphology::processing::{reduced_volume_at_tension, Inflation};
/// let v = [0.98, 0.99, 1.0];
/// let tau = [1.0, 2.0, 4.0];
/// assert_eq!(reduced_volume_at_tension(&v, &tau, 3.0), (0.995, Inflation::Within));
/// assert_eq!(reduced_volume_at_tension(&v, &tau, 9.0), (1.0, Inflation::AboveSweep));
/// assert_eq!(reduced_volume_at_tension(&v, &tau, 0.5), (0.98, Inflation::BelowSweep));
/// ```
pub fn reduced_volume_at_tension(
    reduced_volumes: &[f64],
    reduced_tensions: &[f64],
    target: f64,
) -> (f64, Inflation) {
    let (v, tau) = (reduced_volumes, reduced_tensions);
    let arg = |better: fn(f64, f64) -> bool| {
        (0..tau.len()).fold(0, |b, i| if better(tau[i], tau[b]) { i } else { b })
    };
    let (imax, imin) = (arg(|a, b| a >= b), arg(|a, b| a < b));
    if target > tau[imax] {
        return (v[imax], Inflation::AboveSweep);
    }
    if target < tau[imin] {
        return (v[imin], Inflation::BelowSweep);
    }
    let at = stable_crossing(tau, target).map(|(i, s)| v[i] + s * (v[i + 1] - v[i]));
    (at.unwrap_or(v[imax]), Inflation::Within)
}

/// Where the sampled `values` cross `target`: the interval i and the fraction s in it (linear between samples) of
/// the highest crossing on a rising stretch, or failing that (only falling stretches reach it) the highest one. A
/// state whose tension falls as it inflates is unstable at given tension, so the rising crossing is the stable one.
pub(crate) fn stable_crossing(values: &[f64], target: f64) -> Option<(usize, f64)> {
    let crossing = |i: usize| {
        let (t0, t1) = (values[i], values[i + 1]);
        (t0.min(t1) <= target && target <= t0.max(t1)).then(|| {
            let s = if t1 == t0 {
                1.0
            } else {
                (target - t0) / (t1 - t0)
            };
            (i, s)
        })
    };
    let n = values.len().saturating_sub(1);
    let rising = (0..n)
        .rev()
        .filter(|&i| values[i + 1] > values[i])
        .find_map(crossing);
    rising.or_else(|| (0..n).rev().find_map(crossing))
}

/// Every α's energy curve at `phi` (interpolated in φs), in increasing α: an error if `phi` is outside the swept
/// range, fewer than two shapes were swept, or some α has no curve there (every shape of the sweep takes part, as
/// in Figure 4: a missing curve is an error, not a smaller contest).
pub(crate) fn curves_at(landscape: &EnergyLandscape, phi: f64) -> Result<Vec<(f64, EnergyCurve)>> {
    if !(phi.is_finite() && landscape.covers(phi)) {
        let f = landscape.solid_area_fractions();
        return Err(MorphologyError::OutOfRange {
            field: "solid_area_fraction",
            value: phi.to_string(),
            valid: format!(
                "within the swept range [{}, {}] (no extrapolation)",
                f[0],
                f[f.len() - 1]
            ),
        });
    }
    if landscape.alphas().len() < 2 {
        return Err(MorphologyError::OutOfRange {
            field: "alphas",
            value: format!("{:?}", landscape.alphas()),
            valid: "at least two shapes to choose between".into(),
        });
    }
    let mut curves = Vec::with_capacity(landscape.alphas().len());
    let mut missing = Vec::new();
    for &a in landscape.alphas() {
        match landscape.curve(a, phi) {
            Some(c) => curves.push((a, c)),
            None => missing.push(a),
        }
    }
    if !missing.is_empty() {
        return Err(MorphologyError::OutOfRange {
            field: "alphas",
            value: format!("α = {missing:?} without an energy curve at φs = {phi}"),
            valid:
                "every α of the sweep needs 3 or more converged v̄ on the swept φs next to this one"
                    .into(),
        });
    }
    Ok(curves)
}

/// The predicted shape of a crystal of area fraction φs on a vesicle at membrane tension τ.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapePrediction {
    /// Solid area fraction φs.
    pub solid_area_fraction: f64,
    /// Membrane tension τ, mN/m (the input).
    pub tension_mn_per_m: f64,
    /// τR²/B.
    pub reduced_tension: f64,
    /// The reduced volume the tension corresponds to on the reference curve.
    pub reduced_volume: f64,
    /// Whether that v̄ is inside the computed range.
    pub inflation: Inflation,
    /// The α whose curve maps tension to v̄ (the most compact one of the landscape).
    pub reference_alpha: f64,
    /// The Figure 4 selection at (φs, v̄) among the α that have curves there.
    pub selection: Selection,
    /// The shape class of the preferred α.
    pub shape_class: ShapeClass,
    /// σ*, k_BT/nm: below it some non-compact shape beats the reference (compact) one at this (φs, v̄). `None` if no
    /// other shape has a lower elastic energy than the reference.
    pub critical_line_energy_kt_per_nm: Option<f64>,
}

/// Predicts the crystal shape at solid area fraction `phi` on a vesicle of diameter `scale.diameter_um` at membrane
/// tension `tension_mn_per_m` (module docs: tension → v̄ on the compact curve, then the Figure 4 selection).
///
/// ```
/// use morphology::{processing::{predict_shape, EnergyLandscape, Inflation}, selection::EnergyPoint, LineEnergyScale};
/// // Two shapes whose energies rise toward v̄ = 1, the star's less steeply.
/// let mut pts = vec![];
/// for (alpha, k) in [(1.0, 1e-3), (1.4, 5e-4)] {
///     for v in [0.98, 0.985, 0.99, 0.995] {
///         pts.push(EnergyPoint { alpha, solid_area_fraction: 0.05, reduced_volume: v,
///             energy_over_8pi_b: 1.0 + k / (1.0 - v), energy_error_estimate: 1e-4 });
///     }
/// }
/// let land = EnergyLandscape::new(&pts).unwrap();
/// // A taut vesicle (1 mN/m is far above any bending-regime tension): the most inflated computed state.
/// let p = predict_shape(&land, 0.05, 1.0, &LineEnergyScale::default()).unwrap();
/// assert_eq!(p.inflation, Inflation::AboveSweep);
/// assert_eq!(p.reduced_volume, 0.995);
/// // The line energy of a 30 µm vesicle outweighs the elastic gain: compact.
/// assert_eq!(p.selection.preferred_alpha, 1.0);
/// assert!(p.critical_line_energy_kt_per_nm.unwrap() < 1.0);
/// ```
pub fn predict_shape(
    landscape: &EnergyLandscape,
    solid_area_fraction: f64,
    tension_mn_per_m: f64,
    scale: &LineEnergyScale,
) -> Result<ShapePrediction> {
    let phi = solid_area_fraction;
    if !(tension_mn_per_m.is_finite() && tension_mn_per_m >= 0.0) {
        return Err(MorphologyError::OutOfRange {
            field: "tension_mn_per_m",
            value: tension_mn_per_m.to_string(),
            valid: "must be finite and >= 0".into(),
        });
    }
    let curves = curves_at(landscape, phi)?;
    let (reference_alpha, reference) = &curves[0];
    let tau = legendre::tension_along_curve(&reference.reduced_volumes, &reference.energies, phi)?;
    let radius_um = 0.5 * scale.diameter_um;
    let reduced_tension =
        tension_mn_per_m / legendre::tension_mn_per_m(1.0, scale.bending_kt, radius_um);
    let (v, mut inflation) =
        reduced_volume_at_tension(&reference.reduced_volumes, &tau, reduced_tension);
    // The v̄ range every shape's curve covers; a v̄ outside it is clamped and flagged.
    let (lo, hi) = curves
        .iter()
        .fold((f64::NEG_INFINITY, f64::INFINITY), |(lo, hi), (_, c)| {
            let x = &c.reduced_volumes;
            (lo.max(x[0]), hi.min(x[x.len() - 1]))
        });
    if lo > hi {
        return Err(MorphologyError::OutOfRange {
            field: "reduced_volumes",
            value: format!("no v̄ common to every shape's curve at φs = {phi}"),
            valid: "overlapping v̄ ranges".into(),
        });
    }
    let v = if v > hi {
        inflation = Inflation::AboveSweep;
        hi
    } else if v < lo {
        inflation = Inflation::BelowSweep;
        lo
    } else {
        v
    };
    let mut points = Vec::with_capacity(curves.len());
    for (alpha, c) in &curves {
        let (e, err) = c.at(v);
        points.push(EnergyPoint {
            alpha: *alpha,
            solid_area_fraction: phi,
            reduced_volume: v,
            energy_over_8pi_b: e,
            energy_error_estimate: err,
        });
    }
    let selection =
        select(&points, scale)?
            .into_iter()
            .next()
            .ok_or_else(|| MorphologyError::OutOfRange {
                field: "reduced_volume",
                value: v.to_string(),
                valid: "a reduced volume some shape's curve reaches".into(),
            })?;
    let critical = critical_line_energy(&points, *reference_alpha, scale)?;
    Ok(ShapePrediction {
        solid_area_fraction: phi,
        tension_mn_per_m,
        reduced_tension,
        reduced_volume: v,
        inflation,
        reference_alpha: *reference_alpha,
        shape_class: shape_class(selection.preferred_alpha),
        selection,
        critical_line_energy_kt_per_nm: critical,
    })
}

/// σ* (k_BT/nm) at one (φs, v̄): the largest line energy at which some shape beats the reference one in total energy,
/// from e_ref + s p_ref/(8π) = e_α + s p_α/(8π) with s = Rσ/B and p = P/R (`energy_over_8pi_b` is the elastic
/// energy, or the free energy at fixed tension). `None` if no shape has a lower energy than the reference.
///
/// ```
/// use morphology::{processing::critical_line_energy, selection::EnergyPoint, LineEnergyScale};
/// let p = |alpha: f64, e: f64| EnergyPoint { alpha, solid_area_fraction: 0.05, reduced_volume: 0.99,
///                                          energy_over_8pi_b: e, energy_error_estimate: 0.0 };
/// let scale = LineEnergyScale::default();
/// // The star saves elastic energy: below σ* it wins.
/// let s = critical_line_energy(&[p(1.0, 2.0), p(1.4, 1.5)], 1.0, &scale).unwrap().unwrap();
/// assert!(s > 0.0);
/// assert_eq!(critical_line_energy(&[p(1.0, 1.0), p(1.4, 1.5)], 1.0, &scale).unwrap(), None);
/// ```
pub fn critical_line_energy(
    points: &[EnergyPoint],
    reference_alpha: f64,
    scale: &LineEnergyScale,
) -> Result<Option<f64>> {
    let Some(reference) = points.iter().find(|p| p.alpha == reference_alpha) else {
        return Ok(None);
    };
    let p_ref = reduced_perimeter(reference_alpha, reference.solid_area_fraction)?;
    let mut best: Option<f64> = None;
    for p in points.iter().filter(|p| p.alpha != reference_alpha) {
        let gain = reference.energy_over_8pi_b - p.energy_over_8pi_b;
        let extra = reduced_perimeter(p.alpha, p.solid_area_fraction)? - p_ref;
        if gain > 0.0 && extra > 0.0 {
            let s = 8.0 * std::f64::consts::PI * gain / extra;
            best = Some(best.map_or(s, |b: f64| b.max(s)));
        }
    }
    let radius_nm = 0.5 * scale.diameter_um * 1e3;
    Ok(best.map(|s| s * scale.bending_kt / radius_nm))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// e = 1 + k(α) φs / (1 − v̄) on v̄ ∈ {0.98, …, 0.995}; k falls with α (protrusions relieve bending).
    fn landscape(fractions: &[f64]) -> EnergyLandscape {
        let mut pts = vec![];
        for (alpha, k) in [(1.0, 0.02), (1.4, 0.012), (2.1, 0.008)] {
            for &phi in fractions {
                for v in [0.98, 0.985, 0.99, 0.993, 0.995] {
                    pts.push(EnergyPoint {
                        alpha,
                        solid_area_fraction: phi,
                        reduced_volume: v,
                        energy_over_8pi_b: 1.0 + k * phi / (1.0 - v),
                        energy_error_estimate: 1e-5,
                    });
                }
            }
        }
        EnergyLandscape::new(&pts).unwrap()
    }

    fn reference_tension(land: &EnergyLandscape, phi: f64) -> (Vec<f64>, Vec<f64>) {
        let c = land.curve(1.0, phi).unwrap();
        let t = legendre::tension_along_curve(&c.reduced_volumes, &c.energies, phi).unwrap();
        (c.reduced_volumes, t)
    }

    /// Step 1 inverts the Legendre tension: the tension of a computed state maps back to its v̄.
    #[test]
    fn tension_of_a_computed_state_maps_back_to_its_reduced_volume() {
        let land = landscape(&[0.02, 0.08]);
        let scale = LineEnergyScale::default();
        let unit = legendre::tension_mn_per_m(1.0, scale.bending_kt, 0.5 * scale.diameter_um);
        let (v, t) = reference_tension(&land, 0.08);
        for i in 0..v.len() {
            let p = predict_shape(&land, 0.08, t[i] * unit, &scale).unwrap();
            assert!((p.reduced_volume - v[i]).abs() < 1e-12, "{i}: {p:?}");
            assert_eq!(p.inflation, Inflation::Within);
            assert!((p.reduced_tension - t[i]).abs() < 1e-9 * t[i]);
        }
        // Half-way in tension between two samples lands between their v̄.
        let p = predict_shape(&land, 0.08, 0.5 * (t[1] + t[2]) * unit, &scale).unwrap();
        assert!(p.reduced_volume > v[1] && p.reduced_volume < v[2]);
    }

    #[test]
    fn tensions_outside_the_computed_ones_are_flagged() {
        let land = landscape(&[0.02, 0.08]);
        let scale = LineEnergyScale::default();
        let taut = predict_shape(&land, 0.05, 5.0, &scale).unwrap();
        assert_eq!(taut.inflation, Inflation::AboveSweep);
        assert_eq!(taut.reduced_volume, 0.995);
        let slack = predict_shape(&land, 0.05, 0.0, &scale).unwrap();
        assert_eq!(slack.inflation, Inflation::BelowSweep);
        assert_eq!(slack.reduced_volume, 0.98);
    }

    /// A tension curve with a maximum inside the range: the crossing on the rising stretch nearest v̄ = 1 is taken.
    #[test]
    fn non_monotonic_tension_takes_the_highest_rising_crossing() {
        let v = [0.98, 0.985, 0.99, 0.995, 0.998];
        let t = [1.0, 3.0, 2.0, 2.5, 6.0];
        let (x, f) = reduced_volume_at_tension(&v, &t, 2.2);
        assert_eq!(f, Inflation::Within);
        assert!((x - (0.99 + 0.4 * 0.005)).abs() < 1e-12, "{x}");
    }

    #[test]
    fn interpolation_in_solid_fraction_is_linear_and_exact_on_swept_values() {
        let land = landscape(&[0.02, 0.08]);
        let c0 = land.curve(1.4, 0.02).unwrap();
        let c1 = land.curve(1.4, 0.08).unwrap();
        let mid = land.curve(1.4, 0.05).unwrap();
        for i in 0..mid.energies.len() {
            let avg = 0.5 * (c0.energies[i] + c1.energies[i]);
            assert!((mid.energies[i] - avg).abs() < 1e-14);
        }
        assert!(land.curve(1.4, 0.01).is_none());
        assert!(land.curve(1.4, 0.09).is_none());
    }

    /// σ* is the line energy at which the selection flips: just below it a non-compact shape wins, just above
    /// it the compact one.
    #[test]
    fn critical_line_energy_is_where_the_selection_flips() {
        let land = landscape(&[0.02, 0.08]);
        let base = LineEnergyScale::default();
        let p = predict_shape(&land, 0.08, 5.0, &base).unwrap();
        let sigma = p.critical_line_energy_kt_per_nm.unwrap();
        assert!(sigma > 0.0 && sigma < base.line_energy_kt_per_nm);
        assert_eq!(p.selection.preferred_alpha, 1.0);
        let at = |s: f64| {
            let scale = LineEnergyScale::try_new(base.bending_kt, s, base.diameter_um).unwrap();
            predict_shape(&land, 0.08, 5.0, &scale).unwrap()
        };
        assert_ne!(at(0.99 * sigma).selection.preferred_alpha, 1.0);
        assert_eq!(at(1.01 * sigma).selection.preferred_alpha, 1.0);
        // Without line energy, elastic energy alone picks the most petaled shape.
        assert_eq!(at(1e-9).selection.preferred_alpha, 2.1);
        assert_eq!(at(1e-9).shape_class, ShapeClass::PetaledFlower);
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let land = landscape(&[0.02, 0.08]);
        let s = LineEnergyScale::default();
        let msg = |r: Result<ShapePrediction>| r.unwrap_err().to_string();
        assert!(msg(predict_shape(&land, 0.1, 1.0, &s)).contains("solid_area_fraction"));
        assert!(msg(predict_shape(&land, f64::NAN, 1.0, &s)).contains("solid_area_fraction"));
        assert!(msg(predict_shape(&land, 0.05, -1.0, &s)).contains("tension_mn_per_m"));
        assert!(msg(predict_shape(&land, 0.05, f64::NAN, &s)).contains("tension_mn_per_m"));
        let nan = EnergyPoint {
            alpha: 1.0,
            solid_area_fraction: 0.02,
            reduced_volume: 0.99,
            energy_over_8pi_b: f64::NAN,
            energy_error_estimate: 0.0,
        };
        assert!(EnergyLandscape::new(&[nan])
            .unwrap_err()
            .to_string()
            .contains("energy_over_8pi_b"));
        // Only one shape: nothing to choose between.
        let one: Vec<EnergyPoint> = [0.98, 0.99, 0.995]
            .iter()
            .map(|&v| EnergyPoint {
                reduced_volume: v,
                energy_over_8pi_b: 1.0,
                ..nan
            })
            .collect();
        let land1 = EnergyLandscape::new(&one).unwrap();
        assert!(msg(predict_shape(&land1, 0.02, 1.0, &s)).contains("alphas"));
        // A shape with too few converged v̄ at one swept φs: no prediction next to it, rather than a contest
        // without it (the compact reference would silently change).
        let mut pts = vec![];
        for alpha in [1.0, 1.4] {
            for phi in [0.02, 0.08] {
                for v in [0.98, 0.99, 0.995] {
                    if !(alpha == 1.0 && phi == 0.02 && v == 0.99) {
                        pts.push(EnergyPoint {
                            alpha,
                            solid_area_fraction: phi,
                            reduced_volume: v,
                            ..nan
                        });
                    }
                }
            }
        }
        let pts: Vec<EnergyPoint> = pts
            .into_iter()
            .map(|p| EnergyPoint {
                energy_over_8pi_b: 1.0 + p.alpha * p.reduced_volume,
                ..p
            })
            .collect();
        let gap = EnergyLandscape::new(&pts).unwrap();
        let m = msg(predict_shape(&gap, 0.05, 1.0, &s));
        assert!(m.contains("alphas") && m.contains("[1.0]"), "{m}");
        assert!(predict_shape(&gap, 0.08, 1.0, &s).is_ok());
    }
}
