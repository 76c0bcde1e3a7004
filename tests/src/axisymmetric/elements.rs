//! Per-element functions of the discrete meridian, generic over the scalar so that
//! second-order dual numbers give their exact gradients and Hessians
//! ([`elastic::kernels::hessian`]).
//!
//! A node is `(r, z)`; the meridian runs from the solid's pole (`r = 0`, top) down to the
//! fluid's pole. A segment between two nodes is a conical frustum of the surface of revolution.

use elastic::kernels::Real;
use std::f64::consts::PI;

/// Bending energy `(B/2)(c₁ + c₂)² dA` (eq M2 with B = 1) carried by the middle node of
/// `p = [r₀, z₀, r₁, z₁, r₂, z₂]`: the meridional curvature `c₁` is the turning angle of the
/// two segments over their mean length, the azimuthal `c₂ = sin ψ / r` with the tangent the
/// bisector of the two segments, and `dA = 2π r₁ (l₀₁ + l₁₂)/2` (the trapezoid rule of
/// `∫ 2π r ds`, whose weight vanishes at the poles). A unit sphere gives `c₁ = c₂ = 1`.
///
/// ```
/// use std::f64::consts::PI;
/// // three nodes on the unit circle about the equator: energy density 2 on 2πr ds
/// let d = 1e-3f64;
/// let p = [d.cos(), d.sin(), 1.0, 0.0, d.cos(), -d.sin()];
/// let e = tests::axisymmetric::elements::bending(&p);
/// assert!((e / (2.0 * 2.0 * PI * d) - 1.0).abs() < 1e-6);
/// ```
pub fn bending<T: Real>(p: &[T; 6]) -> T {
    let (c1, c2, mean) = curvatures(p);
    let h2 = c1 + c2;
    h2 * h2 * (0.5 * 2.0 * PI) * p[2] * mean
}

/// `(c₁, c₂, mean segment length)` at the middle node of `p` (see [`bending`]).
fn curvatures<T: Real>(p: &[T; 6]) -> (T, T, T) {
    let (ar, az) = (p[2] - p[0], p[3] - p[1]);
    let (br, bz) = (p[4] - p[2], p[5] - p[3]);
    let la = (ar * ar + az * az).sqrt();
    let lb = (br * br + bz * bz).sqrt();
    let turning = (ar * bz - az * br).atan2(ar * br + az * bz);
    let mean = (la + lb) * 0.5;
    let c1 = -turning / mean;
    let (tr, tz) = (ar / la + br / lb, az / la + bz / lb);
    let c2 = -(tz / (tr * tr + tz * tz).sqrt()) / p[2];
    (c1, c2, mean)
}

/// Bending energy carried by a pole `(0, z_p)` and its neighbour `(r, z)`:
/// `p = [0, z_p, r, z]` for the top pole, `[r, z, 0, z_p]` for the bottom one. At a pole
/// `c₁ = c₂` (the turning angle between the segment and its mirror image over the segment's
/// length) on the disk `π (l/2)²` (the pole's share of `∫ 2π r ds`). This weight keeps the
/// poles smooth: without it a kink at a pole costs nothing.
///
/// ```
/// use std::f64::consts::PI;
/// // the top of the unit sphere: c₁ = c₂ = 1 to second order in the segment's angle
/// let d = 1e-3f64;
/// let e = tests::axisymmetric::elements::pole_bending(&[0.0, 1.0, d.sin(), d.cos()]);
/// assert!((e / (0.5 * 4.0 * PI * d * d / 4.0) - 1.0).abs() < 1e-6);
/// ```
pub fn pole_bending<T: Real>(p: &[T; 4]) -> T {
    // the neighbour, the pole, the neighbour's mirror image (r → −r)
    let (q, pole) = if p[0].re() == 0.0 {
        ([p[2], p[3]], [p[0], p[1]])
    } else {
        ([p[0], p[1]], [p[2], p[3]])
    };
    let stencil = if p[0].re() == 0.0 {
        [-q[0], q[1], pole[0], pole[1], q[0], q[1]]
    } else {
        [q[0], q[1], pole[0], pole[1], -q[0], q[1]]
    };
    let (ar, az) = (stencil[2] - stencil[0], stencil[3] - stencil[1]);
    let (br, bz) = (stencil[4] - stencil[2], stencil[5] - stencil[3]);
    let turning = (ar * bz - az * br).atan2(ar * br + az * bz);
    let l = (br * br + bz * bz).sqrt();
    let c1 = -turning / l;
    let h2 = c1 * 2.0;
    h2 * h2 * (0.5 * PI * 0.25) * l * l
}

/// Elastic constants of the strain energy, as in [`elastic::kernels::strain::StrainModuli`]:
/// `k = Y/(2(1 + ν))`, `c = ν/(1 − ν)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moduli {
    /// `Y/(2(1 + ν))`.
    pub k: f64,
    /// `ν/(1 − ν)`.
    pub c: f64,
}

/// Strain energy (eq S6A, Surface Evolver `linear_elastic`) of the solid segment
/// `p = [r_a, z_a, r_b, z_b]` whose flat reference is the annulus `S_a ≤ S ≤ S_b`:
/// `∫ k (C_s² + C_φ² + c (C_s + C_φ)²) 2π S dS` with the Green–Lagrange strains
/// `C_s = (λ_s² − 1)/2`, `λ_s = l/(S_b − S_a)`, and `C_φ = (λ_φ² − 1)/2`, `λ_φ = r(S)/S`
/// (`r` linear along the segment), by two-point Gauss quadrature.
///
/// ```
/// use tests::axisymmetric::elements::{strain, Moduli};
/// let m = Moduli { k: 1.0, c: 0.4 / 0.6 };
/// // the flat, unstretched annulus costs nothing; stretched by 1 % it costs
/// // k (C² + C² + c (2C)²) π (S_b² − S_a²) with C = (1.01² − 1)/2
/// assert_eq!(strain(&[0.5, 0.0, 0.6, 0.0], 0.5, 0.6, &m), 0.0);
/// let c = (1.01f64.powi(2) - 1.0) / 2.0;
/// let e = strain(&[0.505, 0.0, 0.606, 0.0], 0.5, 0.6, &m);
/// let exact = (2.0 * c * c + m.c * 4.0 * c * c) * std::f64::consts::PI * (0.36 - 0.25);
/// assert!((e / exact - 1.0).abs() < 1e-12);
/// ```
pub fn strain<T: Real>(p: &[T; 4], s_a: f64, s_b: f64, m: &Moduli) -> T {
    let (dr, dz) = (p[2] - p[0], p[3] - p[1]);
    let ds = s_b - s_a;
    let ls2 = (dr * dr + dz * dz) / (ds * ds);
    let cs = (ls2 - 1.0) * 0.5;
    let (mid, half) = (0.5 * (s_a + s_b), 0.5 * ds);
    let g = 1.0 / 3f64.sqrt();
    let mut e = T::from(0.0);
    for xi in [-g, g] {
        let s = mid + half * xi;
        let r = p[0] + dr * ((s - s_a) / ds);
        let lphi = r / s;
        let cphi = (lphi * lphi - 1.0) * 0.5;
        let tr = cs + cphi;
        e += (cs * cs + cphi * cphi + tr * tr * m.c) * (m.k * 2.0 * PI * s * half);
    }
    e
}

/// Area `π (r_a + r_b) l` of the frustum `p = [r_a, z_a, r_b, z_b]`.
///
/// ```
/// // a flat disk of radius 1
/// let a = tests::axisymmetric::elements::area(&[0.0, 0.0, 1.0, 0.0]);
/// assert!((a - std::f64::consts::PI).abs() < 1e-15);
/// ```
pub fn area<T: Real>(p: &[T; 4]) -> T {
    let (dr, dz) = (p[2] - p[0], p[3] - p[1]);
    (p[0] + p[2]) * (dr * dr + dz * dz).sqrt() * PI
}

/// Volume `π/3 (z_a − z_b)(r_a² + r_a r_b + r_b²)` of the frustum `p = [r_a, z_a, r_b, z_b]`
/// (positive when the meridian runs downwards, as from the top pole).
///
/// ```
/// // a cylinder of radius 1 and height 2
/// let v = tests::axisymmetric::elements::volume(&[1.0, 1.0, 1.0, -1.0]);
/// assert!((v - 2.0 * std::f64::consts::PI).abs() < 1e-15);
/// ```
pub fn volume<T: Real>(p: &[T; 4]) -> T {
    (p[1] - p[3]) * (p[0] * p[0] + p[0] * p[2] + p[2] * p[2]) * (PI / 3.0)
}

/// The fluid's tangential gauge between two consecutive fluid segments of
/// `p = [r₀, z₀, r₁, z₁, r₂, z₂]` with prescribed length fractions `w_a`, `w_b`:
/// `l₀₁²/w_a² − l₁₂²/w_b²`, zero when the segments have the prescribed ratio. (The fluid
/// carries no in-plane stiffness; this fixes where its nodes sit along the meridian.)
///
/// ```
/// let g = tests::axisymmetric::elements::spacing(&[0.0, 0.0, 1.0, 0.0, 3.0, 0.0], 1.0, 2.0);
/// assert_eq!(g, 0.0);
/// ```
pub fn spacing<T: Real>(p: &[T; 6], w_a: f64, w_b: f64) -> T {
    let (ar, az) = (p[2] - p[0], p[3] - p[1]);
    let (br, bz) = (p[4] - p[2], p[5] - p[3]);
    (ar * ar + az * az) / (w_a * w_a) - (br * br + bz * bz) / (w_b * w_b)
}
