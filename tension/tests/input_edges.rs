//! The edges of the documented input ranges: they work, or fail with an error naming the field.

use tension::*;

fn problem(props: PhysicalProperties) -> TensionProblem {
    TensionProblem::for_membrane(
        Membrane::from_wt_percent(70.0).unwrap(),
        30.0,
        CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap(),
        props,
        ModelOptions::default(),
    )
    .unwrap()
}

/// `output_points = 100000`, the scene's documented maximum, with the default step limit: the
/// driver stops on every output time, and those stops do not count against `max_steps`.
#[test]
fn output_points_at_the_documented_maximum() {
    let p = problem(PhysicalProperties::default());
    let many = SolverOptions {
        output_points: 100_000,
        ..SolverOptions::default()
    };
    for method in [Method::Convolution, Method::Rodas4] {
        let s = method.solve(&p, &many).unwrap();
        assert!(s.history.len() >= 100_000, "{}", s.history.len());
        let few = method.solve(&p, &SolverOptions::default()).unwrap();
        let rel = (s.final_strain() - few.final_strain()).abs() / few.final_strain();
        assert!(rel < 1e-6, "{}: {rel:e}", method.name());
    }
    // max_steps still bounds the free steps
    let tight = SolverOptions {
        max_steps: 3,
        output_points: 2,
        ..SolverOptions::default()
    };
    let e = solve_rodas4(&p, &tight).unwrap_err();
    assert!(matches!(e, TensionError::StepLimit { .. }), "{e}");
}

/// κ_S = 0 (a solid without thermal expansion) is inside the stated range [0, 0.1]: it
/// validates, the two solvers agree, and ln A_eq follows eq 1B with the φs integral
/// (κ_S − κ_F) ∫φs dT: at 22 °C A_eq is larger than with κ_S = κ_F (the solid shrinks less).
#[test]
fn zero_solid_expansivity_is_accepted() {
    let zero = PhysicalProperties {
        thermal_expansivity_solid_per_c: 0.0,
        ..Default::default()
    };
    zero.validate().unwrap();
    let p = problem(zero);
    let a = solve_convolution(&p, &SolverOptions::with_rtol(1e-10)).unwrap();
    let b = solve_rodas4(&p, &SolverOptions::with_rtol(1e-10)).unwrap();
    let rel = (a.final_strain() - b.final_strain()).abs() / a.final_strain();
    assert!(rel < 1e-8, "{rel:e}");
    let base = problem(PhysicalProperties::default());
    let ln0 = p.equilibrium_area().ln_area(22.0).unwrap();
    let ln1 = base.equilibrium_area().ln_area(22.0).unwrap();
    let integral = base.equilibrium_area().phi_integral(22.0).unwrap();
    assert!(
        (ln0 - (ln1 - 0.005 * integral)).abs() < 1e-12,
        "{ln0} {ln1} {integral}"
    );
    assert!(ln0 > ln1);
}

/// κ_F = κ_S = 0 and ΔA = 0: A_eq never changes, so the tension stays exactly 0.
#[test]
fn no_expansion_at_all_gives_no_tension() {
    let none = PhysicalProperties {
        thermal_expansivity_fluid_per_c: 0.0,
        thermal_expansivity_solid_per_c: 0.0,
        area_change_fluid_to_solid: 0.0,
        ..Default::default()
    };
    let p = problem(none);
    for method in Method::ALL {
        let s = method.solve(&p, &SolverOptions::default()).unwrap();
        assert!(
            s.history.iter().all(|r| r.tension_mn_per_m == 0.0),
            "{}",
            method.name()
        );
    }
}

/// Negative expansivities are outside the model: an error naming the field and the range.
#[test]
fn negative_expansivity_is_a_named_error() {
    let bad = PhysicalProperties {
        thermal_expansivity_solid_per_c: -0.001,
        ..Default::default()
    };
    let e = bad.validate().unwrap_err().to_string();
    assert!(
        e.contains("thermal_expansivity_solid_per_c") && e.contains(">= 0"),
        "{e}"
    );
}
