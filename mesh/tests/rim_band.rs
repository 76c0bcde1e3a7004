//! The rim-resolved band of the composite mesh (opt-in): rows across the tension length
//! √(B/τ) or the solid's layer √(tR), finer across the rim than along it.

mod common;

use common::{assert_d6_and_mirror_symmetric, check_composite};
use mesh::composite::MAX_BAND_ANGLE_DEG;
use mesh::{composite_vesicle, CompositeMesh, CompositeSpec, MeshError};
use std::collections::HashSet;

const T_OVER_R: f64 = 1e-4;

/// Smallest and largest angle of facet `t` (degrees).
fn angles(m: &CompositeMesh, t: [u32; 3]) -> (f64, f64) {
    let p = m.surface.positions();
    let a: Vec<f64> = (0..3)
        .map(|i| {
            let o = p[t[i] as usize];
            let u = p[t[(i + 1) % 3] as usize] - o;
            let v = p[t[(i + 2) % 3] as usize] - o;
            u.angle(&v).to_degrees()
        })
        .collect();
    (
        a.iter().copied().fold(180.0, f64::min),
        a.iter().copied().fold(0.0, f64::max),
    )
}

/// The layer width ℓ of `spec` in the mesh's units (the mesh is rescaled to 4πR² after meshing).
fn layer_in_mesh(m: &CompositeMesh) -> f64 {
    let scale = m.outline_edge / m.spec.resolved_outline_edge().unwrap();
    m.spec.rim_layer_width.unwrap() * scale
}

/// For the circular outline (α = 1): the largest radial extent of an edge with both ends within
/// the layer ℓ of the outline on the flat top, and the distinct vertex radii inside the layer on
/// the solid and on the fluid side (the outline itself excluded).
fn layer_rows(m: &CompositeMesh) -> (f64, usize, usize) {
    let l = layer_in_mesh(m);
    let r0 = m.outline.r0;
    let p = m.surface.positions();
    let radius = |v: u32| p[v as usize].x.hypot(p[v as usize].y);
    let in_layer = |v: u32| p[v as usize].z == 0.0 && (radius(v) - r0).abs() <= l * (1.0 + 1e-9);
    let mut widest = 0.0f64;
    for &[a, b] in m.surface.topology().edges() {
        if in_layer(a) && in_layer(b) {
            widest = widest.max((radius(a) - radius(b)).abs());
        }
    }
    let rows = |sign: f64| {
        let set: HashSet<i64> = (0..p.len() as u32)
            .filter(|&v| in_layer(v) && sign * (radius(v) - r0) > 1e-9)
            .map(|v| ((radius(v) - r0) * 1e9).round() as i64)
            .collect();
        set.len()
    };
    (widest, rows(-1.0), rows(1.0))
}

fn rim_spec(reduced_tension: f64, aspect: f64) -> CompositeSpec {
    CompositeSpec {
        rim_max_aspect: aspect,
        ..CompositeSpec::new(1.0, 0.08, 1500)
    }
    .with_rim_layer(T_OVER_R, reduced_tension)
    .unwrap()
}

#[test]
fn band_puts_rows_finer_than_a_quarter_layer_across_the_rim() {
    // ℓ = min(√(t/R), 1/√(τR²/B)): 0.01 at τR²/B ≤ 10⁴, 3.2e-3 at 10⁵, 1e-3 at 10⁶. Within the
    // layer every edge spans at most ℓ/4 radially, and at least four rows lie inside it on the
    // fluid side. The default aspect cap at low tension, the uncapped band (aspect 1000) up to
    // 10⁶.
    for (tension, aspect) in [(1e3, 6.0), (1e4, 6.0), (1e5, 1000.0), (1e6, 1000.0)] {
        let m = composite_vesicle(&rim_spec(tension, aspect)).unwrap();
        let l = layer_in_mesh(&m);
        let (widest, solid_rows, fluid_rows) = layer_rows(&m);
        assert!(
            widest <= l / 4.0 * (1.0 + 1e-9),
            "tau {tension:e}: an edge spans {widest} radially in the layer {l}"
        );
        // The rows lie on the fluid side; the solid keeps its Delaunay band at the outline edge.
        assert!(
            fluid_rows >= 4,
            "tau {tension:e}: {fluid_rows} fluid rows in the layer ({solid_rows} solid radii)"
        );
        check_composite(&m, 0.08);
    }
}

#[test]
fn isotropic_band_does_not_resolve_the_tension_layer() {
    // The check above fails on today's graded band at τR²/B = 10⁶: the edges at the outline are
    // h0 ≈ 0.037 long, 37 times the layer.
    let m = composite_vesicle(&CompositeSpec::new(1.0, 0.08, 1500)).unwrap();
    let r0 = m.outline.r0;
    let p = m.surface.positions();
    let inside = p
        .iter()
        .filter(|q| {
            q.z == 0.0 && (q.x.hypot(q.y) - r0).abs() <= 1e-3 && (q.x.hypot(q.y) - r0).abs() > 1e-9
        })
        .count();
    assert_eq!(inside, 0, "no vertex within 1e-3 of the outline but on it");
}

#[test]
fn band_facet_counts_stay_affordable() {
    // Measured (target 1500, α = 1, φs = 0.08): 4920 facets isotropic; uncapped band 7272
    // (τR²/B ≤ 10⁴), 8544 (10⁵), 9504 (10⁶): the rows add a number of facets logarithmic in
    // h0/ℓ. The default aspect cap of 6 refines the outline and the solid's band instead:
    // 18672 facets at 10⁴.
    let iso = composite_vesicle(&CompositeSpec::new(1.0, 0.08, 1500))
        .unwrap()
        .surface
        .n_facets();
    let mut last = iso;
    for tension in [1e4, 1e5, 1e6] {
        let n = composite_vesicle(&rim_spec(tension, 1000.0))
            .unwrap()
            .surface
            .n_facets();
        assert!(
            n > last && n < 3 * iso,
            "tau {tension:e}: {n} facets ({iso} isotropic)"
        );
        last = n;
    }
    let capped = composite_vesicle(&rim_spec(1e4, 6.0)).unwrap();
    let n = capped.surface.n_facets();
    assert!(n > 2 * iso && n < 5 * iso, "capped at 6: {n} facets");
    let h0 = capped.spec.resolved_outline_edge().unwrap();
    assert!((h0 - 6.0 * 0.01 / 5.0).abs() < 1e-12, "outline edge {h0}");
    assert_eq!(CompositeSpec::new(1.0, 0.08, 1500).rim_max_aspect, 6.0);
}

#[test]
fn band_keeps_bounded_angles_and_the_rest_its_delaunay_quality() {
    // The band's rule: no angle above MAX_BAND_ANGLE_DEG (the maximum-angle condition of
    // anisotropic linear elements). Outside the band (facets with every angle ≥ 12°, the
    // whole-mesh bound of the isotropic generator) the mesh is the Delaunay one; the skinny
    // facets are band facets on the flat top within the band's width of the outline.
    for (alpha, phi_s, tension) in [(1.0, 0.08, 1e4), (1.0, 0.08, 1e6), (1.0, 0.02, 1e5)] {
        let spec = CompositeSpec {
            rim_max_aspect: 1000.0,
            ..CompositeSpec::new(alpha, phi_s, 1500)
        }
        .with_rim_layer(T_OVER_R, tension)
        .unwrap();
        let m = composite_vesicle(&spec).unwrap();
        let width = 3.0 * m.outline_edge;
        let p = m.surface.positions();
        let mut skinny = 0;
        for &t in m.surface.triangles() {
            let (lo, hi) = angles(&m, t);
            assert!(
                hi <= MAX_BAND_ANGLE_DEG + 1e-9,
                "alpha {alpha} tau {tension:e}: angle {hi}"
            );
            if lo < 12.0 {
                skinny += 1;
                for v in t {
                    let q = p[v as usize];
                    let d = q.x.hypot(q.y) - m.outline.radius(q.y.atan2(q.x));
                    assert!(
                        q.z == 0.0 && d.abs() < width,
                        "skinny facet away from the band: d {d}"
                    );
                }
            }
        }
        assert!(skinny > 0);
        check_composite(&m, phi_s);
    }
}

#[test]
fn rim_resolved_mesh_has_exact_d6_and_mirror_symmetry() {
    let m = composite_vesicle(&rim_spec(1e5, 1000.0)).unwrap();
    assert_d6_and_mirror_symmetric(&m);
}

#[test]
fn uniform_refinement_refines_the_band_too() {
    // Refined by s, the rows' spacing, the outline edge and the growth all shrink by s: the
    // facets grow by about s², and the layer holds about s times as many (fluid) rows.
    let spec = rim_spec(1e4, 6.0);
    let coarse = composite_vesicle(&spec).unwrap();
    let fine = composite_vesicle(&spec.uniformly_refined(2.0).unwrap()).unwrap();
    let ratio = fine.surface.n_facets() as f64 / coarse.surface.n_facets() as f64;
    assert!((3.0..5.0).contains(&ratio), "facets grow by {ratio}");
    assert!((fine.outline_edge * 2.0 / coarse.outline_edge - 1.0).abs() < 1e-2);
    let (_, _, f1) = layer_rows(&coarse);
    let (_, _, f2) = layer_rows(&fine);
    assert!(f2 + 1 >= 2 * f1, "{f1} -> {f2} fluid rows in the layer");
    check_composite(&fine, 0.08);
}

#[test]
fn impossible_rim_requests_are_errors_naming_the_field() {
    let base = CompositeSpec::new(1.0, 0.08, 1500);
    assert!(matches!(
        base.clone().with_rim_layer(T_OVER_R, -1.0),
        Err(MeshError::OutOfRange {
            field: "reduced_tension",
            ..
        })
    ));
    assert!(matches!(
        base.clone().with_rim_layer(0.0, 1e4),
        Err(MeshError::OutOfRange {
            field: "t_over_r",
            ..
        })
    ));
    // 10¹⁰ asks for ℓ = 1e-5, below the valid range [1e-4, 0.2].
    assert!(matches!(
        base.clone().with_rim_layer(T_OVER_R, 1e10),
        Err(MeshError::OutOfRange {
            field: "rim_layer_width",
            ..
        })
    ));
    let wide = CompositeSpec {
        rim_layer_width: Some(0.5),
        ..base.clone()
    };
    assert!(matches!(
        composite_vesicle(&wide),
        Err(MeshError::OutOfRange {
            field: "rim_layer_width",
            ..
        })
    ));
    let aspect = CompositeSpec {
        rim_max_aspect: 0.5,
        ..base.clone()
    };
    assert!(matches!(
        composite_vesicle(&aspect),
        Err(MeshError::OutOfRange {
            field: "rim_max_aspect",
            ..
        })
    ));
    // The notches of a strongly petaled outline (radius of curvature 0.005 r0 at α = 3.5) fold
    // the rows before they cover the layer: the error names the field and the width that fits.
    let petals = CompositeSpec::new(3.5, 0.02, 1500)
        .with_rim_layer(T_OVER_R, 1e4)
        .unwrap();
    let err = composite_vesicle(&petals).unwrap_err();
    assert!(matches!(err, MeshError::RimLayerDoesNotFit { .. }), "{err}");
    assert!(err.to_string().contains("rim_layer_width"), "{err}");
}

#[test]
fn debug_form_of_a_spec_without_rim_layer_is_unchanged() {
    // Fingerprints of stored results hash the Debug form of the protocol and its spec: the rim
    // fields appear only in a rim-resolved spec.
    let spec = CompositeSpec::new(1.0, 0.08, 800);
    assert_eq!(
        format!("{spec:?}"),
        "CompositeSpec { alpha: 1.0, phi_s: 0.08, target_facets: 800, outline_edge: None, \
         grading: 0.25, smoothing_passes: 3, refinement: 1.0 }"
    );
    let rim = format!("{:?}", rim_spec(1e4, 6.0));
    assert!(rim.contains("rim_layer_width: Some(0.01)") && rim.contains("rim_max_aspect: 6.0"));
}
