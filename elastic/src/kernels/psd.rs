//! Projection of a small symmetric matrix onto the cone of positive semidefinite matrices.
//!
//! The nearest positive semidefinite matrix in the Frobenius norm keeps the eigenvectors and
//! clamps the negative eigenvalues to zero: P(A) = Q max(Λ, 0) Qᵀ. Applied element by element it
//! gives a positive semidefinite approximation of an assembled Hessian (projected Newton; Teran,
//! Sifakis, Irving & Fedkiw 2005), and it commutes with rotations and reflections of the
//! coordinates (P(R A Rᵀ) = R P(A) Rᵀ), so symmetric elements stay symmetric.

use nalgebra::{SMatrix, SymmetricEigen};

macro_rules! projection {
    ($name:ident, $n:literal) => {
        #[doc = concat!("P(A) for a symmetric ", stringify!($n), " × ", stringify!($n), " matrix A (A itself if it is positive semidefinite).")]
        pub fn $name(a: &SMatrix<f64, $n, $n>) -> SMatrix<f64, $n, $n> {
            let eigen = SymmetricEigen::new(*a);
            if eigen.eigenvalues.iter().all(|&l| l >= 0.0) {
                return *a;
            }
            let clamped = eigen.eigenvalues.map(|l| l.max(0.0));
            let q = eigen.eigenvectors;
            q * SMatrix::<f64, $n, $n>::from_diagonal(&clamped) * q.transpose()
        }
    };
}

projection!(psd_projection_7, 7);
projection!(psd_projection_9, 9);

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn test_matrix() -> SMatrix<f64, 9, 9> {
        // symmetric, indefinite
        SMatrix::<f64, 9, 9>::from_fn(|i, j| {
            let (i, j) = (i as f64, j as f64);
            (1.3 * i + 0.7 * j).sin()
                + (0.7 * i + 1.3 * j).sin()
                + if i == j { 0.5 - i / 4.0 } else { 0.0 }
        })
    }

    #[test]
    fn projection_is_positive_semidefinite_and_keeps_the_positive_part() {
        let a = test_matrix();
        let ev = SymmetricEigen::new(a).eigenvalues;
        assert!(ev.min() < -0.1, "the test matrix must be indefinite");
        let p = psd_projection_9(&a);
        let pev = SymmetricEigen::new(p).eigenvalues;
        assert!(pev.min() > -1e-12 * ev.amax());
        // the positive eigenvalues are kept: traces of the positive parts agree
        let positive: f64 = ev.iter().filter(|l| **l > 0.0).sum();
        assert_relative_eq!(p.trace(), positive, max_relative = 1e-12);
        // P(A) − A is the negative part: positive semidefinite
        let diff = SymmetricEigen::new(p - a).eigenvalues;
        assert!(diff.min() > -1e-12 * ev.amax());
        // symmetric
        assert_relative_eq!(p, p.transpose(), epsilon = 1e-14);
    }

    #[test]
    fn positive_semidefinite_matrices_are_unchanged() {
        let a = test_matrix();
        let spd = a * a.transpose();
        assert_relative_eq!(
            psd_projection_9(&spd),
            spd,
            max_relative = 1e-10,
            epsilon = 1e-12
        );
        let small = spd.fixed_view::<7, 7>(0, 0).into_owned();
        assert_relative_eq!(
            psd_projection_7(&small),
            small,
            max_relative = 1e-10,
            epsilon = 1e-12
        );
    }

    #[test]
    fn projection_commutes_with_rotations() {
        let a = test_matrix();
        let r3 = nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0).into_inner();
        let mut r = SMatrix::<f64, 9, 9>::zeros();
        for b in 0..3 {
            r.fixed_view_mut::<3, 3>(3 * b, 3 * b).copy_from(&r3);
        }
        let lhs = psd_projection_9(&(r * a * r.transpose()));
        let rhs = r * psd_projection_9(&a) * r.transpose();
        assert_relative_eq!(lhs, rhs, epsilon = 1e-12);
    }
}
