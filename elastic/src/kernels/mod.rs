//! Per-element kernels: pure functions of a few vertex positions.
//!
//! Every kernel is written once, generic over the scalar type [`Real`], so that the same code
//! gives values (`f64`), exact gradients and exact Hessians (forward-mode dual numbers from
//! `num-dual`, see [`hessian`] and [`jacobian`]). The hot-path gradients used by the terms are
//! written by hand in the kernel modules and tested against the dual-number versions.

pub mod edge;
pub mod facet;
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
