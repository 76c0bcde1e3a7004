//! Physical properties of the membrane and its surroundings (Table 1 of the paper).

use crate::error::{non_negative, positive, TensionError};
use phase::equilibrium_area::AreaExpansion;

/// Physical property data of Table 1, with units in the field names.
///
/// `Default` gives the paper's values. Two quantities that the paper uses implicitly are explicit
/// here: the molar volume of water `V_w` and the temperature at which the osmotic permeability
/// `P_f` is converted into the hydraulic permeability ℘/ρ = P_f V_w / (R T) (see
/// [`crate::relaxation`]).
///
/// ```
/// use tension::PhysicalProperties;
/// let p = PhysicalProperties::default();
/// assert_eq!(p.area_modulus_mn_per_m, 237.0);
/// assert!((p.molar_area_ratio() - 46.4 / 69.6).abs() < 1e-15);
/// p.validate().unwrap();
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PhysicalProperties {
    /// κ_F, thermal area expansivity of the fluid phase (1/°C), eq 1A. Table 1: 0.005.
    pub thermal_expansivity_fluid_per_c: f64,
    /// κ_S, thermal area expansivity of the solid phase (1/°C). Table 1: 0.005.
    pub thermal_expansivity_solid_per_c: f64,
    /// K_a, area expansion modulus (mN/m), eq 2A. Table 1: 237.
    pub area_modulus_mn_per_m: f64,
    /// P_f, osmotic water permeability of the bilayer (µm/s). Table 1: 42.
    pub water_permeability_um_per_s: f64,
    /// ΔA^{f-s}, fractional area change from fluid to solid (dimensionless), eq 1B. Table 1: 0.17.
    pub area_change_fluid_to_solid: f64,
    /// A_S, area per lipid in the solid phase (Å²). Table 1: 46.4.
    pub solid_molecular_area_a2: f64,
    /// A_F, area per lipid in the fluid phase (Å²). Table 1: 69.6.
    pub fluid_molecular_area_a2: f64,
    /// B, bending modulus (k_BT). Table 1: 25.
    pub bending_modulus_kbt: f64,
    /// σ, line energy of the solid-fluid boundary (k_BT/nm). Table 1: 1.
    pub line_energy_kbt_per_nm: f64,
    /// V_w, molar volume of water (cm³/mol): 18.0.
    pub water_molar_volume_cm3_per_mol: f64,
    /// Temperature (°C) at which ℘/ρ = P_f V_w/(R T) is evaluated: 25 reproduces the paper's k''.
    pub permeation_temperature_c: f64,
}

impl Default for PhysicalProperties {
    fn default() -> Self {
        Self {
            thermal_expansivity_fluid_per_c: 0.005,
            thermal_expansivity_solid_per_c: 0.005,
            area_modulus_mn_per_m: 237.0,
            water_permeability_um_per_s: 42.0,
            area_change_fluid_to_solid: 0.17,
            solid_molecular_area_a2: 46.4,
            fluid_molecular_area_a2: 69.6,
            bending_modulus_kbt: 25.0,
            line_energy_kbt_per_nm: 1.0,
            water_molar_volume_cm3_per_mol: 18.0,
            permeation_temperature_c: 25.0,
        }
    }
}

impl PhysicalProperties {
    /// Check that every value is finite and positive, except the expansivities κ_F, κ_S and
    /// ΔA^{f-s}, which may also be 0 (a phase without thermal expansion, a transition without
    /// area change) but not negative (a membrane that expands on cooling is outside this model);
    /// ΔA^{f-s} < 1, and the permeation temperature above absolute zero.
    pub fn validate(&self) -> Result<(), TensionError> {
        non_negative(
            "thermal_expansivity_fluid_per_c",
            self.thermal_expansivity_fluid_per_c,
        )?;
        non_negative(
            "thermal_expansivity_solid_per_c",
            self.thermal_expansivity_solid_per_c,
        )?;
        positive("area_modulus_mn_per_m", self.area_modulus_mn_per_m)?;
        positive(
            "water_permeability_um_per_s",
            self.water_permeability_um_per_s,
        )?;
        non_negative(
            "area_change_fluid_to_solid",
            self.area_change_fluid_to_solid,
        )?;
        if self.area_change_fluid_to_solid >= 1.0 {
            return Err(TensionError::InvalidParameter {
                field: "area_change_fluid_to_solid",
                value: self.area_change_fluid_to_solid,
                valid: "in [0, 1)",
            });
        }
        positive("solid_molecular_area_a2", self.solid_molecular_area_a2)?;
        positive("fluid_molecular_area_a2", self.fluid_molecular_area_a2)?;
        positive("bending_modulus_kbt", self.bending_modulus_kbt)?;
        positive("line_energy_kbt_per_nm", self.line_energy_kbt_per_nm)?;
        positive(
            "water_molar_volume_cm3_per_mol",
            self.water_molar_volume_cm3_per_mol,
        )?;
        let t = self.permeation_temperature_c;
        if !(t.is_finite() && t > -273.15) {
            return Err(TensionError::InvalidParameter {
                field: "permeation_temperature_c",
                value: t,
                valid: "finite and > -273.15",
            });
        }
        Ok(())
    }

    /// κ_F, κ_S and ΔA^{f-s}: the constants of eqs 1B-1C, for `phase`'s formulas.
    ///
    /// ```
    /// use tension::PhysicalProperties;
    /// let law = PhysicalProperties::default().area_expansion().unwrap();
    /// assert!(law.equal_expansivities());
    /// ```
    pub fn area_expansion(&self) -> Result<AreaExpansion, TensionError> {
        Ok(AreaExpansion::new(
            self.thermal_expansivity_fluid_per_c,
            self.thermal_expansivity_solid_per_c,
            self.area_change_fluid_to_solid,
        )?)
    }

    /// c = A_S/A_F, the molar area ratio of the lever rule (eq S1, eq 9).
    pub fn molar_area_ratio(&self) -> f64 {
        self.solid_molecular_area_a2 / self.fluid_molecular_area_a2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_defaults_validate() {
        PhysicalProperties::default().validate().unwrap();
    }

    #[test]
    fn negative_modulus_is_rejected_with_its_name() {
        let p = PhysicalProperties {
            area_modulus_mn_per_m: -1.0,
            ..Default::default()
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(
            e.contains("area_modulus_mn_per_m") && e.contains("-1"),
            "{e}"
        );
    }

    #[test]
    fn nan_permeability_is_rejected() {
        let p = PhysicalProperties {
            water_permeability_um_per_s: f64::NAN,
            ..Default::default()
        };
        assert!(p.validate().is_err());
    }
}
