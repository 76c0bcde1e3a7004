//! From the two planar wedges to the closed surface: the wedge in 3D with its facets labelled
//! (step 4), its 12 images under D6 + mirror symmetry, and the rescaling to 4πR².

use super::cap::Cap;
use super::spacing::WEDGE;
use super::{sector_map, WedgeSymmetry};
use crate::error::{MeshError, Result};
use crate::planar::{PlanarMesh, ON_A, ON_B, ORIGIN, RIM};
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The fundamental wedge in 3D: top vertices (z = 0), then the bottom's off the rim; facets
/// with their region and whether they are on top.
pub(super) struct Wedge {
    pos: Vec<[f64; 3]>,
    flags: Vec<u8>,
    tris: Vec<([u32; 3], Region, bool)>,
}

/// The top wedge and the bottom wedge (lifted onto the cap) joined along their shared rim
/// samples; a top facet is solid when its centroid lies inside the outline polygon `line`
/// (sampled at `thetas`).
pub(super) fn wedge(
    top: &PlanarMesh,
    top_rim: usize,
    bottom: &PlanarMesh,
    bottom_rim: usize,
    cap: &Cap,
    thetas: &[f64],
    line: &[[f64; 2]],
) -> Wedge {
    let mut pos: Vec<[f64; 3]> = top.points.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let mut flags = top.flags.clone();
    let mut bmap = vec![u32::MAX; bottom.points.len()];
    for (i, p) in bottom.points.iter().enumerate() {
        if bottom.flags[i] & RIM != 0 {
            bmap[i] = (top_rim + (i - bottom_rim)) as u32;
        } else {
            let q = cap.lift(*p);
            bmap[i] = pos.len() as u32;
            pos.push([q.x, q.y, q.z]);
            flags.push(bottom.flags[i]);
        }
    }
    let seg_of = |theta: f64| -> usize {
        match thetas.binary_search_by(|t| t.partial_cmp(&theta).unwrap()) {
            Ok(k) => k.min(thetas.len() - 2),
            Err(k) => k.clamp(1, thetas.len() - 1) - 1,
        }
    };
    let mut tris: Vec<([u32; 3], Region, bool)> = Vec::new();
    for t in &top.triangles {
        let p = t.map(|v| top.points[v as usize]);
        let c = [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ];
        let k = seg_of(c[1].atan2(c[0]).clamp(0.0, WEDGE));
        let (a, b) = (line[k], line[k + 1]);
        let inside = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0.0;
        let region = if inside { Region::Solid } else { Region::Fluid };
        tris.push((*t, region, true));
    }
    for t in &bottom.triangles {
        tris.push((t.map(|v| bmap[v as usize]), Region::Fluid, false));
    }
    debug_assert!(pos.len() >= top.points.len());
    Wedge { pos, flags, tris }
}

/// The closed surface's arrays before the rescaling, and its symmetry bookkeeping.
pub(super) struct Replicated {
    pub positions: Vec<Vector3<f64>>,
    pub triangles: Vec<[u32; 3]>,
    pub regions: Vec<Region>,
    pub symmetry: WedgeSymmetry,
}

/// The 12 images of the wedge: positions, facets (orientation kept outward), regions and the
/// symmetry bookkeeping; vertices on the mirror lines are shared between neighbouring sectors.
pub(super) fn replicate(w: &Wedge) -> Replicated {
    let nw = w.pos.len();
    let mut global = vec![u32::MAX; 12 * nw];
    let mut sector_ids = vec![u32::MAX; 12 * nw];
    let mut positions: Vec<Vector3<f64>> = Vec::with_capacity(12 * nw);
    let mut wedge_vertex = Vec::with_capacity(12 * nw);
    let mut vertex_sector = Vec::with_capacity(12 * nw);
    for j in 0..12 {
        for i in 0..nw {
            let key = shared_key(w.flags[i], i, j, nw);
            let id = if key != usize::MAX && global[key] != u32::MAX {
                global[key]
            } else {
                let (x, y) = sector_map(j, w.pos[i][0], w.pos[i][1]);
                positions.push(Vector3::new(x, y, w.pos[i][2]));
                wedge_vertex.push(i as u32);
                vertex_sector.push(j as u8);
                let id = (positions.len() - 1) as u32;
                if key != usize::MAX {
                    global[key] = id;
                }
                id
            };
            sector_ids[j * nw + i] = id;
        }
    }
    let nt = 12 * w.tris.len();
    let mut triangles = Vec::with_capacity(nt);
    let mut regions = Vec::with_capacity(nt);
    let mut wedge_facet = Vec::with_capacity(nt);
    let mut facet_sector = Vec::with_capacity(nt);
    for j in 0..12 {
        for (fi, (t, region, is_top)) in w.tris.iter().enumerate() {
            let g = t.map(|v| sector_ids[j * nw + v as usize]);
            // Top facets are counter-clockwise seen from +z (outward); bottom ones reversed;
            // mirror images flip orientation.
            let flip = (!*is_top) ^ (j % 2 == 1);
            triangles.push(if flip { [g[0], g[2], g[1]] } else { g });
            regions.push(*region);
            wedge_facet.push(fi as u32);
            facet_sector.push(j as u8);
        }
    }
    let symmetry = WedgeSymmetry {
        n_wedge_vertices: nw,
        wedge_vertex,
        vertex_sector,
        wedge_facet,
        facet_sector,
        on_mirror_a: w.flags.iter().map(|f| f & ON_A != 0).collect(),
        on_mirror_b: w.flags.iter().map(|f| f & ON_B != 0).collect(),
        sector_vertices: sector_ids,
    };
    Replicated {
        positions,
        triangles,
        regions,
        symmetry,
    }
}

/// The key under which the image of wedge vertex `i` (flags `f`) in sector `j` is shared with
/// the neighbouring sector: the origin is one vertex, a mirror-line vertex is shared by the two
/// sectors on either side of its line; `usize::MAX` for a vertex of one sector only.
fn shared_key(f: u8, i: usize, j: usize, nw: usize) -> usize {
    if f == ORIGIN {
        i
    } else if f & ON_A != 0 {
        let l = if j.is_multiple_of(2) { j } else { (j + 1) % 12 };
        l * nw + i
    } else if f & ON_B != 0 {
        let l = if j.is_multiple_of(2) { j + 1 } else { j };
        l * nw + i
    } else {
        usize::MAX
    }
}

/// The closed surface rescaled to a discrete total area of exactly 4π (R = 1), checked to be a
/// sphere with one fluid-solid boundary loop; returns it, the scale, the loop and the symmetry.
pub(super) fn rescaled_surface(r: Replicated) -> Result<(Surface, f64, Vec<u32>, WedgeSymmetry)> {
    let surface0 = Surface::new(r.positions, r.triangles, r.regions)?;
    let scale = (4.0 * PI / surface0.area()).sqrt();
    let positions: Vec<Vector3<f64>> = surface0.positions().iter().map(|p| p * scale).collect();
    let surface = Surface::from_topology(positions, surface0.topology().clone())?;
    surface.topology().check_sphere()?;
    let loops = surface.topology().boundary_loops()?;
    if loops.len() != 1 {
        return Err(MeshError::Generation(format!(
            "expected one fluid-solid boundary loop, found {}",
            loops.len()
        )));
    }
    let boundary_loop = loops.into_iter().next().unwrap();
    Ok((surface, scale, boundary_loop, r.symmetry))
}
