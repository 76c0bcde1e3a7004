//! Composition units of a binary DPPC/DOPC mixture: weight percent and mole fraction.
//!
//! The mole fraction of component A with weight fraction w is
//! z_A = (w/M_A) / (w/M_A + (1 − w)/M_B).

use crate::error::{check_open, PhaseError};

/// Molar mass of DPPC, g/mol.
pub const DPPC_MOLAR_MASS_G_PER_MOL: f64 = 734.04;
/// Molar mass of DOPC, g/mol.
pub const DOPC_MOLAR_MASS_G_PER_MOL: f64 = 786.11;

/// Molar masses of the crystallising component A (DPPC) and of the fluid component B (DOPC).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MolarMasses {
    /// Molar mass of the crystallising component (DPPC by default), g/mol.
    pub crystallizing_g_per_mol: f64,
    /// Molar mass of the other component (DOPC by default), g/mol.
    pub fluid_g_per_mol: f64,
}

impl Default for MolarMasses {
    fn default() -> Self {
        Self {
            crystallizing_g_per_mol: DPPC_MOLAR_MASS_G_PER_MOL,
            fluid_g_per_mol: DOPC_MOLAR_MASS_G_PER_MOL,
        }
    }
}

impl MolarMasses {
    /// Validated molar masses (both finite and positive).
    pub fn try_new(crystallizing_g_per_mol: f64, fluid_g_per_mol: f64) -> Result<Self, PhaseError> {
        check_open(
            "crystallizing_molar_mass_g_per_mol",
            crystallizing_g_per_mol,
            0.0,
            f64::INFINITY,
        )?;
        check_open(
            "fluid_molar_mass_g_per_mol",
            fluid_g_per_mol,
            0.0,
            f64::INFINITY,
        )?;
        Ok(Self {
            crystallizing_g_per_mol,
            fluid_g_per_mol,
        })
    }

    /// Weight percent (0..=100) of the crystallising component to its mole fraction.
    ///
    /// ```
    /// use phase::composition::MolarMasses;
    /// let z = MolarMasses::default().mole_fraction(50.0).unwrap();
    /// assert!((z - 0.517).abs() < 5e-4); // SI section 2: 50 wt% DPPC is z_A = 0.517
    /// ```
    pub fn mole_fraction(&self, wt_percent: f64) -> Result<f64, PhaseError> {
        if !(wt_percent.is_finite() && (0.0..=100.0).contains(&wt_percent)) {
            return Err(PhaseError::OutOfRange {
                field: "dppc_wt_percent",
                value: wt_percent,
                valid: "must be a finite number in [0, 100]".into(),
            });
        }
        let na = wt_percent / self.crystallizing_g_per_mol;
        let nb = (100.0 - wt_percent) / self.fluid_g_per_mol;
        Ok(na / (na + nb))
    }

    /// Mole fraction (0..=1) of the crystallising component to its weight percent.
    ///
    /// ```
    /// use phase::composition::MolarMasses;
    /// let m = MolarMasses::default();
    /// let w = m.wt_percent(m.mole_fraction(30.0).unwrap()).unwrap();
    /// assert!((w - 30.0).abs() < 1e-12);
    /// ```
    pub fn wt_percent(&self, mole_fraction: f64) -> Result<f64, PhaseError> {
        if !(mole_fraction.is_finite() && (0.0..=1.0).contains(&mole_fraction)) {
            return Err(PhaseError::OutOfRange {
                field: "dppc_mole_fraction",
                value: mole_fraction,
                valid: "must be a finite number in [0, 1]".into(),
            });
        }
        let ma = mole_fraction * self.crystallizing_g_per_mol;
        let mb = (1.0 - mole_fraction) * self.fluid_g_per_mol;
        Ok(100.0 * ma / (ma + mb))
    }
}

/// Weight percent of DPPC to DPPC mole fraction with the default molar masses.
pub fn wt_percent_to_mole_fraction(wt_percent: f64) -> Result<f64, PhaseError> {
    MolarMasses::default().mole_fraction(wt_percent)
}

/// DPPC mole fraction to weight percent with the default molar masses.
pub fn mole_fraction_to_wt_percent(mole_fraction: f64) -> Result<f64, PhaseError> {
    MolarMasses::default().wt_percent(mole_fraction)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// SI section 2: "an overall DPPC composition of 50 wt% (mole fraction z_A = 0.517)".
    #[test]
    fn si_example_50wt_is_0p517() {
        let z = wt_percent_to_mole_fraction(50.0).unwrap();
        assert!((z - 0.517).abs() < 5e-4, "{z}");
    }

    #[test]
    fn out_of_range_weight_names_field() {
        let e = wt_percent_to_mole_fraction(120.0).unwrap_err().to_string();
        assert!(
            e.contains("dppc_wt_percent") && e.contains("120") && e.contains("[0, 100]"),
            "{e}"
        );
        assert!(wt_percent_to_mole_fraction(f64::NAN).is_err());
    }

    proptest! {
        #[test]
        fn weight_mole_round_trip(w in 0.0f64..=100.0) {
            let z = wt_percent_to_mole_fraction(w).unwrap();
            prop_assert!((0.0..=1.0).contains(&z));
            let back = mole_fraction_to_wt_percent(z).unwrap();
            prop_assert!((back - w).abs() < 1e-10);
        }
    }
}
