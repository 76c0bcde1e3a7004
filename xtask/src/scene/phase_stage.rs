//! The `[phase]` section: φs, dφs/dT, x_A and A_eq at a list of temperatures.

use serde::{Deserialize, Serialize};

use phase::{equilibrium_area::relative_equilibrium_area_equal_kappa, Membrane, SolidFraction};

use super::Ctx;
use crate::error::XtaskError;

/// `[phase]`: temperatures at which to evaluate the phase diagram.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseSection {
    /// Temperatures, °C (at least one).
    pub temperatures_c: Vec<f64>,
    /// Reference temperature where A_eq = 1, °C (default 40, where vesicles become spherical).
    pub reference_temperature_c: Option<f64>,
    /// Thermal area expansivity κ_F = κ_S, 1/°C (default 0.005, Table 1).
    pub kappa_per_c: Option<f64>,
    /// Fractional area change on solidification ΔA^{f-s} (default 0.17, Table 1).
    pub delta_area_fluid_to_solid: Option<f64>,
}

/// One evaluated temperature.
#[derive(Debug, Clone, Serialize)]
pub struct PhasePoint {
    /// Temperature, °C.
    pub temperature_c: f64,
    /// DPPC mole fraction of the fluid x_A.
    pub fluid_mole_fraction: f64,
    /// Solid area fraction φs (eq S1).
    pub solid_area_fraction: f64,
    /// dφs/dT, 1/°C (one-sided from below at the liquidus).
    pub d_solid_area_fraction_dt: f64,
    /// A_eq(T)/A_eq(T_ref) from eq 1B with κ_F = κ_S.
    pub equilibrium_area: f64,
}

/// Output of the `[phase]` stage.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseOutput {
    /// Liquidus model used.
    pub liquidus_model: String,
    /// Overall DPPC mole fraction z_A.
    pub dppc_mole_fraction: f64,
    /// Temperature at which the membrane enters the two-phase region, °C.
    pub liquidus_temperature_c: f64,
    /// Liquidus slope dT/dx_A at z_A, K per unit mole fraction.
    pub liquidus_slope_k: f64,
    /// The evaluated temperatures.
    pub points: Vec<PhasePoint>,
}

impl PhaseSection {
    /// Validates and evaluates.
    pub(crate) fn run(&self, ctx: &Ctx, m: &Membrane) -> Result<PhaseOutput, XtaskError> {
        if self.temperatures_c.is_empty() {
            return Err(ctx.invalid(
                "phase.temperatures_c",
                "[]",
                "give at least one temperature",
            ));
        }
        let t_ref = ctx.in_closed(
            "phase.reference_temperature_c",
            self.reference_temperature_c.unwrap_or(40.0),
            -50.0,
            150.0,
        )?;
        let kappa = ctx.in_closed(
            "phase.kappa_per_c",
            self.kappa_per_c.unwrap_or(0.005),
            0.0,
            1.0,
        )?;
        let da = ctx.in_closed(
            "phase.delta_area_fluid_to_solid",
            self.delta_area_fluid_to_solid.unwrap_or(0.17),
            0.0,
            1.0,
        )?;
        let (lo, _) = m.valid_range_c();
        let check_t = |key: String, t: f64| -> Result<f64, XtaskError> {
            let tl = m.liquidus_temperature_c();
            if !t.is_finite() || t > 150.0 || (t < tl && t < lo) {
                return Err(ctx.invalid(
                    &key,
                    t,
                    format!(
                        "must be a finite temperature in [{lo:.2}, 150] °C (the liquidus model `{}` is valid from \
                         {lo:.2} °C; above the liquidus at {tl:.2} °C any temperature is fluid)",
                        m.liquidus().name()
                    ),
                ));
            }
            Ok(t)
        };
        check_t("phase.reference_temperature_c".into(), t_ref)?;
        let mut points = Vec::with_capacity(self.temperatures_c.len());
        for (i, &t) in self.temperatures_c.iter().enumerate() {
            let key = format!("phase.temperatures_c[{i}]");
            let t = check_t(key.clone(), t)?;
            let wrap = |e: phase::PhaseError| ctx.invalid(&key, t, e.to_string());
            points.push(PhasePoint {
                temperature_c: t,
                fluid_mole_fraction: m.fluid_mole_fraction(t).map_err(wrap)?,
                solid_area_fraction: m.solid_area_fraction(t).map_err(wrap)?,
                d_solid_area_fraction_dt: m.d_solid_area_fraction_dt(t).map_err(wrap)?,
                equilibrium_area: relative_equilibrium_area_equal_kappa(m, t, t_ref, kappa, da)
                    .map_err(wrap)?,
            });
        }
        Ok(PhaseOutput {
            liquidus_model: m.liquidus().name().to_string(),
            dppc_mole_fraction: m.dppc_mole_fraction(),
            liquidus_temperature_c: m.liquidus_temperature_c(),
            liquidus_slope_k: m.liquidus_slope_k()?,
            points,
        })
    }
}

impl PhaseOutput {
    /// Human-readable table.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "phase: z_A = {:.4}, liquidus `{}` at {:.2} °C (slope {:.2} K per unit mole fraction)\n",
            self.dppc_mole_fraction, self.liquidus_model, self.liquidus_temperature_c, self.liquidus_slope_k
        );
        s.push_str("  T (°C)    x_A      φs       dφs/dT (1/°C)   A_eq/A_eq(ref)\n");
        for p in &self.points {
            s.push_str(&format!(
                "  {:6.2}   {:.4}   {:.4}   {:+.6}       {:.5}\n",
                p.temperature_c,
                p.fluid_mole_fraction,
                p.solid_area_fraction,
                p.d_solid_area_fraction_dt,
                p.equilibrium_area
            ));
        }
        s
    }
}
