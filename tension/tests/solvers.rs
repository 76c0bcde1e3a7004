//! Solver accuracy and robustness on analytic membranes (straight liquidus, eqs 5, S1).

use std::sync::Arc;
use tension::*;

const KA: f64 = 237.0;

fn problem(m: LinearLiquidus, d_um: f64, cooling: CoolingProgram) -> TensionProblem {
    TensionProblem::new(
        Arc::new(m),
        d_um,
        cooling,
        PhysicalProperties::default(),
        ModelOptions::default(),
    )
    .unwrap()
}

fn ramp() -> CoolingProgram {
    CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap()
}

/// A membrane that never crystallises in 22-40 °C (liquidus at 10 °C): φs = 0.
fn fluid() -> LinearLiquidus {
    LinearLiquidus::new(0.3, 0.95, 46.4 / 69.6, 10.0, 50.0).unwrap()
}

/// A 70 wt%-like membrane with a sharp entry (shallow liquidus).
fn sharp() -> LinearLiquidus {
    LinearLiquidus::new(0.716, 0.95, 46.4 / 69.6, 38.0, 25.0).unwrap()
}

fn max_rel_diff(a: &TensionSolution, b: &TensionSolution) -> f64 {
    assert_eq!(a.history.len(), b.history.len());
    let scale = b
        .history
        .iter()
        .map(|r| r.tension_mn_per_m.abs())
        .fold(0.0, f64::max);
    a.history
        .iter()
        .zip(&b.history)
        .map(|(x, y)| {
            assert_eq!(x.time_s, y.time_s);
            (x.tension_mn_per_m - y.tension_mn_per_m).abs()
        })
        .fold(0.0, f64::max)
        / scale
}

/// Closed form of eq 5 with φs = 0 (a linear ODE): every method matches it to 1e-10 relative at
/// the tightest tolerance.
#[test]
fn thermal_only_closed_form_matched_to_1e_10() {
    let p = problem(fluid(), 30.0, ramp());
    let exact =
        ThermalRamp::new(p.k_double_prime_per_s(), 0.005, 0.3 / 60.0, f64::INFINITY).unwrap();
    let scale = exact.strain_at(3600.0);
    for method in Method::ALL {
        let s = method.solve(&p, &SolverOptions::with_rtol(1e-12)).unwrap();
        let err = s
            .history
            .iter()
            .map(|r| (r.tension_mn_per_m / KA - exact.strain_at(r.time_s)).abs())
            .fold(0.0, f64::max)
            / scale;
        assert!(err < 1e-10, "{}: {err:e}", method.name());
    }
}

/// The general integrator's error falls as the tolerance falls, over the ladder 1e-3 ... 1e-12
/// (70 wt%-like sharp entry, 30 µm; reference: convolution at 1e-13).
#[test]
fn rodas4_error_falls_over_the_tolerance_ladder() {
    let p = problem(sharp(), 30.0, ramp());
    let few = SolverOptions {
        output_points: 19,
        ..SolverOptions::with_rtol(1e-13)
    };
    let reference = solve_convolution(&p, &few).unwrap();
    let mut last = f64::INFINITY;
    let mut first = 0.0;
    for (i, e) in (3..=12).enumerate() {
        let rtol = 10f64.powi(-e);
        let s = solve_rodas4(&p, &SolverOptions { rtol, ..few }).unwrap();
        let err = max_rel_diff(&s, &reference);
        if i == 0 {
            first = err;
        }
        assert!(err < 1.5 * last, "rtol {rtol:e}: {err:e} after {last:e}");
        last = err;
    }
    assert!(last < 1e-6 * first && last < 1e-10, "{first:e} → {last:e}");
}

/// Two independent solvers (convolution of eq 5's linear form, and RODAS4 on eq 5 itself) agree
/// across a sharp liquidus entry.
#[test]
fn convolution_and_rodas4_agree_across_sharp_entry() {
    let p = problem(sharp(), 30.0, ramp());
    let a = solve_convolution(&p, &SolverOptions::with_rtol(1e-12)).unwrap();
    let b = solve_rodas4(&p, &SolverOptions::with_rtol(1e-12)).unwrap();
    let c = solve_dopri5(&p, &SolverOptions::with_rtol(1e-12)).unwrap();
    assert!(max_rel_diff(&b, &a) < 1e-10, "{:e}", max_rel_diff(&b, &a));
    assert!(max_rel_diff(&c, &a) < 1e-10, "{:e}", max_rel_diff(&c, &a));
}

/// D = 0.1 µm: k'' ≈ 116 s⁻¹. Before the entry τ sits on the quasi-steady value
/// K_a κ |dT/dt| / (k'' − κ|dT/dt|) (closed form of eq 5 with φs = 0).
#[test]
fn stiff_vesicle_0p1um_does_not_fail() {
    let p = problem(sharp(), 0.1, ramp());
    let k = p.k_double_prime_per_s();
    assert!(k > 100.0 && k < 130.0);
    let qs = ThermalRamp::new(k, 0.005, 0.3 / 60.0, f64::INFINITY)
        .unwrap()
        .quasi_steady_strain()
        .unwrap();
    for method in [Method::Convolution, Method::Rodas4] {
        let s = method.solve(&p, &SolverOptions::with_rtol(1e-8)).unwrap();
        assert!(s.steps < 100_000);
        let row = s.history.iter().find(|r| r.time_s == 300.0).unwrap(); // 38.5 °C, fluid
        assert!(
            (row.tension_mn_per_m / KA - qs).abs() < 1e-6 * qs,
            "{}",
            method.name()
        );
        assert!(s.history.iter().all(|r| r.tension_mn_per_m.is_finite()));
    }
}

/// D = 1 mm: k'' ≈ 1e-6 s⁻¹, almost no relaxation: τ approaches K_a (A_eq(T0)/A_eq(T) − 1)
/// from below (eq 5 with k'' = 0 gives A = const).
#[test]
fn large_vesicle_1mm_approaches_no_relaxation_limit() {
    let p = problem(sharp(), 1000.0, ramp());
    let s = solve_convolution(&p, &SolverOptions::with_rtol(1e-8)).unwrap();
    let ea = p.equilibrium_area();
    for r in &s.history {
        let limit = 1.0 / ea.area(r.temperature_c).unwrap() - 1.0;
        let u = r.tension_mn_per_m / KA;
        assert!(
            u <= limit + 1e-12 && u >= 0.99 * limit - 1e-12,
            "{u} vs {limit}"
        );
    }
}

/// Cooling at 0.003 and 30 °C/min both run within the step limit; the slow ramp sits on the
/// quasi-steady tension, the fast one approaches the no-relaxation limit.
#[test]
fn extreme_cooling_rates_run_and_bracket_the_limits() {
    for rate in [0.003, 30.0] {
        let p = problem(
            sharp(),
            30.0,
            CoolingProgram::linear_ramp(40.0, 22.0, rate).unwrap(),
        );
        let a = solve_convolution(&p, &SolverOptions::with_rtol(1e-8)).unwrap();
        let b = solve_rodas4(&p, &SolverOptions::with_rtol(1e-8)).unwrap();
        assert!(
            max_rel_diff(&b, &a) < 1e-6,
            "{rate}: {:e}",
            max_rel_diff(&b, &a)
        );
        let before = a.history.iter().rfind(|r| r.temperature_c > 38.5).unwrap();
        let u = before.tension_mn_per_m / KA;
        if rate < 0.01 {
            let k = p.k_double_prime_per_s();
            let qs = ThermalRamp::new(k, 0.005, rate / 60.0, f64::INFINITY)
                .unwrap()
                .quasi_steady_strain()
                .unwrap();
            assert!((u - qs).abs() < 1e-3 * qs, "{u} vs {qs}");
        } else {
            let limit = 1.0 / p.equilibrium_area().area(before.temperature_c).unwrap() - 1.0;
            assert!(u < limit && u > 0.95 * limit);
        }
    }
}

/// A 10-hour hold inside the two-phase region: τ relaxes to zero (dT/dt = 0, eq 5:
/// du/dt = −k'' u).
#[test]
fn ten_hour_hold_relaxes_to_zero_tension() {
    let p = problem(
        sharp(),
        30.0,
        CoolingProgram::ramp_hold(40.0, 37.0, 0.3, 600.0).unwrap(),
    );
    for method in [Method::Convolution, Method::Rodas4] {
        let s = method.solve(&p, &SolverOptions::with_rtol(1e-8)).unwrap();
        assert!(s.steps < 100_000);
        let sm = TensionSummary::new(&p, &s);
        let peak = sm.peak_tension_mn_per_m.unwrap();
        assert!(sm.final_tension_mn_per_m.abs() < 1e-9 * peak + 1e-12);
        // the peak is at or after the start of the hold (37 °C), where cooling stops
        assert!(
            (sm.peak_temperature_c.unwrap() - 37.0).abs() < 1e-6,
            "{:?}",
            sm.peak_temperature_c
        );
    }
}

/// Starting inside the two-phase region: the vesicle is still a zero-tension sphere at t = 0 and
/// the reference area is A_eq(T0) with φs(T0) > 0.
#[test]
fn start_inside_two_phase_region_runs() {
    let m = sharp();
    let p = problem(
        m,
        30.0,
        CoolingProgram::linear_ramp(36.0, 22.0, 0.3).unwrap(),
    );
    assert!(p.start_solid_fraction() > 0.0);
    assert_eq!(p.liquidus_entry_time_s(), Some(0.0));
    let a = solve_convolution(&p, &SolverOptions::with_rtol(1e-10)).unwrap();
    let b = solve_rodas4(&p, &SolverOptions::with_rtol(1e-10)).unwrap();
    assert_eq!(a.history[0].tension_mn_per_m, 0.0);
    assert!(max_rel_diff(&b, &a) < 1e-8);
}

/// Lysis: τ never exceeds the lysis tension, every event drops it to the residual, and events
/// are counted; both solvers find the same events.
#[test]
fn lysis_caps_tension_and_counts_events() {
    let model = ModelOptions {
        lysis: Some(LysisModel {
            lysis_tension_mn_per_m: 8.0,
            residual_tension_mn_per_m: 1.0,
        }),
        ..Default::default()
    };
    let p = TensionProblem::new(
        Arc::new(sharp()),
        50.0,
        ramp(),
        PhysicalProperties::default(),
        model,
    )
    .unwrap();
    let a = solve_convolution(&p, &SolverOptions::with_rtol(1e-10)).unwrap();
    let b = solve_rodas4(&p, &SolverOptions::with_rtol(1e-10)).unwrap();
    assert!(!a.lysis_events.is_empty());
    assert_eq!(a.lysis_events.len(), b.lysis_events.len());
    for (x, y) in a.lysis_events.iter().zip(&b.lysis_events) {
        assert!(
            (x.time_s - y.time_s).abs() < 1e-3,
            "{} {}",
            x.time_s,
            y.time_s
        );
    }
    assert!(a.max_strain() * KA < 8.0 + 1e-6);
    assert_eq!(
        TensionSummary::new(&p, &a).lysis_events,
        a.lysis_events.len()
    );
}

/// Model switches: the convolution solver refuses a time-dependent k''; mixed permeability with
/// ℘_s = ℘_f is the default model; current-area k'' changes τ by only a few percent (paper: "a
/// minimal influence"), and two integrators agree on it.
#[test]
fn model_switches_behave() {
    let mk = |model| {
        TensionProblem::new(
            Arc::new(sharp()),
            30.0,
            ramp(),
            PhysicalProperties::default(),
            model,
        )
        .unwrap()
    };
    let base = solve_rodas4(
        &mk(ModelOptions::default()),
        &SolverOptions::with_rtol(1e-10),
    )
    .unwrap();
    let same = mk(ModelOptions {
        permeability: PermeabilityModel::Mixed {
            solid_um_per_s: 42.0,
        },
        ..Default::default()
    });
    assert!(solve_convolution(&same, &SolverOptions::default()).is_err());
    let s = solve_rodas4(&same, &SolverOptions::with_rtol(1e-10)).unwrap();
    assert!(max_rel_diff(&s, &base) < 1e-9);
    let cur = mk(ModelOptions {
        relaxation_area: RelaxationArea::Current,
        ..Default::default()
    });
    let r = solve_rodas4(&cur, &SolverOptions::with_rtol(1e-10)).unwrap();
    let d = solve_dopri5(&cur, &SolverOptions::with_rtol(1e-10)).unwrap();
    assert!(max_rel_diff(&d, &r) < 1e-8);
    let change = max_rel_diff(&r, &base);
    assert!(change > 1e-4 && change < 0.2, "{change}");
    // impermeable crystals slow relaxation: higher tension
    let solid0 = mk(ModelOptions {
        permeability: PermeabilityModel::Mixed {
            solid_um_per_s: 0.0,
        },
        ..Default::default()
    });
    let z = solve_rodas4(&solid0, &SolverOptions::with_rtol(1e-10)).unwrap();
    assert!(z.max_strain() > base.max_strain());
}

/// κ_F ≠ κ_S: the convolution solver (A_eq by quadrature of eq 1B) and RODAS4 (ℓ = ln A_eq
/// integrated as a second state) are independent paths; they agree.
#[test]
fn unequal_expansivities_two_paths_agree() {
    let props = PhysicalProperties {
        thermal_expansivity_solid_per_c: 0.002,
        ..Default::default()
    };
    let p = TensionProblem::new(
        Arc::new(sharp()),
        30.0,
        ramp(),
        props,
        ModelOptions::default(),
    )
    .unwrap();
    let a = solve_convolution(&p, &SolverOptions::with_rtol(1e-11)).unwrap();
    let b = solve_rodas4(&p, &SolverOptions::with_rtol(1e-11)).unwrap();
    assert!(max_rel_diff(&b, &a) < 1e-9, "{:e}", max_rel_diff(&b, &a));
    // ℓ at the end equals ln A_eq(22 °C) of the quadrature
    let ell = p.equilibrium_area().ln_area(22.0).unwrap();
    assert!((b.final_state[1] - ell).abs() < 1e-10);
}

/// A ramp with an exponential tail and a user table (piecewise linear) both run; a table that
/// reproduces the ramp reproduces its solution.
#[test]
fn tail_and_table_programs_run() {
    let tail = problem(
        sharp(),
        30.0,
        CoolingProgram::ramp_tail(40.0, 22.0, 0.3, 5.0, 60.0).unwrap(),
    );
    let s = solve_convolution(&tail, &SolverOptions::default()).unwrap();
    assert!(s.final_strain().is_finite());
    let table = problem(
        sharp(),
        30.0,
        CoolingProgram::table(&[(0.0, 40.0), (3600.0, 22.0)]).unwrap(),
    );
    let a = solve_convolution(&table, &SolverOptions::with_rtol(1e-10)).unwrap();
    let b = solve_convolution(
        &problem(sharp(), 30.0, ramp()),
        &SolverOptions::with_rtol(1e-10),
    )
    .unwrap();
    assert!(max_rel_diff(&a, &b) < 1e-12);
}

/// Bad input is an error naming the field, never a panic.
#[test]
fn bad_input_is_a_named_error() {
    let e = TensionProblem::new(
        Arc::new(sharp()),
        -3.0,
        ramp(),
        PhysicalProperties::default(),
        ModelOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("diameter_um"));
    let p = problem(sharp(), 30.0, ramp());
    let e = solve_rodas4(&p, &SolverOptions::with_rtol(0.0)).unwrap_err();
    assert!(e.to_string().contains("rtol"));
    let e = solve_rodas4(
        &p,
        &SolverOptions {
            max_steps: 5,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, TensionError::StepLimit { .. }));
}

/// A user table that cools into the two-phase region, holds and cools again: every joint is a
/// breakpoint, the tension relaxes during the hold, and the two solvers agree. A table that warms
/// is refused with the row where T rises (eq 5 would give a negative tension on warming).
#[test]
fn table_cool_hold_cool_and_warming_refused() {
    let p = problem(
        sharp(),
        30.0,
        CoolingProgram::table(&[(0.0, 40.0), (1200.0, 34.0), (2400.0, 34.0), (3000.0, 30.0)])
            .unwrap(),
    );
    assert!(p.segment_times_s().len() >= 5);
    let a = solve_convolution(&p, &SolverOptions::with_rtol(1e-11)).unwrap();
    let b = solve_rodas4(&p, &SolverOptions::with_rtol(1e-11)).unwrap();
    assert!(max_rel_diff(&b, &a) < 1e-9, "{:e}", max_rel_diff(&b, &a));
    let at = |t: f64| {
        a.history
            .iter()
            .find(|r| r.time_s == t)
            .unwrap()
            .tension_mn_per_m
    };
    assert!(at(2400.0) < at(1200.0));
    assert!(a.history.iter().all(|r| r.tension_mn_per_m >= 0.0));
    let e = CoolingProgram::table(&[(0.0, 40.0), (1200.0, 34.0), (2400.0, 40.0)]).unwrap_err();
    assert!(
        matches!(
            e,
            TensionError::TableRow {
                row: 2,
                column: "temperature_c",
                ..
            }
        ),
        "{e}"
    );
}
