//! Wavefront OBJ reader.

use super::perr;
use crate::error::Result;
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::io::BufRead;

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
