//! How far a 3D state of the circular domain is from axisymmetric.

use nalgebra::{Matrix3, Vector3};

/// The rim's departure from a circle, both spreads over the rim's mean radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimDeparture {
    /// max − min of the rim vertices' height out of their best-fit plane: a cylindrically
    /// bent disk lifts two opposite sides of its rim (a `cos 2φ` saddle), an axisymmetric one
    /// keeps its rim in a plane up to the discretisation.
    pub out_of_plane: f64,
    /// max − min of the in-plane distance from the centroid.
    pub radial: f64,
}

/// The departure of the rim vertices `rim` (at least three, not collinear).
///
/// ```
/// use nalgebra::Vector3;
/// // a circle in a tilted plane has none; a saddle-bent one lifts out of its plane
/// let circle: Vec<_> = (0..12)
///     .map(|k| {
///         let a = k as f64 * std::f64::consts::PI / 6.0;
///         Vector3::new(a.cos(), a.sin(), 0.3 * a.cos())
///     })
///     .collect();
/// let d = tests::axisymmetric::compare::rim_departure(&circle);
/// assert!(d.out_of_plane < 1e-12);
/// let saddle: Vec<_> = circle.iter().map(|p| p + Vector3::new(0.0, 0.0, 0.01 * (2.0 * p.y.atan2(p.x)).cos())).collect();
/// assert!(tests::axisymmetric::compare::rim_departure(&saddle).out_of_plane > 0.01);
/// ```
pub fn rim_departure(rim: &[Vector3<f64>]) -> RimDeparture {
    let c = rim.iter().sum::<Vector3<f64>>() / rim.len() as f64;
    let cov = rim
        .iter()
        .fold(Matrix3::zeros(), |m, p| m + (p - c) * (p - c).transpose());
    let eig = cov.symmetric_eigen();
    let n = eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned();
    let heights: Vec<f64> = rim.iter().map(|p| n.dot(&(p - c))).collect();
    let radii: Vec<f64> = rim
        .iter()
        .map(|p| {
            let d = p - c;
            (d - n * n.dot(&d)).norm()
        })
        .collect();
    let mean = radii.iter().sum::<f64>() / radii.len() as f64;
    let spread = |v: &[f64]| {
        v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
    };
    RimDeparture {
        out_of_plane: spread(&heights) / mean,
        radial: spread(&radii) / mean,
    }
}

/// The rim (boundary-class) vertices of a relaxed composite vesicle, at its relaxed positions.
pub fn relaxed_rim(r: &minimize::Relaxation) -> Vec<Vector3<f64>> {
    let x = &r.outcome.state.x;
    r.mesh
        .surface
        .vertex_classes()
        .iter()
        .enumerate()
        .filter(|(_, c)| **c == mesh::VertexClass::Boundary)
        .map(|(v, _)| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]))
        .collect()
}
