//! Gauge fixing of the rigid-body zero modes.
//!
//! Translations and rotations of the whole vesicle leave the energy and every
//! constraint unchanged, so the Hessian has exact zero modes (three translations,
//! three rotations in 3D; two and one in 2D). We remove them by holding a few
//! coordinates fixed: the rigid orbit through x crosses the slice of fixed
//! coordinates transversally when the rigid modes restricted to those coordinates
//! form a nonsingular matrix, so the restricted problem has the same minima (up to a
//! rigid motion) and no zero modes. The coordinates are chosen by greedy
//! (column-pivoted Gram–Schmidt) selection, which keeps that matrix well conditioned.
//! This keeps the Hessian sparse, unlike dense border rows for the modes.

use crate::error::MinimizeError;

/// The rigid-body modes at `positions` (`dim` = 2 or 3 coordinates per point):
/// translations, then rotations about the centroid; each a vector of `positions.len()`.
pub fn rigid_body_modes(positions: &[f64], dim: usize) -> Result<Vec<Vec<f64>>, MinimizeError> {
    if dim != 2 && dim != 3 {
        return Err(MinimizeError::InvalidInput {
            field: "dim",
            value: dim.to_string(),
            expected: "2 or 3",
        });
    }
    if positions.is_empty() || !positions.len().is_multiple_of(dim) {
        return Err(MinimizeError::InvalidInput {
            field: "positions length",
            value: positions.len().to_string(),
            expected: "a positive multiple of dim",
        });
    }
    let np = positions.len() / dim;
    let mut centroid = [0.0; 3];
    for p in positions.chunks(dim) {
        for k in 0..dim {
            centroid[k] += p[k] / np as f64;
        }
    }
    let mut modes = Vec::new();
    for k in 0..dim {
        let mut t = vec![0.0; positions.len()];
        for i in 0..np {
            t[i * dim + k] = 1.0;
        }
        modes.push(t);
    }
    let rel = |i: usize, k: usize| positions[i * dim + k] - centroid[k];
    if dim == 2 {
        let mut r = vec![0.0; positions.len()];
        for i in 0..np {
            r[i * 2] = -rel(i, 1);
            r[i * 2 + 1] = rel(i, 0);
        }
        modes.push(r);
    } else {
        // ω × (p − c) for ω = e_x, e_y, e_z.
        for axis in 0..3 {
            let mut r = vec![0.0; positions.len()];
            for i in 0..np {
                let (x, y, z) = (rel(i, 0), rel(i, 1), rel(i, 2));
                let v = match axis {
                    0 => [0.0, -z, y],
                    1 => [z, 0.0, -x],
                    _ => [-y, x, 0.0],
                };
                r[i * 3..i * 3 + 3].copy_from_slice(&v);
            }
            modes.push(r);
        }
    }
    Ok(modes)
}

/// Coordinates to fix so that no rigid motion is left (6 in 3D, 3 in 2D).
///
/// ```
/// // A unit square in the plane: fixing 3 coordinates removes 2 translations + 1 rotation.
/// let square = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
/// let fixed = minimize::rigid_body_gauge(&square, 2).unwrap();
/// assert_eq!(fixed.len(), 3);
/// ```
pub fn rigid_body_gauge(positions: &[f64], dim: usize) -> Result<Vec<usize>, MinimizeError> {
    let modes = rigid_body_modes(positions, dim)?;
    let k = modes.len();
    // Rows of the n × k mode matrix; pick k rows greedily by residual norm.
    let n = positions.len();
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut chosen = Vec::new();
    for _ in 0..k {
        let mut best = (0.0, usize::MAX);
        for i in 0..n {
            if chosen.contains(&i) {
                continue;
            }
            let mut r: Vec<f64> = modes.iter().map(|m| m[i]).collect();
            for b in &basis {
                let c: f64 = r.iter().zip(b).map(|(x, y)| x * y).sum();
                r.iter_mut().zip(b).for_each(|(x, y)| *x -= c * y);
            }
            let norm: f64 = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > best.0 {
                best = (norm, i);
            }
        }
        if best.1 == usize::MAX || best.0 < 1e-12 {
            return Err(MinimizeError::InvalidInput {
                field: "positions",
                value: format!("{} points", n / dim),
                expected: "points not all on a line (rigid modes must be independent)",
            });
        }
        let i = best.1;
        let mut r: Vec<f64> = modes.iter().map(|m| m[i]).collect();
        for b in &basis {
            let c: f64 = r.iter().zip(b).map(|(x, y)| x * y).sum();
            r.iter_mut().zip(b).for_each(|(x, y)| *x -= c * y);
        }
        let norm: f64 = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        basis.push(r.into_iter().map(|v| v / norm).collect());
        chosen.push(i);
    }
    chosen.sort_unstable();
    Ok(chosen)
}

/// Six linear gauge constraints for use with step frames: the centroid
/// Σ\_v x\_v and the linearised orientation Σ\_v r\_v × x\_v (r\_v the positions at which
/// they are built, about their centroid), each held at its value at `positions`.
/// Returns (function, target, scale) triples; the scale Σ|a\_i| · max|x| is the size of
/// the linear form (the targets may be near zero).
pub fn rigid_body_constraints(
    positions: &[f64],
) -> Result<Vec<(crate::LinearFunction, f64, f64)>, MinimizeError> {
    rigid_body_constraints_on(positions, &vec![true; positions.len() / 3])
}

/// [`rigid_body_constraints`] built on the vertices with `mask[v]` only: the centroid
/// and linearised orientation of that subset are held (zero coefficients elsewhere).
///
/// With normal-only fluid steps, holding the *solid* of a composite vesicle fixes the
/// global rigid motion and also the three motions of the solid relative to the fluid
/// mesh (sliding and spinning the patch over the surface). Those are relabellings of
/// the fluid in the continuum; in the discrete problem they only shear the first fluid
/// rows, and they are what makes the full-space spectrum of a mirror-symmetric minimum
/// dip below zero (measured: α = 1.4, φs = 0.02, v̄ = 0.985, 8016 facets, λ = −0.015
/// with 99 % of the eigenvector's in-plane solid motion a rigid slide/spin).
///
/// ```
/// let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 5.0, 5.0, 5.0];
/// let mask = [true, true, true, true, false];
/// let c = minimize::rigid_body_constraints_on(&x, &mask).unwrap();
/// assert_eq!(c.len(), 6);
/// assert!(c.iter().all(|(f, _, _)| f.0[12..].iter().all(|a| *a == 0.0)));
/// ```
pub fn rigid_body_constraints_on(
    positions: &[f64],
    mask: &[bool],
) -> Result<Vec<(crate::LinearFunction, f64, f64)>, MinimizeError> {
    if mask.len() * 3 != positions.len() {
        return Err(MinimizeError::InvalidInput {
            field: "mask length",
            value: mask.len().to_string(),
            expected: "one entry per vertex",
        });
    }
    let picked: Vec<usize> = (0..mask.len()).filter(|&v| mask[v]).collect();
    let sub: Vec<f64> = picked
        .iter()
        .flat_map(|&v| positions[3 * v..3 * v + 3].iter().copied())
        .collect();
    let modes = rigid_body_modes(&sub, 3)?;
    let xmax = sub
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    Ok(modes
        .into_iter()
        .map(|m| {
            let mut full = vec![0.0; positions.len()];
            for (k, &v) in picked.iter().enumerate() {
                full[3 * v..3 * v + 3].copy_from_slice(&m[3 * k..3 * k + 3]);
            }
            let t: f64 = full.iter().zip(positions).map(|(a, b)| a * b).sum();
            let scale = full.iter().map(|a| a.abs()).sum::<f64>() * xmax;
            (crate::LinearFunction(full), t, scale.max(f64::MIN_POSITIVE))
        })
        .collect())
}
