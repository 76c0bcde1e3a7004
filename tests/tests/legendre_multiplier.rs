//! The tension as the Legendre transform of the energy curve (`morphology::legendre`, the paper: "tension is
//! the reduced-volume derivative of the energies of Figure 3") equals the area-constraint multiplier that `minimize`
//! returns, to the truncation error of the v̄ derivative.
//!
//! A fluid vesicle (no solid, so the ∂e/∂φs term is absent) on one fixed mesh, relaxed to the prolate minimum at five
//! reduced volumes: on one mesh the discretisation error is the same smooth function of v̄ for every point, so the
//! only differences left are the finite-difference truncation (estimated by
//! `legendre::derivative_truncation_nonuniform`) and the convergence tolerance.

mod common;

use minimize::{Minimizer, Settings, StepMode, VesicleProblem};
use morphology::legendre;

/// E/(8πB) and τR²/B from the fluid-area multiplier (τ_A = ν_A A/4π) and from the volume multiplier
/// (τ_V = −3Vν_V/8π, equal to τ_A by the scaling relation 2Aν_A + 3Vν_V = 0 of a scale-invariant energy) of the
/// fluid vesicle relaxed at `reduced_volume`.
fn relax(reduced_volume: f64) -> (f64, f64, f64) {
    let surface = common::prolate_start(3);
    let params = elastic::Parameters::default();
    let v = VesicleProblem::with_step_mode(
        &surface,
        surface.positions(),
        &params,
        reduced_volume,
        StepMode::NormalFluid,
    )
    .unwrap();
    let mut solver = Minimizer::new(&v.problem, Settings::default()).unwrap();
    let out = solver
        .minimize(&v.problem, &v.initial_coordinates())
        .unwrap();
    assert!(
        out.state.step < 1e-9,
        "v̄ = {reduced_volume}: step {}",
        out.state.step
    );
    assert!(out.lowest_eigenvalue.unwrap() > 0.0, "a minimum");
    let constraints = v.problem.constraints();
    let index = |name: &str| constraints.iter().position(|c| c.name == name).unwrap();
    let (ka, kv) = (index("fluid_area"), index("volume"));
    let (area, volume) = (constraints[ka].target, constraints[kv].target);
    let pi = std::f64::consts::PI;
    // τ = −∂E/∂A = ν_A (L = E + Σ ν (c − c₀)), reduced by R² = A/4π with B = 1.
    let tension_area = out.state.multipliers[ka] * area / (4.0 * pi);
    let tension_volume = -3.0 * volume * out.state.multipliers[kv] / (8.0 * pi);
    let r = v.report(&out.state.x).unwrap();
    (r.energy_over_8pi_b, tension_area, tension_volume)
}

/// Along the curve, v̄ changes through the volume target at fixed area, so the energy's v̄-derivative is the volume
/// multiplier's tension exactly (envelope theorem) up to the derivative's truncation error; the area multiplier
/// agrees with it to the discretisation error. Measured (1280 facets, v̄ = 0.88-0.92): the Legendre tension plus its
/// truncation estimate matches τ_V to 2·10⁻⁵-10⁻⁴, and τ_A lies 0.05-0.1 % from τ_V: with normal-only fluid steps
/// the tangential forces are not balanced on the mesh, so 2Aν_A + 3Vν_V is 7·10⁻⁴ of 2Aν_A instead of 0.
#[test]
fn legendre_tension_of_the_energy_curve_equals_the_constraint_multipliers() {
    let volumes = [0.88, 0.89, 0.9, 0.91, 0.92];
    let relaxed: Vec<(f64, f64, f64)> = volumes.iter().map(|&v| relax(v)).collect();
    let energies: Vec<f64> = relaxed.iter().map(|r| r.0).collect();
    let de = legendre::derivative_nonuniform(&volumes, &energies).unwrap();
    let trunc = legendre::derivative_truncation_nonuniform(&volumes, &energies).unwrap();
    let legendre = legendre::tension_along_curve(&volumes, &energies, 0.0).unwrap();
    for (i, &(_, tension_area, tension_volume)) in relaxed.iter().enumerate() {
        let v = volumes[i];
        assert!((legendre[i] - 3.0 * v * de[i]).abs() < 1e-12);
        // The prolate branch: e falls as v̄ grows toward the sphere, so the tension is negative.
        assert!(tension_area < 0.0 && tension_volume < 0.0, "v̄ = {v}");
        let truncation = 3.0 * v * trunc[i];
        // The truncation estimate is small against the tension, so these are sharp tests.
        assert!(
            truncation.abs() < 1e-3 * tension_volume.abs(),
            "v̄ = {v}: {truncation:.2e}"
        );
        let corrected = legendre[i] + truncation;
        assert!(
            (corrected - tension_volume).abs() <= 0.2 * truncation.abs() + 2e-5 * tension_volume.abs(),
            "v̄ = {v}: Legendre {} (+ truncation {truncation:.2e}) against volume multiplier {tension_volume}",
            legendre[i]
        );
        assert!(
            (legendre[i] - tension_area).abs() <= truncation.abs() + 1.5e-3 * tension_area.abs(),
            "v̄ = {v}: Legendre {} against area multiplier {tension_area}",
            legendre[i]
        );
    }
}
