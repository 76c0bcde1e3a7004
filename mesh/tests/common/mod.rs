//! Helpers shared by the integration tests.
#![allow(dead_code)]

/// Least-squares slope of log(err) against log(h).
pub fn convergence_order(h: &[f64], err: &[f64]) -> f64 {
    let n = h.len() as f64;
    let x: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let y: Vec<f64> = err.iter().map(|v| v.ln()).collect();
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Mean edge length of a surface.
pub fn mean_edge(s: &mesh::Surface) -> f64 {
    let l = s.edge_lengths();
    l.iter().sum::<f64>() / l.len() as f64
}

fn shoelace(m: &mesh::CompositeMesh) -> f64 {
    let p = m.surface.positions();
    let l = &m.boundary_loop;
    (0..l.len())
        .map(|k| {
            let (a, b) = (p[l[k] as usize], p[l[(k + 1) % l.len()] as usize]);
            0.5 * (a.x * b.y - a.y * b.x)
        })
        .sum()
}

/// The invariants of every composite mesh: a closed sphere, Gauss-Bonnet, a flat solid at z = 0,
/// the requested solid fraction and total area, the boundary on eq M1, the labels tiling the
/// boundary polygon.
#[allow(clippy::needless_range_loop)]
pub fn check_composite(m: &mesh::CompositeMesh, phi_s: f64) {
    let s = &m.surface;
    let topo = s.topology();
    // Closed genus-0 manifold (validated at construction) with Euler characteristic 2.
    topo.check_sphere().unwrap();
    // Gauss-Bonnet: Σ K_v = 4π to 1e-12.
    let gb = mesh::geometry::total_angle_deficit(s.positions(), topo);
    assert!(
        (gb - 4.0 * std::f64::consts::PI).abs() < 1e-12,
        "Gauss-Bonnet {gb}"
    );
    // Flat solid: zero angle deficit at every interior solid vertex, every solid vertex at z = 0.
    let k = s.angle_deficits();
    for v in 0..s.n_vertices() {
        if s.vertex_classes()[v] == mesh::VertexClass::SolidInterior {
            assert!(k[v].abs() < 1e-12, "K at solid vertex {v}: {}", k[v]);
        }
        if s.vertex_classes()[v] != mesh::VertexClass::Fluid {
            assert_eq!(s.positions()[v].z, 0.0);
        }
    }
    // Area fraction φs (requested to 1e-3; built exactly).
    assert!((m.solid_fraction() - phi_s).abs() < 1e-3 * phi_s);
    assert!((s.area() - 4.0 * std::f64::consts::PI).abs() < 1e-11);
    // The boundary lies on eq M1 to 1e-9.
    for &v in &m.boundary_loop {
        let p = s.positions()[v as usize];
        let r = m.outline.radius(p.y.atan2(p.x));
        assert!((p.x.hypot(p.y) - r).abs() < 1e-9);
    }
    // Labels: the solid facets tile exactly the polygon of the boundary loop.
    let solid = s.region_area(mesh::Region::Solid);
    assert!(
        (solid - shoelace(m)).abs() < 1e-12,
        "{solid} vs {}",
        shoelace(m)
    );
    assert!(s.volume() > 0.0);
}

/// Asserts the exact D6 + mirror symmetry of a composite mesh: the set of positions is closed under y → −y and the
/// 60° rotation, and every vertex is the image of its wedge vertex under its sector map.
pub fn assert_d6_and_mirror_symmetric(m: &mesh::CompositeMesh) {
    use mesh::composite::sector_map;
    use std::collections::HashSet;
    let s = &m.surface;
    let key = |x: f64, y: f64, z: f64| {
        (
            (x * 1e9).round() as i64,
            (y * 1e9).round() as i64,
            (z * 1e9).round() as i64,
        )
    };
    let set: HashSet<_> = s.positions().iter().map(|p| key(p.x, p.y, p.z)).collect();
    for p in s.positions() {
        // Mirror y → −y and rotation by 60°.
        assert!(set.contains(&key(p.x, -p.y, p.z)));
        let (x, y) = sector_map(2, p.x, p.y);
        assert!(set.contains(&key(x, y, p.z)));
    }
    // Every vertex is the image of its wedge vertex under its sector map.
    let sym = &m.symmetry;
    let wedge: Vec<_> = (0..s.n_vertices())
        .filter(|&v| sym.vertex_sector[v] == 0)
        .collect();
    assert_eq!(wedge.len(), sym.n_wedge_vertices);
    for v in 0..s.n_vertices() {
        let w = s.positions()[wedge[sym.wedge_vertex[v] as usize]];
        let (x, y) = sector_map(sym.vertex_sector[v] as usize, w.x, w.y);
        assert!((x - s.positions()[v].x).abs() < 1e-12 && (y - s.positions()[v].y).abs() < 1e-12);
    }
    assert_eq!(s.n_facets() % 12, 0);
}
