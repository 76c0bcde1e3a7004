//! The relaxation rate k'' of eq 6, from water permeation driven by the Laplace pressure.
//!
//! # Derivation of the factor 16π
//! Laplace (eq 3): ΔP = 2τ/R. Water leaves at the rate of eq 4, dV/dt = −A (℘/ρ) ΔP. For a sphere
//! A = 4πR², so A/R = 2√π A^{1/2}, and dV = A^{1/2} dA / (4√π). Hence
//!
//! A^{1/2}/(4√π) · dA/dt = −(℘/ρ) · 2τ · 2√π A^{1/2}  ⇒  dA/dt = −16π (℘/ρ) τ = −16π (℘/ρ) K_a (A' − 1).
//!
//! With A' = A/A_eq and (1/A_eq) dA_eq/dt = κ' dT/dt (eq 1B),
//! dA'/dt = (1/A_eq) dA/dt − A' κ' dT/dt = −k''(A' − 1) − A' κ' dT/dt, which is eq 5 with
//! k'' = 16π (℘/ρ) K_a / A_eq (eq 6). For A_eq = πD² this is k'' = 16 (℘/ρ) K_a / D².
//!
//! # Hydraulic permeability
//! ℘/ρ (volume flux per area per pressure, m/(Pa·s)) follows from the osmotic permeability P_f of
//! Table 1 as ℘/ρ = P_f V_w / (R_gas T), with V_w = 18.0 cm³/mol. At T = 25 °C this gives
//! ℘/ρ = 3.05e-13 m/(Pa·s) and reproduces the paper's k'' = 0.0116, 0.0013, 0.00046 s⁻¹ for
//! D = 10, 30, 50 µm.

use crate::error::{positive, TensionError};
use crate::properties::PhysicalProperties;

/// Gas constant R (J/(mol·K)).
pub const GAS_CONSTANT_J_PER_MOL_K: f64 = 8.314_462_618;

/// ℘/ρ = P_f V_w / (R T) in m/(Pa·s), at the properties' permeation temperature.
///
/// ```
/// let p = tension::PhysicalProperties::default();
/// let lp = tension::relaxation::hydraulic_permeability_m_per_pa_s(&p);
/// assert!((lp - 3.05e-13).abs() < 0.01e-13);
/// ```
pub fn hydraulic_permeability_m_per_pa_s(props: &PhysicalProperties) -> f64 {
    let p_f = props.water_permeability_um_per_s * 1e-6; // m/s
    let v_w = props.water_molar_volume_cm3_per_mol * 1e-6; // m³/mol
    let t_k = props.permeation_temperature_c + 273.15;
    p_f * v_w / (GAS_CONSTANT_J_PER_MOL_K * t_k)
}

/// k'' of eq 6 (1/s) for a spherical vesicle of diameter `diameter_um` (A_eq = πD²).
///
/// ```
/// let p = tension::PhysicalProperties::default();
/// let k = tension::relaxation_rate_per_s(&p, 30.0).unwrap();
/// assert!((k - 0.0013).abs() < 0.00005); // paper: 0.0013 s⁻¹
/// ```
pub fn relaxation_rate_per_s(
    props: &PhysicalProperties,
    diameter_um: f64,
) -> Result<f64, TensionError> {
    props.validate()?;
    let d = positive("diameter_um", diameter_um)? * 1e-6;
    let area = std::f64::consts::PI * d * d;
    let k_a = props.area_modulus_mn_per_m * 1e-3; // N/m
    Ok(16.0 * std::f64::consts::PI * hydraulic_permeability_m_per_pa_s(props) * k_a / area)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k(d: f64) -> f64 {
        relaxation_rate_per_s(&PhysicalProperties::default(), d).unwrap()
    }

    /// Paper, text after eq 6: k'' = 0.0116, 0.0013, 0.00046 s⁻¹ for D = 10, 30, 50 µm.
    #[test]
    fn k_double_prime_matches_paper_digits() {
        assert!((k(10.0) - 0.0116).abs() < 0.00005, "{}", k(10.0));
        assert!((k(30.0) - 0.0013).abs() < 0.00005, "{}", k(30.0));
        assert!((k(50.0) - 0.00046).abs() < 0.000005, "{}", k(50.0));
    }

    /// Paper: 1/k'' = 86 s (10 µm) and 36 min (50 µm).
    #[test]
    fn relaxation_times_match_paper() {
        assert!((1.0 / k(10.0) - 86.0).abs() < 0.5, "{}", 1.0 / k(10.0));
        assert!((1.0 / k(50.0) / 60.0 - 36.0).abs() < 0.5);
    }

    /// eq 6: k'' ∝ 1/A_eq ∝ 1/D².
    #[test]
    fn k_double_prime_scales_as_inverse_area() {
        assert!((k(10.0) / k(20.0) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn zero_diameter_is_an_error() {
        let e = relaxation_rate_per_s(&PhysicalProperties::default(), 0.0).unwrap_err();
        assert!(e.to_string().contains("diameter_um"));
    }
}
