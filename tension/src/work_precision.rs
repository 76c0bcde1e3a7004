//! Work-precision report: error against run time and against right-hand-side evaluations, over
//! tolerances 1e-3 ... 1e-12, for the convolution solver, RODAS4 and Dormand-Prince 5(4).
//!
//! Cases: (a) thermal only (φs = 0) against the closed form of eq 5; (b) 70 wt% / 30 µm (the
//! sharpest liquidus entry) against a very tight reference; and the stiff and extreme cases
//! D = 0.1 µm, 1 µm, 1 mm, cooling at 0.003 and 30 °C/min, z = 0.94, a start inside the
//! two-phase region and a 10-hour hold, each against a tight reference and checked against a
//! physical property.

use crate::closed_form::ThermalRamp;
use crate::cooling::CoolingProgram;
use crate::error::TensionError;
use crate::integrator::Method;
use crate::membrane::Membrane;
use crate::problem::{ModelOptions, TensionProblem};
use crate::properties::PhysicalProperties;
use crate::solution::{SolverOptions, TensionSolution};
use crate::thermal_only::ThermalOnly;
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

/// History rows used to measure the error (every 1 K of the default ramp): few enough that the
/// tolerance, not the output stops, sets the step size.
const OUTPUT_POINTS: usize = 19;
/// Step limit every case must respect.
pub const MAX_STEPS: usize = 100_000;

/// One (case, method, tolerance) measurement.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WorkPrecisionRow {
    /// Case name.
    pub case: String,
    /// Method name.
    pub method: &'static str,
    /// Relative tolerance.
    pub rtol: f64,
    /// max |τ − τ_ref| / max |τ_ref| over the output rows; `None` if the method was not run.
    pub error: Option<f64>,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Wall time of one solve (s), averaged over repeats.
    pub seconds: f64,
    /// Why the method was not run (explicit method on a stiff case), or empty.
    pub note: String,
}

/// A physical property checked on a case's reference solution.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PropertyCheck {
    /// Case name.
    pub case: String,
    /// What is checked.
    pub property: String,
    /// Measured value.
    pub value: f64,
    /// Expected value or bound.
    pub expected: f64,
    /// Whether it holds.
    pub passed: bool,
}

/// The report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WorkPrecisionReport {
    /// Measurements.
    pub rows: Vec<WorkPrecisionRow>,
    /// Property checks.
    pub checks: Vec<PropertyCheck>,
}

/// Settings of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkPrecisionConfig {
    /// Tolerance ladder.
    pub tolerances: Vec<f64>,
    /// Minimum wall time to accumulate per timing (repeats a fast solve), seconds.
    pub min_timing_s: f64,
}

impl Default for WorkPrecisionConfig {
    fn default() -> Self {
        Self {
            tolerances: (3..=12).map(|e| 10f64.powi(-e)).collect(),
            min_timing_s: 2e-3,
        }
    }
}

/// What a case's error is measured against.
enum Reference {
    /// Closed form of eq 5 with φs = 0.
    Thermal(ThermalRamp),
    /// Convolution solver at rtol 1e-13.
    Tight,
}

struct Case {
    name: String,
    problem: TensionProblem,
    reference: Reference,
    stiff: bool,
}

fn ramp(start: f64, rate: f64) -> CoolingProgram {
    CoolingProgram::linear_ramp(start, 22.0, rate).expect("valid ramp")
}

fn membrane_problem(
    m: Membrane,
    d: f64,
    cooling: CoolingProgram,
) -> Result<TensionProblem, TensionError> {
    TensionProblem::for_membrane(
        m,
        d,
        cooling,
        PhysicalProperties::default(),
        ModelOptions::default(),
    )
}

fn cases() -> Result<Vec<Case>, TensionError> {
    let wt70 = || Membrane::from_wt_percent(70.0);
    let thermal = TensionProblem::new(
        Arc::new(ThermalOnly),
        30.0,
        ramp(40.0, 0.3),
        PhysicalProperties::default(),
        ModelOptions::default(),
    )?;
    let exact = ThermalRamp::new(
        thermal.k_double_prime_per_s(),
        PhysicalProperties::default().thermal_expansivity_fluid_per_c,
        0.3 / 60.0,
        f64::INFINITY,
    )?;
    let mk = |name: &str, problem, stiff| Case {
        name: name.to_string(),
        problem,
        reference: Reference::Tight,
        stiff,
    };
    Ok(vec![
        Case {
            name: "(a) thermal only, 30 µm, closed form".into(),
            problem: thermal,
            reference: Reference::Thermal(exact),
            stiff: false,
        },
        mk(
            "(b) 70 wt%, 30 µm",
            membrane_problem(wt70()?, 30.0, ramp(40.0, 0.3))?,
            false,
        ),
        mk(
            "D = 0.1 µm (70 wt%)",
            membrane_problem(wt70()?, 0.1, ramp(40.0, 0.3))?,
            true,
        ),
        mk(
            "D = 1 µm (70 wt%)",
            membrane_problem(wt70()?, 1.0, ramp(40.0, 0.3))?,
            false,
        ),
        mk(
            "D = 1 mm (70 wt%)",
            membrane_problem(wt70()?, 1000.0, ramp(40.0, 0.3))?,
            false,
        ),
        mk(
            "0.003 °C/min (70 wt%, 30 µm)",
            membrane_problem(wt70()?, 30.0, ramp(40.0, 0.003))?,
            false,
        ),
        mk(
            "30 °C/min (70 wt%, 30 µm)",
            membrane_problem(wt70()?, 30.0, ramp(40.0, 30.0))?,
            false,
        ),
        mk(
            "z = 0.94 (30 µm)",
            membrane_problem(Membrane::from_mole_fraction(0.94)?, 30.0, ramp(40.0, 0.3))?,
            false,
        ),
        mk(
            "start at 38 °C inside two-phase (70 wt%, 30 µm)",
            membrane_problem(wt70()?, 30.0, ramp(38.0, 0.3))?,
            false,
        ),
        mk(
            "10 h hold at 38 °C (70 wt%, 30 µm)",
            membrane_problem(
                wt70()?,
                30.0,
                CoolingProgram::ramp_hold(40.0, 38.0, 0.3, 600.0)?,
            )?,
            false,
        ),
    ])
}

fn max_tension_error(sol: &TensionSolution, reference: &[(f64, f64)]) -> f64 {
    let scale = reference.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    sol.history
        .iter()
        .zip(reference)
        .map(|(a, b)| (a.tension_mn_per_m - b.1).abs())
        .fold(0.0, f64::max)
        / scale
}

fn timed(
    method: Method,
    p: &TensionProblem,
    o: &SolverOptions,
    min_s: f64,
) -> Result<(TensionSolution, f64), TensionError> {
    let start = Instant::now();
    let sol = method.solve(p, o)?;
    let mut n = 1u32;
    while start.elapsed().as_secs_f64() < min_s && n < 1000 {
        std::hint::black_box(method.solve(p, o)?);
        n += 1;
    }
    Ok((sol, start.elapsed().as_secs_f64() / f64::from(n)))
}

fn check(case: &str, property: &str, value: f64, expected: f64, passed: bool) -> PropertyCheck {
    PropertyCheck {
        case: case.to_string(),
        property: property.to_string(),
        value,
        expected,
        passed,
    }
}

/// Property checks on a case's reference solution: finite, 0 <= τ <= the no-relaxation bound
/// K_a (A_eq(T0)/A_eq(T) − 1) (from e <= a <= 1 in da/dt = k''(e − a) while cooling), and a
/// case-specific limit.
fn property_checks(case: &Case, sol: &TensionSolution) -> Result<Vec<PropertyCheck>, TensionError> {
    let p = &case.problem;
    let ka = p.properties().area_modulus_mn_per_m;
    let ea = p.equilibrium_area();
    let mut out = Vec::new();
    let mut worst = 0.0f64;
    let mut finite = true;
    for r in &sol.history {
        finite &= r.tension_mn_per_m.is_finite();
        let bound = ka * (1.0 / ea.area(r.temperature_c)? - 1.0);
        worst = worst
            .max(r.tension_mn_per_m - bound)
            .max(-r.tension_mn_per_m);
    }
    out.push(check(
        &case.name,
        "finite, 0 <= τ <= K_a (A_eq(T0)/A_eq(T) − 1) (excess, mN/m)",
        worst,
        0.0,
        finite && worst <= 1e-9,
    ));
    out.push(check(
        &case.name,
        "accepted steps <= 1e5",
        sol.steps as f64,
        MAX_STEPS as f64,
        sol.steps <= MAX_STEPS,
    ));
    let k = p.k_double_prime_per_s();
    let kappa = p.properties().thermal_expansivity_fluid_per_c;
    let rate = p.cooling().rate_c_per_s(0.0).abs();
    // τ at the liquidus entry (an output row): φs = 0 up to there
    let at_entry = p.liquidus_entry_time_s().and_then(|te| {
        sol.history
            .iter()
            .find(|r| r.time_s == te && te > 0.0)
            .copied()
    });
    if let Some(r) = at_entry {
        if k * r.time_s > 12.0 && p.start_solid_fraction() == 0.0 {
            // many relaxation times before the entry: the quasi-steady value of eq 5 with φs = 0,
            // τ = K_a κr/(k'' − κr) ≈ K_a κ|dT/dt|/k''
            let qs = ka * kappa * rate / (k - kappa * rate);
            let rel = (r.tension_mn_per_m - qs).abs() / qs;
            out.push(check(
                &case.name,
                "τ at entry / quasi-steady K_a κ|dT/dt|/(k'' − κ|dT/dt|) − 1",
                rel,
                0.0,
                rel < 1e-4,
            ));
        }
    }
    if k * p.end_time_s() < 0.05 {
        // relaxation negligible over the program: τ at the end near the no-relaxation bound
        let r = sol
            .history
            .last()
            .copied()
            .unwrap_or_else(|| sol.history[0]);
        let bound = ka * (1.0 / ea.area(r.temperature_c)? - 1.0);
        let ratio = r.tension_mn_per_m / bound;
        out.push(check(
            &case.name,
            "final τ / no-relaxation bound",
            ratio,
            1.0,
            ratio > 0.95 && ratio <= 1.0 + 1e-12,
        ));
    }
    if p.cooling().joint_times_s().len() == 1 && p.end_time_s() > 30_000.0 {
        // long hold: dT/dt = 0, du/dt = −k'' u, so τ relaxes to zero
        let m = sol.max_strain() * ka;
        let f = sol.final_strain() * ka;
        out.push(check(
            &case.name,
            "final τ / max τ after the hold",
            f / m,
            0.0,
            f.abs() < 1e-6 * m,
        ));
    }
    if p.start_solid_fraction() > 0.0 {
        out.push(check(
            &case.name,
            "τ(0) for a start inside the two-phase region (mN/m)",
            sol.history[0].tension_mn_per_m,
            0.0,
            sol.history[0].tension_mn_per_m == 0.0,
        ));
    }
    Ok(out)
}

/// Run the whole report. Every case must run at every tolerance (except the explicit method on
/// the stiff case, which is listed as skipped): an error is returned otherwise.
pub fn work_precision_report(
    config: &WorkPrecisionConfig,
) -> Result<WorkPrecisionReport, TensionError> {
    let mut rows = Vec::new();
    let mut checks = Vec::new();
    for case in cases()? {
        let base = SolverOptions {
            output_points: OUTPUT_POINTS,
            max_steps: MAX_STEPS,
            ..SolverOptions::with_rtol(1e-13)
        };
        let reference: Vec<(f64, f64)> = match &case.reference {
            Reference::Thermal(exact) => {
                // the output times of any solve of this problem
                let s = Method::Convolution.solve(&case.problem, &base)?;
                s.history
                    .iter()
                    .map(|r| {
                        (
                            r.time_s,
                            case.problem.properties().area_modulus_mn_per_m
                                * exact.strain_at(r.time_s),
                        )
                    })
                    .collect()
            }
            Reference::Tight => {
                let s = Method::Convolution.solve(&case.problem, &base)?;
                checks.extend(property_checks(&case, &s)?);
                s.history
                    .iter()
                    .map(|r| (r.time_s, r.tension_mn_per_m))
                    .collect()
            }
        };
        for method in Method::ALL {
            for &rtol in &config.tolerances {
                if case.stiff && method == Method::Dopri5 {
                    rows.push(WorkPrecisionRow {
                        case: case.name.clone(),
                        method: method.name(),
                        rtol,
                        error: None,
                        steps: 0,
                        rhs_evaluations: 0,
                        seconds: 0.0,
                        note: "skipped: explicit step bound 3.3/k'' needs > 1e5 steps".into(),
                    });
                    continue;
                }
                let o = SolverOptions { rtol, ..base };
                let (sol, secs) = timed(method, &case.problem, &o, config.min_timing_s)?;
                let err = max_tension_error(&sol, &reference);
                if !err.is_finite() {
                    return Err(TensionError::NonFinite {
                        quantity: "work-precision error",
                        time_s: 0.0,
                    });
                }
                rows.push(WorkPrecisionRow {
                    case: case.name.clone(),
                    method: method.name(),
                    rtol,
                    error: Some(err),
                    steps: sol.steps,
                    rhs_evaluations: sol.rhs_evaluations,
                    seconds: secs,
                    note: String::new(),
                });
            }
        }
    }
    Ok(WorkPrecisionReport { rows, checks })
}

impl WorkPrecisionReport {
    /// Markdown: one table of measurements, one of property checks.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("# Work-precision report (tension, eq 5)\n\n");
        s.push_str("Error: max |τ − τ_ref| / max |τ_ref| over the output rows (every 1 K of a 0.3 °C/min ramp). \
Reference: closed form (a), otherwise the convolution solver at rtol 1e-13.\n\n");
        s.push_str("| case | method | rtol | error | steps | RHS evals | time (ms) | note |\n");
        s.push_str("|---|---|---|---|---|---|---|---|\n");
        for r in &self.rows {
            let err = r.error.map_or("-".to_string(), |e| format!("{e:.2e}"));
            let _ = writeln!(
                s,
                "| {} | {} | {:.0e} | {} | {} | {} | {:.3} | {} |",
                r.case,
                r.method,
                r.rtol,
                err,
                r.steps,
                r.rhs_evaluations,
                r.seconds * 1e3,
                r.note
            );
        }
        s.push_str("\n## Property checks (reference solutions)\n\n| case | property | value | expected | ok |\n|---|---|---|---|---|\n");
        for c in &self.checks {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3e} | {:.3e} | {} |",
                c.case,
                c.property,
                c.value,
                c.expected,
                if c.passed { "yes" } else { "NO" }
            );
        }
        s
    }

    /// CSV of the measurements: case,method,rtol,error,steps,rhs_evaluations,seconds,note.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("case,method,rtol,error,steps,rhs_evaluations,seconds,note\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "\"{}\",{},{:e},{},{},{},{:e},\"{}\"",
                r.case,
                r.method,
                r.rtol,
                r.error.map_or(String::new(), |e| format!("{e:e}")),
                r.steps,
                r.rhs_evaluations,
                r.seconds,
                r.note
            );
        }
        s
    }

    /// True when every property check passed.
    pub fn all_checks_passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }
}
