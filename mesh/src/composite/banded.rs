//! The flat top with the rim-resolved band ([`super::rim`]): the structured band around the
//! outline, the solid inside its deepest row and the fluid outside its outermost row meshed
//! separately by the Delaunay mesher (each bounded by constraint edges), joined on the rows.

use super::rim::{band, row_offsets, Band};
use super::spacing::MIRROR_SPACING;
use super::wedge::{push_mirror_line, push_rim, snap_b, Pslg, ANGLE_LIMIT_DEG};
use super::CompositeSpec;
use crate::error::Result;
use crate::planar::{b_point, mesh_wedge, PlanarMesh, DIR_B, LAYER, ON_A, ON_B, ORIGIN, OUTLINE};

/// The apexes of equilateral triangles on the inner edges of the row `row` (edges 1 to n − 3),
/// on its left (`side` = 1) or right (`side` = −1): the first row of the Delaunay part beyond
/// the band, laid out like the outline's in the isotropic band.
fn apex_chain(g: &mut Pslg, row: &[[f64; 2]], side: f64) -> Vec<usize> {
    (1..row.len() - 2)
        .map(|k| {
            let (p, q) = (row[k], row[k + 1]);
            let h = 0.5 * 3f64.sqrt() * side;
            let apex = [
                0.5 * (p[0] + q[0]) - h * (q[1] - p[1]),
                0.5 * (p[1] + q[1]) + h * (q[0] - p[0]),
            ];
            g.push(apex, LAYER)
        })
        .collect()
}

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// The Delaunay part of the top on one side of the band: the band's last row on that side
/// (`edge`, flagged as an outline so that its first row of facets is the designed one), the
/// equilateral apex chain beyond it ending on the mirror lines one end-edge length away (an
/// isosceles right triangle on each end edge), the mirror lines and, on the fluid side, the rim.
/// Returns the mesh, the index of the row's first point and of the first rim sample.
fn part(
    b: &Band,
    solid: bool,
    spec: &CompositeSpec,
    rim_theta: &[f64],
    rho: f64,
    size_top: &dyn Fn([f64; 2]) -> f64,
) -> Result<(PlanarMesh, usize, usize)> {
    let edge = if solid { &b.solid_edge } else { &b.fluid_edge };
    let row: Vec<[f64; 2]> = edge.iter().map(|&i| b.points[i]).collect();
    let n = row.len();
    let (r_a, s_b) = (
        row[0][0],
        row[n - 1][0] * DIR_B[0] + row[n - 1][1] * DIR_B[1],
    );
    let (e_a, e_b) = (dist(row[0], row[1]), dist(row[n - 2], row[n - 1]));
    let sign = if solid { -1.0 } else { 1.0 };
    let mirror_size = |p: [f64; 2]| MIRROR_SPACING * size_top(p);
    let mut g = Pslg::new();
    if solid {
        g.push([0.0, 0.0], ORIGIN);
    }
    let row_start = g.pts.len();
    for (k, &i) in edge.iter().enumerate() {
        g.push(row[k], OUTLINE | (b.flags[i] & (ON_A | ON_B)));
    }
    g.cons
        .extend((row_start..row_start + n - 1).map(|k| [k, k + 1]));
    let (s_a, s_b) = (r_a + sign * e_a, s_b + sign * e_b);
    let end_a = g.push([s_a, 0.0], ON_A | LAYER);
    let end_b = g.push(b_point(s_b, rho), ON_B | LAYER);
    let mut chain = vec![end_a];
    chain.extend(apex_chain(&mut g, &row, -sign));
    chain.push(end_b);
    g.chain(&chain);
    let mut rim_start = usize::MAX;
    let (a, bb) = if solid {
        let (mut a, mut bb) = (vec![0], vec![0]);
        push_mirror_line(
            &mut g,
            &mut a,
            [1.0, 0.0],
            0.0,
            s_a,
            ON_A,
            rho,
            &mirror_size,
        );
        push_mirror_line(&mut g, &mut bb, DIR_B, 0.0, s_b, ON_B, rho, &mirror_size);
        a.extend([end_a, row_start]);
        bb.extend([end_b, row_start + n - 1]);
        (a, bb)
    } else {
        let (mut a, mut bb) = (vec![row_start, end_a], vec![row_start + n - 1, end_b]);
        push_mirror_line(
            &mut g,
            &mut a,
            [1.0, 0.0],
            s_a,
            rho,
            ON_A,
            rho,
            &mirror_size,
        );
        push_mirror_line(&mut g, &mut bb, DIR_B, s_b, rho, ON_B, rho, &mirror_size);
        rim_start = push_rim(&mut g, rho, rim_theta);
        a.push(rim_start);
        bb.push(rim_start + rim_theta.len() - 1);
        g.cons
            .extend((rim_start..rim_start + rim_theta.len() - 1).map(|k| [k, k + 1]));
        (a, bb)
    };
    g.chain(&a);
    g.chain(&bb);
    Ok((mesh_part(g, spec, rho, size_top)?, row_start, rim_start))
}

fn mesh_part(
    g: Pslg,
    spec: &CompositeSpec,
    rho: f64,
    size_top: &dyn Fn([f64; 2]) -> f64,
) -> Result<PlanarMesh> {
    mesh_wedge(
        g.pts,
        g.fl,
        &g.cons,
        size_top,
        spec.smoothing_passes,
        ANGLE_LIMIT_DEG,
        400_000,
        rho,
    )
}

/// Appends the vertices of `part` that some facet uses to `out`, the part's points
/// `row_start..row_start + edge.len()` (a band row) mapped onto the band's indices `edge`, and
/// its facets; returns the map from the part's indices to `out`'s.
fn append_part(
    out: &mut PlanarMesh,
    part: &PlanarMesh,
    edge: &[usize],
    row_start: usize,
) -> Vec<u32> {
    let mut used = vec![false; part.points.len()];
    for t in &part.triangles {
        t.iter().for_each(|&v| used[v as usize] = true);
    }
    let mut map = vec![u32::MAX; part.points.len()];
    for (i, p) in part.points.iter().enumerate() {
        if (row_start..row_start + edge.len()).contains(&i) {
            map[i] = edge[i - row_start] as u32;
        } else if used[i] {
            map[i] = out.points.len() as u32;
            out.points.push(*p);
            out.flags.push(part.flags[i]);
        }
    }
    out.triangles
        .extend(part.triangles.iter().map(|t| t.map(|v| map[v as usize])));
    map
}

/// The top wedge with the rim-resolved band of layer width `layer`: the band, the solid part
/// and the fluid part, joined; returns the mesh and its first rim vertex, like
/// [`super::top::mesh_top`].
#[allow(clippy::too_many_arguments)]
pub(super) fn mesh_top_banded(
    spec: &CompositeSpec,
    line: &[[f64; 2]],
    layer: f64,
    h0: f64,
    h_rim: f64,
    rim_theta: &[f64],
    rho: f64,
    size_top: &dyn Fn([f64; 2]) -> f64,
) -> Result<(PlanarMesh, usize)> {
    let offsets = row_offsets(layer, spec.refinement, spec.grading, h0)?;
    let b = band(spec, line, &offsets, layer, rho, 2.0 * h_rim.max(h0))?;
    let (solid, solid_row, _) = part(&b, true, spec, rim_theta, rho, size_top)?;
    let (fluid, fluid_row, fluid_rim) = part(&b, false, spec, rim_theta, rho, size_top)?;
    let mut top = PlanarMesh {
        points: b.points.clone(),
        flags: b.flags.clone(),
        triangles: b.triangles.clone(),
    };
    append_part(&mut top, &solid, &b.solid_edge, solid_row);
    let map = append_part(&mut top, &fluid, &b.fluid_edge, fluid_row);
    let top_rim = map[fluid_rim] as usize;
    Ok((snap_b(top, Some(line[line.len() - 1])), top_rim))
}
