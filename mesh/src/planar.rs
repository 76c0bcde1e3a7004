//! Size-graded planar triangulation of one symmetry wedge (constrained Delaunay, via `spade`).
//!
//! Used by the composite-vesicle generator for the flat top (where it is the solid reference)
//! and, in stereographic coordinates, for the spherical bottom.

use crate::error::{MeshError, Result};
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

/// Vertex lies on the mirror line θ = 0 (the x axis).
pub(crate) const ON_A: u8 = 1;
/// Vertex lies on the mirror line θ = π/6.
pub(crate) const ON_B: u8 = 2;
/// Vertex lies on the fluid-solid outline.
pub(crate) const OUTLINE: u8 = 4;
/// Vertex lies on the rim where the flat top meets the bottom.
pub(crate) const RIM: u8 = 8;
/// Vertex of an offset chain of the outline band (kept fixed, like the outline).
pub(crate) const LAYER: u8 = 16;
/// The wedge apex (on both mirror lines).
pub(crate) const ORIGIN: u8 = ON_A | ON_B;

/// Unit direction of the mirror line θ = π/6.
pub(crate) const DIR_B: [f64; 2] = [0.866_025_403_784_438_6, 0.5];

/// Point at distance `s` along the mirror line θ = π/6 of length `len`, bulged out of the wedge
/// by `1e-6 s (len − s)/len`. Points computed on an irrational line are not exactly collinear
/// in floating point, and the triangulation would fill the round-off wiggles with slivers; the
/// tiny bulge makes the wedge strictly convex along that side, so its hull edges are the
/// constraint edges themselves. The generator snaps the vertices back onto the exact line
/// afterwards.
pub(crate) fn b_point(s: f64, len: f64) -> [f64; 2] {
    let d = 1e-6 * s * (len - s) / len;
    [s * DIR_B[0] - d * 0.5, s * DIR_B[1] + d * DIR_B[0]]
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// A planar triangulation with vertex flags (counter-clockwise triangles).
#[derive(Debug, Clone)]
pub(crate) struct PlanarMesh {
    pub points: Vec<[f64; 2]>,
    pub flags: Vec<u8>,
    pub triangles: Vec<[u32; 3]>,
}

fn build(points: &[[f64; 2]], constraints: &[[usize; 2]]) -> Result<Cdt> {
    let verts: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let cdt = Cdt::bulk_load_cdt(verts, constraints.to_vec())
        .map_err(|e| MeshError::Generation(format!("planar triangulation failed: {e:?}")))?;
    if cdt.num_vertices() != points.len() {
        return Err(MeshError::Generation(format!(
            "planar triangulation merged {} coincident points",
            points.len() - cdt.num_vertices()
        )));
    }
    Ok(cdt)
}

/// Inner faces outside the constraint loop (reachable from the hull without crossing a
/// constraint); empty when the wedge boundary is the convex hull, kept as a safeguard.
fn outer_faces(cdt: &Cdt) -> Vec<bool> {
    let mut outer = vec![false; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for f in cdt.inner_faces() {
        for e in f.adjacent_edges() {
            if !e.is_constraint_edge() && e.rev().face().is_outer() && !outer[f.fix().index()] {
                outer[f.fix().index()] = true;
                stack.push(f.fix());
            }
        }
    }
    while let Some(ff) = stack.pop() {
        let f = cdt.face(ff);
        for e in f.adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                if !outer[g.fix().index()] {
                    outer[g.fix().index()] = true;
                    stack.push(g.fix());
                }
            }
        }
    }
    outer
}

fn extract(cdt: &Cdt, n_old: usize, flags: &mut Vec<u8>) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let points: Vec<[f64; 2]> = cdt
        .vertices()
        .map(|v| {
            let p = v.position();
            [p.x, p.y]
        })
        .collect();
    flags.resize(points.len(), 0);
    debug_assert!(points.len() >= n_old);
    let outer = outer_faces(cdt);
    let triangles = cdt
        .inner_faces()
        .filter(|f| !outer[f.fix().index()])
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect();
    (points, triangles)
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Inserts centroids of facets whose longest non-constraint edge exceeds `1.2 h(centroid)`
/// until none is left (constraint edges are sampled at the target length beforehand).
/// Facets touching an outline vertex (the first row of the band, laid out by the caller) are
/// left alone.
fn refine_to_size(
    cdt: &mut Cdt,
    flags: &[u8],
    size: &dyn Fn([f64; 2]) -> f64,
    max_vertices: usize,
) -> Result<()> {
    for _round in 0..200 {
        let mut new_points = Vec::new();
        let outer = outer_faces(cdt);
        for f in cdt.inner_faces() {
            if outer[f.fix().index()]
                || f.vertices().iter().any(|v| {
                    flags
                        .get(v.fix().index())
                        .is_some_and(|&fl| fl & OUTLINE != 0)
                })
            {
                continue;
            }
            let p = f.vertices().map(|v| v.position());
            let c = [
                (p[0].x + p[1].x + p[2].x) / 3.0,
                (p[0].y + p[1].y + p[2].y) / 3.0,
            ];
            let l = f
                .adjacent_edges()
                .iter()
                .filter(|e| !e.is_constraint_edge())
                .map(|e| e.length_2().sqrt())
                .fold(0.0, f64::max);
            if l > 1.2 * size(c) {
                new_points.push(Point2::new(c[0], c[1]));
            }
        }
        if new_points.is_empty() {
            return Ok(());
        }
        if cdt.num_vertices() + new_points.len() > max_vertices {
            return Err(MeshError::Generation(format!(
                "size refinement needs more than {max_vertices} vertices per wedge: increase the outline edge length or lower the target facet count"
            )));
        }
        let before = cdt.num_vertices();
        for p in new_points {
            cdt.insert(p)
                .map_err(|e| MeshError::Generation(format!("insertion failed: {e:?}")))?;
        }
        if cdt.num_vertices() == before {
            // Every centroid coincided with an existing vertex (degenerate faces): no progress
            // is possible, and the angle refinement takes over.
            return Ok(());
        }
    }
    Err(MeshError::Generation(
        "size refinement did not converge in 200 rounds".to_string(),
    ))
}

/// Delaunay refinement to `angle_deg` (constraint edges kept), then [`clear_band`].
fn refine_angles(cdt: &mut Cdt, flags: &[u8], angle_deg: f64) {
    let n = cdt.num_vertices();
    let params = RefinementParameters::<f64>::new()
        .keep_constraint_edges()
        .with_angle_limit(AngleLimit::from_deg(angle_deg))
        .with_max_additional_vertices(n / 2 + 100);
    cdt.refine(params);
    clear_band(cdt, flags);
}

/// Removes every added vertex adjacent to an outline vertex. The caller lays out the band's
/// first row (outline edges, offset chains, their ends on the mirror lines) as constraint
/// edges, but a refinement circumcenter can land behind an encroached constraint edge; without
/// it the first row re-triangulates to its designed shape.
fn clear_band(cdt: &mut Cdt, flags: &[u8]) {
    let n0 = flags.len();
    let stray: Vec<Point2<f64>> = cdt
        .vertices()
        .filter(|v| {
            v.fix().index() >= n0
                && v.out_edges().any(|e| {
                    flags
                        .get(e.to().fix().index())
                        .is_some_and(|&fl| fl & OUTLINE != 0)
                })
        })
        .map(|v| v.position())
        .collect();
    for p in stray {
        cdt.locate_and_remove(p);
    }
}

/// One pass of vertex averaging: free vertices move halfway to the mean of their neighbours,
/// mirror-line vertices slide along their line; outline, band-chain, rim and apex stay fixed. A move that
/// would invert a triangle of the star is rejected.
fn smooth(points: &mut [[f64; 2]], flags: &[u8], triangles: &[[u32; 3]], len_b: f64) {
    let n = points.len();
    let mut nbr: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut tri_of: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (ti, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3]);
            if !nbr[a].contains(&b) {
                nbr[a].push(b);
            }
            if !nbr[b as usize].contains(&(a as u32)) {
                nbr[b as usize].push(a as u32);
            }
            tri_of[a].push(ti as u32);
        }
    }
    for v in 0..n {
        let fl = flags[v];
        if fl & (OUTLINE | RIM | LAYER) != 0 || fl == ORIGIN || nbr[v].is_empty() {
            continue;
        }
        let mut m = [0.0, 0.0];
        for &w in &nbr[v] {
            m[0] += points[w as usize][0];
            m[1] += points[w as usize][1];
        }
        let k = nbr[v].len() as f64;
        let mut target = [
            0.5 * (points[v][0] + m[0] / k),
            0.5 * (points[v][1] + m[1] / k),
        ];
        if fl == ON_A {
            target[1] = 0.0;
        } else if fl == ON_B {
            let s = target[0] * DIR_B[0] + target[1] * DIR_B[1];
            target = b_point(s, len_b);
        }
        let old = points[v];
        points[v] = target;
        let ok = tri_of[v].iter().all(|&ti| {
            let t = triangles[ti as usize];
            orient(
                points[t[0] as usize],
                points[t[1] as usize],
                points[t[2] as usize],
            ) > 0.0
        });
        if !ok {
            points[v] = old;
        }
    }
}

/// Triangulates the wedge bounded by `constraints` (which must include the hull), grading the
/// edge length to `size`, improving angles (`angle_deg`) and averaging vertices. A panic inside
/// the triangulation library (a degenerate configuration) is returned as an error.
#[allow(clippy::too_many_arguments)]
pub(crate) fn mesh_wedge(
    points: Vec<[f64; 2]>,
    flags: Vec<u8>,
    constraints: &[[usize; 2]],
    size: &dyn Fn([f64; 2]) -> f64,
    smoothing_passes: usize,
    angle_deg: f64,
    max_vertices: usize,
    len_b: f64,
) -> Result<PlanarMesh> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        mesh_wedge_inner(
            points,
            flags,
            constraints,
            size,
            smoothing_passes,
            angle_deg,
            max_vertices,
            len_b,
        )
    }))
    .unwrap_or_else(|_| {
        Err(MeshError::Generation(
            "the planar triangulation failed on a degenerate configuration".to_string(),
        ))
    })
}

#[allow(clippy::too_many_arguments)]
fn mesh_wedge_inner(
    points: Vec<[f64; 2]>,
    mut flags: Vec<u8>,
    constraints: &[[usize; 2]],
    size: &dyn Fn([f64; 2]) -> f64,
    smoothing_passes: usize,
    angle_deg: f64,
    max_vertices: usize,
    len_b: f64,
) -> Result<PlanarMesh> {
    let n0 = points.len();
    let mut cdt = build(&points, constraints)?;
    refine_to_size(&mut cdt, &flags, size, max_vertices)?;
    let initial_flags = flags.clone();
    refine_angles(&mut cdt, &initial_flags, angle_deg);
    let (mut pts, mut tris) = extract(&cdt, n0, &mut flags);
    // Vertex averaging with Delaunay re-triangulation after each pass; the angle refinement
    // runs once more at the end (refining after every pass would compound the vertex count).
    for pass in 0..smoothing_passes {
        smooth(&mut pts, &flags, &tris, len_b);
        let mut cdt = build(&pts, constraints)?;
        if pass + 1 == smoothing_passes {
            refine_angles(&mut cdt, &initial_flags, angle_deg);
        } else {
            clear_band(&mut cdt, &initial_flags);
        }
        let (p, t) = extract(&cdt, n0, &mut flags);
        pts = p;
        tris = t;
    }
    Ok(PlanarMesh {
        points: pts,
        flags,
        triangles: tris,
    })
}

/// Parameters `s_0 = 0 < s_1 < … < s_n = length` along a curve of arc-length element `speed(u)`
/// on `u ∈ [0, 1]`, spaced by the local target length `h(u)`: equal steps of `∫ speed/h du`.
pub(crate) fn sample_by_size(speed: &dyn Fn(f64) -> f64, h: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let m = 8000;
    let mut cum = vec![0.0; m + 1];
    let g = |u: f64| speed(u) / h(u);
    let mut prev = g(0.0);
    for i in 1..=m {
        let u = i as f64 / m as f64;
        let cur = g(u);
        cum[i] = cum[i - 1] + 0.5 * (prev + cur) / m as f64;
        prev = cur;
    }
    let total = cum[m];
    let n = (total.round() as usize).max(1);
    let mut out = Vec::with_capacity(n + 1);
    out.push(0.0);
    let mut j = 0;
    for k in 1..n {
        let target = total * k as f64 / n as f64;
        while cum[j + 1] < target {
            j += 1;
        }
        let t = (target - cum[j]) / (cum[j + 1] - cum[j]);
        out.push((j as f64 + t) / m as f64);
    }
    out.push(1.0);
    out
}
