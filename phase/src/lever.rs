//! The inverse lever-arm rule for the solid area fraction (eq S1).

use crate::error::{check_open, PhaseError};

/// Solid (solidus) DPPC mole fraction y_A of the default model: nearly pure DPPC (SI section 2).
pub const DEFAULT_SOLIDUS_MOLE_FRACTION: f64 = 0.95;
/// Area per lipid in the solid phase, Å² (Table 1).
pub const SOLID_AREA_PER_LIPID_A2: f64 = 46.4;
/// Area per lipid in the fluid phase, Å² (Table 1).
pub const FLUID_AREA_PER_LIPID_A2: f64 = 69.6;

/// The solidus composition and the molar-area ratio c = A_S/A_L that turn a tie line into an area fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeverRule {
    solidus_mole_fraction: f64,
    molar_area_ratio: f64,
}

impl Default for LeverRule {
    /// y_A = 0.95 and c = 46.4/69.6 (SI section 2, Table 1).
    fn default() -> Self {
        Self {
            solidus_mole_fraction: DEFAULT_SOLIDUS_MOLE_FRACTION,
            molar_area_ratio: SOLID_AREA_PER_LIPID_A2 / FLUID_AREA_PER_LIPID_A2,
        }
    }
}

impl LeverRule {
    /// A lever rule with solidus composition y_A in (0, 1] and molar-area ratio c > 0.
    pub fn try_new(solidus_mole_fraction: f64, molar_area_ratio: f64) -> Result<Self, PhaseError> {
        if !(solidus_mole_fraction.is_finite()
            && solidus_mole_fraction > 0.0
            && solidus_mole_fraction <= 1.0)
        {
            return Err(PhaseError::OutOfRange {
                field: "solidus_mole_fraction",
                value: solidus_mole_fraction,
                valid: "must be a finite number in (0, 1]".into(),
            });
        }
        check_open("molar_area_ratio", molar_area_ratio, 0.0, f64::INFINITY)?;
        Ok(Self {
            solidus_mole_fraction,
            molar_area_ratio,
        })
    }

    /// The solidus composition y_A.
    pub fn solidus_mole_fraction(&self) -> f64 {
        self.solidus_mole_fraction
    }

    /// The molar-area ratio c = A_S / A_L.
    pub fn molar_area_ratio(&self) -> f64 {
        self.molar_area_ratio
    }

    /// Solid area fraction from the tie line (eq S1):
    /// φs = (1 + (1/c)(z − y)/(x − z))⁻¹ = c(z − x) / (c(z − x) + (y − z)) for x < z < y, and 0 for x ≥ z.
    ///
    /// `overall` is z_A, `fluid` is x_A. The caller guarantees z in (0, y).
    ///
    /// ```
    /// let lever = phase::LeverRule::default();
    /// let phi = lever.solid_area_fraction(0.517, 0.432);
    /// assert!((phi - 0.12).abs() < 0.01); // SI section 2 example at 34 °C
    /// ```
    pub fn solid_area_fraction(&self, overall: f64, fluid: f64) -> f64 {
        self.solid_area_fraction_of_depletion(overall, overall - fluid)
    }

    /// Eq S1 written with the fluid's depletion δ = z_A − x_A (≥ 0 inside the two-phase region):
    /// φs = cδ / (cδ + (y − z)), and 0 for δ ≤ 0. A caller that knows δ directly (a straight
    /// liquidus: δ = (T_liq − T)/S_liq) avoids the rounding of forming x_A first.
    ///
    /// ```
    /// let lever = phase::LeverRule::default();
    /// assert_eq!(lever.solid_area_fraction_of_depletion(0.517, 0.517 - 0.432),
    ///            lever.solid_area_fraction(0.517, 0.432));
    /// ```
    pub fn solid_area_fraction_of_depletion(&self, overall: f64, depletion: f64) -> f64 {
        if depletion <= 0.0 {
            return 0.0;
        }
        let a = self.molar_area_ratio * depletion;
        a / (a + (self.solidus_mole_fraction - overall))
    }

    /// ∂φs/∂x_A at fixed z: −c(y − z) / (c(z − x) + (y − z))², finite as x → z, where it tends to −c/(y − z).
    pub fn d_solid_area_fraction_d_fluid(&self, overall: f64, fluid: f64) -> f64 {
        self.d_solid_area_fraction_d_fluid_of_depletion(overall, overall - fluid)
    }

    /// ∂φs/∂x_A at fixed z as a function of the depletion δ = z − x: −c(y − z) / (cδ + (y − z))²
    /// (δ < 0 is taken as 0, the one-sided value at the liquidus).
    pub fn d_solid_area_fraction_d_fluid_of_depletion(&self, overall: f64, depletion: f64) -> f64 {
        let c = self.molar_area_ratio;
        let ys = self.solidus_mole_fraction - overall;
        let den = c * depletion.max(0.0) + ys;
        -c * ys / (den * den)
    }

    /// Fraction of the lipid molecules that are in the solid, n_s/n = (z − x)/(y − x) (mass balance on the tie line).
    pub fn solid_mole_fraction_of_lipids(&self, overall: f64, fluid: f64) -> f64 {
        if fluid >= overall {
            return 0.0;
        }
        (overall - fluid) / (self.solidus_mole_fraction - fluid)
    }
}
