//! Per-element kernels: pure functions of a few vertex positions.
//!
//! Every kernel is written once, generic over the scalar type [`Real`], so that the same code
//! gives values (`f64`), exact gradients and exact Hessians (forward-mode dual numbers from
//! `num-dual`, see [`hessian`] and [`jacobian`]). The hot-path gradients used by the terms are
//! written by hand in the kernel modules and tested against the dual-number versions.

pub mod edge;
pub mod facet;
pub mod psd;
pub mod star;
pub mod strain;

use nalgebra::SVector;
use num_dual::{Dual2Vec, DualNum, DualVec};

/// Scalar type the kernels are generic over: `f64` or a `num-dual` dual number over `f64`.
pub trait Real: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Real for T {}

/// A 3-vector of generic scalars.
pub type V3<T> = [T; 3];

/// `a - b`.
#[inline]
pub fn sub<T: Real>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
#[inline]
pub fn add<T: Real>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `s a`.
#[inline]
pub fn scale<T: Real>(a: V3<T>, s: T) -> V3<T> {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a · b`.
#[inline]
pub fn dot<T: Real>(a: V3<T>, b: V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
#[inline]
pub fn cross<T: Real>(a: V3<T>, b: V3<T>) -> V3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Vertex `k` (0-based) of a flat 3-vertex coordinate array.
#[inline]
pub fn vertex<T: Real>(p: &[T; 9], k: usize) -> V3<T> {
    [p[3 * k], p[3 * k + 1], p[3 * k + 2]]
}

/// Value, gradient and dense Hessian (row-major `h[i][j]`) of a scalar function of `N` variables,
/// by second-order forward-mode dual numbers. Exact to rounding.
///
/// ```
/// let (v, g, h) = elastic::kernels::hessian(|x: [_; 2]| x[0] * x[0] * x[1], &[2.0, 3.0]);
/// assert_eq!((v, g, h), (12.0, [12.0, 4.0], [[6.0, 4.0], [4.0, 0.0]]));
/// ```
pub fn hessian<const N: usize, F>(f: F, x: &[f64; N]) -> (f64, [f64; N], [[f64; N]; N])
where
    F: Fn([Dual2Vec<f64, nalgebra::Const<N>>; N]) -> Dual2Vec<f64, nalgebra::Const<N>>,
{
    let xv = SVector::<f64, N>::from_column_slice(x);
    let (v, g, h) = num_dual::hessian(
        |y: SVector<Dual2Vec<f64, nalgebra::Const<N>>, N>| f(y.into()),
        &xv,
    );
    let mut ga = [0.0; N];
    let mut ha = [[0.0; N]; N];
    for i in 0..N {
        ga[i] = g[i];
        for j in 0..N {
            ha[i][j] = h[(i, j)];
        }
    }
    (v, ga, ha)
}

/// Values and Jacobian (row-major `j[m][i] = ∂f_m/∂x_i`) of a vector function of `N` variables,
/// by first-order forward-mode dual numbers.
///
/// ```
/// let (v, j) = elastic::kernels::jacobian(|x: [_; 2]| [x[0] * x[1], x[0] + x[1]], &[2.0, 3.0]);
/// assert_eq!((v, j), ([6.0, 5.0], [[3.0, 2.0], [1.0, 1.0]]));
/// ```
pub fn jacobian<const N: usize, const M: usize, F>(f: F, x: &[f64; N]) -> ([f64; M], [[f64; N]; M])
where
    F: Fn([DualVec<f64, nalgebra::Const<N>>; N]) -> [DualVec<f64, nalgebra::Const<N>>; M],
{
    let mut y: [DualVec<f64, nalgebra::Const<N>>; N] =
        std::array::from_fn(|i| DualVec::from_re(x[i]));
    for (i, yi) in y.iter_mut().enumerate() {
        let mut e = SVector::<f64, N>::zeros();
        e[i] = 1.0;
        yi.eps = num_dual::Derivative::some(e);
    }
    let out = f(y);
    let mut v = [0.0; M];
    let mut jac = [[0.0; N]; M];
    for m in 0..M {
        v[m] = out[m].re;
        if let Some(d) = &out[m].eps.0 {
            for i in 0..N {
                jac[m][i] = d[i];
            }
        }
    }
    (v, jac)
}

/// Hand-derived second derivatives of the facet functions, built from the bilinear area vector
/// `u = (p1 − p0) × (p2 − p0)`; tested against the dual-number versions.
pub mod facet_hessians {
    use nalgebra::{Matrix3, SMatrix, Vector3};

    /// 9×9 matrix type for facet Hessians (vertex-major: dof `3a + k`).
    pub type M9 = SMatrix<f64, 9, 9>;
    /// 3×9 Jacobian of a facet 3-vector function.
    pub type J39 = SMatrix<f64, 3, 9>;

    /// `[a]×`, the matrix with `[a]× b = a × b`.
    #[inline]
    pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
    }

    /// Geometry of one facet: vertices, edge vectors `d1 = p1 − p0`, `d2 = p2 − p0`, `u = d1 × d2`.
    #[derive(Debug, Clone, Copy)]
    pub struct FacetFrame {
        /// The three vertices.
        pub p: [Vector3<f64>; 3],
        /// `p1 − p0`.
        pub d1: Vector3<f64>,
        /// `p2 − p0`.
        pub d2: Vector3<f64>,
        /// `d1 × d2` (twice the area vector).
        pub u: Vector3<f64>,
        /// `|u|`.
        pub r: f64,
        /// `u / |u|`.
        pub n: Vector3<f64>,
    }

    impl FacetFrame {
        /// From flat coordinates.
        pub fn new(x: &[f64; 9]) -> Self {
            let p = [
                Vector3::new(x[0], x[1], x[2]),
                Vector3::new(x[3], x[4], x[5]),
                Vector3::new(x[6], x[7], x[8]),
            ];
            let d1 = p[1] - p[0];
            let d2 = p[2] - p[0];
            let u = d1.cross(&d2);
            let r = u.norm();
            Self {
                p,
                d1,
                d2,
                u,
                r,
                n: u / r,
            }
        }
        /// Jacobian `∂u/∂p` (3×9): `[[d2]× − [d1]×, −[d2]×, [d1]×]`.
        pub fn ju(&self) -> J39 {
            let a = skew(&self.d1);
            let b = skew(&self.d2);
            let mut j = J39::zeros();
            j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(b - a));
            j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-b));
            j.fixed_view_mut::<3, 3>(0, 6).copy_from(&a);
            j
        }
        /// Edge opposite the vertex in position `role`: `p2 − p1`, `p0 − p2`, `p1 − p0`.
        pub fn edge(&self, role: usize) -> Vector3<f64> {
            let [p0, p1, p2] = self.p;
            match role {
                0 => p2 - p1,
                1 => p0 - p2,
                _ => p1 - p0,
            }
        }
    }

    /// Hessian of `z · u(p)` for a constant `z` (u is bilinear, so this is constant in `p`).
    pub fn bilinear_u(z: &Vector3<f64>) -> M9 {
        // ∂²(z·(d1×d2))/∂d1_i∂d2_j = ε_ijk z_k = ([z]×)ᵀ_ij
        let m = skew(z).transpose();
        let c1 = [-1.0, 1.0, 0.0];
        let c2 = [-1.0, 0.0, 1.0];
        let mut h = M9::zeros();
        for a in 0..3 {
            for b in 0..3 {
                let blk = m * (c1[a] * c2[b]) + m.transpose() * (c2[a] * c1[b]);
                if blk != Matrix3::zeros() {
                    h.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(&blk);
                }
            }
        }
        h
    }

    /// Hessian of the facet area `|u|/2`: `Juᵀ P Ju/(2|u|) + ∇²(n/2 · u)` with `P = I − n nᵀ`.
    pub fn area(x: &[f64; 9]) -> M9 {
        let f = FacetFrame::new(x);
        let ju = f.ju();
        let p = Matrix3::identity() - f.n * f.n.transpose();
        ju.transpose() * (p / (2.0 * f.r)) * ju + bilinear_u(&(0.5 * f.n))
    }

    /// Hessian of the volume contribution `p0 · (p1 × p2)/6` (constant bilinear blocks).
    pub fn volume(x: &[f64; 9]) -> M9 {
        let p = [
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
            Vector3::new(x[6], x[7], x[8]),
        ];
        let mut h = M9::zeros();
        for a in 0..3 {
            let b = (a + 1) % 3;
            let c = (a + 2) % 3;
            // ∂²/∂p_a,i ∂p_b,j of p_a·(p_b × p_c) = ε_ijk p_c,k
            let m = skew(&p[c]).transpose() / 6.0;
            h.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(&m);
            h.fixed_view_mut::<3, 3>(3 * b, 3 * a)
                .copy_from(&m.transpose());
        }
        h
    }

    /// Jacobians of the star contributions `F^{(role)} = ½ n × e_role`, `N = u/6`, `A = |u|/2` of
    /// one facet (rows 0–2, 3–5, 6 of a 7×9 matrix).
    pub fn star_terms_jacobian(x: &[f64; 9], role: usize) -> SMatrix<f64, 7, 9> {
        let f = FacetFrame::new(x);
        let ju = f.ju();
        let e = f.edge(role);
        // ∂F/∂u = −½([e]× + (n × e) nᵀ)/r, ∂F/∂e = ½ [n]×
        let dfdu = -(skew(&e) + f.n.cross(&e) * f.n.transpose()) * (0.5 / f.r);
        let dfde = skew(&f.n) * 0.5;
        let mut je = J39::zeros();
        let (plus, minus) = match role {
            0 => (2, 1),
            1 => (0, 2),
            _ => (1, 0),
        };
        je.fixed_view_mut::<3, 3>(0, 3 * plus)
            .copy_from(&Matrix3::identity());
        je.fixed_view_mut::<3, 3>(0, 3 * minus)
            .copy_from(&(-Matrix3::identity()));
        let jf = dfdu * ju + dfde * je;
        let mut j = SMatrix::<f64, 7, 9>::zeros();
        j.fixed_view_mut::<3, 9>(0, 0).copy_from(&jf);
        j.fixed_view_mut::<3, 9>(3, 0).copy_from(&(ju / 6.0));
        j.fixed_view_mut::<1, 9>(6, 0)
            .copy_from(&((f.n.transpose() * ju) * 0.5));
        j
    }

    /// Hessian of the facet adjoint `φ = ½ u·w/|u| + μ·u/6 + α|u|/2` with `w = Σ_r e_r × λ_r`
    /// (see [`facet_adjoint`](crate::kernels::star::facet_adjoint)):
    /// `Juᵀ Φ_uu Ju + Juᵀ Φ_uw Jw + Jwᵀ Φ_uw Ju + ∇²(Φ_u · u)`.
    pub fn star_adjoint(
        x: &[f64; 9],
        lambda: &[Vector3<f64>; 3],
        mu: &Vector3<f64>,
        alpha: f64,
    ) -> M9 {
        let f = FacetFrame::new(x);
        let ju = f.ju();
        let (n, r) = (f.n, f.r);
        let e = [f.edge(0), f.edge(1), f.edge(2)];
        let w = e[0].cross(&lambda[0]) + e[1].cross(&lambda[1]) + e[2].cross(&lambda[2]);
        let p = Matrix3::identity() - n * n.transpose();
        let nw = n.dot(&w);
        let pw = w - n * nw;
        let phi_u = pw * (0.5 / r) + n * (0.5 * alpha) + mu / 6.0;
        let phi_uu = -(p * nw + n * pw.transpose() + pw * n.transpose()) * (0.5 / (r * r))
            + p * (0.5 * alpha / r);
        let phi_uw = p * (0.5 / r);
        // ∂w/∂p0 = −[λ1]× + [λ2]×, ∂w/∂p1 = [λ0]× − [λ2]×, ∂w/∂p2 = −[λ0]× + [λ1]×
        let (l0, l1, l2) = (skew(&lambda[0]), skew(&lambda[1]), skew(&lambda[2]));
        let mut jw = J39::zeros();
        jw.fixed_view_mut::<3, 3>(0, 0).copy_from(&(l2 - l1));
        jw.fixed_view_mut::<3, 3>(0, 3).copy_from(&(l0 - l2));
        jw.fixed_view_mut::<3, 3>(0, 6).copy_from(&(l1 - l0));
        let cross = ju.transpose() * phi_uw * jw;
        ju.transpose() * phi_uu * ju + cross + cross.transpose() + bilinear_u(&phi_u)
    }
}
