//! Mesh-quality printout shared by the composite-vesicle examples.

use mesh::geometry::facet_min_angle;

/// Prints the eight worst facets (smallest angle, degrees) at coordinates `x`, with their angle on the initial
/// mesh and their vertex classes.
pub fn quality(surface: &mesh::Surface, x: &[f64]) {
    let now: Vec<nalgebra::Vector3<f64>> = x
        .chunks_exact(3)
        .map(|c| nalgebra::Vector3::new(c[0], c[1], c[2]))
        .collect();
    let mut worst: Vec<(f64, f64, usize)> = surface
        .triangles()
        .iter()
        .enumerate()
        .map(|(f, &t)| {
            (
                facet_min_angle(&now, t).to_degrees(),
                facet_min_angle(surface.positions(), t).to_degrees(),
                f,
            )
        })
        .collect();
    worst.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (a, a0, f) in worst.iter().take(8) {
        let t = surface.triangles()[*f];
        let cls: Vec<_> = t
            .iter()
            .map(|v| surface.vertex_classes()[*v as usize])
            .collect();
        println!(
            "facet {f}: min angle {a:.2} (initial {a0:.2}) {cls:?} {:?}",
            now[t[0] as usize]
        );
    }
}
