//! Files other tools read and write: the legacy VTK file read back by a reader written against
//! the VTK file-format specification, binary PLY as trimesh, Open3D and Blender write it, and
//! Surface Evolver datafiles (our own and a hand-written one).

use mesh::io::{read_fe, read_ply, write_fe, write_vtk, FeOptions, Field};
use mesh::{composite_vesicle, CompositeSpec, MeshError, Region, Surface};
use proptest::prelude::*;

fn composite() -> mesh::CompositeMesh {
    composite_vesicle(&CompositeSpec::new(1.4, 0.08, 1500)).unwrap()
}

/// A legacy VTK dataset as the specification's grammar defines it ("VTK File Formats",
/// Simple Legacy Formats): header, title, `ASCII`, `DATASET UNSTRUCTURED_GRID` with
/// `POINTS n dataType`, `CELLS n size` and `CELL_TYPES n`, then `POINT_DATA n` and
/// `CELL_DATA n` each followed by `SCALARS dataName dataType [numComp]` attributes with their
/// `LOOKUP_TABLE tableName` line. Written here from the specification, independently of the
/// crate's writer.
#[derive(Debug, Default)]
struct LegacyVtk {
    points: Vec<[f64; 3]>,
    cells: Vec<Vec<usize>>,
    cell_types: Vec<u32>,
    point_data: Vec<(String, String, Vec<f64>)>,
    cell_data: Vec<(String, String, Vec<f64>)>,
}

fn read_legacy_vtk(text: &str) -> LegacyVtk {
    let mut lines = text.lines();
    let version = lines.next().unwrap();
    assert!(
        version.starts_with("# vtk DataFile Version "),
        "header {version:?}"
    );
    let title = lines.next().unwrap();
    assert!(title.len() <= 256, "title longer than 256 characters");
    assert_eq!(lines.next().unwrap().trim(), "ASCII");
    let mut tok = lines.flat_map(str::split_whitespace).peekable();
    let mut next = || tok.next().expect("unexpected end of the file");
    let mut out = LegacyVtk::default();
    assert_eq!((next(), next()), ("DATASET", "UNSTRUCTURED_GRID"));
    assert_eq!(next(), "POINTS");
    let n: usize = next().parse().unwrap();
    assert!(["float", "double"].contains(&next()));
    for _ in 0..n {
        let p = [(); 3].map(|_| next().parse::<f64>().unwrap());
        out.points.push(p);
    }
    assert_eq!(next(), "CELLS");
    let (nc, size): (usize, usize) = (next().parse().unwrap(), next().parse().unwrap());
    let mut read = 0;
    for _ in 0..nc {
        let k: usize = next().parse().unwrap();
        out.cells
            .push((0..k).map(|_| next().parse().unwrap()).collect());
        read += k + 1;
    }
    assert_eq!(read, size, "CELLS size counts every integer of the list");
    assert_eq!(next(), "CELL_TYPES");
    assert_eq!(next().parse::<usize>().unwrap(), nc);
    out.cell_types = (0..nc).map(|_| next().parse().unwrap()).collect();
    let mut section: Option<(bool, usize)> = None;
    while let Some(word) = tok.next() {
        match word {
            "POINT_DATA" | "CELL_DATA" => {
                let m: usize = tok.next().unwrap().parse().unwrap();
                section = Some((word == "POINT_DATA", m));
            }
            "SCALARS" => {
                let (is_point, m) = section.expect("SCALARS outside POINT_DATA/CELL_DATA");
                let name = tok.next().unwrap().to_string();
                let ty = tok.next().unwrap().to_string();
                let mut comps = 1;
                if tok.peek() != Some(&"LOOKUP_TABLE") {
                    comps = tok.next().unwrap().parse().unwrap();
                }
                assert_eq!(tok.next(), Some("LOOKUP_TABLE"));
                tok.next().unwrap();
                let values: Vec<f64> = (0..m * comps)
                    .map(|_| tok.next().unwrap().parse().unwrap())
                    .collect();
                let list = if is_point {
                    &mut out.point_data
                } else {
                    &mut out.cell_data
                };
                list.push((name, ty, values));
            }
            other => panic!("unexpected keyword {other:?}"),
        }
    }
    out
}

#[test]
fn legacy_vtk_reads_back_by_the_specification_grammar() {
    let m = composite();
    let s = &m.surface;
    let h = s.mean_curvature_cotangent();
    let k = s.angle_deficits();
    let areas = s.facet_areas();
    let mut buf = Vec::new();
    let point = [
        Field {
            name: "mean_curvature",
            values: &h,
        },
        Field {
            name: "angle_deficit",
            values: &k,
        },
    ];
    let cell = [Field {
        name: "area",
        values: &areas,
    }];
    write_vtk(&mut buf, s, &point, &cell).unwrap();
    let vtk = read_legacy_vtk(&String::from_utf8(buf).unwrap());
    let positions: Vec<[f64; 3]> = s.positions().iter().map(|p| [p.x, p.y, p.z]).collect();
    assert_eq!(vtk.points, positions, "positions to the last bit");
    let cells: Vec<Vec<usize>> = s
        .triangles()
        .iter()
        .map(|t| t.iter().map(|&v| v as usize).collect())
        .collect();
    assert_eq!(vtk.cells, cells);
    assert!(vtk.cell_types.iter().all(|&t| t == 5), "VTK_TRIANGLE");
    let names = |d: &[(String, String, Vec<f64>)]| -> Vec<(String, String)> {
        d.iter().map(|(n, t, _)| (n.clone(), t.clone())).collect()
    };
    let pair = |n: &str, t: &str| (n.to_string(), t.to_string());
    assert_eq!(
        names(&vtk.point_data),
        [
            pair("vertex_class", "int"),
            pair("mean_curvature", "double"),
            pair("angle_deficit", "double")
        ]
    );
    assert_eq!(
        names(&vtk.cell_data),
        [pair("region", "int"), pair("area", "double")]
    );
    let classes: Vec<f64> = s
        .vertex_classes()
        .iter()
        .map(|c| f64::from(c.code()))
        .collect();
    let regions: Vec<f64> = s.regions().iter().map(|r| f64::from(r.code())).collect();
    assert_eq!(vtk.point_data[0].2, classes);
    assert_eq!(vtk.point_data[1].2, h);
    assert_eq!(vtk.point_data[2].2, k);
    assert_eq!(vtk.cell_data[0].2, regions);
    assert_eq!(vtk.cell_data[1].2, areas);
    assert!(regions.contains(&1.0) && regions.contains(&0.0));
}

#[test]
fn legacy_vtk_rejects_a_short_field_and_a_name_with_spaces() {
    let s = mesh::icosphere(1).unwrap();
    let h = s.mean_curvature_cotangent();
    let short = write_vtk(
        Vec::new(),
        &s,
        &[Field {
            name: "H",
            values: &h[1..],
        }],
        &[],
    );
    assert!(matches!(
        short,
        Err(MeshError::LengthMismatch {
            got: 41,
            expected: 42,
            ..
        })
    ));
    let spaced = write_vtk(
        Vec::new(),
        &s,
        &[Field {
            name: "mean curvature",
            values: &h,
        }],
        &[],
    );
    assert!(matches!(spaced, Err(MeshError::Parse { .. })));
}

/// How a binary PLY stores its numbers.
#[derive(Clone, Copy)]
enum Float {
    F32,
    F64,
}

#[derive(Clone, Copy)]
enum Index {
    /// `property list uchar int vertex_indices` (trimesh, Open3D).
    UcharInt,
    /// `property list uchar uint vertex_indices` (Blender).
    UcharUint,
    /// `property list int int vertex_index`.
    IntInt,
}

/// A hand-built binary PLY of `s`: vertex x y z (plus normals nx ny nz, which the reader
/// skips), face lists, a uchar `region`, and an extra `edge` element after the faces.
fn binary_ply(s: &Surface, big_endian: bool, float: Float, index: Index) -> Vec<u8> {
    let order = if big_endian {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let ft = match float {
        Float::F32 => "float",
        Float::F64 => "double",
    };
    let list = match index {
        Index::UcharInt => "list uchar int vertex_indices",
        Index::UcharUint => "list uchar uint vertex_indices",
        Index::IntInt => "list int int vertex_index",
    };
    let header = format!(
        "ply\nformat {order} 1.0\ncomment hand-built\nelement vertex {}\nproperty {ft} x\n\
         property {ft} y\nproperty {ft} z\nproperty float nx\nproperty float ny\nproperty float nz\n\
         element face {}\nproperty {list}\nproperty uchar region\nelement edge 1\n\
         property int vertex1\nproperty int vertex2\nend_header\n",
        s.n_vertices(),
        s.n_facets()
    );
    let mut b = header.into_bytes();
    let put4 = |b: &mut Vec<u8>, x: [u8; 4], y: [u8; 4]| b.extend(if big_endian { x } else { y });
    for p in s.positions() {
        for c in [p.x, p.y, p.z] {
            match float {
                Float::F32 => put4(&mut b, (c as f32).to_be_bytes(), (c as f32).to_le_bytes()),
                Float::F64 => b.extend(if big_endian {
                    c.to_be_bytes()
                } else {
                    c.to_le_bytes()
                }),
            }
        }
        for c in [0.0f32, 0.0, 1.0] {
            put4(&mut b, c.to_be_bytes(), c.to_le_bytes());
        }
    }
    for (t, r) in s.triangles().iter().zip(s.regions()) {
        match index {
            Index::IntInt => put4(&mut b, 3i32.to_be_bytes(), 3i32.to_le_bytes()),
            _ => b.push(3),
        }
        for &v in t {
            match index {
                Index::UcharUint => put4(&mut b, v.to_be_bytes(), v.to_le_bytes()),
                _ => put4(&mut b, (v as i32).to_be_bytes(), (v as i32).to_le_bytes()),
            }
        }
        b.push(r.code());
    }
    for v in [0i32, 1] {
        put4(&mut b, v.to_be_bytes(), v.to_le_bytes());
    }
    b
}

#[test]
fn binary_ply_reads_as_trimesh_open3d_and_blender_write_it() {
    let m = composite();
    let s = &m.surface;
    let as_f32: Vec<_> = s
        .positions()
        .iter()
        .map(|p| p.map(|c| f64::from(c as f32)))
        .collect();
    for big_endian in [false, true] {
        for float in [Float::F32, Float::F64] {
            for index in [Index::UcharInt, Index::UcharUint, Index::IntInt] {
                let bytes = binary_ply(s, big_endian, float, index);
                let back = read_ply(&bytes[..]).unwrap();
                match float {
                    Float::F32 => assert_eq!(back.positions(), &as_f32[..]),
                    Float::F64 => assert_eq!(back.positions(), s.positions()),
                }
                assert_eq!(back.triangles(), s.triangles());
                assert_eq!(back.regions(), s.regions());
            }
        }
    }
}

#[test]
fn binary_ply_splits_quads_and_reports_a_truncated_body() {
    // A cube of six quads, binary little endian, double vertices, uchar/int lists.
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let quads: [[i32; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty double x\n\
        property double y\nproperty double z\nelement face 6\n\
        property list uchar int vertex_indices\nend_header\n"
        .to_vec();
    corners
        .iter()
        .flatten()
        .for_each(|c| b.extend(c.to_le_bytes()));
    for q in quads {
        b.push(4);
        q.iter().for_each(|v| b.extend(v.to_le_bytes()));
    }
    let cube = read_ply(&b[..]).unwrap();
    assert_eq!(cube.n_facets(), 12);
    assert!((cube.volume() - 1.0).abs() < 1e-15);
    assert!((cube.area() - 6.0).abs() < 1e-15);
    let cut = read_ply(&b[..b.len() - 3]);
    match cut {
        Err(MeshError::Parse { message, .. }) => {
            assert!(message.contains("face 5"), "{message}")
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let wrong = read_ply(&b"ply\nformat binary_middle_endian 1.0\nend_header\n"[..]);
    assert!(matches!(wrong, Err(MeshError::Parse { line: 2, .. })));
    let float_list = read_ply(
        &b"ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\nend_header\n"
            [..],
    );
    assert!(matches!(float_list, Err(MeshError::Parse { line: 4, .. })));
}

#[test]
fn fe_write_then_read_gives_the_same_mesh() {
    let m = composite();
    let s = &m.surface;
    let opts = FeOptions {
        header: "quantity bend energy method star_perp_sq_mean_curvature global".into(),
        solid_facet_suffix: "lastic".into(),
        poisson_ratio: Some(0.4),
        body_suffix: "density 0".into(),
        ..Default::default()
    };
    let mut buf = Vec::new();
    write_fe(&mut buf, s, Some(&m.reference_positions), &opts).unwrap();
    let back = read_fe(&buf[..]).unwrap();
    assert_eq!(back.positions(), s.positions());
    assert_eq!(back.triangles(), s.triangles());
    assert_eq!(back.regions(), s.regions());
    assert!(back.regions().contains(&Region::Solid));
}

/// A small datafile in the style of Surface Evolver's `cube.fe` example: comments of both kinds,
/// attribute definitions, parameters, element attributes (`fixed`, `color`, `constraint`,
/// `density`), square faces, a `\`-continued line and a `read` section of commands.
const CUBE_FE: &str = r#"// cube.fe: a unit cube
/* element attributes
   and parameters are read past */
define facet attribute is_solid integer
parameter side = 1.0
constraint 1 formula: z = 0

vertices
1  0.0 0.0 0.0   constraint 1
2  1.0 0.0 0.0   fixed
3  1.0 1.0 0.0
4  0.0 1.0 0.0
5  0.0 0.0 1.0
6  1.0 0.0 1.0 /* top */
7  1.0 1.0 1.0
8  0.0 1.0 1.0

EDGES  // upper case, as Evolver allows
1  1 2
2  2 3
3  3 4
4  4 1
5  5 6
6  6 7
7  7 8
8  8 5
9  1 5   color red
10 2 6
11 3 7
12 4 8

faces
1   1 10 -5  -9  is_solid 1
2   2 11 -6 -10  color green
3   3 12 -7 -11 \
    density 2
4   4  9 -8 -12
5   5  6  7   8
6  -4 -3 -2  -1  is_solid 0

bodies
1   1 2 3 4 5 6  volume 1

read
vertices // a command, not a section
refine edges where length > 0.5
"#;

#[test]
fn fe_reads_a_hand_written_cube_with_comments_and_attributes() {
    let cube = read_fe(CUBE_FE.as_bytes()).unwrap();
    assert_eq!(cube.n_vertices(), 8);
    assert_eq!(cube.n_facets(), 12);
    assert!((cube.volume() - 1.0).abs() < 1e-15);
    assert!((cube.area() - 6.0).abs() < 1e-15);
    let solid = cube
        .regions()
        .iter()
        .filter(|&&r| r == Region::Solid)
        .count();
    assert_eq!(solid, 2, "face 1's two triangles");
    assert_eq!(cube.regions()[0], Region::Solid);
    // Errors name the line.
    let bad_edge = CUBE_FE.replace("12 4 8", "12 4 80");
    match read_fe(bad_edge.as_bytes()) {
        Err(MeshError::Parse { line, message, .. }) => {
            assert_eq!(line, 30);
            assert!(message.contains("vertex 80"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let open_loop = CUBE_FE.replace("5   5  6  7   8", "5   5  6  8   7");
    assert!(matches!(
        read_fe(open_loop.as_bytes()),
        Err(MeshError::Parse { line: 38, .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Bad input is an error, never a panic or a hang: any prefix of a binary PLY or of a
    /// datafile, with any byte changed.
    #[test]
    fn damaged_ply_and_fe_files_are_errors_not_panics(
        cut in 0.0f64..1.0,
        at in 0.0f64..1.0,
        byte in any::<u8>(),
    ) {
        let s = mesh::icosphere(1).unwrap();
        let mut fe = Vec::new();
        write_fe(&mut fe, &s, None, &FeOptions::default()).unwrap();
        for file in [binary_ply(&s, false, Float::F32, Index::UcharInt), fe, CUBE_FE.as_bytes().to_vec()] {
            let mut damaged = file[..(cut * file.len() as f64) as usize].to_vec();
            if !damaged.is_empty() {
                let k = ((at * damaged.len() as f64) as usize).min(damaged.len() - 1);
                damaged[k] = byte;
            }
            let _ = read_ply(&damaged[..]);
            let _ = read_fe(&damaged[..]);
        }
    }
}

#[test]
fn a_huge_element_without_properties_is_read_past_and_an_empty_mesh_is_an_error() {
    let tetra = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
        property float z\nelement junk 18446744073709551615\nelement face 4\n\
        property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n\
        3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    assert_eq!(read_ply(tetra.as_bytes()).unwrap().n_facets(), 4);
    let empty = b"ply\nformat binary_big_endian 1.0\nelement vertex 0\nproperty float x\n\
        property float y\nproperty float z\nend_header\n";
    assert!(matches!(read_ply(&empty[..]), Err(MeshError::Parse { .. })));
}
