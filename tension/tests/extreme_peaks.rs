//! The reported peak and maximum tension at extreme but valid input (a 0.01 µm vesicle, a cooling
//! rate of 1e-300 °C/min): taken from the solution where it is accurate, never from an
//! interpolant that overshoots it. References: RODAS4 at rtol 1e-12 and the quasi-steady closed
//! form of eq 5 (the limit |dT/dt|/k'' → 0 behind eqs 7-9).

use tension::*;

/// The paper's ramp at `rate_c_per_min` for a `d_um` vesicle of `wt` % DPPC (the scene's
/// `[membrane]`, `[vesicle]` and `[cooling]` sections through the library API).
fn problem(wt: f64, d_um: f64, rate_c_per_min: f64) -> TensionProblem {
    TensionProblem::for_membrane(
        Membrane::from_wt_percent(wt).unwrap(),
        d_um,
        CoolingProgram::linear_ramp(40.0, 22.0, rate_c_per_min).unwrap(),
        PhysicalProperties::default(),
        ModelOptions::default(),
    )
    .unwrap()
}

fn summary(p: &TensionProblem, method: Method, rtol: f64) -> TensionSummary {
    let sol = method.solve(p, &SolverOptions::with_rtol(rtol)).unwrap();
    TensionSummary::new(p, &sol)
}

fn history_max(s: &TensionSummary) -> f64 {
    s.history
        .iter()
        .map(|r| r.tension_mn_per_m)
        .fold(f64::MIN, f64::max)
}

/// Eq 5 with du/dt → 0 (|dT/dt|/k'' far below every temperature scale of φs):
/// τ(T) = K_a κ'(T) r / (k'' − κ'(T) r), r = −dT/dt. Its maximum over the two-phase part of the
/// ramp (on a 1 mK grid from just inside the liquidus): the peak when the vesicle relaxes at once.
fn quasi_steady_peak_mn_per_m(p: &TensionProblem, rate_c_per_s: f64) -> f64 {
    let t_liq = p.membrane().liquidus_temperature_c();
    let k = p.k_double_prime_per_s();
    let ka = p.properties().area_modulus_mn_per_m;
    let a = p.equilibrium_area();
    (0..=((t_liq - 22.0) * 1000.0) as usize)
        .map(|i| t_liq - 1e-9 - 1e-3 * i as f64)
        .map(|t| {
            let kr = a.effective_expansivity_per_c(t).unwrap() * rate_c_per_s;
            ka * kr / (k - kr)
        })
        .fold(f64::MIN, f64::max)
}

/// D = 0.01 µm (k'' ≈ 1.2·10⁴ s⁻¹): every solver's peak and maximum lie within the history's
/// scale, agree with RODAS4 at rtol 1e-12 and with the quasi-steady closed form. Before, the
/// convolution solver reported 2.45e-4 mN/m at 50 wt% (and 0.165 at 70 wt%) against a history
/// that never exceeds 4.8e-6: the Hermite interpolant of a step with k''h >> 1 overshoots.
#[test]
fn stiff_vesicle_0p01um_peak_is_the_solutions_own() {
    for wt in [50.0, 70.0] {
        let p = problem(wt, 0.01, 0.3);
        let reference = summary(&p, Method::Rodas4, 1e-12);
        let closed = quasi_steady_peak_mn_per_m(&p, 0.3 / 60.0);
        let peak_ref = reference.peak_tension_mn_per_m.unwrap();
        assert!(
            (peak_ref - closed).abs() < 1e-4 * closed,
            "{wt}: rodas4 1e-12 {peak_ref:e} vs closed form {closed:e}"
        );
        for method in [Method::Convolution, Method::Rodas4] {
            let s = summary(&p, method, 1e-8);
            let peak = s.peak_tension_mn_per_m.unwrap();
            // rtol 1e-8 with atol 1e-11 in strain: 20 tolerance units of τ are 4.7e-8 mN/m
            let atol = SolverOptions::with_rtol(1e-8).absolute_tolerance();
            let tol = 20.0 * atol * p.properties().area_modulus_mn_per_m;
            assert!(
                (peak - peak_ref).abs() < tol && (s.max_tension_mn_per_m - peak_ref).abs() < tol,
                "{wt} {}: peak {peak:e}, max {:e}, reference {peak_ref:e}",
                method.name(),
                s.max_tension_mn_per_m
            );
            // the peak is no higher than the history's highest row beyond the permitted error
            assert!(history_max(&s) <= peak + tol, "{wt} {}", method.name());
            // the peak sits right at the liquidus entry (within 0.01 K: 1/k'' is 86 µs)
            let depth = s.liquidus_entry_temperature_c - s.peak_temperature_c.unwrap();
            assert!(
                (0.0..0.01).contains(&depth),
                "{wt} {}: {depth}",
                method.name()
            );
        }
    }
}

/// rate_c_per_min = 1e-300 (a 30 µm vesicle): τ is of order 1e-299 mN/m and du/dt is subnormal
/// (about 1e-316 per s), at the edge of floating point. The maximum never exceeds the
/// quasi-steady closed form (k'' |dT/dt| ≈ 1e-305: eq 5 is exactly quasi-steady), matches it at
/// 50 wt%, and the peak is no higher than the maximum; before, RODAS4 reported 1.4e-4 mN/m.
/// At 70 wt% the solvers' maximum lies 11 % below the closed form's value at the entry edge
/// (measured): the steep fall of κ' just inside the liquidus is not resolved where f underflows.
#[test]
fn rate_1e_minus_300_maximum_is_the_solutions_own() {
    for (wt, rel) in [(50.0, 1e-3), (70.0, 0.12)] {
        let p = problem(wt, 30.0, 1e-300);
        let closed = quasi_steady_peak_mn_per_m(&p, 1e-300 / 60.0);
        assert!(closed > 1e-300 && closed < 1e-297, "{closed:e}");
        for method in [Method::Convolution, Method::Rodas4] {
            let s = summary(&p, method, 1e-8);
            let m = s.max_tension_mn_per_m;
            assert!(
                m <= closed * (1.0 + 1e-3) && m >= closed * (1.0 - rel) && m >= history_max(&s),
                "{wt} {}: max {m:e} vs closed form {closed:e}",
                method.name()
            );
            if let Some(peak) = s.peak_tension_mn_per_m {
                assert!(peak <= m, "{wt} {}", method.name());
            }
        }
    }
}
