//! Strain energy closed forms (eq S6A, Surface Evolver's `linear_elastic`).

mod common;

use common::Rng;
use elastic::kernels::strain::{energy, energy_gradient, StrainModuli, StrainReference};
use elastic::kernels::{facet, hessian};
use elastic::{Functional, StrainEnergy};
use nalgebra::{Matrix3, Rotation3, Vector3};

const NU: f64 = 0.4;
const Y: f64 = 1e8;

/// A flat reference triangle in the plane z = 0 and its reference object.
fn reference() -> ([f64; 9], StrainReference) {
    let r = [0.1, -0.2, 0.0, 1.3, 0.1, 0.0, 0.4, 0.9, 0.0];
    (r, StrainReference::from_triangle(&r, 0).unwrap())
}

fn map(r: &[f64; 9], f: impl Fn(Vector3<f64>) -> Vector3<f64>) -> [f64; 9] {
    let mut p = [0.0; 9];
    for k in 0..3 {
        let q = f(Vector3::new(r[3 * k], r[3 * k + 1], r[3 * k + 2]));
        p[3 * k..3 * k + 3].copy_from_slice(q.as_slice());
    }
    p
}

/// Analytic energy for a homogeneous in-plane deformation gradient `G` (2×2): C = (GᵀG − I)/2.
fn analytic(area0: f64, g: [[f64; 2]; 2]) -> f64 {
    let c11 = 0.5 * (g[0][0] * g[0][0] + g[1][0] * g[1][0] - 1.0);
    let c22 = 0.5 * (g[0][1] * g[0][1] + g[1][1] * g[1][1] - 1.0);
    let c12 = 0.5 * (g[0][0] * g[0][1] + g[1][0] * g[1][1]);
    let tr = c11 + c22;
    let tr2 = c11 * c11 + 2.0 * c12 * c12 + c22 * c22;
    Y * area0 / (2.0 * (1.0 + NU)) * (tr2 + NU / (1.0 - NU) * tr * tr)
}

#[test]
fn strain_zero_for_rigid_motions_of_flat_reference() {
    let (r, rf) = reference();
    let m = StrainModuli::new(Y, NU).unwrap();
    let mut rng = Rng(42);
    for _ in 0..20 {
        let axis = Vector3::new(rng.sym(), rng.sym(), rng.sym()).normalize();
        let rot = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 3.0 * rng.sym());
        let t = Vector3::new(rng.sym(), rng.sym(), rng.sym()) * 10.0;
        let p = map(&r, |q| rot * q + t);
        let e: f64 = energy(&p, &rf, &m);
        // Y = 1e8: rounding of F Q − I at 1e-16 gives E ~ Y·1e-32
        assert!(e.abs() < 1e-20, "rigid motion gives strain energy {e:e}");
        let (_, g) = energy_gradient(&p, &rf, &m);
        assert!(
            g.iter().all(|v| v.norm() < 1e-6),
            "rigid motion gives force {g:?}"
        );
    }
}

#[test]
fn strain_uniform_stretch_matches_closed_form() {
    let (r, rf) = reference();
    let m = StrainModuli::new(Y, NU).unwrap();
    for lambda in [0.9, 1.0 + 1e-4, 1.05, 1.5] {
        // isotropic stretch: C = (λ² − 1)/2 I, E = Y A₀/(2(1+ν)) · ((λ²−1)²/2)(1 + 2ν/(1−ν))
        let p = map(&r, |q| q * lambda);
        let c = 0.5 * (lambda * lambda - 1.0);
        let closed =
            Y * rf.area0 / (2.0 * (1.0 + NU)) * (2.0 * c * c + NU / (1.0 - NU) * 4.0 * c * c);
        let e: f64 = energy(&p, &rf, &m);
        // F Q − I cancels: relative rounding ~ ε/|C| (1e-12 at C = 1e-4)
        let tol = 1e-13 + 1e-15 / c.abs();
        assert!(
            (e - closed).abs() <= tol * closed,
            "isotropic λ={lambda}: {e} vs {closed}"
        );
        // uniaxial stretch along x
        let p = map(&r, |q| Vector3::new(lambda * q.x, q.y, q.z));
        let want = analytic(rf.area0, [[lambda, 0.0], [0.0, 1.0]]);
        let e: f64 = energy(&p, &rf, &m);
        assert!(
            (e - want).abs() <= tol * want,
            "uniaxial λ={lambda}: {e} vs {want}"
        );
    }
}

#[test]
fn strain_simple_shear_matches_closed_form() {
    let (r, rf) = reference();
    let m = StrainModuli::new(Y, NU).unwrap();
    for gamma in [1e-3, 0.1, 0.5] {
        // x' = x + γ y: C = ½[[0, γ], [γ, γ²]], Tr C = γ²/2, Tr C² = γ²/2 + γ⁴/4
        let p = map(&r, |q| Vector3::new(q.x + gamma * q.y, q.y, q.z));
        let (tr, tr2) = (
            0.5 * gamma * gamma,
            0.5 * gamma * gamma + 0.25 * gamma.powi(4),
        );
        let closed = Y * rf.area0 / (2.0 * (1.0 + NU)) * (tr2 + NU / (1.0 - NU) * tr * tr);
        let e: f64 = energy(&p, &rf, &m);
        assert!(
            (e - closed).abs() <= 1e-12 * closed,
            "shear γ={gamma}: {e} vs {closed}"
        );
        assert!((analytic(rf.area0, [[1.0, gamma], [0.0, 1.0]]) - closed).abs() <= 1e-12 * closed);
    }
}

#[test]
fn strain_hand_gradient_equals_dual_number_gradient() {
    let (r, rf) = reference();
    let m = StrainModuli::new(Y, NU).unwrap();
    let mut rng = Rng(9);
    for _ in 0..50 {
        let p: [f64; 9] = std::array::from_fn(|i| r[i] + 0.3 * rng.sym());
        let (e, g) = energy_gradient(&p, &rf, &m);
        let (e2, g2, _) = hessian(|q| energy(&q, &rf, &m), &p);
        let scale = g2.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!((e - e2).abs() <= 1e-13 * e2.abs().max(1e-300));
        for k in 0..9 {
            assert!((g[k / 3][k % 3] - g2[k]).abs() <= 1e-12 * scale);
        }
    }
}

#[test]
fn strain_term_on_rotated_flat_patch_is_zero() {
    // a whole flat patch moved rigidly: zero energy and zero gradient
    let reference = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];
    let facets = [[0, 1, 2], [0, 2, 3]];
    let s = StrainEnergy::from_reference_positions(Y, NU, 4, &facets, &reference).unwrap();
    let rot = Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    let x: Vec<f64> = reference
        .chunks(3)
        .flat_map(|q| (rot * Vector3::new(q[0], q[1], q[2])).data.0[0])
        .collect();
    let mut g = vec![0.0; 12];
    let e = s.value_gradient(&x, &mut g).unwrap();
    assert!(e.abs() < 1e-20 && g.iter().all(|v| v.abs() < 1e-6));
    // and facet::gather sees the same triangles
    assert_eq!(facet::gather(&x, [0, 1, 2])[3..6], [0.0, 1.0, 0.0]);
}

#[test]
fn bad_strain_parameters_are_errors() {
    let reference = [0.0; 9];
    let err =
        StrainEnergy::from_reference_positions(Y, NU, 3, &[[0, 1, 2]], &reference).unwrap_err();
    assert!(err.to_string().contains("degenerate"), "{err}");
    let err = StrainModuli::new(Y, 1.2).unwrap_err();
    assert!(err.to_string().contains("poisson_ratio"), "{err}");
    let err = StrainModuli::new(-1.0, NU).unwrap_err();
    assert!(err.to_string().contains("young_modulus"), "{err}");
}

#[test]
fn strain_hand_hessian_equals_dual_number_hessian() {
    use elastic::kernels::strain::energy_hessian;
    let (r, rf) = reference();
    let m = StrainModuli::new(Y, NU).unwrap();
    let mut rng = Rng(10);
    for _ in 0..50 {
        let p: [f64; 9] = std::array::from_fn(|i| r[i] + 0.3 * rng.sym());
        let (_, _, h) = hessian(|q| energy(&q, &rf, &m), &p);
        let hh = energy_hessian(&p, &rf, &m);
        let scale = h.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
        for i in 0..9 {
            for j in 0..9 {
                assert!(
                    (hh[(i, j)] - h[i][j]).abs() <= 1e-12 * scale,
                    "({i},{j}): {} vs {}",
                    hh[(i, j)],
                    h[i][j]
                );
            }
        }
    }
}
