//! The scene-level summary of one solve, serialised as the `"tension"` JSON object.

use crate::closed_form::{delta_t_max_eq7_k, tau_max_eq9_mn_per_m};
use crate::problem::TensionProblem;
use crate::solution::{HistoryRow, TensionSolution};

/// Summary of a tension history (field names are the JSON keys of the scene output).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TensionSummary {
    /// Solver used.
    pub method: &'static str,
    /// k'' of eq 6 (1/s).
    pub k_double_prime_per_s: f64,
    /// Temperature at which the membrane enters the two-phase region (°C): the liquidus
    /// temperature, or the start temperature when cooling starts inside the two-phase region.
    pub liquidus_entry_temperature_c: f64,
    /// τ at the liquidus entry (mN/m); null if the program never reaches the liquidus.
    pub tension_at_entry_mn_per_m: Option<f64>,
    /// τ at the first interior maximum after the entry (mN/m); null if τ rises to the end.
    pub peak_tension_mn_per_m: Option<f64>,
    /// Temperature of that maximum (°C); null if τ rises monotonically to the end.
    pub peak_temperature_c: Option<f64>,
    /// Time of that maximum (s).
    pub peak_time_s: Option<f64>,
    /// τ at the end of the program (mN/m).
    pub final_tension_mn_per_m: f64,
    /// Largest τ over the program (mN/m).
    pub max_tension_mn_per_m: f64,
    /// Eq 7: |dT/dt|/k'' at the entry (K).
    pub delta_t_max_eq7_k: f64,
    /// Eq 9 (mN/m), when z_A and S_liq are known.
    pub tau_max_eq9_mn_per_m: Option<f64>,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side (membrane model) evaluations.
    pub rhs_evaluations: usize,
    /// Number of lysis events (0 when the lysis model is off).
    pub lysis_events: usize,
    /// History rows.
    pub history: Vec<HistoryRow>,
}

impl TensionSummary {
    /// Summarise `solution` of `problem`.
    pub fn new(problem: &TensionProblem, solution: &TensionSolution) -> Self {
        let ka = problem.properties().area_modulus_mn_per_m;
        let cooling = problem.cooling();
        let entry = problem.liquidus_entry_time_s();
        let t_liq = problem.membrane().liquidus_temperature_c();
        let entry_temp = match entry {
            Some(t) => cooling.temperature_c(t),
            None => t_liq,
        };
        let tension_at_entry = entry.and_then(|te| {
            let tol = 1e-9 * problem.end_time_s().max(1.0);
            solution
                .history
                .iter()
                .find(|r| (r.time_s - te).abs() <= tol)
                .map(|r| r.tension_mn_per_m)
        });
        let peak = entry.and_then(|te| solution.first_peak_after(te));
        // cooling rate at the entry, from the side before it (a ramp that turns into a hold at
        // the liquidus still has its ramp rate)
        let t_rate = entry.unwrap_or(0.0);
        let rate = cooling
            .rate_c_per_s((t_rate - 1e-6 * problem.end_time_s()).max(0.0))
            .abs();
        let k = problem.k_double_prime_per_s();
        let dt7 = delta_t_max_eq7_k(rate, k);
        let tau9 = problem.liquidus_data().map(|d| {
            tau_max_eq9_mn_per_m(
                problem.properties(),
                dt7,
                d.dppc_mole_fraction,
                d.liquidus_slope_k,
            )
        });
        Self {
            method: solution.method,
            k_double_prime_per_s: k,
            liquidus_entry_temperature_c: entry_temp,
            tension_at_entry_mn_per_m: tension_at_entry,
            peak_tension_mn_per_m: peak.map(|p| ka * p.1),
            peak_temperature_c: peak.map(|p| cooling.temperature_c(p.0)),
            peak_time_s: peak.map(|p| p.0),
            final_tension_mn_per_m: ka * solution.final_strain(),
            max_tension_mn_per_m: ka * solution.max_strain(),
            delta_t_max_eq7_k: dt7,
            tau_max_eq9_mn_per_m: tau9,
            steps: solution.steps,
            rhs_evaluations: solution.rhs_evaluations,
            lysis_events: solution.lysis_events.len(),
            history: solution.history.clone(),
        }
    }
}
