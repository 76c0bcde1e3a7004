//! Data products: Figure 1C (φs(T), A_eq(T)), Figure 5 (τ(T) for three diameters and three
//! compositions plus the thermal-only curve) and the lower panels of Figure 2 (τ on a grid of
//! diameter and φs, for contours of constant tension).

use crate::cooling::CoolingProgram;
use crate::equilibrium::EquilibriumArea;
use crate::error::TensionError;
use crate::membrane::{Membrane, SolidFraction};
use crate::problem::{ModelOptions, TensionProblem};
use crate::properties::PhysicalProperties;
use crate::solution::{HistoryRow, SolverOptions};
use crate::summary::TensionSummary;
use crate::thermal_only::ThermalOnly;
use crate::{solve_convolution, Method};
use std::sync::Arc;

/// The compositions of Figures 1C, 2 and 5 (DPPC wt%).
pub const PAPER_COMPOSITIONS_WT: [f64; 3] = [30.0, 50.0, 70.0];
/// The diameters of Figure 5 (µm).
pub const FIGURE5_DIAMETERS_UM: [f64; 3] = [10.0, 30.0, 50.0];

/// One row of Figure 1C.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Figure1cRow {
    /// T (°C).
    pub temperature_c: f64,
    /// φs(T) (top panel).
    pub solid_area_fraction: f64,
    /// A_eq(T)/A_eq(40 °C), closed form (κ_F = κ_S) (bottom panel).
    pub equilibrium_area: f64,
    /// A_eq by quadrature of eq 1B (identical for κ_F = κ_S; differs when they differ).
    pub equilibrium_area_quadrature: f64,
}

/// One composition of Figure 1C.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Figure1cCurve {
    /// DPPC wt%.
    pub dppc_wt_percent: f64,
    /// Rows from 40 °C down to 22 °C.
    pub rows: Vec<Figure1cRow>,
}

/// Figure 1C: φs(T) and A_eq(T)/A_eq(40 °C) for 30/50/70 wt%, every `step_c` from 40 to 22 °C.
pub fn figure_1c(
    props: &PhysicalProperties,
    step_c: f64,
) -> Result<Vec<Figure1cCurve>, TensionError> {
    crate::error::positive("step_c", step_c)?;
    let n = (18.0 / step_c).round() as usize;
    PAPER_COMPOSITIONS_WT
        .iter()
        .map(|&wt| {
            let m: Arc<dyn SolidFraction> = Arc::new(Membrane::from_wt_percent(wt)?);
            let closed = EquilibriumArea::new(m.clone(), *props, 40.0)?;
            let rows = (0..=n)
                .map(|i| {
                    let t = 40.0 - 18.0 * i as f64 / n as f64;
                    let quad = 40.0f64.min(t);
                    Ok(Figure1cRow {
                        temperature_c: t,
                        solid_area_fraction: m.solid_area_fraction(t)?,
                        equilibrium_area: closed.area(t)?,
                        equilibrium_area_quadrature: (props.thermal_expansivity_fluid_per_c
                            * (t - 40.0)
                            + (props.thermal_expansivity_solid_per_c
                                - props.thermal_expansivity_fluid_per_c)
                                * closed.phi_integral(quad)?
                            - props.area_change_fluid_to_solid
                                * (m.solid_area_fraction(t)? - closed.phi_reference()))
                        .exp(),
                    })
                })
                .collect::<Result<Vec<_>, TensionError>>()?;
            Ok(Figure1cCurve {
                dppc_wt_percent: wt,
                rows,
            })
        })
        .collect()
}

/// One curve of Figure 5.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Figure5Curve {
    /// Vesicle diameter (µm).
    pub diameter_um: f64,
    /// DPPC wt%, or `None` for the thermal-only curve (φs ≡ 0).
    pub dppc_wt_percent: Option<f64>,
    /// Summary and history (τ(T)).
    pub summary: TensionSummary,
}

/// The paper's Figure 5 cooling program: zero-tension sphere at 40 °C, 0.3 °C/min to 22 °C.
pub fn paper_cooling() -> CoolingProgram {
    CoolingProgram::linear_ramp(40.0, 22.0, 0.3).expect("constant, valid program")
}

/// One Figure 5 curve: composition `wt` (None: thermal only) and diameter, solved with `method`.
pub fn figure_5_curve(
    dppc_wt_percent: Option<f64>,
    diameter_um: f64,
    method: Method,
    opts: &SolverOptions,
) -> Result<Figure5Curve, TensionError> {
    let props = PhysicalProperties::default();
    let problem = match dppc_wt_percent {
        Some(wt) => TensionProblem::for_membrane(
            Membrane::from_wt_percent(wt)?,
            diameter_um,
            paper_cooling(),
            props,
            ModelOptions::default(),
        )?,
        None => TensionProblem::new(
            Arc::new(ThermalOnly),
            diameter_um,
            paper_cooling(),
            props,
            ModelOptions::default(),
        )?,
    };
    let sol = method.solve(&problem, opts)?;
    Ok(Figure5Curve {
        diameter_um,
        dppc_wt_percent,
        summary: TensionSummary::new(&problem, &sol),
    })
}

/// Figure 5: for D = 10, 30, 50 µm, the curves of 30/50/70 wt% and the thermal-only curve
/// (12 curves; the paper's nine plus three thermal-only).
pub fn figure_5(method: Method, opts: &SolverOptions) -> Result<Vec<Figure5Curve>, TensionError> {
    let mut out = Vec::with_capacity(12);
    for &d in &FIGURE5_DIAMETERS_UM {
        for &wt in &PAPER_COMPOSITIONS_WT {
            out.push(figure_5_curve(Some(wt), d, method, opts)?);
        }
        out.push(figure_5_curve(None, d, method, opts)?);
    }
    Ok(out)
}

/// τ on a (diameter, φs) grid for one composition: `tension_mn_per_m[i][j]` at `diameters_um[i]`
/// and `solid_area_fractions[j]` (None where the cooling program never reaches that φs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Figure2Grid {
    /// DPPC wt%.
    pub dppc_wt_percent: f64,
    /// Diameters (µm).
    pub diameters_um: Vec<f64>,
    /// φs levels.
    pub solid_area_fractions: Vec<f64>,
    /// Temperature at which each φs level is reached (°C).
    pub temperatures_c: Vec<Option<f64>>,
    /// τ (mN/m), rows by diameter.
    pub tension_mn_per_m: Vec<Vec<Option<f64>>>,
}

/// Temperature in [22, T_liq] where φs(T) = phi (φs decreases with T), by bisection.
fn temperature_at_phi(m: &dyn SolidFraction, phi: f64) -> Result<Option<f64>, TensionError> {
    let t_liq = m.liquidus_temperature_c();
    let (mut lo, mut hi) = (22.0f64, t_liq.min(40.0));
    if phi <= 0.0 {
        return Ok(Some(hi));
    }
    if m.solid_area_fraction(lo)? < phi {
        return Ok(None);
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if m.solid_area_fraction(mid)? >= phi {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(0.5 * (lo + hi)))
}

/// Figure 2, lower panels: for each composition, τ over diameters 5-60 µm (step 5) and φs from 0
/// in steps of `phi_step`, during the paper's cooling program (τ read from the dense output).
pub fn figure_2_grid(
    phi_step: f64,
    opts: &SolverOptions,
) -> Result<Vec<Figure2Grid>, TensionError> {
    crate::error::positive("phi_step", phi_step)?;
    let diameters: Vec<f64> = (1..=12).map(|i| 5.0 * i as f64).collect();
    let cooling = paper_cooling();
    let mut out = Vec::new();
    for &wt in &PAPER_COMPOSITIONS_WT {
        let membrane = Membrane::from_wt_percent(wt)?;
        let phi_max = membrane.solid_area_fraction(22.0)?;
        let n = (phi_max / phi_step).floor() as usize;
        let phis: Vec<f64> = (0..=n).map(|j| phi_step * j as f64).collect();
        let temps = phis
            .iter()
            .map(|&p| temperature_at_phi(&membrane, p))
            .collect::<Result<Vec<_>, _>>()?;
        let arc: Arc<dyn SolidFraction> = Arc::new(membrane);
        let mut rows = Vec::with_capacity(diameters.len());
        for &d in &diameters {
            let p = TensionProblem::new(
                arc.clone(),
                d,
                cooling.clone(),
                PhysicalProperties::default(),
                ModelOptions::default(),
            )?;
            let sol = solve_convolution(&p, opts)?;
            let ka = p.properties().area_modulus_mn_per_m;
            rows.push(
                temps
                    .iter()
                    .map(|t| {
                        t.and_then(|t| cooling.crossing_times_s(t).first().copied())
                            .and_then(|time| sol.strain_at(time))
                            .map(|u| ka * u)
                    })
                    .collect(),
            );
        }
        out.push(Figure2Grid {
            dppc_wt_percent: wt,
            diameters_um: diameters.clone(),
            solid_area_fractions: phis,
            temperatures_c: temps,
            tension_mn_per_m: rows,
        });
    }
    Ok(out)
}

/// History rows of a Figure 5 curve (convenience for plotting τ against T).
pub fn tension_vs_temperature(curve: &Figure5Curve) -> Vec<(f64, f64)> {
    curve
        .summary
        .history
        .iter()
        .map(|r: &HistoryRow| (r.temperature_c, r.tension_mn_per_m))
        .collect()
}
