//! Equilibrium (zero-tension) membrane area A_eq(T), eq 1B / S2 (lower panel of Figure 1C).
//!
//! d ln A_eq / dT = κ' = κ_F (1 − φs) + κ_S φs − ΔA^{f-s} dφs/dT (eq 1C). Integrated from the
//! reference temperature T0 (where A_eq = 1):
//!
//! ln A_eq(T) = κ_F (T − T0) + (κ_S − κ_F) ∫_{T0}^{T} φs dT' − ΔA^{f-s} (φs(T) − φs(T0)).
//!
//! For κ_F = κ_S = κ the integral drops out and ln A_eq = κ (T − T0) − ΔA^{f-s} (φs(T) − φs(T0))
//! (the closed form); otherwise the integral is evaluated by Gauss-Legendre quadrature between the
//! breakpoints of φs(T) (where it is smooth). The formulas of eqs 1B and 1C themselves are
//! [`phase::equilibrium_area::AreaExpansion`]'s; this module supplies the integral.

use crate::error::{finite, TensionError};
use crate::membrane::SolidFraction;
use crate::properties::PhysicalProperties;
use crate::quadrature::integrate;
use phase::equilibrium_area::AreaExpansion;
use std::sync::Arc;

/// Longest quadrature piece (°C): φs is smooth between breakpoints, 1 K pieces of a 10-point rule
/// integrate it to rounding error.
const MAX_PIECE_C: f64 = 1.0;

/// A_eq(T)/A_eq(T0) for one membrane, eq 1B integrated from T0.
///
/// ```
/// use std::sync::Arc;
/// use tension::{EquilibriumArea, Membrane, PhysicalProperties};
/// // SI section 2: 50 wt% (z = 0.517) at 34 °C gives A_eq ≈ 0.95 relative to 40 °C
/// let m = Arc::new(Membrane::from_wt_percent(50.0).unwrap());
/// let a = EquilibriumArea::new(m, PhysicalProperties::default(), 40.0).unwrap();
/// assert!((a.area(34.0).unwrap() - 0.95).abs() < 0.005);
/// ```
#[derive(Clone)]
pub struct EquilibriumArea {
    membrane: Arc<dyn SolidFraction>,
    law: AreaExpansion,
    reference_c: f64,
    phi_reference: f64,
    /// Breakpoints and T0, ascending, with ∫_{T0}^{node} φs dT at each (general κ only).
    nodes: Vec<(f64, f64)>,
}

impl std::fmt::Debug for EquilibriumArea {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EquilibriumArea")
            .field("reference_c", &self.reference_c)
            .field("phi_reference", &self.phi_reference)
            .finish_non_exhaustive()
    }
}

impl EquilibriumArea {
    /// A_eq normalised to 1 at `reference_c` (40 °C in Figure 1C).
    pub fn new(
        membrane: Arc<dyn SolidFraction>,
        props: PhysicalProperties,
        reference_c: f64,
    ) -> Result<Self, TensionError> {
        props.validate()?;
        finite("reference_c", reference_c)?;
        let phi_reference = membrane.solid_area_fraction(reference_c)?;
        let mut s = Self {
            membrane,
            law: props.area_expansion()?,
            reference_c,
            phi_reference,
            nodes: Vec::new(),
        };
        if !s.law.equal_expansivities() {
            let (lo, hi) = s.membrane.valid_range_c();
            let mut temps: Vec<f64> = s
                .membrane
                .breakpoints_c()
                .into_iter()
                .filter(|t| *t >= lo && *t <= hi)
                .collect();
            temps.push(reference_c);
            temps.sort_by(f64::total_cmp);
            temps.dedup();
            let i0 = temps.iter().position(|t| *t == reference_c).unwrap_or(0);
            let mut nodes = vec![(0.0, 0.0); temps.len()];
            nodes[i0] = (reference_c, 0.0);
            for i in (i0 + 1)..temps.len() {
                let c = nodes[i - 1].1 + s.phi_integral_smooth(temps[i - 1], temps[i])?;
                nodes[i] = (temps[i], c);
            }
            for i in (0..i0).rev() {
                let c = nodes[i + 1].1 + s.phi_integral_smooth(temps[i + 1], temps[i])?;
                nodes[i] = (temps[i], c);
            }
            s.nodes = nodes;
        }
        Ok(s)
    }

    /// The reference temperature T0 (°C) where A_eq = 1.
    pub fn reference_c(&self) -> f64 {
        self.reference_c
    }

    /// φs(T0).
    pub fn phi_reference(&self) -> f64 {
        self.phi_reference
    }

    /// ∫_a^b φs dT over an interval on which φs is smooth.
    fn phi_integral_smooth(&self, a: f64, b: f64) -> Result<f64, TensionError> {
        let t_liq = self.membrane.liquidus_temperature_c();
        if a >= t_liq && b >= t_liq {
            return Ok(0.0);
        }
        integrate(a, b, MAX_PIECE_C, |t| {
            self.membrane
                .solid_area_fraction(t)
                .map_err(TensionError::from)
        })
    }

    /// ∫_{T0}^{T} φs dT' (°C), by quadrature between breakpoints.
    pub fn phi_integral(&self, temperature_c: f64) -> Result<f64, TensionError> {
        if self.nodes.is_empty() {
            // not precomputed (equal κ): do it from scratch
            let mut temps: Vec<f64> = self.membrane.breakpoints_c();
            temps.retain(|t| {
                (*t > self.reference_c.min(temperature_c))
                    && (*t < self.reference_c.max(temperature_c))
            });
            temps.push(self.reference_c);
            temps.push(temperature_c);
            temps.sort_by(f64::total_cmp);
            let mut sum = 0.0;
            for w in temps.windows(2) {
                sum += self.phi_integral_smooth(w[0], w[1])?;
            }
            return Ok(if temperature_c >= self.reference_c {
                sum
            } else {
                -sum
            });
        }
        // the largest node <= T, or the lowest node when T is below all of them
        let i = self.nodes.partition_point(|n| n.0 <= temperature_c);
        let (tn, cn) = self.nodes[i.saturating_sub(1)];
        Ok(cn + self.phi_integral_smooth(tn, temperature_c)?)
    }

    /// ln(A_eq(T)/A_eq(T0)), eq 1B integrated (closed form for κ_F = κ_S).
    pub fn ln_area(&self, temperature_c: f64) -> Result<f64, TensionError> {
        let phi = self.membrane.solid_area_fraction(temperature_c)?;
        let integral = if self.law.equal_expansivities() {
            0.0
        } else {
            self.phi_integral(temperature_c)?
        };
        Ok(self.law.ln_relative_area(
            temperature_c,
            self.reference_c,
            phi,
            self.phi_reference,
            integral,
        ))
    }

    /// A_eq(T)/A_eq(T0).
    pub fn area(&self, temperature_c: f64) -> Result<f64, TensionError> {
        Ok(self.ln_area(temperature_c)?.exp())
    }

    /// The material constants of eqs 1B-1C (κ_F, κ_S, ΔA^{f-s}).
    pub fn area_expansion(&self) -> &AreaExpansion {
        &self.law
    }

    /// κ'(T) of eq 1C (1/°C): κ_F (1 − φs) + κ_S φs − ΔA dφs/dT.
    pub fn effective_expansivity_per_c(&self, temperature_c: f64) -> Result<f64, TensionError> {
        effective_expansivity(&*self.membrane, &self.law, temperature_c)
    }
}

/// κ'(T) of eq 1C (1/°C) for `membrane`, from φs(T) and dφs/dT.
pub(crate) fn effective_expansivity(
    membrane: &dyn SolidFraction,
    law: &AreaExpansion,
    temperature_c: f64,
) -> Result<f64, TensionError> {
    let phi = membrane.solid_area_fraction(temperature_c)?;
    let dphi = membrane.d_solid_area_fraction_dt(temperature_c)?;
    Ok(law.effective_expansivity_per_c(phi, dphi))
}
