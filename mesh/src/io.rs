//! Mesh I/O: legacy VTK, VTK XML (`.vtu`) and PLY writers with per-vertex and per-facet fields
//! (ParaView opens all three), PLY and OBJ readers, and a Surface Evolver datafile (`.fe`) writer.
//!
//! Every writer takes any `std::io::Write`; every reader any `std::io::BufRead`.

use crate::error::{MeshError, Result};
use crate::geometry;
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::io::{BufRead, Write};

/// A named scalar field with one value per vertex or per facet.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    /// Field name (no spaces).
    pub name: &'a str,
    /// Values.
    pub values: &'a [f64],
}

fn check_fields(fields: &[Field], n: usize, what: &'static str) -> Result<()> {
    for f in fields {
        if f.values.len() != n {
            return Err(MeshError::LengthMismatch {
                field: what,
                got: f.values.len(),
                expected: n,
            });
        }
        if f.name.is_empty() || f.name.contains(char::is_whitespace) {
            return Err(MeshError::Parse {
                format: "field name",
                line: 0,
                message: format!("field name {:?} must be non-empty without spaces", f.name),
            });
        }
    }
    Ok(())
}

/// Writes legacy ASCII VTK (`POLYDATA`) with the region and vertex class always included
/// (`region`: 0 fluid / 1 solid per facet, `vertex_class`: 0 fluid / 1 boundary / 2 solid
/// interior) plus the given point and cell fields.
pub fn write_vtk<W: Write>(
    mut w: W,
    surface: &Surface,
    point_fields: &[Field],
    cell_fields: &[Field],
) -> Result<()> {
    check_fields(point_fields, surface.n_vertices(), "point field")?;
    check_fields(cell_fields, surface.n_facets(), "cell field")?;
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "mesh crate surface")?;
    writeln!(w, "ASCII")?;
    writeln!(w, "DATASET POLYDATA")?;
    writeln!(w, "POINTS {} double", surface.n_vertices())?;
    for p in surface.positions() {
        writeln!(w, "{:e} {:e} {:e}", p.x, p.y, p.z)?;
    }
    let nf = surface.n_facets();
    writeln!(w, "POLYGONS {} {}", nf, 4 * nf)?;
    for t in surface.triangles() {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    writeln!(w, "POINT_DATA {}", surface.n_vertices())?;
    writeln!(w, "SCALARS vertex_class int 1\nLOOKUP_TABLE default")?;
    for c in surface.vertex_classes() {
        writeln!(w, "{}", c.code())?;
    }
    for f in point_fields {
        writeln!(w, "SCALARS {} double 1\nLOOKUP_TABLE default", f.name)?;
        for v in f.values {
            writeln!(w, "{v:e}")?;
        }
    }
    writeln!(w, "CELL_DATA {nf}")?;
    writeln!(w, "SCALARS region int 1\nLOOKUP_TABLE default")?;
    for r in surface.regions() {
        writeln!(w, "{}", r.code())?;
    }
    for f in cell_fields {
        writeln!(w, "SCALARS {} double 1\nLOOKUP_TABLE default", f.name)?;
        for v in f.values {
            writeln!(w, "{v:e}")?;
        }
    }
    Ok(())
}

/// Writes a VTK XML unstructured grid (`.vtu`, ASCII) of triangles (cell type 5), with the same
/// data as [`write_vtk`]: `vertex_class` and `region` always, plus the given point and cell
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

/// Writes ASCII PLY: vertex `x y z` plus the point fields, face `vertex_indices` plus
/// `region` (0 fluid / 1 solid) and the cell fields. Coordinates are written with 17
/// significant digits, so [`read_ply`] recovers them exactly.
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

fn perr(format: &'static str, line: usize, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        format,
        line,
        message: message.into(),
    }
}

/// Reads an ASCII PLY triangle mesh (vertex `x y z`, face `vertex_indices`, optional integer
/// face property `region`, non-zero = solid; other properties are skipped). Polygons with more
/// than three vertices are split into fans.
pub fn read_ply<R: BufRead>(r: R) -> Result<Surface> {
    let mut lines = r.lines().enumerate();
    let mut next = |what: &str| -> Result<(usize, String)> {
        match lines.next() {
            Some((i, l)) => Ok((i + 1, l?)),
            None => Err(perr(
                "PLY",
                0,
                format!("unexpected end of file while reading {what}"),
            )),
        }
    };
    let (_, magic) = next("magic")?;
    if magic.trim() != "ply" {
        return Err(perr("PLY", 1, "missing 'ply' magic"));
    }
    // Header.
    type Element = (String, usize, Vec<(String, bool)>);
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let (ln, line) = next("header")?;
        let tok: Vec<&str> = line.split_whitespace().collect();
        match tok.first().copied() {
            Some("format") if tok.get(1) != Some(&"ascii") => {
                return Err(perr(
                    "PLY",
                    ln,
                    format!("only ascii PLY is supported, got {line:?}"),
                ));
            }
            Some("element") => {
                let n = tok
                    .get(2)
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(|| perr("PLY", ln, "bad element line"))?;
                elements.push((tok.get(1).unwrap_or(&"").to_string(), n, Vec::new()));
            }
            Some("property") => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| perr("PLY", ln, "property before element"))?;
                let is_list = tok.get(1) == Some(&"list");
                let name = tok.last().unwrap_or(&"").to_string();
                el.2.push((name, is_list));
            }
            Some("end_header") => break,
            _ => {}
        }
    }
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut regions = Vec::new();
    for (name, n, props) in &elements {
        for _ in 0..*n {
            let (ln, line) = next(name)?;
            let tok: Vec<&str> = line.split_whitespace().collect();
            let mut k = 0;
            let mut xyz = [f64::NAN; 3];
            let mut face: Vec<u32> = Vec::new();
            let mut region = Region::Fluid;
            for (pname, is_list) in props {
                if *is_list {
                    let cnt: usize = tok
                        .get(k)
                        .and_then(|s| s.parse().ok())
                        .ok_or_else(|| perr("PLY", ln, "bad list count"))?;
                    k += 1;
                    for _ in 0..cnt {
                        let v: u32 = tok
                            .get(k)
                            .and_then(|s| s.parse().ok())
                            .ok_or_else(|| perr("PLY", ln, "bad vertex index"))?;
                        face.push(v);
                        k += 1;
                    }
                } else {
                    let s = tok
                        .get(k)
                        .ok_or_else(|| perr("PLY", ln, format!("missing property {pname}")))?;
                    let val: f64 = s
                        .parse()
                        .map_err(|_| perr("PLY", ln, format!("bad number {s:?}")))?;
                    match (name.as_str(), pname.as_str()) {
                        ("vertex", "x") => xyz[0] = val,
                        ("vertex", "y") => xyz[1] = val,
                        ("vertex", "z") => xyz[2] = val,
                        ("face", "region") => region = Region::from_code(val as i64),
                        _ => {}
                    }
                    k += 1;
                }
            }
            match name.as_str() {
                "vertex" => positions.push(Vector3::new(xyz[0], xyz[1], xyz[2])),
                "face" => {
                    if face.len() < 3 {
                        return Err(perr("PLY", ln, "face with fewer than 3 vertices"));
                    }
                    for j in 1..face.len() - 1 {
                        triangles.push([face[0], face[j], face[j + 1]]);
                        regions.push(region);
                    }
                }
                _ => {}
            }
        }
    }
    Surface::new(positions, triangles, regions)
}

/// Reads a Wavefront OBJ triangle mesh (`v x y z` and `f a b c` lines, with `a/b/c` index
/// forms and negative indices; polygons split into fans). All facets are fluid.
pub fn read_obj<R: BufRead>(r: R) -> Result<Surface> {
    let mut positions: Vec<Vector3<f64>> = Vec::new();
    let mut triangles = Vec::new();
    for (i, line) in r.lines().enumerate() {
        let line = line?;
        let ln = i + 1;
        let mut tok = line.split_whitespace();
        match tok.next() {
            Some("v") => {
                let c: Vec<f64> = tok
                    .take(3)
                    .map(|s| {
                        s.parse()
                            .map_err(|_| perr("OBJ", ln, format!("bad number {s:?}")))
                    })
                    .collect::<Result<_>>()?;
                if c.len() != 3 {
                    return Err(perr("OBJ", ln, "vertex needs 3 coordinates"));
                }
                positions.push(Vector3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let idx: Vec<u32> = tok
                    .map(|s| {
                        let first = s.split('/').next().unwrap_or("");
                        let k: i64 = first
                            .parse()
                            .map_err(|_| perr("OBJ", ln, format!("bad index {s:?}")))?;
                        let n = positions.len() as i64;
                        let z = if k < 0 { n + k } else { k - 1 };
                        if z < 0 || z >= n {
                            return Err(perr("OBJ", ln, format!("index {k} out of range 1..={n}")));
                        }
                        Ok(z as u32)
                    })
                    .collect::<Result<_>>()?;
                if idx.len() < 3 {
                    return Err(perr("OBJ", ln, "face with fewer than 3 vertices"));
                }
                for j in 1..idx.len() - 1 {
                    triangles.push([idx[0], idx[j], idx[j + 1]]);
                }
            }
            _ => {}
        }
    }
    let n = triangles.len();
    Surface::new(positions, triangles, vec![Region::Fluid; n])
}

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
