//! The planar straight-line graph of a wedge (points, their flags, constraint edges) and the
//! pieces both wedges are built from: mirror-line samples, rim samples, the snap back onto the
//! mirror line θ = π/6.

use crate::planar::{b_point, sample_by_size, PlanarMesh, DIR_B, ON_A, ON_B, ORIGIN, OUTLINE, RIM};

/// Minimum-angle target of the Delaunay refinement (degrees).
pub(super) const ANGLE_LIMIT_DEG: f64 = 28.0;

/// Points with their flags and the constraint edges between them, in insertion order.
pub(super) struct Pslg {
    pub pts: Vec<[f64; 2]>,
    pub fl: Vec<u8>,
    pub cons: Vec<[usize; 2]>,
}

impl Pslg {
    pub fn new() -> Self {
        Pslg {
            pts: Vec::new(),
            fl: Vec::new(),
            cons: Vec::new(),
        }
    }

    /// Adds a point; returns its index.
    pub fn push(&mut self, p: [f64; 2], flag: u8) -> usize {
        self.pts.push(p);
        self.fl.push(flag);
        self.pts.len() - 1
    }

    /// Constrains the consecutive edges of the chain of point indices `chain`.
    pub fn chain(&mut self, chain: &[usize]) {
        self.cons.extend(chain.windows(2).map(|w| [w[0], w[1]]));
    }
}

/// Samples the mirror line along `dir` between distances `from` and `to` (both ends excluded)
/// at the size field `size`, appending the points (flag `flag`; on θ = π/6 placed by
/// [`b_point`] with length `len_b`) to `g` and their indices to `chain`.
#[allow(clippy::too_many_arguments)]
pub(super) fn push_mirror_line(
    g: &mut Pslg,
    chain: &mut Vec<usize>,
    dir: [f64; 2],
    from: f64,
    to: f64,
    flag: u8,
    len_b: f64,
    size: &dyn Fn([f64; 2]) -> f64,
) {
    let us = sample_by_size(&|_| to - from, &|u| {
        let s = from + u * (to - from);
        size([s * dir[0], s * dir[1]])
    });
    for &u in &us[1..us.len() - 1] {
        let s = from + u * (to - from);
        let p = if flag == ON_B {
            b_point(s, len_b)
        } else {
            [s * dir[0], s * dir[1]]
        };
        chain.push(g.push(p, flag));
    }
}

/// Appends the rim samples at angles `rim_theta` on the circle of `radius` (the first exactly on
/// θ = 0, the last exactly on θ = π/6); returns the index of the first.
pub(super) fn push_rim(g: &mut Pslg, radius: f64, rim_theta: &[f64]) -> usize {
    let rim_start = g.pts.len();
    for (k, &t) in rim_theta.iter().enumerate() {
        let mut p = [radius * t.cos(), radius * t.sin()];
        let mut f = RIM;
        if k == 0 {
            f |= ON_A;
            p[1] = 0.0;
        }
        if k + 1 == rim_theta.len() {
            f |= ON_B;
            p = [radius * DIR_B[0], radius * DIR_B[1]];
        }
        g.push(p, f);
    }
    rim_start
}

/// Snaps the (bulged) θ = π/6 mirror-line vertices back onto the exact line; the outline end
/// point returns to its exact place on eq M1.
pub(super) fn snap_b(mut m: PlanarMesh, outline_end: Option<[f64; 2]>) -> PlanarMesh {
    for (p, &f) in m.points.iter_mut().zip(&m.flags) {
        if f & ON_B != 0 && f != ORIGIN {
            match outline_end {
                Some(q) if f & OUTLINE != 0 => *p = q,
                _ => {
                    let s = p[0] * DIR_B[0] + p[1] * DIR_B[1];
                    *p = [s * DIR_B[0], s * DIR_B[1]];
                }
            }
        }
    }
    m
}
