//! Legacy VTK writer (`.vtk`, ASCII, `DATASET UNSTRUCTURED_GRID` of triangles).

use super::{check_fields, Field};
use crate::error::Result;
use crate::surface::Surface;
use std::io::Write;

/// VTK cell type of a linear triangle (`VTK_TRIANGLE`).
const VTK_TRIANGLE: u8 = 5;

/// Writes legacy ASCII VTK as an unstructured grid of triangles (`DATASET UNSTRUCTURED_GRID`,
/// `CELLS` and `CELL_TYPES` 5), the dataset type that meshio 5 and ParaView both read, with
/// the region and vertex class always included (`region`: 0 fluid / 1 solid per facet,
/// `vertex_class`: 0 fluid / 1 boundary / 2 solid interior) plus the given point and cell
/// fields. Coordinates and values are written with 17 significant digits, so they read back
/// exactly.
///
/// The layout follows the legacy format of the VTK file-format specification: header line,
/// title, `ASCII`, the dataset (`POINTS n double`, `CELLS n size` with size = 4n,
/// `CELL_TYPES n`), then `POINT_DATA` and `CELL_DATA`, each attribute a
/// `SCALARS name type 1` block with `LOOKUP_TABLE default`.
///
/// ```
/// let s = mesh::icosphere(1).unwrap();
/// let h = s.mean_curvature_cotangent();
/// let mut out = Vec::new();
/// let field = mesh::io::Field { name: "mean_curvature", values: &h };
/// mesh::io::write_vtk(&mut out, &s, &[field], &[]).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert!(text.contains("DATASET UNSTRUCTURED_GRID\nPOINTS 42 double\n"));
/// assert!(text.contains("CELLS 80 320\n") && text.contains("CELL_TYPES 80\n"));
/// assert!(text.contains("SCALARS mean_curvature double 1\nLOOKUP_TABLE default\n"));
/// ```
pub fn write_vtk<W: Write>(
    mut w: W,
    surface: &Surface,
    point_fields: &[Field],
    cell_fields: &[Field],
) -> Result<()> {
    let (nv, nf) = (surface.n_vertices(), surface.n_facets());
    check_fields(point_fields, nv, "point field")?;
    check_fields(cell_fields, nf, "cell field")?;
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "composite vesicle surface (mesh crate)")?;
    writeln!(w, "ASCII")?;
    writeln!(w, "DATASET UNSTRUCTURED_GRID")?;
    writeln!(w, "POINTS {nv} double")?;
    for p in surface.positions() {
        writeln!(w, "{:.16e} {:.16e} {:.16e}", p.x, p.y, p.z)?;
    }
    writeln!(w, "CELLS {nf} {}", 4 * nf)?;
    for t in surface.triangles() {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    writeln!(w, "CELL_TYPES {nf}")?;
    for _ in 0..nf {
        writeln!(w, "{VTK_TRIANGLE}")?;
    }
    let classes: Vec<i32> = surface
        .vertex_classes()
        .iter()
        .map(|c| i32::from(c.code()))
        .collect();
    let regions: Vec<i32> = surface
        .regions()
        .iter()
        .map(|r| i32::from(r.code()))
        .collect();
    for (section, n, label, codes, fields) in [
        ("POINT_DATA", nv, "vertex_class", &classes, point_fields),
        ("CELL_DATA", nf, "region", &regions, cell_fields),
    ] {
        writeln!(w, "{section} {n}")?;
        writeln!(w, "SCALARS {label} int 1\nLOOKUP_TABLE default")?;
        for c in codes {
            writeln!(w, "{c}")?;
        }
        for f in fields {
            writeln!(w, "SCALARS {} double 1\nLOOKUP_TABLE default", f.name)?;
            for v in f.values {
                writeln!(w, "{v:.16e}")?;
            }
        }
    }
    Ok(())
}
