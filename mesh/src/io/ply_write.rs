//! ASCII PLY writer.

use super::{check_fields, Field};
use crate::error::Result;
use crate::surface::Surface;
use std::io::Write;

/// Writes ASCII PLY: vertex `x y z` plus the point fields, face `vertex_indices` plus
/// `region` (0 fluid / 1 solid) and the cell fields. Coordinates are written with 17
/// significant digits, so [`read_ply`](super::read_ply) recovers them exactly.
pub fn write_ply<W: Write>(
    mut w: W,
    surface: &Surface,
    point_fields: &[Field],
    cell_fields: &[Field],
) -> Result<()> {
    check_fields(point_fields, surface.n_vertices(), "point field")?;
    check_fields(cell_fields, surface.n_facets(), "cell field")?;
    writeln!(
        w,
        "ply\nformat ascii 1.0\ncomment written by the mesh crate"
    )?;
    writeln!(w, "element vertex {}", surface.n_vertices())?;
    writeln!(w, "property double x\nproperty double y\nproperty double z")?;
    for f in point_fields {
        writeln!(w, "property double {}", f.name)?;
    }
    writeln!(w, "element face {}", surface.n_facets())?;
    writeln!(
        w,
        "property list uchar int vertex_indices\nproperty int region"
    )?;
    for f in cell_fields {
        writeln!(w, "property double {}", f.name)?;
    }
    writeln!(w, "end_header")?;
    for (i, p) in surface.positions().iter().enumerate() {
        write!(w, "{:.17e} {:.17e} {:.17e}", p.x, p.y, p.z)?;
        for f in point_fields {
            write!(w, " {:.17e}", f.values[i])?;
        }
        writeln!(w)?;
    }
    for (i, (t, r)) in surface
        .triangles()
        .iter()
        .zip(surface.regions())
        .enumerate()
    {
        write!(w, "3 {} {} {} {}", t[0], t[1], t[2], r.code())?;
        for f in cell_fields {
            write!(w, " {:.17e}", f.values[i])?;
        }
        writeln!(w)?;
    }
    Ok(())
}
