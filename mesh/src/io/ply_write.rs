//! ASCII PLY writer.

use super::{check_fields, Field};
use crate::error::Result;
use crate::surface::Surface;
use std::io::Write;

/// Writes ASCII PLY: vertex `x y z`, `vertex_class` (0 fluid / 1 boundary / 2 solid interior)
/// and the point fields, face `vertex_indices` plus `region` (0 fluid / 1 solid) and the cell
/// fields: the same labels as [`write_vtk`](super::write_vtk) and [`write_vtu`](super::write_vtu).
/// Coordinates are written with 17 significant digits, so [`read_ply`](super::read_ply)
/// recovers them exactly.
///
/// ```
/// let s = mesh::icosphere(1).unwrap();
/// let mut out = Vec::new();
/// mesh::io::write_ply(&mut out, &s, &[], &[]).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert!(text.contains("element vertex 42\nproperty double x\n"));
/// assert!(text.contains("property int vertex_class\nelement face 80\n"));
/// assert_eq!(mesh::io::read_ply(text.as_bytes()).unwrap().positions(), s.positions());
/// ```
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
    writeln!(w, "property int vertex_class")?;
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
    for (i, (p, c)) in surface
        .positions()
        .iter()
        .zip(surface.vertex_classes())
        .enumerate()
    {
        write!(w, "{:.17e} {:.17e} {:.17e} {}", p.x, p.y, p.z, c.code())?;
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
