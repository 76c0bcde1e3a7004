//! Sphere: bending energy → 8πB at second order on icospheres, both discretisations
//! (eqs M2/M3 normalised as (B/2)∫(2H)² dA).

use elastic::{flatten, BendingEnergy, Functional, StarKind};
use std::f64::consts::PI;

fn errors(kind: StarKind) -> Vec<(f64, f64)> {
    (1..=5)
        .map(|s| {
            let m = mesh::icosphere(s).unwrap();
            let b = BendingEnergy::new(kind, 1.0, m.n_vertices(), m.triangles()).unwrap();
            let e = b.value(&flatten(m.positions())).unwrap();
            // mesh size h ∝ 2^-s
            let h = 0.5f64.powi(s as i32);
            (h, (e - 8.0 * PI).abs() / (8.0 * PI))
        })
        .collect()
}

fn check_second_order(kind: StarKind) {
    let errs = errors(kind);
    for w in errs.windows(2) {
        let order = (w[0].1 / w[1].1).log2();
        println!(
            "{kind:?}: h={:.4} rel.err={:.3e} -> {:.3e}, order {order:.3}",
            w[1].0, w[0].1, w[1].1
        );
    }
    let last = errs.len() - 1;
    let order = (errs[last - 1].1 / errs[last].1).log2();
    assert!(
        (order - 2.0).abs() < 0.15,
        "{kind:?}: observed order {order}"
    );
    assert!(errs[last].1 < 2e-3, "{kind:?}: {:e}", errs[last].1);
}

#[test]
fn sphere_star_perp_bending_converges_to_8pi_second_order() {
    check_second_order(StarKind::StarPerp);
}

#[test]
fn sphere_cotangent_bending_converges_to_8pi_second_order() {
    check_second_order(StarKind::Cotangent);
}

#[test]
fn sphere_radius_does_not_change_bending() {
    // scale invariance of (B/2)∫(2H)² dA, here on the exact unit and radius-7 icospheres
    let m = mesh::icosphere(3).unwrap();
    let b = BendingEnergy::new(StarKind::StarPerp, 2.5, m.n_vertices(), m.triangles()).unwrap();
    let x = flatten(m.positions());
    let y: Vec<f64> = x.iter().map(|v| 7.0 * v).collect();
    let (e1, e2) = (b.value(&x).unwrap(), b.value(&y).unwrap());
    assert!((e1 - e2).abs() < 1e-12 * e1);
    assert!((e1 / 2.5 - 8.0 * PI).abs() < 0.05 * 8.0 * PI);
}
