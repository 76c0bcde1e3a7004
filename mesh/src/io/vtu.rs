//! VTK XML unstructured-grid writer (`.vtu`, ASCII).

use super::{check_fields, Field};
use crate::error::{MeshError, Result};
use crate::surface::Surface;
use std::io::Write;

/// Writes a VTK XML unstructured grid (`.vtu`, ASCII) of triangles (cell type 5), with the same
/// data as [`write_vtk`](super::write_vtk): `vertex_class` and `region` always, plus the given point and cell
/// fields. Coordinates and values are written with 17 significant digits.
///
/// ```
/// let s = mesh::icosphere(1).unwrap();
/// let h = s.mean_curvature_cotangent();
/// let mut out = Vec::new();
/// let field = mesh::io::Field { name: "mean_curvature", values: &h };
/// mesh::io::write_vtu(&mut out, &s, &[field], &[]).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert!(text.contains(r#"<Piece NumberOfPoints="42" NumberOfCells="80">"#));
/// assert!(text.contains(r#"Name="mean_curvature""#));
/// ```
pub fn write_vtu<W: Write>(
    mut w: W,
    surface: &Surface,
    point_fields: &[Field],
    cell_fields: &[Field],
) -> Result<()> {
    check_fields(point_fields, surface.n_vertices(), "point field")?;
    check_fields(cell_fields, surface.n_facets(), "cell field")?;
    for f in point_fields.iter().chain(cell_fields) {
        if f.name.contains(['<', '>', '&', '"', '\'']) {
            return Err(MeshError::Parse {
                format: "field name",
                line: 0,
                message: format!(
                    "field name {:?} must not contain XML markup characters",
                    f.name
                ),
            });
        }
    }
    let (nv, nf) = (surface.n_vertices(), surface.n_facets());
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">"#
    )?;
    writeln!(w, "<UnstructuredGrid>")?;
    writeln!(w, r#"<Piece NumberOfPoints="{nv}" NumberOfCells="{nf}">"#)?;
    let ints = |w: &mut W, name: &str, values: &mut dyn Iterator<Item = i64>| -> Result<()> {
        writeln!(
            w,
            r#"<DataArray type="Int32" Name="{name}" format="ascii">"#
        )?;
        for v in values {
            writeln!(w, "{v}")?;
        }
        writeln!(w, "</DataArray>")?;
        Ok(())
    };
    let doubles = |w: &mut W, f: &Field| -> Result<()> {
        writeln!(
            w,
            r#"<DataArray type="Float64" Name="{}" format="ascii">"#,
            f.name
        )?;
        for v in f.values {
            writeln!(w, "{v:.16e}")?;
        }
        writeln!(w, "</DataArray>")?;
        Ok(())
    };
    // PointData and CellData: the mesh's own labels, then the caller's fields.
    let vertex_classes: Vec<i64> = surface
        .vertex_classes()
        .iter()
        .map(|c| i64::from(c.code()))
        .collect();
    let regions: Vec<i64> = surface
        .regions()
        .iter()
        .map(|r| i64::from(r.code()))
        .collect();
    for (tag, label, codes, fields) in [
        ("PointData", "vertex_class", &vertex_classes, point_fields),
        ("CellData", "region", &regions, cell_fields),
    ] {
        writeln!(w, r#"<{tag} Scalars="{label}">"#)?;
        ints(&mut w, label, &mut codes.iter().copied())?;
        for f in fields {
            doubles(&mut w, f)?;
        }
        writeln!(w, "</{tag}>")?;
    }
    writeln!(w, "<Points>")?;
    writeln!(
        w,
        r#"<DataArray type="Float64" NumberOfComponents="3" format="ascii">"#
    )?;
    for p in surface.positions() {
        writeln!(w, "{:.16e} {:.16e} {:.16e}", p.x, p.y, p.z)?;
    }
    writeln!(w, "</DataArray>")?;
    writeln!(w, "</Points>")?;
    writeln!(w, "<Cells>")?;
    writeln!(
        w,
        r#"<DataArray type="Int32" Name="connectivity" format="ascii">"#
    )?;
    for t in surface.triangles() {
        writeln!(w, "{} {} {}", t[0], t[1], t[2])?;
    }
    writeln!(w, "</DataArray>")?;
    ints(&mut w, "offsets", &mut (1..=nf as i64).map(|k| 3 * k))?;
    writeln!(w, r#"<DataArray type="UInt8" Name="types" format="ascii">"#)?;
    for _ in 0..nf {
        writeln!(w, "5")?;
    }
    writeln!(w, "</DataArray>")?;
    writeln!(w, "</Cells>")?;
    writeln!(w, "</Piece>")?;
    writeln!(w, "</UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")?;
    Ok(())
}
