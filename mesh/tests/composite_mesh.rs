//! The composite-vesicle mesh of SI section 4 (Figure S5, steps 1-4).
#![allow(clippy::needless_range_loop)]

mod common;

use common::{assert_d6_and_mirror_symmetric, check_composite, convergence_order};
use mesh::{composite_vesicle, geometry, CompositeSpec, Region, VertexClass};
use proptest::prelude::*;
use std::f64::consts::PI;

#[test]
fn composite_solid_is_flat_on_m1_with_requested_fraction() {
    for (alpha, phi_s) in [
        (1.0, 0.02),
        (1.4, 0.04),
        (2.1, 0.08),
        (3.5, 0.02),
        (3.5, 0.2),
    ] {
        let m = composite_vesicle(&CompositeSpec::new(alpha, phi_s, 5000)).unwrap();
        check_composite(&m, phi_s);
    }
}

#[test]
fn circular_boundary_length_converges_to_2pi_r0() {
    // α = 1: the outline is a circle of radius r0; the inscribed polygon's perimeter converges
    // at second order in the outline edge length.
    let mut h = vec![];
    let mut err = vec![];
    for h0 in [0.04, 0.02, 0.01, 0.005] {
        let m =
            composite_vesicle(&CompositeSpec::new(1.0, 0.04, 2000).with_outline_edge(h0)).unwrap();
        h.push(m.outline_edge);
        err.push((m.surface.boundary_length() - 2.0 * PI * m.outline.r0).abs() / m.outline.r0);
    }
    let p = convergence_order(&h, &err);
    assert!((p - 2.0).abs() < 0.15, "order {p}: {err:?}");
    assert!(err[3] < 1e-4);
}

/// Facets touching the fluid-solid outline (either side): their minimum angle (degrees) and the
/// longest fluid edge leaving an outline vertex.
fn outline_facets(m: &mesh::CompositeMesh) -> (f64, f64) {
    let s = &m.surface;
    let on = |v: u32| s.vertex_classes()[v as usize] == VertexClass::Boundary;
    let mut worst_edge = 0.0f64;
    let mut touching = vec![];
    for (f, tri) in s.triangles().iter().enumerate() {
        if !tri.iter().any(|&v| on(v)) {
            continue;
        }
        touching.push(f);
        if s.regions()[f] == Region::Fluid {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if on(a) || on(b) {
                    let l = (s.positions()[a as usize] - s.positions()[b as usize]).norm();
                    worst_edge = worst_edge.max(l);
                }
            }
        }
    }
    assert!(touching.len() >= 2 * m.boundary_loop.len());
    (s.min_angle_of(touching).to_degrees(), worst_edge)
}

/// Acceptance bound on the minimum angle of the facets touching the outline.
const OUTLINE_MIN_ANGLE_DEG: f64 = 25.0;

#[test]
fn graded_band_resolves_boundary_layer_sqrt_tr() {
    // The fluid boundary layer has width √(t R); edges at the outline on the fluid side must be
    // at most √(t R)/3, and the facets touching the outline (both sides) keep angles above 25°,
    // also at the notches of petaled outlines (radius of curvature 0.005 r0 at α = 3.5).
    // Measured (examples/outline_angles.rs, target 5000): ≥ 30.3° over α ∈ {1, 1.4, 2.1, 2.8,
    // 3.5}, φs ∈ {0.01, 0.02, 0.08, 0.2}, t/R ∈ {1e-3, 1e-4, 1e-5}; fluid edges ≤ 0.87 √(tR)/3.
    // t/R = 1e-5 meshes are large (α = 3.5, φs = 0.01: 4.2e5 facets; φs = 0.2: 3.5e6), so only
    // the smallest domains are built here.
    let mut cases = vec![];
    for alpha in [1.0, 1.4, 2.1, 2.8, 3.5] {
        for phi_s in [0.01, 0.2] {
            cases.push((alpha, phi_s, 1e-3));
        }
    }
    for alpha in [1.0, 2.1, 3.5] {
        for phi_s in [0.01, 0.08] {
            cases.push((alpha, phi_s, 1e-4));
        }
    }
    cases.push((1.0, 0.01, 1e-5));
    cases.push((3.5, 0.01, 1e-5));
    for (alpha, phi_s, t) in cases {
        let spec = CompositeSpec::new(alpha, phi_s, 5000).with_boundary_layer(t);
        let m = composite_vesicle(&spec).unwrap();
        let (min_angle, worst_edge) = outline_facets(&m);
        let bound = t.sqrt() / 3.0;
        eprintln!(
            "alpha {alpha} phi_s {phi_s} t/R {t:e}: {} facets, outline edge <= {worst_edge:.5} (bound {bound:.5}), min angle at outline {min_angle:.2} deg",
            m.surface.n_facets()
        );
        assert!(worst_edge <= bound, "edge {worst_edge} > {bound}");
        assert!(
            min_angle > OUTLINE_MIN_ANGLE_DEG,
            "alpha {alpha} phi_s {phi_s} t/R {t}: min angle at outline {min_angle}"
        );
        check_composite(&m, phi_s);
    }
}

#[test]
fn outline_facets_keep_25_degrees_at_default_spacing() {
    // Without a boundary layer the outline spacing is min(h_bg/2, P/96), refined where eq M1
    // curves (0.4 ρ) and in the narrow fluid creases between petals. Measured: ≥ 30.3°.
    for alpha in [1.0, 1.4, 2.1, 2.8, 3.5] {
        for phi_s in [0.01, 0.02, 0.08, 0.2] {
            let m = composite_vesicle(&CompositeSpec::new(alpha, phi_s, 2000)).unwrap();
            let (min_angle, _) = outline_facets(&m);
            assert!(
                min_angle > OUTLINE_MIN_ANGLE_DEG,
                "alpha {alpha} phi_s {phi_s}: min angle at outline {min_angle}"
            );
        }
    }
}

#[test]
fn composite_mesh_has_exact_d6_and_mirror_symmetry() {
    let m = composite_vesicle(&CompositeSpec::new(2.1, 0.04, 3000)).unwrap();
    assert_d6_and_mirror_symmetric(&m);
}

#[test]
fn invalid_composite_specs_are_rejected() {
    assert!(matches!(
        composite_vesicle(&CompositeSpec::new(0.5, 0.04, 5000)),
        Err(mesh::MeshError::OutOfRange { field: "alpha", .. })
    ));
    assert!(matches!(
        composite_vesicle(&CompositeSpec::new(2.0, 0.9, 5000)),
        Err(mesh::MeshError::OutOfRange { field: "phi_s", .. })
    ));
    assert!(matches!(
        composite_vesicle(&CompositeSpec::new(2.0, 0.04, 10)),
        Err(mesh::MeshError::OutOfRange {
            field: "target_facets",
            ..
        })
    ));
    assert!(matches!(
        composite_vesicle(&CompositeSpec::new(5.0, 0.3, 5000)),
        Err(mesh::MeshError::OutlineDoesNotFit { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn random_composite_meshes_are_valid(alpha in 1.0f64..3.5, phi_s in 0.01f64..0.2, target in 1000usize..30000) {
        let m = composite_vesicle(&CompositeSpec::new(alpha, phi_s, target)).unwrap();
        check_composite(&m, phi_s);
        // Stated bound on the minimum angle of the whole mesh (80 random specs: worst 14.5°).
        prop_assert!(m.surface.min_angle().to_degrees() > 12.0, "min angle {}", m.surface.min_angle().to_degrees());
        // The facets touching the outline keep the acceptance bound of 25°.
        let (at_outline, _) = outline_facets(&m);
        prop_assert!(at_outline > OUTLINE_MIN_ANGLE_DEG, "min angle at outline {at_outline}");
    }
}

#[test]
fn reference_metric_is_the_flat_unstrained_solid() {
    // The reference (eq S6A's unstrained state) is the generated flat solid: its form factors
    // equal the current ones, and a moved surface keeps the reference.
    let mut m = composite_vesicle(&CompositeSpec::new(1.7, 0.08, 3000)).unwrap();
    let solid: Vec<usize> = (0..m.surface.n_facets())
        .filter(|&f| m.surface.regions()[f] == Region::Solid)
        .collect();
    assert!(!solid.is_empty());
    for &f in &solid {
        let now = geometry::form_factors(m.surface.positions(), m.surface.triangles()[f]);
        assert_eq!(m.reference_form_factors(f), now);
        let [s11, s12, s22] = now;
        // Gram matrix of a non-degenerate triangle: positive definite.
        assert!(s11 > 0.0 && s22 > 0.0 && s11 * s22 - s12 * s12 > 0.0);
    }
    for p in m.surface.positions_mut() {
        p.z += 0.1 * p.x * p.x;
    }
    let f = solid[0];
    let moved = geometry::form_factors(m.surface.positions(), m.surface.triangles()[f]);
    assert_ne!(m.reference_form_factors(f), moved);
    assert_eq!(
        m.reference_form_factors(f),
        geometry::form_factors(&m.reference_positions, m.surface.triangles()[f])
    );
}

/// Uniform refinement for convergence studies: every edge
/// target is divided by s, so the facet count grows by about s² (the band included, unlike
/// a refinement of the background alone) and the outline edge is h0/s.
#[test]
fn uniform_refinement_scales_the_whole_size_field() {
    let spec = mesh::CompositeSpec::new(1.4, 0.02, 800);
    let coarse = mesh::composite_vesicle(&spec).unwrap();
    let h0 = spec.resolved_outline_edge().unwrap();
    assert!((coarse.outline_edge / h0 - 1.0).abs() < 1e-2);
    let same = mesh::composite_vesicle(&spec.uniformly_refined(1.0).unwrap()).unwrap();
    assert_eq!(same.surface.n_facets(), coarse.surface.n_facets());
    for s in [2f64.sqrt(), 2.0] {
        let fine = mesh::composite_vesicle(&spec.uniformly_refined(s).unwrap()).unwrap();
        assert!((fine.outline_edge * s / coarse.outline_edge - 1.0).abs() < 1e-2);
        let ratio = fine.surface.n_facets() as f64 / coarse.surface.n_facets() as f64;
        assert!(
            (0.8 * s * s..1.25 * s * s).contains(&ratio),
            "s = {s}: facets grow by {ratio}"
        );
        check_composite(&fine, 0.02);
    }
    // Strongly petaled outlines too: their notch spacing is set by the curvature, not h0, and is
    // refined with the rest.
    let petals = mesh::CompositeSpec::new(3.5, 0.02, 800);
    let c = mesh::composite_vesicle(&petals).unwrap();
    let f = mesh::composite_vesicle(&petals.uniformly_refined(2.0).unwrap()).unwrap();
    let ratio = f.surface.n_facets() as f64 / c.surface.n_facets() as f64;
    assert!(
        (2.8..5.0).contains(&ratio),
        "α = 3.5: facets grow by {ratio}"
    );
    check_composite(&f, 0.02);
    // Refining the background alone leaves the band: far fewer new facets.
    let background = mesh::CompositeSpec::new(1.4, 0.02, 3200);
    let b = mesh::composite_vesicle(&background).unwrap();
    assert!((b.surface.n_facets() as f64) < 0.8 * 4.0 * coarse.surface.n_facets() as f64);
}
