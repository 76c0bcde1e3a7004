//! Analytic checks of the discrete geometry on spheres.

mod common;

use common::{convergence_order, mean_edge};
use mesh::geometry;
use mesh::{geodesic_sphere, icosphere, MeshError, Region, Surface, Topology};
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::PI;

#[test]
fn gauss_bonnet_angle_deficits_sum_to_4pi_on_spheres() {
    // Gauss-Bonnet: Σ (2π − Σθ) = 2πχ = 4π for every closed genus-0 mesh, to round-off.
    for s in (0..=6)
        .map(|k| icosphere(k).unwrap())
        .chain([1, 7, 23, 60].map(|n| geodesic_sphere(n).unwrap()))
    {
        assert_eq!(s.topology().euler_characteristic(), 2);
        s.topology().check_sphere().unwrap();
        let total = geometry::total_angle_deficit(s.positions(), s.topology());
        assert!(
            (total - 4.0 * PI).abs() < 1e-12,
            "{} facets: {total}",
            s.n_facets()
        );
    }
}

#[test]
fn sphere_area_and_volume_converge_second_order_in_edge_length() {
    // Inscribed polyhedra: A → 4π, V → 4π/3 with error O(h²).
    let mut h = vec![];
    let mut ea = vec![];
    let mut ev = vec![];
    for k in 2..=6 {
        let s = icosphere(k).unwrap();
        h.push(mean_edge(&s));
        ea.push((s.area() - 4.0 * PI).abs());
        ev.push((s.volume() - 4.0 * PI / 3.0).abs());
    }
    let (pa, pv) = (convergence_order(&h, &ea), convergence_order(&h, &ev));
    assert!((pa - 2.0).abs() < 0.1, "area order {pa}");
    assert!((pv - 2.0).abs() < 0.1, "volume order {pv}");
    // The geodesic family (any frequency) converges the same way.
    let mut h = vec![];
    let mut ea = vec![];
    for n in [5, 9, 17, 33] {
        let s = geodesic_sphere(n).unwrap();
        h.push(mean_edge(&s));
        ea.push((s.area() - 4.0 * PI).abs());
    }
    let pa = convergence_order(&h, &ea);
    assert!((pa - 2.0).abs() < 0.1, "geodesic area order {pa}");
}

fn max_err(h: &[f64], exact: f64) -> f64 {
    h.iter().map(|v| (v - exact).abs()).fold(0.0, f64::max)
}

#[test]
fn sphere_mean_curvature_converges_second_order_both_discretisations() {
    // H = 1/R on a sphere of radius R.
    // - Cotangent Laplacian with mixed Voronoi areas: pointwise (max over vertices) O(h²).
    // - Surface Evolver's h = ½ F·N/N·N normalises by the barycentric area (|N| = A_star/3),
    //   which is not pointwise consistent on the irregular icosphere stars (max error stays
    //   ≈ 0.146/R at the 12 valence-5 vertices); its area-weighted mean and the discrete
    //   bending integral Σ h² A_star/3 → 4π of eq S6 converge at O(h²).
    for radius in [1.0, 3.0] {
        let mut h = vec![];
        let mut e_mean = vec![];
        let mut e_energy = vec![];
        let mut e_cot = vec![];
        for k in 2..=6 {
            let mut s = icosphere(k).unwrap();
            for p in s.positions_mut() {
                *p *= radius;
            }
            h.push(mean_edge(&s));
            let hs = s.mean_curvature_star_perp();
            let mut star = vec![0.0; s.n_vertices()];
            geometry::vertex_star_areas(s.positions(), s.topology(), &mut star);
            let w: f64 = star.iter().sum();
            let mean = hs.iter().zip(&star).map(|(a, b)| a * b).sum::<f64>() / w;
            let energy = hs
                .iter()
                .zip(&star)
                .map(|(a, b)| a * a * b / 3.0)
                .sum::<f64>();
            e_mean.push((mean - 1.0 / radius).abs());
            e_energy.push((energy - 4.0 * PI).abs());
            e_cot.push(max_err(&s.mean_curvature_cotangent(), 1.0 / radius));
        }
        let p_mean = convergence_order(&h, &e_mean);
        let p_energy = convergence_order(&h, &e_energy);
        let p_cot = convergence_order(&h, &e_cot);
        assert!(
            (p_mean - 2.0).abs() < 0.1,
            "star_perp mean order {p_mean}: {e_mean:?}"
        );
        assert!(
            (p_energy - 2.0).abs() < 0.1,
            "star_perp energy order {p_energy}: {e_energy:?}"
        );
        assert!(
            (p_cot - 2.0).abs() < 0.1,
            "cotangent max order {p_cot}: {e_cot:?}"
        );
    }
}

fn perturbed_sphere() -> Surface {
    let mut s = geodesic_sphere(6).unwrap();
    for (i, p) in s.positions_mut().iter_mut().enumerate() {
        let f = 1.0 + 0.05 * ((i as f64) * 1.7).sin();
        *p *= f;
    }
    s
}

#[test]
fn area_and_volume_gradients_match_finite_differences() {
    let s = perturbed_sphere();
    let topo = s.topology();
    let mut ga = vec![Vector3::zeros(); s.n_vertices()];
    let mut gv = vec![Vector3::zeros(); s.n_vertices()];
    geometry::area_gradient(s.positions(), topo, &mut ga);
    geometry::volume_gradient(s.positions(), topo, &mut gv);
    let eps = 1e-6;
    for v in [0usize, 17, 101, 250] {
        let (fr, nr) = geometry::vertex_area_volume_gradients(s.positions(), topo, v);
        assert!((fr - ga[v]).norm() < 1e-13 && (nr - gv[v]).norm() < 1e-13);
        for d in 0..3 {
            let mut p = s.positions().to_vec();
            p[v][d] += eps;
            let (ap, vp) = (
                geometry::total_area(&p, topo),
                geometry::enclosed_volume(&p, topo),
            );
            p[v][d] -= 2.0 * eps;
            let (am, vm) = (
                geometry::total_area(&p, topo),
                geometry::enclosed_volume(&p, topo),
            );
            assert!(((ap - am) / (2.0 * eps) - ga[v][d]).abs() < 1e-7);
            assert!(((vp - vm) / (2.0 * eps) - gv[v][d]).abs() < 1e-7);
        }
    }
}

#[test]
fn cotangent_weights_reproduce_the_area_gradient() {
    // ∂A/∂x_i = Σ_j w_ij (x_i − x_j) with w = ½ (cot α + cot β).
    let s = perturbed_sphere();
    let topo = s.topology();
    let mut w = vec![0.0; topo.n_edges()];
    geometry::cotangent_weights(s.positions(), topo, &mut w);
    let mut g = vec![Vector3::zeros(); s.n_vertices()];
    for (e, &[a, b]) in topo.edges().iter().enumerate() {
        let d = s.positions()[a as usize] - s.positions()[b as usize];
        g[a as usize] += w[e] * d;
        g[b as usize] -= w[e] * d;
    }
    let mut ga = vec![Vector3::zeros(); s.n_vertices()];
    geometry::area_gradient(s.positions(), topo, &mut ga);
    for (x, y) in g.iter().zip(&ga) {
        assert!((x - y).norm() < 1e-12);
    }
}

#[test]
fn geometry_is_invariant_under_rigid_motions() {
    let s = perturbed_sphere();
    let rot = Rotation3::from_euler_angles(0.3, -1.1, 2.0);
    let shift = Vector3::new(0.4, -2.0, 5.0);
    let moved: Vec<Vector3<f64>> = s.positions().iter().map(|p| rot * p + shift).collect();
    let mut t = s.clone();
    t.set_positions(&moved).unwrap();
    assert!((s.area() - t.area()).abs() < 1e-12);
    assert!((s.volume() - t.volume()).abs() < 1e-12);
    for (a, b) in s
        .mean_curvature_star_perp()
        .iter()
        .zip(t.mean_curvature_star_perp())
    {
        assert!((a - b).abs() < 1e-9);
    }
    for (a, b) in s
        .mean_curvature_cotangent()
        .iter()
        .zip(t.mean_curvature_cotangent())
    {
        assert!((a - b).abs() < 1e-9);
    }
    for (a, b) in s.angle_deficits().iter().zip(t.angle_deficits()) {
        assert!((a - b).abs() < 1e-12);
    }
    // Scale invariance of the reduced volume, and v̄ → 1 for a sphere.
    assert!((icosphere(6).unwrap().reduced_volume() - 1.0).abs() < 1e-3);
}

#[test]
fn mixed_voronoi_areas_sum_to_total_area() {
    let s = perturbed_sphere();
    let mut a = vec![0.0; s.n_vertices()];
    geometry::mixed_voronoi_areas(s.positions(), s.topology(), &mut a);
    assert!((a.iter().sum::<f64>() - s.area()).abs() < 1e-12);
}

#[test]
fn topology_rings_are_cyclic_and_consistent() {
    let s = icosphere(3).unwrap();
    let topo = s.topology();
    for v in 0..s.n_vertices() {
        let ring = topo.ring(v);
        let star = topo.star(v);
        let d = ring.len();
        for k in 0..d {
            let t = topo.triangles()[star[k] as usize];
            let pos = t.iter().position(|&x| x == v as u32).unwrap();
            assert_eq!(t[(pos + 1) % 3], ring[k]);
            assert_eq!(t[(pos + 2) % 3], ring[(k + 1) % d]);
        }
    }
    for (e, &[a, b]) in topo.edges().iter().enumerate() {
        let [l, r] = topo.edge_facets()[e];
        assert!(
            topo.triangles()[l as usize].contains(&a) && topo.triangles()[r as usize].contains(&b)
        );
        assert!(topo.facet_edges()[l as usize].contains(&(e as u32)));
        assert!(topo.facet_edges()[r as usize].contains(&(e as u32)));
    }
}

#[test]
fn invalid_meshes_are_rejected_with_named_errors() {
    let tet = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    assert!(Topology::new(4, tet.clone(), vec![Region::Fluid; 4]).is_ok());
    // One facet flipped: inconsistent orientation.
    let mut flipped = tet.clone();
    flipped[0] = [0, 1, 2];
    assert!(matches!(
        Topology::new(4, flipped, vec![Region::Fluid; 4]),
        Err(MeshError::DuplicateDirectedEdge { .. })
    ));
    // One facet removed: open.
    assert!(matches!(
        Topology::new(4, tet[..3].to_vec(), vec![Region::Fluid; 3]),
        Err(MeshError::OpenEdge { .. })
    ));
    assert!(matches!(
        Topology::new(3, tet.clone(), vec![Region::Fluid; 4]),
        Err(MeshError::VertexOutOfRange { .. })
    ));
    assert!(matches!(
        Topology::new(5, tet.clone(), vec![Region::Fluid; 4]),
        Err(MeshError::IsolatedVertex { vertex: 4 })
    ));
    assert!(matches!(
        Topology::new(4, tet.clone(), vec![Region::Fluid; 3]),
        Err(MeshError::LengthMismatch { .. })
    ));
    // Two tetrahedra sharing one vertex: non-manifold vertex.
    let mut two = tet.clone();
    two.extend(
        tet.iter()
            .map(|t| t.map(|v| if v == 0 { 0 } else { v + 3 })),
    );
    assert!(matches!(
        Topology::new(7, two, vec![Region::Fluid; 8]),
        Err(MeshError::NonManifoldVertex { .. })
    ));
    let bad = vec![Vector3::new(f64::NAN, 0.0, 0.0); 4];
    assert!(matches!(
        Surface::new(bad, tet, vec![Region::Fluid; 4]),
        Err(MeshError::NonFinitePosition { vertex: 0, .. })
    ));
}

/// Why star_perp cannot converge pointwise on an icosphere (the third acceptance /// item), derived: at a vertex whose star is a regular n-gon of radius ρ, depth δ below
/// the apex, the area gradient along the axis is |F| = n tan(π/n) δ and the volume
/// gradient is |N| = (n/6) ρ² sin(2π/n) (to leading order in ρ/R), so
/// h = ½ F·N/N·N = 3δ / (2ρ² cos²(π/n)). On a sphere δ = ρ²/(2R), hence
/// h R → 3 / (4 cos²(π/n)): exactly 1 for n = 6, and 1.1459 for n = 5 — a fixed
/// 14.6 % excess at the 12 valence-5 vertices of every icosphere, however fine. The
/// test checks that the valence-5 values converge to this limit (and not to 1) at
/// second order, while the cotangent curvature is exactly 1/R there.
#[test]
fn star_perp_at_valence_five_converges_to_the_derived_limit_not_to_one_over_r() {
    let limit = 3.0 / (4.0 * (PI / 5.0).cos().powi(2));
    assert!((limit - 1.1459).abs() < 1e-4);
    let mut h = vec![];
    let mut err_limit = vec![];
    let mut err_cot = vec![];
    for k in 2..=6 {
        let s = icosphere(k).unwrap();
        h.push(mean_edge(&s));
        let hs = s.mean_curvature_star_perp();
        let hc = s.mean_curvature_cotangent();
        let five: Vec<usize> = (0..s.n_vertices())
            .filter(|&v| s.topology().ring(v).len() == 5)
            .collect();
        assert_eq!(five.len(), 12);
        err_limit.push(
            five.iter()
                .map(|&v| (hs[v] - limit).abs())
                .fold(0.0, f64::max),
        );
        err_cot.push(
            five.iter()
                .map(|&v| (hc[v] - 1.0).abs())
                .fold(0.0, f64::max),
        );
    }
    let p = convergence_order(&h, &err_limit);
    assert!(
        (p - 2.0).abs() < 0.2,
        "order to the limit {p}: {err_limit:?}"
    );
    assert!(*err_limit.last().unwrap() < 1e-3, "{err_limit:?}");
    // The cotangent formula is exact at a regular star on a sphere (to rounding).
    assert!(
        err_cot.iter().all(|e| *e < 1e-12),
        "cotangent at valence 5: {err_cot:?}"
    );
}
