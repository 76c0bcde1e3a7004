//! The flat top (SI section 4, steps 2-3): the outline of eq M1 fitted to the discrete area, and
//! the top wedge with the outline, the first row of the band on both sides and the rim as
//! constraint edges.

use super::spacing::MIRROR_SPACING;
use super::wedge::{push_mirror_line, push_rim, snap_b, Pslg, ANGLE_LIMIT_DEG};
use super::CompositeSpec;
use crate::error::{MeshError, Result};
use crate::outline::Outline;
use crate::planar::{b_point, mesh_wedge, PlanarMesh, DIR_B, LAYER, ON_A, ON_B, ORIGIN, OUTLINE};

/// The final outline: `r0` such that the outline polygon through the samples `thetas` encloses
/// exactly φs of the discrete total area `area_total`, and its points (the last exactly on the
/// mirror line θ = π/6). Fails if the outline comes closer than 3 % of ρ to the rim.
pub(super) fn fitted_outline(
    spec: &CompositeSpec,
    guess: &Outline,
    thetas: &[f64],
    area_total: f64,
    rho: f64,
) -> Result<(Outline, Vec<[f64; 2]>)> {
    let unit = Outline {
        a: guess.a,
        r0: 1.0,
    };
    let unit_poly_wedge: f64 = thetas
        .windows(2)
        .map(|w| 0.5 * unit.radius(w[0]) * unit.radius(w[1]) * (w[1] - w[0]).sin())
        .sum();
    let r0 = (spec.phi_s * area_total / (12.0 * unit_poly_wedge)).sqrt();
    let outline = Outline { a: guess.a, r0 };
    let line: Vec<[f64; 2]> = thetas
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            if k + 1 == thetas.len() {
                let r = outline.radius(t);
                [r * DIR_B[0], r * DIR_B[1]]
            } else {
                outline.point(t)
            }
        })
        .collect();
    if outline.outer_radius() > 0.97 * rho {
        return Err(MeshError::OutlineDoesNotFit {
            outer_radius: outline.outer_radius(),
            disk_radius: rho,
            phi_s: spec.phi_s,
            alpha: spec.alpha,
        });
    }
    Ok((outline, line))
}

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// The chains of constraint vertices along the two mirror lines: from the origin to the
/// outline (solid side) and from the outline to the rim (fluid side), with the ends of the
/// band's first row on each side.
struct MirrorChains {
    a: Vec<usize>,
    b: Vec<usize>,
    a_out: Vec<usize>,
    b_out: Vec<usize>,
    solid_ends: (usize, usize),
    fluid_ends: (usize, usize),
    outline: (usize, usize),
}

/// The mirror lines and the outline. The end edges of the outline (which meet a mirror line at
/// a right angle) get an isosceles right triangle whose apex is a chain's end point on the
/// mirror line, one edge length from the outline: its angles stay near 90° and 45° however
/// much the outline turns there.
fn mirror_chains(
    g: &mut Pslg,
    outline: &Outline,
    line: &[[f64; 2]],
    rho: f64,
    mirror_size: &dyn Fn([f64; 2]) -> f64,
) -> MirrorChains {
    let (r_a, r_b) = (outline.outer_radius(), outline.inner_radius());
    let n_line = line.len();
    let e_a = dist(line[0], line[1]);
    let e_b = dist(line[n_line - 2], line[n_line - 1]);
    let (mut a, mut b) = (vec![0usize], vec![0usize]);
    push_mirror_line(
        g,
        &mut a,
        [1.0, 0.0],
        0.0,
        r_a - e_a,
        ON_A,
        rho,
        mirror_size,
    );
    a.push(g.push([r_a - e_a, 0.0], ON_A | LAYER));
    push_mirror_line(g, &mut b, DIR_B, 0.0, r_b - e_b, ON_B, rho, mirror_size);
    b.push(g.push(b_point(r_b - e_b, rho), ON_B | LAYER));
    let solid_ends = (a[a.len() - 1], b[b.len() - 1]);
    let out_start = g.pts.len();
    for (k, p) in line.iter().enumerate() {
        let last = k + 1 == line.len();
        let p = if last { b_point(r_b, rho) } else { *p };
        let mut f = OUTLINE;
        if k == 0 {
            f |= ON_A;
        }
        if last {
            f |= ON_B;
        }
        g.push(p, f);
    }
    let out_end = g.pts.len() - 1;
    a.push(out_start);
    b.push(out_end);
    let mut a_out = vec![out_start, g.push([r_a + e_a, 0.0], ON_A | LAYER)];
    let mut b_out = vec![out_end, g.push(b_point(r_b + e_b, rho), ON_B | LAYER)];
    let fluid_ends = (a_out[1], b_out[1]);
    push_mirror_line(
        g,
        &mut a_out,
        [1.0, 0.0],
        r_a + e_a,
        rho,
        ON_A,
        rho,
        mirror_size,
    );
    push_mirror_line(g, &mut b_out, DIR_B, r_b + e_b, rho, ON_B, rho, mirror_size);
    MirrorChains {
        a,
        b,
        a_out,
        b_out,
        solid_ends,
        fluid_ends,
        outline: (out_start, out_end),
    }
}

/// The first row of the band: on each side of the outline an offset chain through the apexes
/// of equilateral triangles on the inner outline edges (solid side on the left of the
/// counter-clockwise outline), between the chain ends on the mirror lines.
fn offset_chains(g: &mut Pslg, line: &[[f64; 2]], c: &MirrorChains) {
    for (side, (start, end)) in [(1.0, c.solid_ends), (-1.0, c.fluid_ends)] {
        let mut chain = vec![start];
        for k in 1..line.len() - 2 {
            let (p, q) = (line[k], line[k + 1]);
            let h = 0.5 * 3f64.sqrt() * side;
            let apex = [
                0.5 * (p[0] + q[0]) - h * (q[1] - p[1]),
                0.5 * (p[1] + q[1]) + h * (q[0] - p[0]),
            ];
            chain.push(g.push(apex, LAYER));
        }
        chain.push(end);
        g.chain(&chain);
    }
}

/// The top wedge: mirror lines, outline, the band's first row and the rim as constraints,
/// meshed at the top's size field `size_top`; returns the mesh and its first rim vertex.
pub(super) fn mesh_top(
    spec: &CompositeSpec,
    outline: &Outline,
    line: &[[f64; 2]],
    rim_theta: &[f64],
    rho: f64,
    size_top: &dyn Fn([f64; 2]) -> f64,
) -> Result<(PlanarMesh, usize)> {
    let mut g = Pslg::new();
    g.push([0.0, 0.0], ORIGIN);
    let mirror_size = |p: [f64; 2]| MIRROR_SPACING * size_top(p);
    let mut c = mirror_chains(&mut g, outline, line, rho, &mirror_size);
    offset_chains(&mut g, line, &c);
    let rim_start = push_rim(&mut g, rho, rim_theta);
    c.a_out.push(rim_start);
    c.b_out.push(rim_start + rim_theta.len() - 1);
    for chain in [&c.a, &c.b, &c.a_out, &c.b_out] {
        g.chain(chain);
    }
    let (out_start, out_end) = c.outline;
    g.cons.extend((out_start..out_end).map(|k| [k, k + 1]));
    g.cons
        .extend((rim_start..rim_start + rim_theta.len() - 1).map(|k| [k, k + 1]));
    let m = mesh_wedge(
        g.pts,
        g.fl,
        &g.cons,
        size_top,
        spec.smoothing_passes,
        ANGLE_LIMIT_DEG,
        400_000,
        rho,
    )?;
    Ok((snap_b(m, Some(line[line.len() - 1])), rim_start))
}
