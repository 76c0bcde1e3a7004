//! Relative equilibrium (zero-tension) membrane area for equal fluid and solid expansivities (eq 1B closed form).

use crate::{error::PhaseError, SolidFraction};

/// A_eq(T)/A_eq(T_ref) from eq 1B when κ_F = κ_S = κ:
/// ln A_eq(T)/A_eq(T_ref) = κ (T − T_ref) − ΔA^{f-s} (φs(T) − φs(T_ref)).
///
/// The general case κ_F ≠ κ_S needs a quadrature and lives in the `tension` crate.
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
    let phi = membrane.solid_area_fraction(temperature_c)?;
    let phi_ref = membrane.solid_area_fraction(reference_c)?;
    Ok(
        (kappa_per_c * (temperature_c - reference_c) - delta_area_fluid_to_solid * (phi - phi_ref))
            .exp(),
    )
}
