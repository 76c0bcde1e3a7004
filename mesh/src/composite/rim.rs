//! The rim-resolved band (opt-in, [`CompositeSpec::with_rim_layer`]): rows of vertices parallel
//! to the outline on its fluid side, finer across the rim than along it.
//!
//! Under a lateral tension τ the fluid membrane relaxes to its shape over the tension length
//! ℓ_τ = √(B/τ) = R/√(τR²/B), and the solid expels its Gaussian curvature into a layer of width
//! √(tR); the narrower of the two carries the energy at the rim. The solution varies across the
//! rim on that scale and along it only on the outline's own scale, so the band is a structured
//! strip: row j lies at the distance d_j from the outline (measured along the miter normal of
//! each outline vertex, so row edges are parallel to the outline edges), sharing the outline's
//! samples. Inside the layer the rows are `ROWS_IN_LAYER × refinement` equal steps of ℓ; beyond
//! it the steps grow by `1 + γ` per row until they reach half the outline edge h0, where the
//! isotropic Delaunay mesh takes over.
//!
//! The solid side keeps the Delaunay band at the outline spacing: with rows of ℓ/5 on the solid
//! side too, the composite protocol's Young-modulus ramp stalls (stages of 200 iterations that
//! do not converge, measured at ℓ = 0.01 R, t/R = 1e-4), while the same rows on the fluid side
//! alone relax (docs/measurements/rim-resolved-meshes.md).
//!
//! Quality rule of the band: every cell is a strictly convex quadrilateral split along the
//! diagonal with the smaller largest angle, and no band triangle has an angle above
//! [`MAX_BAND_ANGLE_DEG`]. Anisotropic linear elements converge when their largest angle stays
//! bounded away from 180° (the maximum-angle condition); the minimum-angle rule of the Delaunay
//! mesh does not apply in the band, where the aspect ratio is h0/δ by design.

use super::CompositeSpec;
use crate::error::{MeshError, Result};
use crate::planar::{b_point, DIR_B, LAYER, ON_A, ON_B, OUTLINE};

/// Rows across the layer width ℓ at refinement 1: the across spacing in the layer is ℓ/5, so
/// at least four edges lie across the layer.
pub(super) const ROWS_IN_LAYER: f64 = 5.0;

/// The cap on the outline edge of a rim-resolved spec: [`CompositeSpec::rim_max_aspect`]
/// times the first row's spacing ℓ/(5 s); infinite without a rim layer. At ℓ = 0.01 R
/// (t/R = 1e-4) the composite protocol relaxes the band of aspect ratio 6, stalls in its
/// Young-modulus ramp at 12 and folds facets in its v̄ ramp at 18
/// (docs/measurements/rim-resolved-meshes.md), which sets the default 6.
pub(super) fn outline_edge_cap(spec: &CompositeSpec) -> f64 {
    spec.rim_layer_width.map_or(f64::INFINITY, |l| {
        spec.rim_max_aspect * l / (ROWS_IN_LAYER * spec.refinement)
    })
}

/// Largest angle allowed in a band triangle (degrees).
pub const MAX_BAND_ANGLE_DEG: f64 = 120.0;

/// Largest ratio of a row edge to its outline edge (or of an outline edge to its row edge).
const MAX_EDGE_RATIO: f64 = 1.25;

/// Most rows on one side of the outline.
const MAX_ROWS: usize = 400;

impl CompositeSpec {
    /// Resolves the rim for a dimensionless thickness `t/R` and a reduced tension `τR²/B`:
    /// the layer width ℓ = min(√(t/R), 1/√(τR²/B)) in units of R (the solid's bending layer
    /// √(tR) and the fluid's tension length √(B/τ)), laid out as the rows of
    /// [`rim_layer_width`](Self::rim_layer_width).
    ///
    /// ```
    /// let spec = mesh::CompositeSpec::new(1.0, 0.08, 2000).with_rim_layer(1e-4, 1e6).unwrap();
    /// assert!((spec.rim_layer_width.unwrap() - 1e-3).abs() < 1e-15);
    /// let m = mesh::composite_vesicle(&spec).unwrap();
    /// assert!((m.solid_fraction() - 0.08).abs() < 1e-12);
    /// assert!(mesh::CompositeSpec::new(1.0, 0.08, 2000).with_rim_layer(1e-4, -1.0).is_err());
    /// ```
    pub fn with_rim_layer(mut self, t_over_r: f64, reduced_tension: f64) -> Result<Self> {
        if !(t_over_r.is_finite() && t_over_r > 0.0) {
            return Err(MeshError::OutOfRange {
                field: "t_over_r",
                value: t_over_r,
                range: "(0, inf)",
            });
        }
        if !(reduced_tension.is_finite() && reduced_tension > 0.0) {
            return Err(MeshError::OutOfRange {
                field: "reduced_tension",
                value: reduced_tension,
                range: "(0, inf)",
            });
        }
        self.rim_layer_width = Some(t_over_r.sqrt().min(1.0 / reduced_tension.sqrt()));
        self.validate()?;
        Ok(self)
    }
}

/// Checks the layer width against its valid range (1e-4 R, τR²/B = 10⁸, to 0.2 R).
pub(super) fn validate_layer(layer: Option<f64>) -> Result<()> {
    match layer {
        Some(l) if !(1e-4..=0.2).contains(&l) => Err(MeshError::OutOfRange {
            field: "rim_layer_width",
            value: l,
            range: "[1e-4, 0.2]",
        }),
        _ => Ok(()),
    }
}

/// Distances d_1 < d_2 < … of the rows from the outline: equal steps δ₀ = min(ℓ/(5 s), h0/2)
/// through the layer ℓ, then steps growing by `1 + γ` until a step would exceed h0/2.
pub(super) fn row_offsets(layer: f64, refinement: f64, gamma: f64, h0: f64) -> Result<Vec<f64>> {
    let delta0 = (layer / (ROWS_IN_LAYER * refinement)).min(0.5 * h0);
    let mut rows = Vec::new();
    let mut d = 0.0;
    let mut delta = delta0;
    loop {
        if d >= layer * (1.0 - 1e-9) {
            delta *= 1.0 + gamma;
            if delta > 0.5 * h0 {
                break;
            }
        }
        d += delta;
        rows.push(d);
        if rows.len() > MAX_ROWS {
            return Err(MeshError::OutOfRange {
                field: "rim_layer_width",
                value: layer,
                range: "at most 400 rows of ℓ/5 per side: ℓ ≤ 80 h0 (raise outline_edge)",
            });
        }
    }
    Ok(rows)
}

/// The band's points and triangles in the top plane.
pub(super) struct Band {
    /// Points: the outline (index k), then the rows of each side.
    pub points: Vec<[f64; 2]>,
    /// Their flags (outline, band row, mirror lines).
    pub flags: Vec<u8>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Indices of the deepest solid row and of the outermost fluid row, from θ = 0 to π/6.
    pub solid_edge: Vec<usize>,
    /// See [`Band::solid_edge`].
    pub fluid_edge: Vec<usize>,
}

/// Miter normals of the outline polyline `line` (pointing into the fluid, with the length
/// 1/cos(φ/2) at a vertex where the polyline turns by φ, so that offset rows are parallel to
/// the outline's edges); radial at the two ends, which lie on the mirror lines.
fn miter_normals(line: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let n = line.len();
    let edge_normal = |k: usize| {
        let (p, q) = (line[k], line[k + 1]);
        let (tx, ty) = (q[0] - p[0], q[1] - p[1]);
        let l = tx.hypot(ty);
        [ty / l, -tx / l]
    };
    (0..n)
        .map(|k| {
            if k == 0 {
                [1.0, 0.0]
            } else if k + 1 == n {
                DIR_B
            } else {
                let (a, b) = (edge_normal(k - 1), edge_normal(k));
                let m = [a[0] + b[0], a[1] + b[1]];
                let dot = m[0] * a[0] + m[1] * a[1];
                [m[0] / dot, m[1] / dot]
            }
        })
        .collect()
}

/// The row at signed distance `d` (positive into the fluid) from the outline `line`.
fn offset_row(line: &[[f64; 2]], normals: &[[f64; 2]], d: f64, rho: f64) -> Vec<[f64; 2]> {
    let n = line.len();
    (0..n)
        .map(|k| {
            if k + 1 == n {
                let r = line[k][0].hypot(line[k][1]);
                b_point(r + d, rho)
            } else {
                [
                    line[k][0] + d * normals[k][0],
                    line[k][1] + d * normals[k][1],
                ]
            }
        })
        .collect()
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Largest angle of the triangle `(a, b, c)` in degrees.
pub(super) fn largest_angle_deg(p: [[f64; 2]; 3]) -> f64 {
    (0..3)
        .map(|i| {
            let (o, a, b) = (p[i], p[(i + 1) % 3], p[(i + 2) % 3]);
            let u = [a[0] - o[0], a[1] - o[1]];
            let v = [b[0] - o[0], b[1] - o[1]];
            (u[0] * v[1] - u[1] * v[0])
                .abs()
                .atan2(u[0] * v[0] + u[1] * v[1])
                .to_degrees()
        })
        .fold(0.0, f64::max)
}

/// The two counter-clockwise triangles of the cell with corners `q` (counter-clockwise), split
/// along the diagonal with the smaller largest angle; `None` unless the cell is strictly convex
/// and both triangles keep every angle below [`MAX_BAND_ANGLE_DEG`].
fn split_cell(q: [[f64; 2]; 4], id: [u32; 4]) -> Option<[[u32; 3]; 2]> {
    if (0..4).any(|i| cross(q[i], q[(i + 1) % 4], q[(i + 2) % 4]) <= 0.0) {
        return None;
    }
    let worst = |s: usize| {
        let t1 = [q[s], q[(s + 1) % 4], q[(s + 2) % 4]];
        let t2 = [q[s], q[(s + 2) % 4], q[(s + 3) % 4]];
        largest_angle_deg(t1).max(largest_angle_deg(t2))
    };
    let s = if worst(1) < worst(0) { 1 } else { 0 };
    if worst(s) > MAX_BAND_ANGLE_DEG {
        return None;
    }
    let t = |a: usize, b: usize, c: usize| [id[(s + a) % 4], id[(s + b) % 4], id[(s + c) % 4]];
    Some([t(0, 1, 2), t(0, 2, 3)])
}

/// Whether the row `row` keeps inside the fluid part of the top: within the wedge and at least
/// `margin` inside the rim of radius `rho`.
fn inside_top(row: &[[f64; 2]], rho: f64, margin: f64) -> bool {
    let n = row.len();
    row.iter().enumerate().all(|(k, p)| {
        let r = p[0].hypot(p[1]);
        let in_wedge = k == 0 || k + 1 == n || (p[1] > 0.0 && cross([0.0, 0.0], *p, DIR_B) > 0.0);
        in_wedge && r < rho - margin && r > margin
    })
}

/// Whether every edge of the row `row` is within a factor [`MAX_EDGE_RATIO`] of the outline
/// edge it is parallel to: rows converge towards the centre of curvature of a tip or a notch,
/// and the Delaunay part beyond them needs edges close to the outline's spacing.
fn parallel_enough(line: &[[f64; 2]], row: &[[f64; 2]]) -> bool {
    line.windows(2).zip(row.windows(2)).all(|(l, r)| {
        let ratio = (r[1][0] - r[0][0]).hypot(r[1][1] - r[0][1])
            / (l[1][0] - l[0][0]).hypot(l[1][1] - l[0][1]);
        (1.0 / MAX_EDGE_RATIO..=MAX_EDGE_RATIO).contains(&ratio)
    })
}

/// Lays out the band around the outline polyline `line` (counter-clockwise, θ from 0 to π/6)
/// at the row distances `offsets`: on each side the rows are added outwards while every cell
/// passes the quality rule and the row stays on the top (`margin` from the rim and the apex);
/// fails if a side cannot hold the rows inside the layer `layer`.
pub(super) fn band(
    spec: &CompositeSpec,
    line: &[[f64; 2]],
    offsets: &[f64],
    layer: f64,
    rho: f64,
    margin: f64,
) -> Result<Band> {
    let n = line.len();
    let normals = miter_normals(line);
    let mut points: Vec<[f64; 2]> = line.to_vec();
    let last = points.len() - 1;
    points[last] = b_point(line[last][0].hypot(line[last][1]), rho);
    let end_flags = |k: usize| {
        if k == 0 {
            ON_A
        } else if k + 1 == n {
            ON_B
        } else {
            0
        }
    };
    let mut flags: Vec<u8> = (0..n).map(|k| OUTLINE | end_flags(k)).collect();
    let mut triangles = Vec::new();
    let mut edges = Vec::new();
    for side in [-1.0, 1.0] {
        let mut inner: Vec<usize> = (0..n).collect();
        let mut count = 0;
        if side < 0.0 {
            // The solid side keeps the Delaunay band at the outline spacing (see the module
            // documentation).
            edges.push(inner);
            continue;
        }
        for &d in offsets {
            let row = offset_row(line, &normals, side * d, rho);
            if !inside_top(&row, rho, margin) || !parallel_enough(line, &row) {
                break;
            }
            let base = points.len();
            let Some(cells) = row_cells(&points, &inner, &row, base, side) else {
                break;
            };
            points.extend_from_slice(&row);
            flags.extend((0..n).map(|k| LAYER | end_flags(k)));
            triangles.extend(cells);
            inner = (base..base + n).collect();
            count += 1;
        }
        let reached = if count == 0 { 0.0 } else { offsets[count - 1] };
        if reached < layer * (1.0 - 1e-9) {
            return Err(MeshError::RimLayerDoesNotFit {
                rim_layer_width: layer,
                max_width: reached,
                alpha: spec.alpha,
                phi_s: spec.phi_s,
            });
        }
        edges.push(inner);
    }
    let fluid_edge = edges.pop().expect("two sides");
    let solid_edge = edges.pop().expect("two sides");
    Ok(Band {
        points,
        flags,
        triangles,
        solid_edge,
        fluid_edge,
    })
}

/// The triangles of the strip between the row `inner` (indices into `points`) and the new
/// row `row` (whose points get the indices `base + k`) on `side` (−1 solid, +1 fluid), or
/// `None` if a cell fails the quality rule.
fn row_cells(
    points: &[[f64; 2]],
    inner: &[usize],
    row: &[[f64; 2]],
    base: usize,
    side: f64,
) -> Option<Vec<[u32; 3]>> {
    let mut cells = Vec::with_capacity(2 * row.len());
    for k in 0..row.len() - 1 {
        let (a, b) = (inner[k], inner[k + 1]);
        let (c, d) = (base + k + 1, base + k);
        let pos = |i: usize| if i >= base { row[i - base] } else { points[i] };
        // Counter-clockwise: the solid lies on the left of the outline, so the fluid strip
        // runs a → d → c → b and the solid strip a → b → c → d.
        let ids = if side > 0.0 {
            [a, d, c, b]
        } else {
            [a, b, c, d]
        };
        let q = ids.map(pos);
        cells.extend(split_cell(q, ids.map(|i| i as u32))?);
    }
    Some(cells)
}
