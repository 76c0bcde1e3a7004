//! Surface Evolver datafile writer.

use crate::error::{MeshError, Result};
use crate::geometry;
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::io::Write;

/// Options of the Surface Evolver datafile writer.
#[derive(Debug, Clone, Default)]
pub struct FeOptions {
    /// Extra text for the top section, after the attribute definitions: parameters, method
    /// instances and quantities (e.g. `quantity bend energy method star_perp_sq_mean_curvature global`).
    pub header: String,
    /// Text appended to every solid facet line (e.g. non-global method instance names).
    pub solid_facet_suffix: String,
    /// Text appended to every fluid facet line.
    pub fluid_facet_suffix: String,
    /// Poisson ratio written as the `poisson_ratio` attribute of solid facets (method
    /// `linear_elastic`); `None` omits the attribute.
    pub poisson_ratio: Option<f64>,
    /// Target volume of the body; `None` writes the current volume as the target.
    pub target_volume: Option<f64>,
    /// Text appended to the body line (e.g. `density 0`).
    pub body_suffix: String,
}

/// Writes a Surface Evolver datafile of `surface`: vertices, edges, faces as oriented edge
/// loops, one body with its volume, and per-facet attributes `is_solid` (0 fluid, 1 solid) and,
/// for solid facets, `form_factors {s11, s12, s22}` of the `reference` positions (dot products
/// of the reference sides, the unstrained metric of method `linear_elastic`). Element numbers
/// are 1-based in file order: vertex `i` is `i + 1`, facet `f` is `f + 1`, edge `e` is `e + 1`
/// with the orientation of [`crate::Topology::edges`].
pub fn write_fe<W: Write>(
    mut w: W,
    surface: &Surface,
    reference: Option<&[Vector3<f64>]>,
    options: &FeOptions,
) -> Result<()> {
    if let Some(r) = reference {
        if r.len() != surface.n_vertices() {
            return Err(MeshError::LengthMismatch {
                field: "reference positions",
                got: r.len(),
                expected: surface.n_vertices(),
            });
        }
    }
    let topo = surface.topology();
    writeln!(
        w,
        "// Written by the mesh crate: closed composite vesicle surface."
    )?;
    writeln!(
        w,
        "// is_solid: 0 = fluid, 1 = solid; form_factors: reference metric of solid facets."
    )?;
    writeln!(w, "define facet attribute is_solid integer")?;
    writeln!(w, "define facet attribute form_factors real[3]")?;
    if options.poisson_ratio.is_some() {
        writeln!(w, "define facet attribute poisson_ratio real")?;
    }
    writeln!(w, "{}", options.header)?;
    writeln!(w, "\nvertices")?;
    for (i, p) in surface.positions().iter().enumerate() {
        writeln!(w, "{} {:.17e} {:.17e} {:.17e}", i + 1, p.x, p.y, p.z)?;
    }
    writeln!(w, "\nedges")?;
    for (e, [a, b]) in topo.edges().iter().enumerate() {
        writeln!(w, "{} {} {}", e + 1, a + 1, b + 1)?;
    }
    writeln!(w, "\nfaces")?;
    for (f, t) in surface.triangles().iter().enumerate() {
        write!(w, "{}", f + 1)?;
        for (k, &tk) in t.iter().enumerate() {
            let e = topo.facet_edges()[f][k] as usize;
            let forward = topo.edges()[e][0] == tk;
            write!(w, " {}{}", if forward { "" } else { "-" }, e + 1)?;
        }
        let region = surface.regions()[f];
        write!(w, " is_solid {}", region.code())?;
        if region == Region::Solid {
            let ff = geometry::form_factors(reference.unwrap_or(surface.positions()), *t);
            write!(
                w,
                " form_factors {{{:.17e}, {:.17e}, {:.17e}}}",
                ff[0], ff[1], ff[2]
            )?;
            if let Some(nu) = options.poisson_ratio {
                write!(w, " poisson_ratio {nu:.17e}")?;
            }
            if !options.solid_facet_suffix.is_empty() {
                write!(w, " {}", options.solid_facet_suffix)?;
            }
        } else if !options.fluid_facet_suffix.is_empty() {
            write!(w, " {}", options.fluid_facet_suffix)?;
        }
        writeln!(w)?;
    }
    writeln!(w, "\nbodies")?;
    write!(w, "1")?;
    for f in 0..surface.n_facets() {
        write!(w, " {}", f + 1)?;
        if f % 20 == 19 {
            writeln!(w, " \\")?;
        }
    }
    let v = options.target_volume.unwrap_or_else(|| surface.volume());
    writeln!(w, " volume {v:.17e} {}", options.body_suffix)?;
    Ok(())
}
