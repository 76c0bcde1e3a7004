//! Strain energy of one solid facet (eq S6A), in the form of Surface Evolver's `linear_elastic`.
//!
//! With `S` the Gram matrix of the flat reference triangle (the *form factors*
//! `s11 = |r1 − r0|²`, `s12 = (r1 − r0)·(r2 − r0)`, `s22 = |r2 − r0|²`), `Q = S⁻¹`, `F` the Gram matrix
//! of the current triangle and `C = (F Q − I)/2` the Cauchy–Green strain,
//!
//! `E = Y A₀ / (2(1 + ν)) · (Tr C² + ν (Tr C)² / (1 − ν))`,
//!
//! with `A₀ = ½ √det S` the reference area. (Eq S4 as printed swaps the two traces; S6A and
//! `linear_elastic` put `ν/(1 − ν)` on `(Tr C)²`.)

use super::{dot, sub, vertex, Real};
use crate::error::{ElasticError, Result};
use nalgebra::Vector3;

/// The unstrained shape of one solid facet: inverse Gram matrix and reference area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainReference {
    /// `Q = S⁻¹` stored as `[q11, q12, q22]`.
    pub q: [f64; 3],
    /// Reference area `A₀ = ½ √det S`.
    pub area0: f64,
    /// The form factors `[s11, s12, s22]` (entries of `S`), as Surface Evolver stores them.
    pub form_factors: [f64; 3],
}

impl StrainReference {
    /// From Surface Evolver's form factors `[s11, s12, s22]`; `facet` only labels the error.
    ///
    /// ```
    /// let r = elastic::kernels::strain::StrainReference::from_form_factors([1.0, 0.0, 1.0], 0).unwrap();
    /// assert_eq!(r.area0, 0.5);
    /// assert!(elastic::kernels::strain::StrainReference::from_form_factors([1.0, 1.0, 1.0], 7).is_err());
    /// ```
    pub fn from_form_factors(s: [f64; 3], facet: usize) -> Result<Self> {
        let det = s[0] * s[2] - s[1] * s[1];
        let scale = s[0].abs().max(s[2].abs());
        if !(det.is_finite() && det > 1e-14 * scale * scale && s[0] > 0.0) {
            return Err(ElasticError::DegenerateReference {
                facet,
                s11: s[0],
                s12: s[1],
                s22: s[2],
            });
        }
        Ok(Self {
            q: [s[2] / det, -s[1] / det, s[0] / det],
            area0: 0.5 * det.sqrt(),
            form_factors: s,
        })
    }

    /// From the three reference vertex positions (flat `[x0, y0, z0, …, z2]`).
    pub fn from_triangle(r: &[f64; 9], facet: usize) -> Result<Self> {
        let e1 = sub(vertex(r, 1), vertex(r, 0));
        let e2 = sub(vertex(r, 2), vertex(r, 0));
        Self::from_form_factors([dot(e1, e1), dot(e1, e2), dot(e2, e2)], facet)
    }
}

/// Elastic constants of the strain energy: `k = Y/(2(1 + ν))` and `c = ν/(1 − ν)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainModuli {
    /// `Y / (2(1 + ν))`.
    pub k: f64,
    /// `ν / (1 − ν)`.
    pub c: f64,
}

impl StrainModuli {
    /// From the 2D Young's modulus `Y > 0` and Poisson ratio `−1 < ν < 1`.
    ///
    /// ```
    /// let m = elastic::kernels::strain::StrainModuli::new(1e8, 0.4).unwrap();
    /// assert!((m.k - 1e8 / 2.8).abs() < 1e-6);
    /// assert!(elastic::kernels::strain::StrainModuli::new(1.0, 1.0).is_err());
    /// ```
    pub fn new(young: f64, poisson: f64) -> Result<Self> {
        if !(young.is_finite() && young >= 0.0) {
            return Err(ElasticError::Parameter {
                name: "young_modulus",
                value: young,
                valid: "finite and >= 0",
            });
        }
        if !(poisson > -1.0 && poisson < 1.0) {
            return Err(ElasticError::Parameter {
                name: "poisson_ratio",
                value: poisson,
                valid: "in (-1, 1)",
            });
        }
        Ok(Self {
            k: young / (2.0 * (1.0 + poisson)),
            c: poisson / (1.0 - poisson),
        })
    }
}

/// Strain energy of one facet, generic over the scalar (for exact Hessians).
pub fn energy<T: Real>(p: &[T; 9], r: &StrainReference, m: &StrainModuli) -> T {
    let e1 = sub(vertex(p, 1), vertex(p, 0));
    let e2 = sub(vertex(p, 2), vertex(p, 0));
    let (f11, f12, f22) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
    let [q11, q12, q22] = r.q;
    // M = F Q
    let m11 = f11 * q11 + f12 * q12;
    let m12 = f11 * q12 + f12 * q22;
    let m21 = f12 * q11 + f22 * q12;
    let m22 = f12 * q12 + f22 * q22;
    let a = m11 - 1.0;
    let d = m22 - 1.0;
    let tr_c = (a + d) * 0.5;
    let tr_c2 = (a * a + m12 * m21 * 2.0 + d * d) * 0.25;
    (tr_c2 + tr_c * tr_c * m.c) * (m.k * r.area0)
}

/// Strain energy of one facet and its gradient with respect to the three vertices (by hand:
/// `∂E/∂F = k A₀ [½(QFQ − Q) + c Tr C Q]`, chained through `F = [eᵢ·eⱼ]`).
pub fn energy_gradient(
    p: &[f64; 9],
    r: &StrainReference,
    m: &StrainModuli,
) -> (f64, [Vector3<f64>; 3]) {
    let p0 = Vector3::new(p[0], p[1], p[2]);
    let e1 = Vector3::new(p[3], p[4], p[5]) - p0;
    let e2 = Vector3::new(p[6], p[7], p[8]) - p0;
    let (f11, f12, f22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
    let [q11, q12, q22] = r.q;
    let m11 = f11 * q11 + f12 * q12;
    let m12 = f11 * q12 + f12 * q22;
    let m21 = f12 * q11 + f22 * q12;
    let m22 = f12 * q12 + f22 * q22;
    let a = m11 - 1.0;
    let d = m22 - 1.0;
    let tr_c = 0.5 * (a + d);
    let tr_c2 = 0.25 * (a * a + 2.0 * m12 * m21 + d * d);
    let ka = m.k * r.area0;
    let e = ka * (tr_c2 + m.c * tr_c * tr_c);
    // Q F Q (symmetric): (Q M)
    let qfq11 = q11 * m11 + q12 * m21;
    let qfq12 = q11 * m12 + q12 * m22;
    let qfq22 = q12 * m12 + q22 * m22;
    let t = m.c * tr_c;
    let s11 = ka * (0.5 * (qfq11 - q11) + t * q11);
    let s12 = ka * (0.5 * (qfq12 - q12) + t * q12);
    let s22 = ka * (0.5 * (qfq22 - q22) + t * q22);
    let g1 = 2.0 * (s11 * e1 + s12 * e2);
    let g2 = 2.0 * (s12 * e1 + s22 * e2);
    (e, [-(g1 + g2), g1, g2])
}

/// Strain energy as a function of the current Gram entries `(f11, f12, f22)` (a quadratic),
/// generic over the scalar.
pub fn energy_from_gram<T: Real>(g: [T; 3], r: &StrainReference, m: &StrainModuli) -> T {
    let [f11, f12, f22] = g;
    let [q11, q12, q22] = r.q;
    let m11 = f11 * q11 + f12 * q12;
    let m12 = f11 * q12 + f12 * q22;
    let m21 = f12 * q11 + f22 * q12;
    let m22 = f12 * q12 + f22 * q22;
    let a = m11 - 1.0;
    let d = m22 - 1.0;
    let tr_c = (a + d) * 0.5;
    let tr_c2 = (a * a + m12 * m21 * 2.0 + d * d) * 0.25;
    (tr_c2 + tr_c * tr_c * m.c) * (m.k * r.area0)
}

/// Hessian of the strain energy of one facet (9×9, vertex-major), through the Gram entries:
/// `Jᵀ E_φφ J + Σ E_φ ∇²φ` with `φ = (e1·e1, e1·e2, e2·e2)`, `e_i = p_i − p0`.
pub fn energy_hessian(
    p: &[f64; 9],
    r: &StrainReference,
    m: &StrainModuli,
) -> super::facet_hessians::M9 {
    use nalgebra::{Matrix3, SMatrix};
    let p0 = Vector3::new(p[0], p[1], p[2]);
    let e1 = Vector3::new(p[3], p[4], p[5]) - p0;
    let e2 = Vector3::new(p[6], p[7], p[8]) - p0;
    let phi = [e1.dot(&e1), e1.dot(&e2), e2.dot(&e2)];
    let (_, g, h) = super::hessian(|y| energy_from_gram(y, r, m), &phi);
    // J: ∂φ/∂(e1, e2), 3×6
    let mut j = SMatrix::<f64, 3, 6>::zeros();
    j.fixed_view_mut::<1, 3>(0, 0)
        .copy_from(&(2.0 * e1).transpose());
    j.fixed_view_mut::<1, 3>(1, 0).copy_from(&e2.transpose());
    j.fixed_view_mut::<1, 3>(1, 3).copy_from(&e1.transpose());
    j.fixed_view_mut::<1, 3>(2, 3)
        .copy_from(&(2.0 * e2).transpose());
    let hphi = nalgebra::Matrix3::from_fn(|a, b| h[a][b]);
    let mut he = j.transpose() * hphi * j;
    let i = Matrix3::<f64>::identity();
    let blocks = [
        (0, 0, 2.0 * g[0]),
        (0, 3, g[1]),
        (3, 0, g[1]),
        (3, 3, 2.0 * g[2]),
    ];
    for (r0, c0, w) in blocks {
        let mut v = he.fixed_view_mut::<3, 3>(r0, c0);
        v += i * w;
    }
    // (e1, e2) = T p with T = [[−I, I, 0], [−I, 0, I]]
    let mut t = SMatrix::<f64, 6, 9>::zeros();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-i));
    t.fixed_view_mut::<3, 3>(0, 3).copy_from(&i);
    t.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-i));
    t.fixed_view_mut::<3, 3>(3, 6).copy_from(&i);
    t.transpose() * he * t
}
