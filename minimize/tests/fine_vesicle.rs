//! The fluid vesicle on finer meshes: the start (a stretched sphere at v̄ ≈ 0.98) is too far
//! from the volume target for projection alone, and the minimiser approaches the target by
//! continuation (`Settings::target_continuation`).

use minimize::{MinimizeError, Minimizer, Outcome, Settings, StepMode, VesicleProblem};

/// The geodesic sphere of `frequency` (20·f² facets) stretched as the fluid scene does.
fn stretched_sphere(frequency: u32) -> mesh::Surface {
    let mut surface = mesh::geodesic_sphere(frequency).unwrap();
    for p in surface.positions_mut() {
        p.z *= 1.25;
        p.x *= 0.95;
    }
    surface
}

fn fluid(surface: &mesh::Surface, reduced_volume: f64) -> VesicleProblem {
    VesicleProblem::with_step_mode(
        surface,
        surface.positions(),
        &elastic::Parameters::default(),
        reduced_volume,
        StepMode::NormalFluid,
    )
    .unwrap()
}

/// Extents along x, y, z, sorted.
fn sorted_extents(x: &[f64]) -> Vec<f64> {
    let mut ext: Vec<f64> = (0..3)
        .map(|k| {
            let c = x.iter().skip(k).step_by(3);
            c.clone().fold(f64::MIN, |m, v| m.max(*v)) - c.fold(f64::MAX, |m, v| m.min(*v))
        })
        .collect();
    ext.sort_by(f64::total_cmp);
    ext
}

fn relax(
    reduced_volume: f64,
    settings: Settings,
) -> (VesicleProblem, Result<Outcome, MinimizeError>) {
    let surface = stretched_sphere(16);
    assert_eq!(surface.n_facets(), 5120);
    let v = fluid(&surface, reduced_volume);
    let mut solver = Minimizer::new(&v.problem, settings).unwrap();
    let out = solver.minimize(&v.problem, &v.initial_coordinates());
    (v, out)
}

/// At 5120 facets, v̄ = 0.8 and 0.9 converge to the paper's criterion (step below 1e-9) at a
/// minimum on the prolate branch, with the energy within 0.3% of the continuum prolate
/// shape: E/(8πB) = 1.1896 at v̄ = 0.9 and 1.3874 at 0.8 from an independent axisymmetric
/// solution (`docs/measurements/prolate_continuum.py`, meridian of 50 and 100 segments
/// extrapolated in h²: the prolate branch of Seifert, Berndl and Lipowsky 1991 at zero spontaneous curvature). The
/// discretisation error of the mesh is positive (measured: +0.07% at v̄ = 0.9, +0.17% at 0.8), so the mesh
/// energy must also lie above the continuum one.
#[test]
fn fluid_vesicle_at_5120_facets_converges_at_reduced_volumes_0p8_and_0p9() {
    for (reduced_volume, continuum) in [(0.8, 1.3874), (0.9, 1.1896)] {
        let (v, out) = relax(reduced_volume, Settings::default());
        let out = out.unwrap_or_else(|e| panic!("v̄ = {reduced_volume}: {e}"));
        let r = v.report(&out.state.x).unwrap();
        assert!(out.state.step < 1e-9, "step {}", out.state.step);
        assert!(out.state.constraint_residual <= 1e-12);
        assert!((r.reduced_volume - reduced_volume).abs() < 1e-10);
        let lowest = out.lowest_eigenvalue.unwrap();
        assert!(
            lowest > 0.0,
            "v̄ = {reduced_volume}: lowest eigenvalue {lowest}"
        );
        let e = r.energy_over_8pi_b;
        assert!(
            e > continuum && e < continuum * 1.003,
            "v̄ = {reduced_volume}: E/8πB = {e}, continuum {continuum}"
        );
        // Prolate: one long axis, the other two equal to 5%.
        let ext = sorted_extents(&out.state.x);
        assert!(
            ext[2] > 1.3 * ext[1] && ext[1] < 1.05 * ext[0],
            "extents {ext:?}"
        );
    }
}

/// Without the continuation the same start fails in its first restoration, as projection
/// alone cannot reach the volume target from it; the error names the restoration.
#[test]
fn without_target_continuation_the_fine_start_fails_to_restore() {
    let settings = Settings {
        target_continuation: false,
        ..Settings::default()
    };
    let (_, out) = relax(0.8, settings);
    match out {
        Err(MinimizeError::RestorationFailed { residual, .. }) => assert!(residual > 1e-12),
        other => panic!(
            "expected RestorationFailed, got {:?}",
            other.map(|o| o.state.energy)
        ),
    }
}

/// The continuation's iterations are reported to the observer as they happen, the first
/// ones before the volume target is met (large residual), and the run's history holds them.
#[test]
fn continuation_iterations_reach_the_observer() {
    let surface = stretched_sphere(16);
    let v = fluid(&surface, 0.9);
    let mut solver = Minimizer::new(&v.problem, Settings::default()).unwrap();
    let mut seen = Vec::new();
    let out = solver
        .minimize_with(&v.problem, &v.initial_coordinates(), &mut |r| {
            seen.push((r.iteration, r.constraint_residual))
        })
        .unwrap();
    assert_eq!(seen.len(), out.history.len());
    assert!(seen.windows(2).all(|w| w[1].0 > w[0].0), "{seen:?}");
    assert!(seen[0].1 > 1e-3, "first residual {}", seen[0].1);
    assert!(out.state.constraint_residual <= 1e-12);
}
