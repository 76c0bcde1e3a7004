//! The composite-vesicle protocol:
//! a flat solid domain (eq M1 outline) in a fluid vesicle, relaxed by
//! [`minimize::relax_composite`] and stiffened from t/R = 10⁻³ to 10⁻⁴.

use minimize::{relax_composite, Protocol, Relaxation};

/// The paper's convergence criteria (SI section 4, step 5): Newton step below 10⁻⁹,
/// constraints at 10⁻¹⁰ relative, a minimum (lowest constrained eigenvalue > 0), and
/// the solid nearly isometric to its flat reference: its integrated Gaussian
/// curvature (angle deficits over solid-interior vertices) is far below that of a
/// spherical cap of the same area, φs·4π (Gauss–Bonnet), because the curvature is
/// expelled into the fluid boundary layer.
fn assert_converged_minimum(r: &Relaxation, phi_s: f64, k_fraction: f64, what: &str) {
    let s = &r.outcome.state;
    assert!(s.step < 1e-9, "{what}: Newton step {:e}", s.step);
    assert!(
        s.constraint_residual < 1e-10,
        "{what}: constraints {:e}",
        s.constraint_residual
    );
    let lowest = r.outcome.lowest_eigenvalue.expect("saddle check ran");
    assert!(
        lowest > 0.0,
        "{what}: lowest constrained eigenvalue {lowest:e}"
    );
    let cap = phi_s * 4.0 * std::f64::consts::PI;
    let k = r.report.solid_gaussian_curvature;
    assert!(
        k.abs() < k_fraction * cap,
        "{what}: solid Gaussian curvature {k} vs cap {cap}"
    );
    assert!(r.report.energy_over_8pi_b.is_finite());
    assert!((r.report.solid_area_fraction - phi_s).abs() < 1e-9);
}

#[test]
fn small_composite_vesicle_converges_at_t_over_r_1e3_then_1e4() {
    // The paper's reduced-volume range, from the default two-cap start.
    let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
    let target = 0.99;
    let protocol = Protocol::new(spec, 1e-3, 0.4, target);
    let mut r = relax_composite(&protocol, &mut |_| {}).unwrap();
    assert!((r.report.reduced_volume - target).abs() < 1e-9);
    // At t/R = 1e-3 the solid still keeps a sixth of a cap's curvature at v̄ = 0.99
    // (measured 0.165 of 1.005); a ten times thinner solid expels most of it.
    assert_converged_minimum(&r, 0.08, 0.25, "t/R = 1e-3");
    let (e3, k3) = (
        r.report.energy_over_8pi_b,
        r.report.solid_gaussian_curvature,
    );
    r.stiffen(&protocol, 1e-4, &mut |_| {}).unwrap();
    assert_converged_minimum(&r, 0.08, 0.1, "t/R = 1e-4");
    assert!(
        r.report.solid_gaussian_curvature.abs() < 0.5 * k3.abs(),
        "K {k3} -> {}",
        r.report.solid_gaussian_curvature
    );
    // A stiffer solid cannot lower the minimum much: the strain is already tiny.
    let e4 = r.report.energy_over_8pi_b;
    assert!((e4 - e3).abs() < 0.05 * e3, "E/8πB {e3} -> {e4}");
    assert!(r.young_modulus > 0.99e8);
}

#[test]
fn the_papers_flat_top_start_also_converges() {
    // SI section 4's start: the mesh as generated (v̄ ≈ 0.77), v̄ ramped up from there.
    let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
    let v0 = mesh::composite_vesicle(&spec)
        .unwrap()
        .surface
        .reduced_volume();
    let target = v0 + 0.02;
    let protocol = Protocol::new(spec, 1e-3, 0.4, target).with_start(minimize::Start::FlatTop);
    let r = relax_composite(&protocol, &mut |_| {}).unwrap();
    assert!((r.report.reduced_volume - target).abs() < 1e-9);
    assert_converged_minimum(&r, 0.08, 0.1, "flat-top start, t/R = 1e-3");
}

#[test]
fn bad_protocol_inputs_are_typed_errors() {
    let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
    for (t, nu, v) in [(0.0, 0.4, 0.9), (1e-3, 1.5, 0.9), (1e-3, 0.4, 1.2)] {
        let e = relax_composite(&Protocol::new(spec.clone(), t, nu, v), &mut |_| {}).unwrap_err();
        assert!(
            matches!(e, minimize::MinimizeError::InvalidInput { .. }),
            "{e}"
        );
    }
    let mut no_polish = Protocol::new(spec.clone(), 1e-3, 0.4, 0.9);
    no_polish.polish_iterations = 0;
    let e = relax_composite(&no_polish, &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("polish_iterations"), "{e}");
    let bad_mesh = mesh::CompositeSpec::new(1.0, 0.08, 10);
    let e = relax_composite(&Protocol::new(bad_mesh, 1e-3, 0.4, 0.9), &mut |_| {}).unwrap_err();
    // mesh's own error, typed, as the source.
    assert!(matches!(e, minimize::MinimizeError::Mesh(_)), "{e}");
    let source = std::error::Error::source(&e).expect("the mesh error");
    assert!(
        source.downcast_ref::<mesh::MeshError>().is_some(),
        "{source}"
    );
}

#[test]
fn mirror_reduced_relaxation_matches_the_full_space_one() {
    // The symmetry-reduced problem (a quarter of the unknowns) gives
    // the same minimum as the full mesh when the minimum is symmetric, and the full
    // space's saddle check confirms it is a minimum there.
    let spec = mesh::CompositeSpec::new(1.4, 0.08, 600);
    let mirrored = Protocol::new(spec.clone(), 1e-3, 0.4, 0.99);
    let mut full = mirrored.clone();
    full.step_mode = minimize::StepMode::NormalFluid;
    let a = relax_composite(&mirrored, &mut |_| {}).unwrap();
    let b = relax_composite(&full, &mut |_| {}).unwrap();
    assert_converged_minimum(&a, 0.08, 0.25, "mirrored");
    assert_converged_minimum(&b, 0.08, 0.25, "full");
    let (ea, eb) = (a.report.energy_over_8pi_b, b.report.energy_over_8pi_b);
    // Both reach the 1e-9 step; the energies differ by the path-dependent tangential
    // spacing of the fluid vertices (normal-only steps, re-averaged between rounds):
    // measured 2e-7 relative, far below the discretisation error (~1e-3).
    assert!((ea - eb).abs() < 1e-5 * eb, "mirrored {ea} vs full {eb}");
    let lowest = a
        .full_space_lowest_eigenvalue
        .expect("full-space check ran");
    assert!(lowest > 0.0, "full-space lowest eigenvalue {lowest}");
    assert_eq!(b.full_space_lowest_eigenvalue, b.outcome.lowest_eigenvalue);
    assert!(a.polish.is_none() && b.polish.is_none());
}

#[test]
fn a_symmetric_saddle_is_polished_to_a_full_space_minimum() {
    // The timing row (α = 1, φs = 0.08, v̄ = 0.985, 2568 facets, t/R = 10⁻⁴): the
    // mirror-reduced minimum is a saddle of the full problem (measured lowest eigenvalue
    // −1.2e-3). The polish descends along the circular domain's soft bending-direction mode
    // for about 350 iterations (measured 347 in the half-turn subspace, 349 in the full space,
    // to the same state) to a minimum 1.9e-4 below it; the final run's budget of 200 iterations
    // stopped it half way and kept the saddle.
    let spec = mesh::CompositeSpec::new(1.0, 0.08, 1000).with_outline_edge(0.08);
    let protocol = Protocol::new(spec, 1e-4, 0.4, 0.985);
    let r = relax_composite(&protocol, &mut |_| {}).unwrap();
    assert_eq!(r.mesh.surface.n_facets(), 2568);
    let p = r
        .polish
        .as_ref()
        .expect("the symmetric state is a full-space saddle");
    assert!(p.rejected.is_none(), "{:?}", p.rejected);
    assert!(p.iterations > 200, "{} iterations", p.iterations);
    // The minimum keeps the half turn about z (a bent circular domain does at any bending
    // direction), so the half-turn-symmetric run reaches it without a full-space run.
    assert!(p.half_turn, "a full-space run was needed");
    let e = p.polished_energy_over_8pi_b.expect("converged");
    assert!(
        e < p.mirrored_energy_over_8pi_b - 1e-4,
        "{} -> {e}",
        p.mirrored_energy_over_8pi_b
    );
    assert_eq!(r.report.energy_over_8pi_b, e);
    assert!(r.full_space_lowest_eigenvalue.is_some_and(|l| l > 0.0));
    assert_converged_minimum(&r, 0.08, 0.01, "polished timing row");
}

#[test]
fn branch_tension_equals_the_fluid_area_multiplier() {
    // The Legendre transform on the state's own branch: re-converged energies at A_fluid (1 ± h), (1 ± 2h) with
    // V and A_solid held give −∂E/∂A_fluid, which the envelope theorem makes equal to
    // the fluid-area multiplier on the same mesh.
    let spec = mesh::CompositeSpec::new(1.4, 0.04, 600);
    let protocol = Protocol::new(spec, 1e-3, 0.4, 0.99);
    let mut r = relax_composite(&protocol, &mut |_| {}).unwrap();
    let before = (
        r.problem.fluid_area_target(),
        r.outcome.state.energy,
        r.outcome.state.x.clone(),
    );
    let t = r
        .fluid_tension_along_branch(&protocol.settings, 5e-5)
        .unwrap();
    let nu = t.multiplier;
    // Measured: τ = −4.8849427, ν = −4.8849419 (estimate 2.2e-5), state's ν −4.8848693.
    assert_eq!(
        t.state_multiplier,
        r.outcome.state.multipliers[r.problem.fluid_area_index()]
    );
    // Exact up to the truncation of the differences: the same parametrisation.
    assert!(
        (t.tension - nu).abs() <= t.error_estimate,
        "branch tension {} vs multiplier {nu} (estimate {:e})",
        t.tension,
        t.error_estimate
    );
    // The relaxation's own multiplier: off by the tangential stationarity that
    // normal-only fluid steps leave, far below the discretisation error (~1e-3).
    assert!(
        (t.tension - t.state_multiplier).abs() < 1e-4 * nu.abs(),
        "branch tension {} vs the state's multiplier {}",
        t.tension,
        t.state_multiplier
    );
    assert!(
        t.error_estimate < 1e-4 * nu.abs(),
        "estimate {:e}",
        t.error_estimate
    );
    assert!(t.iterations > 0);
    // The problem and the converged state are left as they were.
    assert_eq!(r.problem.fluid_area_target(), before.0);
    assert_eq!(r.outcome.state.energy, before.1);
    assert_eq!(r.outcome.state.x, before.2);
    assert_eq!(r.problem.problem.energy(&before.2).unwrap(), before.1);
    // A step outside (0, 0.01] is a typed error naming the field.
    for h in [0.0, -1e-4, 0.5, f64::NAN] {
        let e = r
            .fluid_tension_along_branch(&protocol.settings, h)
            .unwrap_err();
        assert!(e.to_string().contains("relative_step"), "{e}");
    }
}

#[test]
fn a_failed_convexified_first_attempt_runs_again_with_the_exact_volume_stage() {
    // A stiffness ramp in one jump of 10⁴ with a 60-iteration stage budget cannot advance at its
    // full increment, nor at half of it (in log Y). The first attempt (convexified volume stage)
    // gives up after those two failed stages; the second, with the exact volume stage, halves
    // the increment further as before and converges.
    let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
    let mut protocol = Protocol::new(spec, 1e-4, 0.4, 0.99);
    protocol.young_factor = 1e4;
    protocol.rounds = 1;
    protocol.stage_settings.max_iterations = 60;
    let mut volume_stages = 0;
    let r = relax_composite(&protocol, &mut |p| {
        if let minimize::Progress::Stage(s) = p {
            if matches!(s.stage, minimize::Stage::ReducedVolume(_)) {
                volume_stages += 1;
            }
        }
    })
    .unwrap();
    let why = r
        .exact_fallback
        .as_deref()
        .expect("the first attempt failed");
    assert!(
        matches!(
            why,
            minimize::MinimizeError::ContinuationFailed {
                stage: "Young modulus",
                ..
            }
        ),
        "{why}"
    );
    assert_eq!(volume_stages, 2, "two attempts, one volume stage each");
    assert_converged_minimum(&r, 0.08, 0.1, "after the fallback");
    // The default protocol needs no fallback on this mesh.
    let plain = relax_composite(
        &Protocol::new(r.mesh.spec.clone(), 1e-4, 0.4, 0.99),
        &mut |_| {},
    )
    .unwrap();
    assert!(plain.exact_fallback.is_none());
}

#[test]
fn a_refined_mesh_starts_from_the_relaxed_coarse_state() {
    // Mesh continuation (`relax_composite_from`): the coarse minimum carried onto the uniformly
    // refined mesh of the same vesicle starts the fine run near its minimum, at the coarse run's
    // stiffness. Measured (3648 → 7464 facets, t/R = 1e-3): volume stage 28 iterations instead of
    // 70 from the two-cap start, 91 in all (with a 60-iteration full-space polish) instead of 148,
    // and the same polished minimum to 2·10⁻⁵ (1.043462 against 1.043476).
    let spec = mesh::CompositeSpec::new(1.4, 0.08, 300);
    let (t, v) = (1e-3, 0.99);
    let coarse = relax_composite(&Protocol::new(spec.clone(), t, 0.4, v), &mut |_| {}).unwrap();
    let fine_protocol = Protocol::new(spec.uniformly_refined(2f64.sqrt()).unwrap(), t, 0.4, v);
    let direct = relax_composite(&fine_protocol, &mut |_| {}).unwrap();
    let from = minimize::relax_composite_from(&fine_protocol, &coarse, &mut |_| {}).unwrap();
    assert!(from.continuation_fallback.is_none());
    assert_eq!(from.mesh.surface.n_facets(), direct.mesh.surface.n_facets());
    assert!(from.mesh.surface.n_facets() > coarse.mesh.surface.n_facets());
    assert_converged_minimum(&from, 0.08, 0.25, "from the coarse state");
    assert!((from.report.reduced_volume - v).abs() < 1e-9);
    let (ef, ed) = (
        from.report.energy_over_8pi_b,
        direct.report.energy_over_8pi_b,
    );
    assert!(
        (ef - ed).abs() < 1e-4 * ed,
        "fine minimum {ef} from the coarse state, {ed} directly"
    );
    // No stiffness ramp: the volume stage runs at the coarse run's (and the target's) Y.
    assert!(from
        .stages
        .iter()
        .all(|s| !matches!(s.stage, minimize::Stage::YoungModulus(_))));
    let (sf, sd) = (from.stages[0].iterations, direct.stages[0].iterations);
    assert!(
        2 * sf < sd,
        "volume stage: {sf} iterations from the coarse state, {sd} directly"
    );
    assert!(from.iterations < direct.iterations);

    // Another outline is not a coarse state of this vesicle.
    let other = Protocol::new(mesh::CompositeSpec::new(2.1, 0.08, 300), t, 0.4, v);
    let e = minimize::relax_composite_from(&other, &coarse, &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            e,
            minimize::MinimizeError::InvalidInput {
                field: "coarse relaxation",
                ..
            }
        ),
        "{e}"
    );
}
