//! The equilibrium (zero-tension) membrane area A_eq(T) of eq 1B and its logarithmic derivative
//! κ'(T) of eq 1C: the one home of these formulas (the `tension` layer integrates eq 5 with them).

use crate::{error::PhaseError, SolidFraction};

/// The three material constants of eqs 1A-1C: κ_F, κ_S (1/°C) and ΔA^{f-s}.
///
/// ```
/// use phase::equilibrium_area::AreaExpansion;
/// let law = AreaExpansion::new(0.005, 0.005, 0.17).unwrap();
/// // eq 1C: κ' = κ_F (1 − φs) + κ_S φs − ΔA dφs/dT
/// assert!((law.effective_expansivity_per_c(0.2, -0.05) - (0.005 + 0.17 * 0.05)).abs() < 1e-15);
/// // eq 1B for κ_F = κ_S: ln A_eq = κ (T − T0) − ΔA (φs(T) − φs(T0)); the integral drops out
/// assert!((law.ln_relative_area(34.0, 40.0, 0.12, 0.0, f64::NAN) - (-0.03 - 0.17 * 0.12)).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AreaExpansion {
    thermal_expansivity_fluid_per_c: f64,
    thermal_expansivity_solid_per_c: f64,
    area_change_fluid_to_solid: f64,
}

impl AreaExpansion {
    /// κ_F and κ_S in [0, ∞) (a phase with no thermal expansion is allowed), ΔA^{f-s} in [0, 1).
    pub fn new(
        thermal_expansivity_fluid_per_c: f64,
        thermal_expansivity_solid_per_c: f64,
        area_change_fluid_to_solid: f64,
    ) -> Result<Self, PhaseError> {
        let non_negative = |field: &'static str, v: f64, hi: f64| {
            if v.is_finite() && v >= 0.0 && v < hi {
                Ok(v)
            } else {
                Err(PhaseError::OutOfRange {
                    field,
                    value: v,
                    valid: format!("must be a finite number in [0, {hi})"),
                })
            }
        };
        Ok(Self {
            thermal_expansivity_fluid_per_c: non_negative(
                "thermal_expansivity_fluid_per_c",
                thermal_expansivity_fluid_per_c,
                f64::INFINITY,
            )?,
            thermal_expansivity_solid_per_c: non_negative(
                "thermal_expansivity_solid_per_c",
                thermal_expansivity_solid_per_c,
                f64::INFINITY,
            )?,
            area_change_fluid_to_solid: non_negative(
                "area_change_fluid_to_solid",
                area_change_fluid_to_solid,
                1.0,
            )?,
        })
    }

    /// True when κ_F = κ_S exactly: eq 1B then needs no integral of φs.
    pub fn equal_expansivities(&self) -> bool {
        self.thermal_expansivity_fluid_per_c == self.thermal_expansivity_solid_per_c
    }

    /// Eq 1B integrated from the reference temperature T0 (where A_eq = 1):
    ///
    /// ln A_eq(T)/A_eq(T0) = κ_F (T − T0) + (κ_S − κ_F) ∫_{T0}^{T} φs dT' − ΔA^{f-s} (φs(T) − φs(T0)).
    ///
    /// `phi_integral_c` is ∫_{T0}^{T} φs dT' (°C); it is not read when κ_F = κ_S.
    pub fn ln_relative_area(
        &self,
        temperature_c: f64,
        reference_c: f64,
        phi: f64,
        phi_reference: f64,
        phi_integral_c: f64,
    ) -> f64 {
        let mut ln = self.thermal_expansivity_fluid_per_c * (temperature_c - reference_c)
            - self.area_change_fluid_to_solid * (phi - phi_reference);
        if !self.equal_expansivities() {
            ln += (self.thermal_expansivity_solid_per_c - self.thermal_expansivity_fluid_per_c)
                * phi_integral_c;
        }
        ln
    }

    /// Eq 1C: κ'(T) = d ln A_eq/dT = κ_F (1 − φs) + κ_S φs − ΔA^{f-s} dφs/dT (1/°C).
    pub fn effective_expansivity_per_c(&self, phi: f64, d_phi_dt: f64) -> f64 {
        self.thermal_expansivity_fluid_per_c * (1.0 - phi)
            + self.thermal_expansivity_solid_per_c * phi
            - self.area_change_fluid_to_solid * d_phi_dt
    }
}

/// A_eq(T)/A_eq(T_ref) from eq 1B when κ_F = κ_S = κ:
/// ln A_eq(T)/A_eq(T_ref) = κ (T − T_ref) − ΔA^{f-s} (φs(T) − φs(T_ref)).
///
/// The general case κ_F ≠ κ_S needs ∫φs dT, which the `tension` layer's `EquilibriumArea`
/// integrates by quadrature and passes to [`AreaExpansion::ln_relative_area`].
///
/// ```
/// use phase::{Membrane, equilibrium_area::relative_equilibrium_area_equal_kappa};
/// let m = Membrane::from_mole_fraction(0.517).unwrap();
/// let a = relative_equilibrium_area_equal_kappa(&m, 34.0, 40.0, 0.005, 0.17).unwrap();
/// assert!((a - 0.95).abs() < 0.005); // SI section 2
/// ```
pub fn relative_equilibrium_area_equal_kappa(
    membrane: &dyn SolidFraction,
    temperature_c: f64,
    reference_c: f64,
    kappa_per_c: f64,
    delta_area_fluid_to_solid: f64,
) -> Result<f64, PhaseError> {
    let law = AreaExpansion::new(kappa_per_c, kappa_per_c, delta_area_fluid_to_solid)?;
    let phi = membrane.solid_area_fraction(temperature_c)?;
    let phi_ref = membrane.solid_area_fraction(reference_c)?;
    Ok(law
        .ln_relative_area(temperature_c, reference_c, phi, phi_ref, 0.0)
        .exp())
}
