//! The tension-controlled ensemble (G = E + τA at fixed V, `minimize::tension_ensemble`): its
//! Legendre partnership with the v̄ ensemble on one mesh, the fluid sphere under tension
//! (Laplace's law), continuation in tension and its fallback, and bad input.

use std::f64::consts::PI;
use std::sync::{Mutex, MutexGuard, OnceLock};

use minimize::{
    relax_composite, relax_tension, relax_tension_from, MinimizeError, Minimizer, Protocol,
    Relaxation, Settings, StepMode, TensionProblem, TensionProtocol, TensionStart, VesicleProblem,
};

/// Target facets of the test meshes.
const FACETS: usize = 600;

/// The v̄-ensemble state of the small test meshes (t/R = 10⁻³).
fn relaxed(alpha: f64, phi_s: f64, v: f64) -> (Protocol, Relaxation) {
    let spec = mesh::CompositeSpec::new(alpha, phi_s, FACETS);
    let protocol = Protocol::new(spec, 1e-3, 0.4, v);
    let r = relax_composite(&protocol, &mut |_| {}).unwrap();
    (protocol, r)
}

/// The settled v̄-ensemble minimum at α = 1, φs = 0.08, v̄ = 0.99 (τR²/B = 11.94), relaxed once
/// for the tests that share it.
fn shared() -> MutexGuard<'static, (Protocol, Relaxation)> {
    static STATE: OnceLock<Mutex<(Protocol, Relaxation)>> = OnceLock::new();
    let state = STATE.get_or_init(|| {
        let (volume, mut r) = relaxed(1.0, 0.08, 0.99);
        r.settle(&volume.settings).unwrap();
        Mutex::new((volume, r))
    });
    state
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn ensembles_agree_on_one_mesh() {
    // The tension ensemble is the Legendre transform of the v̄ ensemble (G = min_A E*(A) + τA):
    // at the tension τR²/B = ν A/(4πB) of a v̄-ensemble minimum (its fluid-area multiplier) and
    // the same volume, that minimum is the tension ensemble's state: the same E and v̄, A = A₀,
    // G/8πB = E/8πB + τ̃/2. Each point is a minimum of G too (positive lowest eigenvalue).
    // Measured: E and v̄ agree to 7.3e-9 and 8.0e-10 at α = 2.1, φs = 0.08, v̄ = 0.997 (two
    // Newton iterations), to 7e-11 or better elsewhere (one iteration). The state is settled
    // first (`Relaxation::settle`): without it the tension run moves E by 2e-7.
    // α = 2.1, φs = 0.02 on this mesh has a negative tension that falls with v̄, and its states
    // are not minima of G: at v̄ = 0.99 (τR²/B = −5.79) the tension run leaves for a state of
    // larger area (measured E/8πB 1.0223 → 1.5276), at 0.997 (−5.66) it drifts by 3·10⁻⁶.
    let points = [
        (1.0, 0.02, 0.99),
        (1.0, 0.02, 0.997),
        (1.0, 0.08, 0.99),
        (1.0, 0.08, 0.997),
        (2.1, 0.08, 0.99),
        (2.1, 0.08, 0.997),
    ];
    for (alpha, phi_s, v) in points {
        let what = format!("alpha {alpha}, phi_s {phi_s}, v {v}");
        let (volume, mut r) = relaxed(alpha, phi_s, v);
        r.settle(&volume.settings).unwrap();
        let tension = r.reduced_tension().unwrap();
        let protocol = TensionProtocol::new(volume, tension);
        let t = relax_tension_from(&protocol, TensionStart::Volume(&r), &mut |_| {}).unwrap();
        assert!(t.warm_start_fallback.is_none(), "{what}");
        let (e_v, e_t) = (
            r.report.energy_over_8pi_b,
            t.report.vesicle.energy_over_8pi_b,
        );
        let (v_v, v_t) = (r.report.reduced_volume, t.report.vesicle.reduced_volume);
        assert!(rel(e_t, e_v) < 1e-8, "{what}: E/8πB {e_v} -> {e_t}");
        assert!(rel(v_t, v_v) < 1e-8, "{what}: v̄ {v_v} -> {v_t}");
        assert!((t.report.area_over_reference - 1.0).abs() < 1e-8, "{what}");
        let g = e_v + 0.5 * tension;
        assert!(
            rel(t.report.grand_energy_over_8pi_b, g) < 1e-10,
            "{what}: G"
        );
        assert_eq!(t.report.reduced_tension, tension);
        assert!(t.outcome.state.step < 1e-9, "{what}");
        let lowest = t.full_space_lowest_eigenvalue.expect("saddle check ran");
        assert!(lowest > 0.0, "{what}: lowest eigenvalue of G {lowest:e}");
    }
}

#[test]
fn fluid_sphere_under_tension_obeys_laplace() {
    // A fluid vesicle (no solid) at fixed V under tension τ: the sphere minimises both the
    // area at fixed V and the bending energy (8πB, scale invariant), so from a prolate
    // ellipsoid G = E + τA relaxes to a sphere of radius R_V = (3V/4π)^{1/3}, with
    // E = 8πB (up to the discretisation), Δp = −ν_V = 2τ/R_V (Laplace, bending adds no
    // pressure by scale invariance) and g = 1 + τ̃ R_V²/(2R²).
    let s = mesh::icosphere(3).unwrap();
    let stretched: Vec<_> = s
        .positions()
        .iter()
        .map(|p| nalgebra::Vector3::new(1.15 * p.x, p.y, p.z / 1.15))
        .collect();
    let mut surface = s.clone();
    surface.set_positions(&stretched).unwrap();
    let params = elastic::Parameters::default();
    let v0 = surface.reduced_volume();
    let mode = StepMode::NormalFluid;
    let fluid = VesicleProblem::with_step_mode(&surface, &stretched, &params, v0, mode).unwrap();
    let x = fluid.initial_coordinates();
    let tension = 20.0;
    let t = TensionProblem::from_volume_problem(&fluid, &x, tension).unwrap();
    let a0 = t.reference_area();
    let volume = t.volume_target();
    let mut solver = Minimizer::new(t.problem(), Settings::default()).unwrap();
    let out = solver.minimize(t.problem(), &x).unwrap();
    assert!(out.lowest_eigenvalue.is_some_and(|l| l > 0.0));
    let report = t.report(&out.state).unwrap();
    let r = (a0 / (4.0 * PI)).sqrt();
    let r_v = (3.0 * volume / (4.0 * PI)).cbrt();
    // Laplace's law; measured 1.9e-3 on 1280 facets (the discrete sphere's bending pressure).
    let laplace = 2.0 * tension * r / r_v;
    let dp = report.reduced_pressure;
    assert!(
        rel(dp, laplace) < 5e-3,
        "Δp R³/B {dp} vs 2τ̃ R/R_V {laplace}"
    );
    // The sphere: v̄ → 1 and E → 8πB to the discretisation of 1280 facets (measured v̄ 0.99838,
    // E/8πB 1.0032, A/A₀ 1.1e-3 and G 1.3e-3 from the sphere's; the mesh keeps the vertex
    // spacing of the ellipsoid).
    let v = report.vesicle.reduced_volume;
    assert!(v > 0.998 && v <= 1.0, "v̄ {v}");
    let e = report.vesicle.energy_over_8pi_b;
    assert!((e - 1.0).abs() < 2e-2, "E/8πB {e}");
    let a_sphere = (r_v / r).powi(2);
    assert!(rel(report.area_over_reference, a_sphere) < 2e-3, "A/A₀");
    let g_sphere = 1.0 + 0.5 * tension * a_sphere;
    let g = report.grand_energy_over_8pi_b;
    assert!(
        rel(g, g_sphere) < 2e-3,
        "G/8πB {g} vs the sphere's {g_sphere}"
    );
    // The envelope theorem of the Legendre transform, independent of the discretisation:
    // dg/dτ̃ = a/2, by central differences of re-converged G at τ̃ (1 ± h).
    let h = 1e-4;
    let g_at = |f: f64| {
        let p = TensionProblem::from_volume_problem(&fluid, &out.state.x, tension * f).unwrap();
        let mut solver = Minimizer::new(p.problem(), Settings::default()).unwrap();
        let o = solver.minimize(p.problem(), &out.state.x).unwrap();
        p.report(&o.state).unwrap().grand_energy_over_8pi_b
    };
    let slope = (g_at(1.0 + h) - g_at(1.0 - h)) / (2.0 * h * tension);
    let half_a = 0.5 * report.area_over_reference;
    assert!(rel(slope, half_a) < 1e-6, "dg/dτ̃ {slope} vs a/2 {half_a}");
}

#[test]
fn reduced_tension_is_minus_the_area_derivative_of_the_energy() {
    // The units and sign of `Relaxation::reduced_tension` (τR²/B = ν A/4πB, τ = −∂E/∂A_fluid at
    // fixed V and A_solid) against the branch's own Legendre transform: re-converged energies
    // at A_fluid (1 ± h), (1 ± 2h), Richardson-extrapolated (`fluid_tension_along_branch`,
    // in units B = 1 and the mesh's lengths, 4π against A = A₀ here).
    let mut guard = shared();
    let (volume, r) = &mut *guard;
    let reduced = r.reduced_tension().unwrap();
    let area = r.problem.total_area_target();
    let branch = r
        .fluid_tension_along_branch(&volume.settings, 5e-5)
        .unwrap();
    let from_branch = branch.tension * area / (4.0 * PI);
    // Measured: 11.9408186 and 11.9408201 (1.2e-7 relative; the differences' own truncation
    // estimate, 2.7e-3, is a loose bound).
    assert!(
        (reduced - from_branch).abs() < 1e-5 * reduced.abs(),
        "τR²/B {reduced} from the multiplier, {from_branch} from −∂E/∂A (estimate {:e})",
        branch.error_estimate
    );
    assert!(reduced > 0.0, "{reduced}");
}

#[test]
fn a_state_at_one_tension_starts_the_run_at_another() {
    // Mesh continuation in tension: the state at τ₁ (itself warm-started from the v̄
    // ensemble) starts the run at τ₂ = 2τ₁ at full stiffness, without the cold protocol; the
    // state at τ₂ then brings the run back to τ₁ and finds the first state again, up to
    // the path-dependent tangential spacing of the fluid vertices (normal-only steps, no
    // re-averaging; measured: E 4.0e-5 and v̄ 1.7e-5 relative, against a discretisation error
    // of about 10⁻³). A higher tension pulls the membrane in: less area, higher v̄, higher E
    // on this branch.
    let guard = shared();
    let (volume, r) = &*guard;
    let t1 = r.reduced_tension().unwrap();
    let at = |t| TensionProtocol::new(volume.clone(), t);
    let first = relax_tension_from(&at(t1), TensionStart::Volume(r), &mut |_| {}).unwrap();
    let second =
        relax_tension_from(&at(2.0 * t1), TensionStart::Tension(&first), &mut |_| {}).unwrap();
    assert!(second.warm_start_fallback.is_none());
    assert_eq!(second.start_reduced_tension, t1);
    let (a, b) = (&first.report, &second.report);
    assert!(b.area_over_reference < a.area_over_reference);
    assert!(b.vesicle.reduced_volume > a.vesicle.reduced_volume);
    assert!(b.vesicle.energy_over_8pi_b > a.vesicle.energy_over_8pi_b);
    assert!(second.full_space_lowest_eigenvalue.is_some_and(|l| l > 0.0));
    let back = relax_tension_from(&at(t1), TensionStart::Tension(&second), &mut |_| {}).unwrap();
    let (e1, e) = (
        a.vesicle.energy_over_8pi_b,
        back.report.vesicle.energy_over_8pi_b,
    );
    assert!(rel(e, e1) < 1e-4, "E/8πB {e1} -> {e}");
    let (v1, v) = (a.vesicle.reduced_volume, back.report.vesicle.reduced_volume);
    assert!(rel(v, v1) < 5e-5, "v̄ {v1} -> {v}");
}

#[test]
fn a_failed_warm_start_falls_back_to_the_cold_protocol() {
    // A warm start from a broken state (a NaN coordinate) cannot run; the cold protocol (v̄ ensemble at v̄₀, continuation in tension) then gives the state,
    // and the relaxation says why.
    let (volume, r) = relaxed(1.0, 0.08, 0.99);
    let protocol = TensionProtocol::new(volume, r.reduced_tension().unwrap());
    let mut good = relax_tension_from(&protocol, TensionStart::Volume(&r), &mut |_| {}).unwrap();
    let e = good.report.vesicle.energy_over_8pi_b;
    good.outcome.state.x[0] = f64::NAN;
    let cold = relax_tension_from(&protocol, TensionStart::Tension(&good), &mut |_| {}).unwrap();
    let why = cold
        .warm_start_fallback
        .as_deref()
        .expect("the warm start failed");
    assert!(!why.is_empty());
    assert!(cold.outcome.state.step < 1e-9);
    let e_cold = cold.report.vesicle.energy_over_8pi_b;
    assert!(rel(e_cold, e) < 1e-8, "E/8πB {e} warm, {e_cold} cold");
}

#[test]
fn bad_tension_inputs_are_typed_errors() {
    let guard = shared();
    let (volume, r) = &*guard;
    let e =
        relax_tension(&TensionProtocol::new(volume.clone(), f64::NAN), &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            e,
            MinimizeError::InvalidInput {
                field: "reduced_tension",
                ..
            }
        ),
        "{e}"
    );
    let mut p = TensionProtocol::new(volume.clone(), 10.0);
    p.min_step_fraction = 0.0;
    let e = relax_tension(&p, &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("min_step_fraction"), "{e}");
    // A warm start on another mesh.
    let mut other = TensionProtocol::new(volume.clone(), 10.0);
    other.volume.spec = mesh::CompositeSpec::new(2.1, 0.08, FACETS);
    let e = relax_tension_from(&other, TensionStart::Volume(r), &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            e,
            MinimizeError::InvalidInput {
                field: "warm start",
                ..
            }
        ),
        "{e}"
    );
}
