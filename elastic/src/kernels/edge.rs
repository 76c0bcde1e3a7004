//! Edge length, for the line energy σ·P (eq M4) on the solid–fluid boundary.

use nalgebra::{Matrix3, Vector3};

/// Length of the edge `(a, b)`, its gradient with respect to `a` (that w.r.t. `b` is the
/// negative) and the 3×3 block `K = (I − t tᵀ)/L` of its Hessian, which is `[[K, −K], [−K, K]]`.
///
/// ```
/// use nalgebra::Vector3;
/// let (l, g, _) = elastic::kernels::edge::length(&Vector3::new(0.0, 0.0, 0.0), &Vector3::new(3.0, 4.0, 0.0));
/// assert_eq!(l, 5.0);
/// assert_eq!(g, Vector3::new(-0.6, -0.8, 0.0));
/// ```
pub fn length(a: &Vector3<f64>, b: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let d = a - b;
    let l = d.norm();
    let t = d / l;
    (l, t, (Matrix3::identity() - t * t.transpose()) / l)
}
