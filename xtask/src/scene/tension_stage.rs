//! The `[vesicle]`, `[cooling]`, `[tension]` and `[properties]` sections: the tension history of eq 5.

use std::sync::Arc;

use serde::Deserialize;

use phase::Membrane;
use tension::{
    CoolingProgram, LiquidusData, LysisModel, Method, ModelOptions, PermeabilityModel,
    PhysicalProperties, RelaxationArea, SolverOptions, TensionProblem, TensionSummary,
};

use super::Ctx;
use crate::error::XtaskError;

/// `[vesicle]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VesicleSection {
    /// Vesicle diameter, µm, in (0, 10⁴] (tension stage).
    pub diameter_um: Option<f64>,
    /// Target reduced volume v̄ = √(36π) V/A^{3/2}, in (0, 1) (vesicle minimisation).
    pub reduced_volume: Option<f64>,
    /// A held reduced tension τR²/B, in [0, 10⁸], instead of `reduced_volume` (vesicle minimisation in the tension
    /// ensemble).
    pub reduced_tension: Option<f64>,
    /// A held tension, mN/m, in [0, 100], instead of `reduced_volume` (needs `diameter_um`; B from
    /// `elasticity.bending_kt`).
    pub tension_mn_per_m: Option<f64>,
}

impl VesicleSection {
    /// Whether a vesicle minimisation target (v̄ or a tension) is given.
    pub(crate) fn has_minimisation_target(&self) -> bool {
        self.reduced_volume.is_some()
            || self.reduced_tension.is_some()
            || self.tension_mn_per_m.is_some()
    }
}

/// `[cooling]`: a linear ramp by default; `hold_c` adds a hold (ramp then hold), `tail_time_constant_minutes`
/// an exponential tail toward `end_c` (or `hold_c`), `table` replaces everything by a user table T(t).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoolingSection {
    /// Cooling rate, °C/min (default 0.3).
    pub rate_c_per_min: Option<f64>,
    /// Start temperature, °C (default 40: a zero-tension sphere there).
    pub start_c: Option<f64>,
    /// End temperature of a ramp, °C (default 22).
    pub end_c: Option<f64>,
    /// Hold temperature, °C (ramp to it, then hold).
    pub hold_c: Option<f64>,
    /// Hold duration, minutes (default 60 with `hold_c`).
    pub hold_minutes: Option<f64>,
    /// Time constant of an exponential tail toward the final temperature, minutes.
    pub tail_time_constant_minutes: Option<f64>,
    /// Duration of the tail, minutes (default 5 time constants).
    pub tail_minutes: Option<f64>,
    /// A table of `[time_s, temperature_c]` rows, piecewise linear; replaces the ramp keys.
    pub table: Option<Vec<Vec<f64>>>,
}

/// `[tension]`: solver and model switches.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensionSection {
    /// Relative tolerance, [1e-13, 1e-2] (default 1e-8).
    pub rtol: Option<f64>,
    /// `"rodas4"` (default), `"dopri5"` or `"convolution"`.
    pub method: Option<String>,
    /// History rows (default 181).
    pub output_points: Option<usize>,
    /// k'' from the current A_eq instead of the initial one (default false).
    pub current_area_relaxation: Option<bool>,
    /// Solid-phase water permeability, µm/s: turns on ℘ = φs ℘_s + (1 − φs) ℘_f.
    pub solid_permeability_um_per_s: Option<f64>,
    /// Lysis tension, mN/m: turns on venting (7-10 mN/m measured).
    pub lysis_tension_mn_per_m: Option<f64>,
    /// Tension right after venting, mN/m (default 0).
    pub residual_tension_mn_per_m: Option<f64>,
}

/// `[properties]`: overrides of Table 1.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropertiesSection {
    /// κ_F, 1/°C.
    pub thermal_expansivity_fluid_per_c: Option<f64>,
    /// κ_S, 1/°C.
    pub thermal_expansivity_solid_per_c: Option<f64>,
    /// K_a, mN/m.
    pub area_modulus_mn_per_m: Option<f64>,
    /// P_f, µm/s.
    pub water_permeability_um_per_s: Option<f64>,
    /// ΔA^{f-s}.
    pub area_change_fluid_to_solid: Option<f64>,
    /// Temperature for ℘/ρ = P_f V_w/(R T), °C.
    pub permeation_temperature_c: Option<f64>,
}

impl PropertiesSection {
    pub(crate) fn build(&self, ctx: &Ctx) -> Result<PhysicalProperties, XtaskError> {
        let mut p = PhysicalProperties::default();
        let set = |slot: &mut f64,
                   v: Option<f64>,
                   key: &str,
                   lo: f64,
                   hi: f64|
         -> Result<(), XtaskError> {
            if let Some(v) = v {
                *slot = ctx.in_closed(key, v, lo, hi)?;
            }
            Ok(())
        };
        set(
            &mut p.thermal_expansivity_fluid_per_c,
            self.thermal_expansivity_fluid_per_c,
            "properties.thermal_expansivity_fluid_per_c",
            0.0,
            0.1,
        )?;
        set(
            &mut p.thermal_expansivity_solid_per_c,
            self.thermal_expansivity_solid_per_c,
            "properties.thermal_expansivity_solid_per_c",
            0.0,
            0.1,
        )?;
        set(
            &mut p.area_modulus_mn_per_m,
            self.area_modulus_mn_per_m,
            "properties.area_modulus_mn_per_m",
            1.0,
            1e4,
        )?;
        set(
            &mut p.water_permeability_um_per_s,
            self.water_permeability_um_per_s,
            "properties.water_permeability_um_per_s",
            1e-6,
            1e4,
        )?;
        set(
            &mut p.area_change_fluid_to_solid,
            self.area_change_fluid_to_solid,
            "properties.area_change_fluid_to_solid",
            0.0,
            0.9,
        )?;
        set(
            &mut p.permeation_temperature_c,
            self.permeation_temperature_c,
            "properties.permeation_temperature_c",
            -20.0,
            100.0,
        )?;
        p.validate()
            .map_err(|e| ctx.invalid("properties", "", e.to_string()))?;
        Ok(p)
    }
}

/// Everything the tension stage needs, validated.
pub(crate) struct TensionInputs<'a> {
    pub vesicle: Option<&'a VesicleSection>,
    pub cooling: Option<&'a CoolingSection>,
    pub tension: Option<&'a TensionSection>,
    pub properties: Option<&'a PropertiesSection>,
}

impl TensionInputs<'_> {
    /// Validates and solves.
    pub(crate) fn run(&self, ctx: &Ctx, membrane: &Membrane) -> Result<TensionSummary, XtaskError> {
        let d = self.vesicle.and_then(|v| v.diameter_um).ok_or_else(|| {
            ctx.invalid(
                "vesicle.diameter_um",
                "missing",
                "the tension stage needs the vesicle diameter in µm, in (0, 10000]",
            )
        })?;
        let d = if d.is_finite() && d > 0.0 && d <= 1e4 {
            d
        } else {
            return Err(ctx.invalid(
                "vesicle.diameter_um",
                d,
                "must be a finite diameter in (0, 10000] µm",
            ));
        };
        let props = self
            .properties
            .map(|p| p.build(ctx))
            .transpose()?
            .unwrap_or_default();
        let cooling = self.cooling_program(ctx)?;
        let t = self.tension.cloned().unwrap_or_default();
        let rtol = ctx.in_closed("tension.rtol", t.rtol.unwrap_or(1e-8), 1e-13, 1e-2)?;
        let method = match t.method.as_deref().unwrap_or("rodas4") {
            "rodas4" => Method::Rodas4,
            "dopri5" => Method::Dopri5,
            "convolution" => Method::Convolution,
            other => {
                return Err(ctx.invalid(
                    "tension.method",
                    format!("\"{other}\""),
                    "must be \"rodas4\", \"dopri5\" or \"convolution\"",
                ))
            }
        };
        let output_points = t.output_points.unwrap_or(181);
        if !(2..=100_000).contains(&output_points) {
            return Err(ctx.invalid(
                "tension.output_points",
                output_points,
                "must be in [2, 100000]",
            ));
        }
        let mut model = ModelOptions::default();
        if t.current_area_relaxation.unwrap_or(false) {
            model.relaxation_area = RelaxationArea::Current;
        }
        if let Some(ps) = t.solid_permeability_um_per_s {
            model.permeability = PermeabilityModel::Mixed {
                solid_um_per_s: ctx.in_closed(
                    "tension.solid_permeability_um_per_s",
                    ps,
                    0.0,
                    1e4,
                )?,
            };
        }
        if let Some(l) = t.lysis_tension_mn_per_m {
            let lysis = ctx.in_open("tension.lysis_tension_mn_per_m", l, 0.0, 1e4)?;
            let residual = t.residual_tension_mn_per_m.unwrap_or(0.0);
            if !(residual.is_finite() && residual >= 0.0 && residual < lysis) {
                return Err(ctx.invalid(
                    "tension.residual_tension_mn_per_m",
                    residual,
                    format!("must be in [0, {lysis}) (below the lysis tension)"),
                ));
            }
            model.lysis = Some(LysisModel {
                lysis_tension_mn_per_m: lysis,
                residual_tension_mn_per_m: residual,
            });
        } else if let Some(r) = t.residual_tension_mn_per_m {
            return Err(ctx.invalid(
                "tension.residual_tension_mn_per_m",
                r,
                "needs `tension.lysis_tension_mn_per_m` (lysis is off without it)",
            ));
        }
        if method == Method::Convolution && !model.constant_relaxation() {
            return Err(ctx.invalid(
                "tension.method",
                "\"convolution\"",
                "the convolution solver needs a constant k'': drop current_area_relaxation and \
                 solid_permeability_um_per_s, or use \"rodas4\"",
            ));
        }
        let problem = TensionProblem::new(Arc::new(membrane.clone()), d, cooling, props, model)
            .and_then(|p| {
                p.with_liquidus_data(LiquidusData {
                    dppc_mole_fraction: membrane.dppc_mole_fraction(),
                    liquidus_slope_k: membrane
                        .liquidus_slope_k()
                        .map_err(tension::TensionError::from)?,
                })
            })
            .map_err(|e| ctx.invalid("cooling", "the program", e.to_string()))?;
        let opts = SolverOptions {
            rtol,
            output_points,
            ..SolverOptions::default()
        };
        let solution = method
            .solve(&problem, &opts)
            .map_err(|e| XtaskError::Compute(format!("tension ODE ({}): {e}", method.name())))?;
        Ok(TensionSummary::new(&problem, &solution))
    }

    fn cooling_program(&self, ctx: &Ctx) -> Result<CoolingProgram, XtaskError> {
        let c = self.cooling.cloned().unwrap_or_default();
        let wrap = |e: tension::TensionError| ctx.invalid("cooling", "the program", e.to_string());
        if let Some(table) = &c.table {
            return table_program(ctx, &c, table);
        }
        let rate = ctx.in_open(
            "cooling.rate_c_per_min",
            c.rate_c_per_min.unwrap_or(0.3),
            0.0,
            1e3,
        )?;
        let start = ctx.in_closed("cooling.start_c", c.start_c.unwrap_or(40.0), -20.0, 100.0)?;
        let end = match (c.end_c, c.hold_c) {
            (Some(e), Some(h)) => {
                return Err(ctx.invalid(
                    "cooling.hold_c",
                    h,
                    format!(
                    "give either `end_c` ({e}) for a ramp or `hold_c` for ramp-then-hold, not both"
                ),
                ))
            }
            (_, Some(h)) => ctx.in_closed("cooling.hold_c", h, -20.0, 100.0)?,
            (e, None) => ctx.in_closed("cooling.end_c", e.unwrap_or(22.0), -20.0, 100.0)?,
        };
        if end >= start {
            let key = if c.hold_c.is_some() {
                "cooling.hold_c"
            } else {
                "cooling.end_c"
            };
            return Err(ctx.invalid(
                key,
                end,
                format!("must be below cooling.start_c = {start} (this is a cooling program)"),
            ));
        }
        if let Some(tau) = c.tail_time_constant_minutes {
            if let Some(m) = c.hold_minutes {
                return Err(ctx.invalid(
                    "cooling.hold_minutes",
                    m,
                    "cannot be combined with `cooling.tail_time_constant_minutes`: a program ends in a hold or in \
                     an exponential tail, not both",
                ));
            }
            let tau = ctx.in_open("cooling.tail_time_constant_minutes", tau, 0.0, 1e4)?;
            let tail = ctx.in_open(
                "cooling.tail_minutes",
                c.tail_minutes.unwrap_or(5.0 * tau),
                0.0,
                1e5,
            )?;
            return CoolingProgram::ramp_tail(start, end, rate, tau, tail).map_err(wrap);
        }
        if let Some(m) = c.tail_minutes {
            return Err(ctx.invalid(
                "cooling.tail_minutes",
                m,
                "needs `cooling.tail_time_constant_minutes`",
            ));
        }
        if c.hold_c.is_some() {
            let hold = ctx.in_closed(
                "cooling.hold_minutes",
                c.hold_minutes.unwrap_or(60.0),
                0.0,
                1e5,
            )?;
            return CoolingProgram::ramp_hold(start, end, rate, hold).map_err(wrap);
        }
        if let Some(m) = c.hold_minutes {
            return Err(ctx.invalid("cooling.hold_minutes", m, "needs `cooling.hold_c`"));
        }
        CoolingProgram::linear_ramp(start, end, rate).map_err(wrap)
    }
}

/// Valid temperatures of a cooling program, °C (the range of `cooling.start_c`).
const TEMPERATURE_RANGE_C: (f64, f64) = (-20.0, 100.0);

/// `cooling.table`: every row checked (two fields, times from 0 strictly increasing, temperatures in range), the
/// ramp, hold and tail keys refused beside it.
fn table_program(
    ctx: &Ctx,
    c: &CoolingSection,
    table: &[Vec<f64>],
) -> Result<CoolingProgram, XtaskError> {
    for (key, v) in [
        ("cooling.rate_c_per_min", c.rate_c_per_min),
        ("cooling.start_c", c.start_c),
        ("cooling.end_c", c.end_c),
        ("cooling.hold_c", c.hold_c),
        ("cooling.hold_minutes", c.hold_minutes),
        (
            "cooling.tail_time_constant_minutes",
            c.tail_time_constant_minutes,
        ),
        ("cooling.tail_minutes", c.tail_minutes),
    ] {
        if let Some(v) = v {
            return Err(ctx.invalid(key, v, "cannot be combined with `cooling.table`"));
        }
    }
    if table.len() < 2 {
        return Err(ctx.invalid(
            "cooling.table",
            format!("{} rows", table.len()),
            "needs at least 2 rows [time_s, temperature_c]",
        ));
    }
    let (lo, hi) = TEMPERATURE_RANGE_C;
    let mut pts: Vec<(f64, f64)> = Vec::with_capacity(table.len());
    for (i, row) in table.iter().enumerate() {
        let shown = format!("{row:?}");
        let &[t, temp] = row.as_slice() else {
            return Err(ctx.invalid(
                &format!("cooling.table[{i}]"),
                shown,
                format!(
                    "has {} fields; each row is [time_s, temperature_c]",
                    row.len()
                ),
            ));
        };
        let time_ok = if i == 0 {
            t == 0.0
        } else {
            t.is_finite() && t > pts[i - 1].0
        };
        if !time_ok {
            let rule = if i == 0 {
                "the first time must be exactly 0 s".to_string()
            } else {
                format!(
                    "times must be finite and strictly increasing (row {} has {} s)",
                    i - 1,
                    pts[i - 1].0
                )
            };
            return Err(ctx.invalid(&format!("cooling.table[{i}].time_s"), t, rule));
        }
        if !(temp.is_finite() && (lo..=hi).contains(&temp)) {
            return Err(ctx.invalid(
                &format!("cooling.table[{i}].temperature_c"),
                temp,
                format!("must be a finite temperature in [{lo}, {hi}] °C"),
            ));
        }
        pts.push((t, temp));
    }
    CoolingProgram::table(&pts).map_err(|e| match e {
        tension::TensionError::TableRow {
            table,
            row,
            column,
            value,
            valid,
        } => ctx.invalid(
            &format!("{table}[{row}].{column}"),
            value,
            format!("must be {valid}"),
        ),
        other => ctx.invalid("cooling.table", "the table", other.to_string()),
    })
}
