//! The hand-derived facet Hessians and Jacobians equal the dual-number ones (exact derivatives).

mod common;

use common::Rng;
use elastic::kernels::facet_hessians as fh;
use elastic::kernels::star::{facet_adjoint, facet_adjoint_gradient, facet_star_terms};
use elastic::kernels::{facet, hessian, jacobian};
use nalgebra::Vector3;

fn random_facet(rng: &mut Rng) -> [f64; 9] {
    let base = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.3, 0.9, 0.0];
    std::array::from_fn(|i| base[i] + 0.4 * rng.sym())
}

fn close(a: &fh::M9, b: &[[f64; 9]; 9]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for i in 0..9 {
        for j in 0..9 {
            worst = worst.max((a[(i, j)] - b[i][j]).abs() / scale);
        }
    }
    worst
}

#[test]
fn area_and_volume_hessians_equal_dual_numbers() {
    let mut rng = Rng(1);
    for _ in 0..100 {
        let p = random_facet(&mut rng);
        let (_, _, ha) = hessian(|q| facet::area(&q), &p);
        assert!(close(&fh::area(&p), &ha) < 1e-13);
        let (_, _, hv) = hessian(|q| facet::volume(&q), &p);
        assert!(close(&fh::volume(&p), &hv) < 1e-13);
    }
}

#[test]
fn star_jacobians_and_adjoint_hessian_equal_dual_numbers() {
    let mut rng = Rng(2);
    for _ in 0..100 {
        let p = random_facet(&mut rng);
        for role in 0..3 {
            let (_, j) = jacobian(|q| facet_star_terms(&q, role), &p);
            let jh = fh::star_terms_jacobian(&p, role);
            for r in 0..7 {
                for c in 0..9 {
                    assert!(
                        (jh[(r, c)] - j[r][c]).abs() < 1e-13 * (1.0 + j[r][c].abs()),
                        "role {role} ({r},{c})"
                    );
                }
            }
        }
        let lambda: [Vector3<f64>; 3] =
            std::array::from_fn(|_| Vector3::new(rng.sym(), rng.sym(), rng.sym()));
        let mu = Vector3::new(rng.sym(), rng.sym(), rng.sym());
        let alpha = rng.sym();
        let la = lambda.map(|l| [l.x, l.y, l.z]);
        let (_, g, h) = hessian(|q| facet_adjoint(&q, &la, &[mu.x, mu.y, mu.z], alpha), &p);
        assert!(close(&fh::star_adjoint(&p, &lambda, &mu, alpha), &h) < 1e-12);
        let gh = facet_adjoint_gradient(&p, &lambda, &mu, alpha);
        let scale = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..9 {
            assert!((gh[k / 3][k % 3] - g[k]).abs() < 1e-13 * scale);
        }
    }
}

#[test]
fn vertex_energy_hessian_equals_dual_numbers() {
    use elastic::kernels::star::{
        vertex_energy, vertex_energy_gradient, vertex_energy_hessian, StarKind,
    };
    let mut rng = Rng(3);
    for _ in 0..100 {
        let y: [f64; 7] = std::array::from_fn(|i| rng.sym() + if i == 6 { 2.0 } else { 0.0 });
        let (f, n, a) = (
            Vector3::new(y[0], y[1], y[2]),
            Vector3::new(y[3], y[4], y[5]),
            y[6],
        );
        for kind in [StarKind::StarPerp, StarKind::Cotangent] {
            let (e, g, h) = hessian(
                |z| vertex_energy(kind, [z[0], z[1], z[2]], [z[3], z[4], z[5]], z[6]),
                &y,
            );
            let hh = vertex_energy_hessian(kind, &f, &n, a);
            let scale = h.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..7 {
                for j in 0..7 {
                    assert!(
                        (hh[(i, j)] - h[i][j]).abs() < 1e-12 * scale,
                        "{kind:?} ({i},{j}): {} vs {}",
                        hh[(i, j)],
                        h[i][j]
                    );
                }
            }
            let (e2, gf, gn, ga) = vertex_energy_gradient(kind, &f, &n, a);
            let gscale = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!((e - e2).abs() < 1e-13 * e.abs().max(1e-300));
            for k in 0..3 {
                assert!(
                    (gf[k] - g[k]).abs() < 1e-13 * gscale
                        && (gn[k] - g[3 + k]).abs() < 1e-13 * gscale
                );
            }
            assert!((ga - g[6]).abs() < 1e-13 * gscale);
        }
    }
}
