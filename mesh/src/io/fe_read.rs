//! Surface Evolver datafile reader for the vertex/edge/face subset that
//! [`write_fe`](super::write_fe) emits.

use super::perr;
use crate::error::Result;
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::io::BufRead;

/// The datafile section a line belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Section {
    Top,
    Vertices,
    Edges,
    Faces,
    /// `bodies` and other sections past the faces.
    Other,
    /// After `read`: Surface Evolver commands, to the end of the file.
    Commands,
}

/// The datafile's logical lines: comments (`//` to the end of the line, `/* ... */`)
/// removed, `\`-continued lines joined, each with the number of its first physical line.
fn logical_lines<R: BufRead>(r: R) -> Result<Vec<(usize, String)>> {
    let mut out = Vec::new();
    let mut pending: Option<(usize, String)> = None;
    let mut in_block = false;
    for (i, line) in r.lines().enumerate() {
        let line = line?;
        let mut text = String::new();
        let mut rest = line.as_str();
        loop {
            if in_block {
                match rest.find("*/") {
                    Some(k) => {
                        rest = &rest[k + 2..];
                        in_block = false;
                    }
                    None => break,
                }
            } else {
                let (line_c, block_c) = (rest.find("//"), rest.find("/*"));
                match (line_c, block_c) {
                    (Some(a), b) if b.is_none_or(|b| a < b) => {
                        text.push_str(&rest[..a]);
                        break;
                    }
                    (_, Some(b)) => {
                        text.push_str(&rest[..b]);
                        text.push(' ');
                        rest = &rest[b + 2..];
                        in_block = true;
                    }
                    _ => {
                        text.push_str(rest);
                        break;
                    }
                }
            }
        }
        let trimmed = text.trim_end();
        let (body, continued) = match trimmed.strip_suffix('\\') {
            Some(b) => (b, true),
            None => (trimmed, false),
        };
        let (start, mut joined) = pending.take().unwrap_or((i + 1, String::new()));
        joined.push(' ');
        joined.push_str(body);
        if continued {
            pending = Some((start, joined));
        } else {
            out.push((start, joined));
        }
    }
    out.extend(pending);
    Ok(out)
}

/// The section a keyword line opens, if it is one.
fn section_of(keyword: &str) -> Option<Section> {
    Some(match keyword.to_ascii_lowercase().as_str() {
        "vertices" => Section::Vertices,
        "edges" => Section::Edges,
        "faces" | "facets" => Section::Faces,
        "bodies" => Section::Other,
        "read" => Section::Commands,
        _ => return None,
    })
}

/// A datafile element number (a positive integer).
fn element_id(tok: &str, ln: usize, what: &str) -> Result<u64> {
    tok.parse::<u64>().ok().filter(|&k| k > 0).ok_or_else(|| {
        perr(
            "FE",
            ln,
            format!("bad {what} number {tok:?}: expected a positive integer"),
        )
    })
}

/// Vertex, edge and face records read from the datafile, by element number.
#[derive(Default)]
struct Records {
    vertex_index: HashMap<u64, u32>,
    positions: Vec<Vector3<f64>>,
    edges: HashMap<u64, [u32; 2]>,
    faces: Vec<(usize, Vec<i64>, Region)>,
}

impl Records {
    fn vertex(&mut self, ln: usize, tok: &[&str]) -> Result<()> {
        let id = element_id(tok[0], ln, "vertex")?;
        let c: Vec<f64> = tok[1..]
            .iter()
            .take(3)
            .map(|s| s.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| perr("FE", ln, "a vertex needs three numeric coordinates x y z"))?;
        if c.len() != 3 {
            return Err(perr(
                "FE",
                ln,
                "a vertex needs three numeric coordinates x y z",
            ));
        }
        let index = self.positions.len() as u32;
        if self.vertex_index.insert(id, index).is_some() {
            return Err(perr("FE", ln, format!("vertex {id} defined twice")));
        }
        self.positions.push(Vector3::new(c[0], c[1], c[2]));
        Ok(())
    }

    fn edge(&mut self, ln: usize, tok: &[&str]) -> Result<()> {
        if tok.len() < 3 {
            return Err(perr(
                "FE",
                ln,
                "an edge needs its number and two vertex numbers",
            ));
        }
        let id = element_id(tok[0], ln, "edge")?;
        let mut ends = [0u32; 2];
        for (k, t) in tok[1..3].iter().enumerate() {
            let v = element_id(t, ln, "vertex")?;
            ends[k] = *self.vertex_index.get(&v).ok_or_else(|| {
                perr(
                    "FE",
                    ln,
                    format!("edge {id} refers to vertex {v}, which is not defined"),
                )
            })?;
        }
        if self.edges.insert(id, ends).is_some() {
            return Err(perr("FE", ln, format!("edge {id} defined twice")));
        }
        Ok(())
    }

    fn face(&mut self, ln: usize, tok: &[&str]) -> Result<()> {
        element_id(tok[0], ln, "face")?;
        let loop_edges: Vec<i64> = tok[1..]
            .iter()
            .map_while(|t| t.parse::<i64>().ok())
            .collect();
        let attrs = &tok[1 + loop_edges.len()..];
        let mut region = Region::Fluid;
        if let Some(k) = attrs.iter().position(|t| *t == "is_solid") {
            let v = attrs.get(k + 1).and_then(|t| t.parse::<i64>().ok());
            region = Region::from_code(
                v.ok_or_else(|| perr("FE", ln, "is_solid needs an integer value"))?,
            );
        }
        self.faces.push((ln, loop_edges, region));
        Ok(())
    }

    /// The triangles of the faces: the tail vertices of each oriented edge loop, split into a
    /// fan when a face has more than three edges.
    fn into_surface(self) -> Result<Surface> {
        let mut triangles = Vec::new();
        let mut regions = Vec::new();
        for (ln, loop_edges, region) in self.faces {
            if loop_edges.len() < 3 {
                return Err(perr("FE", ln, "a face needs at least three edges"));
            }
            let oriented: Vec<[u32; 2]> = loop_edges
                .iter()
                .map(|&e| {
                    let [a, b] = *self.edges.get(&e.unsigned_abs()).ok_or_else(|| {
                        perr(
                            "FE",
                            ln,
                            format!("face refers to edge {e}, which is not defined"),
                        )
                    })?;
                    Ok(if e > 0 { [a, b] } else { [b, a] })
                })
                .collect::<Result<_>>()?;
            for k in 0..oriented.len() {
                if oriented[k][1] != oriented[(k + 1) % oriented.len()][0] {
                    return Err(perr(
                        "FE",
                        ln,
                        format!("the edges {loop_edges:?} do not form a closed loop"),
                    ));
                }
            }
            let v: Vec<u32> = oriented.iter().map(|e| e[0]).collect();
            for j in 1..v.len() - 1 {
                triangles.push([v[0], v[j], v[j + 1]]);
                regions.push(region);
            }
        }
        Surface::new(self.positions, triangles, regions)
    }
}

/// Reads a Surface Evolver datafile: the `vertices` (`id x y z`), `edges` (`id tail head`) and
/// `faces` (`id e1 e2 e3`, signed edge numbers: `-e` is edge `e` reversed) sections, the subset
/// that [`write_fe`](super::write_fe) emits. The face attribute `is_solid` (non-zero = solid)
/// sets the region; every other attribute, the top section (definitions, parameters,
/// quantities, methods), the `bodies` section and everything after `read` are read past, and
/// `//` and `/* */` comments and `\` continuations are understood. Element numbers may be any
/// positive integers; vertices keep the file's order. A face with more than three edges is
/// split into a fan (Surface Evolver itself would add a centre vertex).
///
/// ```
/// let s = mesh::icosphere(1).unwrap();
/// let mut fe = Vec::new();
/// mesh::io::write_fe(&mut fe, &s, None, &Default::default()).unwrap();
/// let back = mesh::io::read_fe(&fe[..]).unwrap();
/// assert_eq!(back.positions(), s.positions());
/// assert_eq!(back.triangles(), s.triangles());
/// ```
pub fn read_fe<R: BufRead>(r: R) -> Result<Surface> {
    let mut section = Section::Top;
    let mut records = Records::default();
    for (ln, line) in logical_lines(r)? {
        let tok: Vec<&str> = line.split_whitespace().collect();
        let Some(first) = tok.first() else { continue };
        if section == Section::Commands {
            break;
        }
        if let Some(s) = section_of(first) {
            section = s;
            continue;
        }
        match section {
            Section::Vertices => records.vertex(ln, &tok)?,
            Section::Edges => records.edge(ln, &tok)?,
            Section::Faces => records.face(ln, &tok)?,
            Section::Top | Section::Other | Section::Commands => {}
        }
    }
    if records.positions.is_empty() || records.faces.is_empty() {
        return Err(perr(
            "FE",
            0,
            "no vertices or no faces section with elements",
        ));
    }
    records.into_surface()
}
