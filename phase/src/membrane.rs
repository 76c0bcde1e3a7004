//! A membrane of fixed overall composition on a liquidus model: φs(T) and dφs/dT.

use std::sync::Arc;

use crate::{
    composition::MolarMasses,
    error::PhaseError,
    liquidus::{LiquidusModel, MonotoneCubic},
    LeverRule, LiquidusTable,
};

/// φs(T) of one membrane composition: the interface the `tension` layer integrates over.
pub trait SolidFraction: Send + Sync {
    /// Solid area fraction φs at temperature T (°C); exactly 0 at and above the liquidus temperature.
    fn solid_area_fraction(&self, temperature_c: f64) -> Result<f64, PhaseError>;
    /// dφs/dT in 1/°C (≤ 0). Zero above the liquidus; at exactly T_liq the one-sided value from below (inside the
    /// two-phase region): dφs/dT jumps there from 0 to −c/((y − z) S_liq).
    fn d_solid_area_fraction_dt(&self, temperature_c: f64) -> Result<f64, PhaseError>;
    /// Temperature (°C) at which this composition enters the two-phase region on cooling.
    fn liquidus_temperature_c(&self) -> f64;
    /// Temperatures (°C, descending) where φs(T) is not smooth: the liquidus entry and the model's knots below it.
    fn breakpoints_c(&self) -> Vec<f64>;
    /// (lowest, highest) temperature at which the model can be evaluated; above the liquidus every T is fine.
    fn valid_range_c(&self) -> (f64, f64);
}

/// A binary DOPC/DPPC membrane: overall composition z_A, a liquidus model and the lever rule (eq S1).
#[derive(Debug, Clone)]
pub struct Membrane {
    z: f64,
    liquidus: Arc<dyn LiquidusModel>,
    lever: LeverRule,
    t_liquidus_c: f64,
}

impl Membrane {
    /// A membrane of DPPC mole fraction `z` on the given liquidus model and lever rule.
    ///
    /// Errors: z ≤ 0 or z ≥ y_A (no two-phase region on this tie-line model), or z outside the compositions the
    /// liquidus model covers.
    pub fn try_new(
        z: f64,
        liquidus: Arc<dyn LiquidusModel>,
        lever: LeverRule,
    ) -> Result<Self, PhaseError> {
        let y = lever.solidus_mole_fraction();
        if !(z.is_finite() && z > 0.0 && z < y) {
            return Err(PhaseError::OutOfRange {
                field: "dppc_mole_fraction",
                value: z,
                valid: format!("must be in (0, {y}) (below the solidus composition y_A = {y})"),
            });
        }
        let t_liquidus_c = liquidus.liquidus_temperature_c(z)?;
        Ok(Self {
            z,
            liquidus,
            lever,
            t_liquidus_c,
        })
    }

    /// Defaults: monotone liquidus on the embedded table, y_A = 0.95, c = 46.4/69.6.
    ///
    /// ```
    /// use phase::{Membrane, SolidFraction};
    /// let m = Membrane::from_mole_fraction(0.517).unwrap();
    /// let phi = m.solid_area_fraction(34.0).unwrap();
    /// assert!((phi - 0.12).abs() < 0.01); // SI section 2
    /// ```
    pub fn from_mole_fraction(z: f64) -> Result<Self, PhaseError> {
        Self::try_new(z, default_liquidus(), LeverRule::default())
    }

    /// Defaults as [`Membrane::from_mole_fraction`], composition in DPPC weight percent.
    pub fn from_wt_percent(dppc_wt_percent: f64) -> Result<Self, PhaseError> {
        Self::from_mole_fraction(MolarMasses::default().mole_fraction(dppc_wt_percent)?)
    }

    /// Overall DPPC mole fraction z_A.
    pub fn dppc_mole_fraction(&self) -> f64 {
        self.z
    }

    /// Solidus composition y_A.
    pub fn solidus_mole_fraction(&self) -> f64 {
        self.lever.solidus_mole_fraction()
    }

    /// Molar-area ratio c = A_S / A_L.
    pub fn molar_area_ratio(&self) -> f64 {
        self.lever.molar_area_ratio()
    }

    /// The liquidus model.
    pub fn liquidus(&self) -> &Arc<dyn LiquidusModel> {
        &self.liquidus
    }

    /// The lever rule.
    pub fn lever_rule(&self) -> &LeverRule {
        &self.lever
    }

    /// S_liq = dT/dx_A of the liquidus at x_A = z_A (K per unit mole fraction), as used in eq 9.
    pub fn liquidus_slope_k(&self) -> Result<f64, PhaseError> {
        Ok(1.0 / self.liquidus.d_fluid_mole_fraction_dt(self.t_liquidus_c)?)
    }

    /// Fluid composition x_A at T: the liquidus value inside the two-phase region, z above it.
    pub fn fluid_mole_fraction(&self, temperature_c: f64) -> Result<f64, PhaseError> {
        if !temperature_c.is_finite() {
            return Err(nonfinite_temperature(temperature_c));
        }
        if temperature_c >= self.t_liquidus_c {
            Ok(self.z)
        } else {
            self.liquidus.fluid_mole_fraction(temperature_c)
        }
    }
}

fn nonfinite_temperature(t: f64) -> PhaseError {
    PhaseError::OutOfRange {
        field: "temperature_c",
        value: t,
        valid: "must be a finite temperature in °C".into(),
    }
}

/// The default liquidus model: monotone cubic on the embedded table, built once.
pub fn default_liquidus() -> Arc<dyn LiquidusModel> {
    static MODEL: std::sync::OnceLock<Arc<dyn LiquidusModel>> = std::sync::OnceLock::new();
    MODEL
        .get_or_init(|| {
            Arc::new(
                MonotoneCubic::fit(&LiquidusTable::embedded())
                    .expect("the embedded table gives a valid monotone model (unit-tested)"),
            )
        })
        .clone()
}

impl SolidFraction for Membrane {
    fn solid_area_fraction(&self, temperature_c: f64) -> Result<f64, PhaseError> {
        let x = self.fluid_mole_fraction(temperature_c)?;
        Ok(self.lever.solid_area_fraction(self.z, x))
    }

    fn d_solid_area_fraction_dt(&self, temperature_c: f64) -> Result<f64, PhaseError> {
        if !temperature_c.is_finite() {
            return Err(nonfinite_temperature(temperature_c));
        }
        if temperature_c > self.t_liquidus_c {
            return Ok(0.0);
        }
        let x = self.liquidus.fluid_mole_fraction(temperature_c)?;
        let dx = self.liquidus.d_fluid_mole_fraction_dt(temperature_c)?;
        Ok(self.lever.d_solid_area_fraction_d_fluid(self.z, x) * dx)
    }

    fn liquidus_temperature_c(&self) -> f64 {
        self.t_liquidus_c
    }

    fn breakpoints_c(&self) -> Vec<f64> {
        let mut b = vec![self.t_liquidus_c];
        let mut knots: Vec<f64> = self
            .liquidus
            .knots_c()
            .into_iter()
            .filter(|&k| k < self.t_liquidus_c)
            .collect();
        knots.sort_by(|a, b| b.total_cmp(a));
        b.extend(knots);
        b
    }

    fn valid_range_c(&self) -> (f64, f64) {
        self.liquidus.valid_range_c()
    }
}
