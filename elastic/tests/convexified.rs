//! The convexified (projected-Newton) Hessian: `add_convexified_hessian` of the bending energy is
//! positive semidefinite, differs from the exact Hessian by a positive semidefinite matrix (the
//! removed negative curvature), agrees on the parallel and sequential paths and under element
//! weights, and the total energy forwards it term by term.

mod common;

use common::*;
use elastic::{BendingEnergy, Functional, HessianPattern, Parameters, StarKind};
use nalgebra::DMatrix;

fn assemble(f: &dyn Functional, x: &[f64], convexified: bool, weights: Option<&[f64]>) -> Vec<f64> {
    let pattern = HessianPattern::new(f.n_vertices(), &[f]).unwrap();
    let mut h = pattern.zeros();
    let mut sink = match weights {
        Some(w) => pattern.weighted_sink(0, 1.0, w, &mut h).unwrap(),
        None => pattern.sink(0, 1.0, &mut h).unwrap(),
    };
    if convexified {
        f.add_convexified_hessian(x, &mut sink).unwrap();
    } else {
        f.add_hessian(x, &mut sink).unwrap();
    }
    h
}

fn dense(f: &dyn Functional, h: &[f64]) -> DMatrix<f64> {
    let pattern = HessianPattern::new(f.n_vertices(), &[f]).unwrap();
    let n = pattern.dim();
    DMatrix::from_row_slice(n, n, &pattern.to_dense(h))
}

#[test]
fn convexified_bending_hessian_is_the_exact_one_without_its_negative_curvature() {
    let s = mesh::icosphere(2).unwrap();
    let x = perturbed(&flat(&s), 0.05, 3);
    let b = BendingEnergy::new(StarKind::StarPerp, 1.0, s.n_vertices(), s.triangles()).unwrap();
    let exact = dense(&b, &assemble(&b, &x, false, None));
    let convex = dense(&b, &assemble(&b, &x, true, None));
    let scale = exact.amax();
    let lowest = |m: &DMatrix<f64>| m.clone().symmetric_eigenvalues().min();
    assert!(
        lowest(&exact) < -1e-3 * scale,
        "the test needs an indefinite exact Hessian: lowest {:e}",
        lowest(&exact)
    );
    assert!(
        lowest(&convex) > -1e-10 * scale,
        "lowest {:e}",
        lowest(&convex)
    );
    assert!(
        lowest(&(&convex - &exact)) > -1e-10 * scale,
        "convexified − exact must be positive semidefinite"
    );
    // The rigid motions stay zero modes: a translation costs nothing in either.
    let t: Vec<f64> = (0..x.len()).map(|i| [0.3, -0.5, 0.8][i % 3]).collect();
    let t = nalgebra::DVector::from_vec(t);
    assert!((&convex * &t).amax() < 1e-9 * scale * t.amax());
}

#[test]
fn convexified_hessian_agrees_on_both_paths_with_weights_and_in_the_total() {
    let s = mesh::geodesic_sphere(8).unwrap();
    let x = perturbed(&flat(&s), 0.02, 5);
    let par = BendingEnergy::new(StarKind::StarPerp, 1.3, s.n_vertices(), s.triangles()).unwrap();
    let seq = BendingEnergy::new(StarKind::StarPerp, 1.3, s.n_vertices(), s.triangles())
        .unwrap()
        .with_parallel(false);
    let hp = assemble(&par, &x, true, None);
    let hs = assemble(&seq, &x, true, None);
    let scale = hp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(hp
        .iter()
        .zip(&hs)
        .all(|(a, b)| (a - b).abs() <= 1e-13 * scale));
    // complementary 0/1 element weights add up to the whole convexified Hessian
    let mut stencils = elastic::Stencils::new();
    par.stencils(&mut stencils);
    let a: Vec<f64> = (0..stencils.len())
        .map(|e| (e % 3 == 0) as u8 as f64)
        .collect();
    let b: Vec<f64> = a.iter().map(|w| 1.0 - w).collect();
    let (ha, hb) = (
        assemble(&par, &x, true, Some(&a)),
        assemble(&par, &x, true, Some(&b)),
    );
    assert!((0..hp.len()).all(|k| (ha[k] + hb[k] - hp[k]).abs() <= 1e-13 * scale));

    // The total: convexified bending plus the exact strain and line Hessians.
    let (_, m, x0) = capped_model(
        1,
        0.5,
        &Parameters {
            young_modulus: 1e4,
            line_tension: 0.3,
            ..Parameters::default()
        },
    );
    let xm = perturbed(&x0, 0.02, 7);
    let total = dense(&m.energy, &assemble(&m.energy, &xm, true, None));
    let mut parts = DMatrix::zeros(total.nrows(), total.ncols());
    for t in m.energy.terms() {
        let convexified = t.name() == "bending";
        parts += dense(t.as_ref(), &assemble(t.as_ref(), &xm, convexified, None));
    }
    let scale = total.amax();
    assert!((&total - &parts).amax() <= 1e-12 * scale);
    // ... and it differs from the exact total (the test would not see a forwarding bug otherwise)
    let exact = dense(&m.energy, &assemble(&m.energy, &xm, false, None));
    assert!((&total - &exact).amax() > 1e-8 * scale);
}
