//! PLY reader (format 1.0): `ascii`, `binary_little_endian` and `binary_big_endian`, every
//! scalar type of the format, list properties with any integer count and index types.

use super::perr;
use crate::error::Result;
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::io::{BufRead, Read};

/// A scalar type of the PLY format (both the old names `uchar`, `int`, `float` ... and the
/// sized names `uint8`, `int32`, `float32` ...).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The range of an integer type.
    fn range(self) -> (i64, i64) {
        match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::F32 | Scalar::F64 => (i64::MIN, i64::MAX),
        }
    }

    /// Decodes one value from its bytes (`bytes.len()` is the type's size).
    fn decode(self, bytes: &[u8], big_endian: bool) -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let b = bytes.try_into().expect("sized by the type");
                (if big_endian {
                    <$t>::from_be_bytes(b)
                } else {
                    <$t>::from_le_bytes(b)
                }) as f64
            }};
        }
        match self {
            Scalar::I8 => num!(i8),
            Scalar::U8 => num!(u8),
            Scalar::I16 => num!(i16),
            Scalar::U16 => num!(u16),
            Scalar::I32 => num!(i32),
            Scalar::U32 => num!(u32),
            Scalar::F32 => num!(f32),
            Scalar::F64 => num!(f64),
        }
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

/// A property of an element: a scalar, or a list with its count and item types.
#[derive(Debug)]
enum Property {
    Scalar(String, Scalar),
    List(String, Scalar, Scalar),
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

/// The body's encoding (`format` line of the header).
#[derive(Debug, Clone, Copy)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

/// Where values come from: the whitespace-separated tokens of one line per element (ASCII) or
/// the packed bytes of the body (binary).
trait Source {
    /// Starts element `index` of `element`.
    fn begin(&mut self, element: &str, index: usize) -> Result<()>;
    /// The next value, of type `ty`, of property `what`.
    fn value(&mut self, ty: Scalar, what: &str) -> Result<f64>;
}

struct AsciiSource<R> {
    reader: R,
    line: usize,
    tokens: Vec<String>,
    next: usize,
}

impl<R: BufRead> Source for AsciiSource<R> {
    fn begin(&mut self, element: &str, index: usize) -> Result<()> {
        let mut text = String::new();
        // Skip blank lines between records.
        while text.trim().is_empty() {
            text.clear();
            if self.reader.read_line(&mut text)? == 0 {
                return Err(perr(
                    "PLY",
                    self.line,
                    format!("unexpected end of file at {element} {index}"),
                ));
            }
            self.line += 1;
        }
        self.tokens = text.split_whitespace().map(str::to_string).collect();
        self.next = 0;
        Ok(())
    }

    fn value(&mut self, ty: Scalar, what: &str) -> Result<f64> {
        let tok = self
            .tokens
            .get(self.next)
            .ok_or_else(|| perr("PLY", self.line, format!("missing value of {what}")))?;
        self.next += 1;
        let bad = || {
            perr(
                "PLY",
                self.line,
                format!("bad {ty:?} value {tok:?} of {what}"),
            )
        };
        if ty.is_integer() {
            let v: i64 = tok.parse().map_err(|_| bad())?;
            let (lo, hi) = ty.range();
            if v < lo || v > hi {
                return Err(bad());
            }
            Ok(v as f64)
        } else {
            tok.parse().map_err(|_| bad())
        }
    }
}

struct BinarySource<R> {
    reader: R,
    big_endian: bool,
    at: String,
}

impl<R: Read> Source for BinarySource<R> {
    fn begin(&mut self, element: &str, index: usize) -> Result<()> {
        self.at = format!("{element} {index}");
        Ok(())
    }

    fn value(&mut self, ty: Scalar, what: &str) -> Result<f64> {
        let mut buf = [0u8; 8];
        let bytes = &mut buf[..ty.size()];
        self.reader.read_exact(bytes).map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                perr(
                    "PLY",
                    0,
                    format!("binary body ends inside {} ({what})", self.at),
                )
            } else {
                e.into()
            }
        })?;
        Ok(ty.decode(bytes, self.big_endian))
    }
}

/// Reads the header up to `end_header`; returns the encoding, the elements and the number of
/// header lines.
fn read_header<R: BufRead>(r: &mut R) -> Result<(Encoding, Vec<Element>, usize)> {
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut raw = Vec::new();
    for ln in 1.. {
        raw.clear();
        if r.read_until(b'\n', &mut raw)? == 0 {
            return Err(perr("PLY", ln, "unexpected end of file in the header"));
        }
        let line = String::from_utf8_lossy(&raw);
        let tok: Vec<&str> = line.split_whitespace().collect();
        if ln == 1 {
            if tok != ["ply"] {
                return Err(perr("PLY", 1, "missing 'ply' magic"));
            }
            continue;
        }
        match tok.as_slice() {
            ["format", kind, version] => {
                if *version != "1.0" {
                    return Err(perr(
                        "PLY",
                        ln,
                        format!("format version {version:?}: only 1.0 is supported"),
                    ));
                }
                encoding = Some(match *kind {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Binary { big_endian: false },
                    "binary_big_endian" => Encoding::Binary { big_endian: true },
                    _ => {
                        return Err(perr(
                            "PLY",
                            ln,
                            format!("format {kind:?}: expected ascii, binary_little_endian or binary_big_endian"),
                        ))
                    }
                });
            }
            ["element", name, count] => {
                let count = count
                    .parse()
                    .map_err(|_| perr("PLY", ln, format!("bad element count {count:?}")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", rest @ ..] => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| perr("PLY", ln, "property before any element"))?;
                let ty = |s: &str| {
                    Scalar::parse(s)
                        .ok_or_else(|| perr("PLY", ln, format!("unknown property type {s:?}")))
                };
                el.properties.push(match rest {
                    ["list", count, item, name] => {
                        let (count, item) = (ty(count)?, ty(item)?);
                        if !count.is_integer() || !item.is_integer() {
                            return Err(perr(
                                "PLY",
                                ln,
                                "list count and item types must be integers",
                            ));
                        }
                        Property::List(name.to_string(), count, item)
                    }
                    [t, name] => Property::Scalar(name.to_string(), ty(t)?),
                    _ => {
                        return Err(perr(
                            "PLY",
                            ln,
                            format!("bad property line {:?}", line.trim()),
                        ))
                    }
                });
            }
            ["end_header"] => {
                let encoding =
                    encoding.ok_or_else(|| perr("PLY", ln, "no format line before end_header"))?;
                return Ok((encoding, elements, ln));
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            _ => {
                return Err(perr(
                    "PLY",
                    ln,
                    format!("unknown header line {:?}", line.trim()),
                ))
            }
        }
    }
    unreachable!("the header loop returns")
}

/// A list value's entry as a vertex index or count (a non-negative integer).
fn index(v: f64, what: &str) -> Result<u32> {
    if v >= 0.0 && v <= f64::from(u32::MAX) && v.fract() == 0.0 {
        Ok(v as u32)
    } else {
        Err(perr("PLY", 0, format!("{what} {v} is not a vertex index")))
    }
}

/// Reads the body: positions from vertex `x y z`, triangles from face `vertex_indices` (or
/// `vertex_index`) split into fans, regions from face `region`.
fn read_body(elements: &[Element], src: &mut dyn Source) -> Result<Surface> {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut regions = Vec::new();
    for el in elements {
        if el.name == "vertex" {
            for axis in ["x", "y", "z"] {
                if !el
                    .properties
                    .iter()
                    .any(|p| matches!(p, Property::Scalar(n, _) if n == axis))
                {
                    return Err(perr(
                        "PLY",
                        0,
                        format!("element vertex has no property {axis}"),
                    ));
                }
            }
        }
        if el.properties.is_empty() {
            // Nothing to read (binary) or one empty line each (ASCII): read past without
            // counting through a huge declared count.
            continue;
        }
        for i in 0..el.count {
            src.begin(&el.name, i)?;
            let mut xyz = [0.0; 3];
            let mut face: Vec<u32> = Vec::new();
            let mut region = Region::Fluid;
            for p in &el.properties {
                match p {
                    Property::Scalar(name, ty) => {
                        let v = src.value(*ty, name)?;
                        match (el.name.as_str(), name.as_str()) {
                            ("vertex", "x") => xyz[0] = v,
                            ("vertex", "y") => xyz[1] = v,
                            ("vertex", "z") => xyz[2] = v,
                            ("face", "region") => region = Region::from_code(v as i64),
                            _ => {}
                        }
                    }
                    Property::List(name, count_ty, item_ty) => {
                        let n = index(src.value(*count_ty, name)?, "list count")?;
                        let keep = el.name == "face"
                            && (name == "vertex_indices" || name == "vertex_index");
                        for _ in 0..n {
                            let v = src.value(*item_ty, name)?;
                            if keep {
                                face.push(index(v, "vertex index")?);
                            }
                        }
                    }
                }
            }
            match el.name.as_str() {
                "vertex" => positions.push(Vector3::new(xyz[0], xyz[1], xyz[2])),
                "face" if face.len() < 3 => {
                    return Err(perr(
                        "PLY",
                        0,
                        format!("face {i} has {} vertices, fewer than 3", face.len()),
                    ))
                }
                "face" => {
                    for j in 1..face.len() - 1 {
                        triangles.push([face[0], face[j], face[j + 1]]);
                        regions.push(region);
                    }
                }
                _ => {}
            }
        }
    }
    if positions.is_empty() || triangles.is_empty() {
        return Err(perr("PLY", 0, "no vertices or no faces"));
    }
    Surface::new(positions, triangles, regions)
}

/// Reads a PLY triangle mesh in any of the three encodings of format 1.0 (`ascii`,
/// `binary_little_endian`, `binary_big_endian`: what trimesh, Open3D and Blender write):
/// vertex `x y z` of any scalar type, face `vertex_indices` (or `vertex_index`) with any
/// integer count and index types, optional face property `region` (non-zero = solid). Other
/// elements and properties are read past; polygons with more than three vertices are split
/// into fans.
///
/// ```
/// // One tetrahedron in binary little-endian PLY: float vertices, uchar/int face lists.
/// let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n\
///     property float x\nproperty float y\nproperty float z\nelement face 4\n\
///     property list uchar int vertex_indices\nend_header\n".to_vec();
/// for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
///     p.iter().for_each(|c| ply.extend(c.to_le_bytes()));
/// }
/// for f in [[0i32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
///     ply.push(3);
///     f.iter().for_each(|v| ply.extend(v.to_le_bytes()));
/// }
/// let s = mesh::io::read_ply(&ply[..]).unwrap();
/// assert_eq!((s.n_vertices(), s.n_facets()), (4, 4));
/// assert!((s.volume() - 1.0 / 6.0).abs() < 1e-15);
/// ```
pub fn read_ply<R: BufRead>(mut r: R) -> Result<Surface> {
    let (encoding, elements, header_lines) = read_header(&mut r)?;
    match encoding {
        Encoding::Ascii => read_body(
            &elements,
            &mut AsciiSource {
                reader: r,
                line: header_lines,
                tokens: Vec::new(),
                next: 0,
            },
        ),
        Encoding::Binary { big_endian } => read_body(
            &elements,
            &mut BinarySource {
                reader: r,
                big_endian,
                at: String::new(),
            },
        ),
    }
}
