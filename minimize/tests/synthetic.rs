//! The solver core on synthetic problems with known answers.

mod common;

use common::*;
use minimize::{
    rigid_body_gauge, EvaluationError, MinimizeError, Minimizer, Problem, Settings, SmoothFunction,
    StepKind,
};
use nalgebra::{DMatrix, DVector};

/// Dense KKT solution of min ½xᵀAx − bᵀx s.t. Cx = t.
fn dense_kkt(a: &DMatrix<f64>, b: &[f64], c: &[Vec<f64>], t: &[f64]) -> Vec<f64> {
    let n = a.nrows();
    let m = c.len();
    let mut k = DMatrix::zeros(n + m, n + m);
    k.view_mut((0, 0), (n, n)).copy_from(a);
    for (r, row) in c.iter().enumerate() {
        for j in 0..n {
            k[(n + r, j)] = row[j];
            k[(j, n + r)] = row[j];
        }
    }
    let mut rhs = DVector::zeros(n + m);
    rhs.rows_mut(0, n).copy_from_slice(b);
    rhs.rows_mut(n, m).copy_from_slice(t);
    let sol = k.lu().solve(&rhs).expect("KKT nonsingular");
    sol.rows(0, n).iter().copied().collect()
}

fn dense_rows(n: usize, seed: u64, m: usize) -> Vec<Vec<f64>> {
    let mut rng = minimize::SplitMix64::new(seed);
    (0..m)
        .map(|_| (0..n).map(|_| 1.0 + rng.symmetric()).collect())
        .collect()
}

/// A tridiagonal SPD quadratic with three dense linear constraints: one Newton step
/// solves it exactly (bordered Schur solve against the dense KKT solution).
#[test]
fn qp_with_dense_equality_constraints_matches_dense_kkt() {
    let n = 60;
    let mut entries = Vec::new();
    for i in 0..n {
        entries.push((i, i, 4.0 + (i % 7) as f64));
        if i + 1 < n {
            entries.push((i + 1, i, -1.0));
        }
    }
    let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
    let q = Quadratic {
        n,
        entries,
        b: b.clone(),
    };
    let a = q.dense();
    let rows = dense_rows(n, 7, 3);
    let targets = [1.0, -2.0, 0.5];
    let mut p = Problem::new(n).unwrap();
    p.add_term("quadratic", Box::new(q), 1.0).unwrap();
    for (r, t) in rows.iter().zip(targets) {
        p.add_constraint("linear", Box::new(Linear(r.clone())), t)
            .unwrap();
    }
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let out = solver.minimize(&p, &vec![0.0; n]).unwrap();
    let exact = dense_kkt(&a, &b, &rows, &targets);
    let err = out
        .state
        .x
        .iter()
        .zip(&exact)
        .map(|(x, e)| (x - e).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-12, "max error {err}");
    assert!(out.iterations <= 3, "iterations {}", out.iterations);
    assert!(out.state.constraint_residual < 1e-12);
    assert!(out.lowest_eigenvalue.unwrap() > 0.0);
}

/// The lowest eigenvalue of the Hessian on the constraint tangent space (saddle
/// check) against a dense null-space computation.
#[test]
fn saddle_check_lowest_eigenvalue_matches_dense_reduced_hessian() {
    let n = 40;
    let mut entries = Vec::new();
    for i in 0..n {
        entries.push((i, i, 2.0 + 0.1 * i as f64));
        if i + 1 < n {
            entries.push((i + 1, i, -0.9));
        }
    }
    let q = Quadratic {
        n,
        entries,
        b: vec![1.0; n],
    };
    let a = q.dense();
    let rows = dense_rows(n, 11, 2);
    let mut p = Problem::new(n).unwrap();
    p.add_term("quadratic", Box::new(q), 1.0).unwrap();
    for r in &rows {
        p.add_constraint("linear", Box::new(Linear(r.clone())), 0.3)
            .unwrap();
    }
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let out = solver.minimize(&p, &vec![0.0; n]).unwrap();
    // Orthonormal null-space basis of C from the SVD of Cᵀ.
    let mut ct = DMatrix::zeros(n, 2);
    for (j, r) in rows.iter().enumerate() {
        ct.column_mut(j).copy_from_slice(r);
    }
    let full = ct.clone().insert_columns(2, n - 2, 0.0);
    let qr = full.qr();
    let qm = qr.q();
    let z = qm.columns(2, n - 2);
    let reduced = z.transpose() * &a * z;
    let lowest = reduced.symmetric_eigen().eigenvalues.min();
    let got = out.lowest_eigenvalue.unwrap();
    assert!(
        (got - lowest).abs() < 1e-9 * lowest.abs(),
        "Lanczos {got} vs dense {lowest}"
    );
}

/// Condition number 1e10 (diagonal from 1 to 1e10, coupled neighbours) with two
/// dense constraints: Newton is affine invariant, so it converges in a few steps to
/// a step below 1e-9 and the dense solution.
#[test]
fn ill_conditioned_qp_condition_1e10_converges() {
    let n = 80;
    let mut entries = Vec::new();
    let diag: Vec<f64> = (0..n)
        .map(|i| 10f64.powf(10.0 * i as f64 / (n - 1) as f64))
        .collect();
    for i in 0..n {
        entries.push((i, i, diag[i]));
        if i + 1 < n {
            entries.push((i + 1, i, 0.3 * diag[i].min(diag[i + 1])));
        }
    }
    let b: Vec<f64> = (0..n)
        .map(|i| diag[i] * (1.0 + 0.5 * (i as f64).cos()))
        .collect();
    let q = Quadratic {
        n,
        entries,
        b: b.clone(),
    };
    let a = q.dense();
    let eig = a.clone().symmetric_eigen().eigenvalues;
    let cond = eig.max() / eig.min();
    assert!(cond > 1e9, "condition number {cond:e}");
    let rows = dense_rows(n, 3, 2);
    let targets = [2.0, 40.0];
    let mut p = Problem::new(n).unwrap();
    p.add_term("quadratic", Box::new(q), 1.0).unwrap();
    for (r, t) in rows.iter().zip(targets) {
        p.add_constraint("linear", Box::new(Linear(r.clone())), t)
            .unwrap();
    }
    let settings = Settings {
        gradient_tolerance: 1e-3,
        ..Settings::default()
    };
    let mut solver = Minimizer::new(&p, settings).unwrap();
    let out = solver.minimize(&p, &vec![0.0; n]).unwrap();
    let exact = dense_kkt(&a, &b, &rows, &targets);
    let err = out
        .state
        .x
        .iter()
        .zip(&exact)
        .map(|(x, e)| (x - e).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-8, "max error {err:e}");
    assert!(out.state.step < 1e-9);
    assert!(out.iterations <= 4, "iterations {}", out.iterations);
}

/// Nonconvex: extended Rosenbrock on the sphere Σx² = n, whose minimum (all ones,
/// E = 0) lies on the sphere. The Hessian is indefinite along the way (inertia
/// control) and Newton converges quadratically at the end.
#[test]
fn rosenbrock_on_sphere_reaches_all_ones() {
    let n = 20;
    check_derivatives(&ExtendedRosenbrock(n), &vec![0.3; n], 1e-5);
    let mut p = Problem::new(n).unwrap();
    p.add_term("rosenbrock", Box::new(ExtendedRosenbrock(n)), 1.0)
        .unwrap();
    p.add_constraint("sphere", Box::new(SquaredNorm(n)), n as f64)
        .unwrap();
    let x0: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let mut shifted = 0;
    let out = solver
        .minimize_with(&p, &x0, &mut |r| {
            if r.shift > 0.0 {
                shifted += 1;
            }
        })
        .unwrap();
    assert!(out.state.energy < 1e-20, "E = {:e}", out.state.energy);
    for v in &out.state.x {
        assert!((v - 1.0).abs() < 1e-9, "{v}");
    }
    assert!(shifted > 0, "the indefinite region should need a shift");
    assert!(out.iterations < 60, "iterations {}", out.iterations);
    // Quadratic convergence: the last Newton steps shrink at least quadratically.
    let steps: Vec<f64> = out.history.iter().map(|r| r.newton_step).collect();
    let k = steps.len();
    assert!(steps[k - 1] < 1e-9);
    assert!(
        steps[k - 2] < 1e-3 && steps[k - 1] <= 10.0 * steps[k - 2].powi(2) + 1e-14,
        "{steps:?}"
    );
}

/// Σ|e|² at fixed area: the regular n-gon, E = 4 A tan(π/n). Rigid motions are exact
/// zero modes (removed by the gauge); the Hessian of the Lagrangian is singular
/// along the dilation mode, which the constraint removes: projected CG must recover
/// the exact Newton step from the shifted factor.
#[test]
fn polygon_springs_at_fixed_area_give_regular_polygon() {
    let n = 12;
    check_derivatives(&PolygonSprings(n), &polygon_start(n), 1e-5);
    check_derivatives(&PolygonArea(n), &polygon_start(n), 1e-5);
    let area = 2.0;
    let x0 = polygon_start(n);
    let mut p = Problem::new(2 * n).unwrap();
    p.add_term("springs", Box::new(PolygonSprings(n)), 1.0)
        .unwrap();
    p.add_constraint("area", Box::new(PolygonArea(n)), area)
        .unwrap();
    p.fix(&rigid_body_gauge(&x0, 2).unwrap()).unwrap();
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let out = solver.minimize(&p, &x0).unwrap();
    let exact = 4.0 * area * (std::f64::consts::PI / n as f64).tan();
    // The area is met to 1e-12 relative (restoration tolerance), and E ∝ A here.
    assert!(
        (out.state.energy - exact).abs() < 1e-11 * exact,
        "{} vs {exact}",
        out.state.energy
    );
    let lowest = out.lowest_eigenvalue.unwrap();
    assert!(lowest > 1e-3, "lowest constrained eigenvalue {lowest}");
    assert!(out.history.iter().all(|r| r.kind == StepKind::Newton));
    assert!(out.iterations < 15, "iterations {}", out.iterations);
}

fn polygon_start(n: usize) -> Vec<f64> {
    let mut rng = minimize::SplitMix64::new(5);
    (0..n)
        .flat_map(|i| {
            let t = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            let r = 1.0 + 0.2 * rng.symmetric();
            [1.5 * r * t.cos() + 0.3, r * t.sin() - 0.1]
        })
        .collect()
}

/// A spring network on the icosahedron (30 edges, 12 vertices: infinitesimally
/// rigid, so the only zero modes are the six rigid motions) at the volume of the
/// regular icosahedron with that edge length: the minimum is E = 0, every edge at
/// rest length. The gauge removes the six modes.
#[test]
fn icosahedron_spring_network_with_volume_reaches_rigid_minimum() {
    let (x_reg, faces) = icosahedron();
    let e = edges(&faces);
    assert_eq!(e.len(), 30);
    let dim = x_reg.len();
    let rest = {
        let (a, b) = e[0];
        (0..3)
            .map(|c| (x_reg[3 * a + c] - x_reg[3 * b + c]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let springs = SpringNetwork {
        dim,
        edges: e.clone(),
        rest,
    };
    let volume = EnclosedVolume {
        dim,
        faces: faces.clone(),
    };
    let v0 = volume.value(&x_reg).unwrap();
    // Regular icosahedron volume (5/12)(3 + √5) a³.
    let v_exact = 5.0 / 12.0 * (3.0 + 5f64.sqrt()) * rest.powi(3);
    assert!((v0 - v_exact).abs() < 1e-12 * v_exact);
    let mut rng = minimize::SplitMix64::new(9);
    let x0: Vec<f64> = x_reg
        .iter()
        .map(|v| 1.1 * v + 0.05 * rng.symmetric())
        .collect();
    check_derivatives(&springs, &x0, 1e-5);
    check_derivatives(&volume, &x0, 1e-5);
    let mut p = Problem::new(dim).unwrap();
    p.add_term("springs", Box::new(springs), 1.0).unwrap();
    p.add_constraint("volume", Box::new(volume), v0).unwrap();
    p.fix(&rigid_body_gauge(&x0, 3).unwrap()).unwrap();
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let out = solver.minimize(&p, &x0).unwrap();
    assert!(out.state.energy < 1e-20, "E = {:e}", out.state.energy);
    for &(a, b) in &e {
        let l = (0..3)
            .map(|c| (out.state.x[3 * a + c] - out.state.x[3 * b + c]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((l - rest).abs() < 1e-9, "edge {a}-{b}: {l} vs {rest}");
    }
    assert!(out.lowest_eigenvalue.unwrap() > 0.0);
    assert!(out.iterations < 20, "iterations {}", out.iterations);
}

/// Started exactly at a saddle (zero gradient), the Newton criterion holds at once;
/// the saddle check finds the negative eigenvalue −2 on the tangent space of
/// x + z = 0, steps along its eigenvector and re-converges to the minimum −¼.
#[test]
fn saddle_is_detected_and_escaped() {
    let mut p = Problem::new(3).unwrap();
    p.add_term("saddle", Box::new(SaddleFunction), 1.0).unwrap();
    p.add_constraint("plane", Box::new(Linear(vec![1.0, 0.0, 1.0])), 0.0)
        .unwrap();
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let pairs = solver
        .lowest_eigenpairs(&p, &[0.0, 0.0, 0.0], &[0.0], 2)
        .unwrap();
    assert!((pairs[0].0 + 2.0).abs() < 1e-12, "{pairs:?}");
    assert!((pairs[1].0 - 2.0).abs() < 1e-12, "{pairs:?}");
    let out = solver.minimize(&p, &[0.0, 0.0, 0.0]).unwrap();
    assert_eq!(out.saddle_escapes, 1);
    assert!(
        (out.state.energy + 0.25).abs() < 1e-14,
        "E = {}",
        out.state.energy
    );
    assert!((out.state.x[1].abs() - 0.5f64.sqrt()).abs() < 1e-9);
    assert!(out.lowest_eigenvalue.unwrap() > 0.0);
    assert!(out.history.iter().any(|r| r.kind == StepKind::SaddleEscape));
}

/// Jiggle: random perturbations of the converged polygon re-minimise to the same energy.
#[test]
fn jiggle_returns_to_the_same_minimum() {
    let n = 10;
    let x0 = polygon_start(n);
    let mut p = Problem::new(2 * n).unwrap();
    p.add_term("springs", Box::new(PolygonSprings(n)), 1.0)
        .unwrap();
    p.add_constraint("area", Box::new(PolygonArea(n)), 1.0)
        .unwrap();
    p.fix(&rigid_body_gauge(&x0, 2).unwrap()).unwrap();
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let out = solver.minimize(&p, &x0).unwrap();
    for seed in 0..3 {
        let j = solver.jiggle(&p, &out.state.x, 0.05, seed, 1e-10).unwrap();
        assert!(j.same_minimum, "{} vs {}", j.energy_after, j.energy_before);
        assert!(j.energy_after >= j.energy_before - 1e-12);
    }
}

/// Every iteration reaches the observer, in order, with finite numbers.
#[test]
fn observer_sees_every_iteration() {
    let n = 8;
    let mut p = Problem::new(n).unwrap();
    p.add_term("rosenbrock", Box::new(ExtendedRosenbrock(n)), 1.0)
        .unwrap();
    p.add_constraint("sphere", Box::new(SquaredNorm(n)), n as f64)
        .unwrap();
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    let mut seen = Vec::new();
    let out = solver
        .minimize_with(&p, &[0.5; 8], &mut |r| seen.push(r.clone()))
        .unwrap();
    assert_eq!(seen.len(), out.history.len());
    for (k, r) in seen.iter().enumerate() {
        assert_eq!(r.iteration, k + 1);
        assert!(r.energy.is_finite() && r.gradient.is_finite() && r.constraint_residual <= 1e-12);
    }
    assert!(out.counts.factorizations >= out.iterations);
}

/// Typed errors: bad input, an exhausted budget (with the last state kept), a NaN
/// energy, and an inadmissible configuration.
#[test]
fn failures_are_typed_errors_with_last_state() {
    let n = 8;
    let mut p = Problem::new(n).unwrap();
    p.add_term("rosenbrock", Box::new(ExtendedRosenbrock(n)), 1.0)
        .unwrap();
    p.add_constraint("sphere", Box::new(SquaredNorm(n)), n as f64)
        .unwrap();
    let settings = Settings {
        max_iterations: 2,
        ..Settings::default()
    };
    let mut solver = Minimizer::new(&p, settings).unwrap();
    let x0 = [-1.2, 1.0, -1.2, 1.0, -1.2, 1.0, -1.2, 1.0];
    match solver.minimize(&p, &x0) {
        Err(e @ MinimizeError::NotConverged { .. }) => {
            let last = e.last_state().unwrap();
            assert!(last.energy.is_finite() && last.constraint_residual <= 1e-12);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
    let mut x_nan = x0;
    x_nan[3] = f64::NAN;
    assert!(matches!(
        solver.minimize(&p, &x_nan),
        Err(MinimizeError::InvalidInput { field: "x0", .. })
    ));
    assert!(matches!(
        solver.minimize(&p, &x0[..4]),
        Err(MinimizeError::InvalidInput { .. })
    ));
    let bad = Settings {
        step_tolerance: -1.0,
        ..Settings::default()
    };
    assert!(matches!(
        Minimizer::new(&p, bad),
        Err(MinimizeError::InvalidInput {
            field: "step_tolerance",
            ..
        })
    ));

    // NaN energy at the start.
    struct NanEnergy;
    impl SmoothFunction for NanEnergy {
        fn dim(&self) -> usize {
            2
        }
        fn hessian_pattern(&self) -> Vec<(usize, usize)> {
            vec![]
        }
        fn value(&self, _x: &[f64]) -> Result<f64, EvaluationError> {
            Ok(f64::NAN)
        }
        fn gradient(&self, _x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
            g.fill(f64::NAN);
            Ok(())
        }
        fn hessian_values(&self, _x: &[f64], _h: &mut [f64]) -> Result<(), EvaluationError> {
            Ok(())
        }
    }
    let mut p2 = Problem::new(2).unwrap();
    p2.add_term("nan", Box::new(NanEnergy), 1.0).unwrap();
    let mut s2 = Minimizer::new(&p2, Settings::default()).unwrap();
    assert!(matches!(
        s2.minimize(&p2, &[0.0, 0.0]),
        Err(MinimizeError::NonFinite { .. })
    ));

    // An inadmissible start (as an inverted facet would be).
    struct Tangle;
    impl SmoothFunction for Tangle {
        fn dim(&self) -> usize {
            2
        }
        fn hessian_pattern(&self) -> Vec<(usize, usize)> {
            vec![(0, 0), (1, 1)]
        }
        fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
            Ok(x[0] * x[0] + x[1] * x[1])
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
            g[0] = 2.0 * x[0];
            g[1] = 2.0 * x[1];
            Ok(())
        }
        fn hessian_values(&self, _x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
            h.fill(2.0);
            Ok(())
        }
        fn check(&self, x: &[f64]) -> Result<(), EvaluationError> {
            if x[0] < 0.0 {
                Err(format!("facet 0 inverted (x = {})", x[0]).into())
            } else {
                Ok(())
            }
        }
    }
    let mut p3 = Problem::new(2).unwrap();
    p3.add_term("tangle", Box::new(Tangle), 1.0).unwrap();
    let mut s3 = Minimizer::new(&p3, Settings::default()).unwrap();
    assert!(matches!(
        s3.minimize(&p3, &[-1.0, 0.0]),
        Err(MinimizeError::Tangled { .. })
    ));
    // From an admissible start, the line search stays admissible and converges to (0, 0).
    let out = s3.minimize(&p3, &[1.0, 2.0]).unwrap();
    assert!(out.state.x[0] >= 0.0 && out.state.energy < 1e-20);
}

/// A structure change after building the Minimizer is refused.
#[test]
fn minimizer_refuses_a_different_problem() {
    let mut p = Problem::new(4).unwrap();
    p.add_term("r", Box::new(ExtendedRosenbrock(4)), 1.0)
        .unwrap();
    let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
    p.add_constraint("s", Box::new(SquaredNorm(4)), 4.0)
        .unwrap();
    assert!(matches!(
        solver.minimize(&p, &[0.0; 4]),
        Err(MinimizeError::InvalidInput {
            field: "problem",
            ..
        })
    ));
}

/// A stiff quadratic (curvature ~1e12, like the solid's strain at small t/R) whose projected
/// gradient cannot reach the absolute tolerance 1e-6 in floating point: Ax − b keeps a rounding
/// residual of order ulp(1e12) ~ 1e-4 at every representable x near the minimum. The Newton
/// step there is far below 1e-9 and the decrease it predicts is below the energy's rounding
/// noise, so the state is converged, instead of a stall that ends in `NotConverged` (as the
/// composite point α = 1, φs = 0.02, v̄ = 0.99 at t/R = 1e-3 did after 200 iterations).
#[test]
fn stiff_quadratic_at_the_rounding_floor_is_converged() {
    let n = 40;
    let k = 1.0e12;
    let mut entries = Vec::new();
    for i in 0..n {
        entries.push((i, i, k * (4.0 + (i % 7) as f64 / 3.0)));
        if i + 1 < n {
            entries.push((i + 1, i, -k / 3.0));
        }
    }
    let target: Vec<f64> = (0..n).map(|i| 2.0 + (i as f64 * 0.37).sin()).collect();
    let probe = Quadratic {
        n,
        entries: entries.clone(),
        b: vec![0.0; n],
    };
    let b = probe.dense() * DVector::from_column_slice(&target);
    let q = Quadratic {
        n,
        entries,
        b: b.iter().copied().collect(),
    };
    let mut p = Problem::new(n).unwrap();
    p.add_term("stiff", Box::new(q), 1.0).unwrap();
    let settings = Settings::default();
    let mut solver = Minimizer::new(&p, settings.clone()).unwrap();
    let out = solver.minimize(&p, &vec![1.0; n]).unwrap();
    assert!(
        out.state.gradient > settings.gradient_tolerance,
        "the test needs a gradient above the tolerance at the floor: {}",
        out.state.gradient
    );
    assert!(out.state.step <= settings.step_tolerance);
    assert!(out.iterations <= 5, "iterations {}", out.iterations);
    for (x, t) in out.state.x.iter().zip(&target) {
        assert!((x - t).abs() < 1e-12, "{x} vs {t}");
    }
}

#[test]
fn convexified_hessian_until_unshifted_reaches_the_exact_minimum() {
    // Double wells coupled by springs, started on the hump where the exact Hessian is
    // indefinite: the convexified Hessian is used until a factorisation needs no shift, then the
    // exact one converges quadratically to the same kind of minimum (a stationary point with a
    // positive definite Hessian).
    let f = CoupledWells { n: 30, c: 0.05 };
    let x0: Vec<f64> = (0..30).map(|i| 0.02 * (i as f64 * 0.9).sin()).collect();
    check_derivatives(&f, &x0, 1e-6);
    let mut p = Problem::new(30).unwrap();
    p.add_term("wells", Box::new(CoupledWells { n: 30, c: 0.05 }), 1.0)
        .unwrap();
    let settings = Settings {
        hessian: minimize::HessianChoice::ConvexifiedUntilUnshifted,
        ..Settings::default()
    };
    let mut solver = Minimizer::new(&p, settings).unwrap();
    let mut kinds = Vec::new();
    let out = solver
        .minimize_with(&p, &x0, &mut |r| kinds.push((r.convexified, r.shift)))
        .unwrap();
    assert!(
        out.state.gradient < 1e-9,
        "gradient {:e}",
        out.state.gradient
    );
    assert!(out.lowest_eigenvalue.unwrap() > 0.0);
    // It starts convexified, switches once, after the first unshifted factorisation, and ends
    // exact (quadratic convergence: the last steps shrink at least quadratically).
    assert!(kinds[0].0, "{kinds:?}");
    let switch = kinds
        .iter()
        .position(|k| !k.0)
        .expect("switches to the exact Hessian");
    assert!(kinds[..switch].iter().all(|k| k.0) && kinds[switch..].iter().all(|k| !k.0));
    assert_eq!(kinds[switch - 1].1, 0.0, "{kinds:?}");
    let steps: Vec<f64> = out.history.iter().map(|r| r.newton_step).collect();
    let k = steps.len();
    assert!(
        steps[k - 1] <= 10.0 * steps[k - 2].powi(2) + 1e-14,
        "{steps:?}"
    );
    // The exact Hessian from the same start needs a shift of the size of its negative
    // curvature (about 1 here) on the hump; the convexified one only a rounding-level one.
    let mut exact = Minimizer::new(&p, Settings::default()).unwrap();
    let mut shifts = Vec::new();
    exact
        .minimize_with(&p, &x0, &mut |r| shifts.push(r.shift))
        .unwrap();
    assert!(
        shifts[0] > 1e6 * kinds[0].1.max(f64::MIN_POSITIVE),
        "{shifts:?} vs {kinds:?}"
    );
}
