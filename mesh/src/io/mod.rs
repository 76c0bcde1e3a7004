//! Mesh I/O: writers of legacy VTK (`.vtk`, an unstructured grid of triangles), VTK XML
//! (`.vtu`) and PLY with per-vertex and per-facet fields (ParaView and meshio read all three);
//! readers of PLY (ASCII and binary), Wavefront OBJ and Surface Evolver datafiles (`.fe`), and a
//! Surface Evolver datafile writer.
//!
//! Every writer takes any `std::io::Write`; every reader any `std::io::BufRead`.

mod fe_read;
mod fe_write;
mod obj;
mod ply_read;
mod ply_write;
mod vtk;
mod vtu;

pub use fe_read::read_fe;
pub use fe_write::{write_fe, FeOptions};
pub use obj::read_obj;
pub use ply_read::read_ply;
pub use ply_write::write_ply;
pub use vtk::write_vtk;
pub use vtu::write_vtu;

use crate::error::{MeshError, Result};

/// A named scalar field with one value per vertex or per facet.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    /// Field name (no spaces).
    pub name: &'a str,
    /// Values.
    pub values: &'a [f64],
}

/// Checks that every field has `n` values and a non-empty name without whitespace.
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

/// A parse error of `format` at 1-based `line` (0 when the position is not a line).
fn perr(format: &'static str, line: usize, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        format,
        line,
        message: message.into(),
    }
}
