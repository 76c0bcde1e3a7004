//! Outline geometry of eq M1.

use mesh::outline::{a_from_alpha, alpha_from_a, shape_class, ShapeClass};
use mesh::Outline;
use std::f64::consts::PI;

#[test]
fn alpha_and_a_map_as_in_eq_m1() {
    // α = (5 + 2a)/(5 − 3a): α = 3.5 ↔ a = 1, α = 1 ↔ a = 0.
    assert!((a_from_alpha(3.5) - 1.0).abs() < 1e-15);
    assert_eq!(a_from_alpha(1.0), 0.0);
    assert!((alpha_from_a(1.0) - 3.5).abs() < 1e-15);
    for alpha in [1.0, 1.1, 1.2, 1.4, 1.7, 2.1, 3.5] {
        let o = Outline::from_alpha(alpha, 1.0).unwrap();
        assert!((o.alpha() - alpha).abs() < 1e-14);
        // α is the ratio of the outer to the inner radius.
        assert!((o.outer_radius() / o.inner_radius() - alpha).abs() < 1e-13);
        let (rmax, rmin) = (0..10000)
            .map(|k| o.radius(2.0 * PI * k as f64 / 10000.0))
            .fold((0.0f64, f64::INFINITY), |(a, b), r| (a.max(r), b.min(r)));
        assert!((rmax - o.outer_radius()).abs() < 1e-12 && (rmin - o.inner_radius()).abs() < 1e-12);
    }
}

#[test]
fn exact_area_matches_quadrature() {
    // A = π r0² (1 + a²/8 + a²/200) (derived in mesh::outline).
    for alpha in [1.0, 1.2, 2.1, 3.5] {
        let o = Outline::from_alpha(alpha, 0.7).unwrap();
        let a = o.a;
        let exact = PI * 0.49 * (1.0 + a * a / 8.0 + a * a / 200.0);
        assert!((o.area() - exact).abs() < 1e-15);
        assert!((o.area_by_quadrature(4096) - exact).abs() < 1e-13);
    }
}

#[test]
fn perimeter_by_quadrature_converges_to_1e12() {
    for alpha in [1.0, 1.4, 2.1, 3.5] {
        let o = Outline::from_alpha(alpha, 1.0).unwrap();
        let p = o.perimeter();
        let p2 = o.perimeter_by_quadrature(32768);
        assert!((p - p2).abs() < 1e-12 * p, "alpha {alpha}: {p} vs {p2}");
    }
    // Circle: P = 2π r0.
    let c = Outline::from_alpha(1.0, 0.3).unwrap();
    assert!((c.perimeter() - 2.0 * PI * 0.3).abs() < 1e-13);
}

#[test]
fn shape_classes_follow_the_paper() {
    assert_eq!(shape_class(1.0), ShapeClass::Circle);
    assert_eq!(shape_class(1.1), ShapeClass::Compact);
    assert_eq!(shape_class(1.15), ShapeClass::Compact);
    assert_eq!(shape_class(1.2), ShapeClass::SixArmedStar);
    assert_eq!(shape_class(1.7), ShapeClass::SixArmedStar);
    assert_eq!(shape_class(2.1), ShapeClass::PetaledFlower);
    assert_eq!(
        Outline::from_alpha(3.5, 1.0).unwrap().shape_class(),
        ShapeClass::PetaledFlower
    );
    assert!(Outline::from_alpha(0.9, 1.0).is_err());
    assert!(Outline::from_alpha(2.0, -1.0).is_err());
}
