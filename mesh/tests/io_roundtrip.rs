//! Mesh I/O: PLY round trip, OBJ and VTK XML, a Surface Evolver datafile that `evolver-nox-d`
//! loads with the same facet count, area, volume and bending energy, and Surface Evolver's own
//! dump of a refined surface read back by `read_fe`.

use mesh::io::{read_fe, read_obj, read_ply, write_fe, write_ply, write_vtu, FeOptions, Field};
use mesh::{composite_vesicle, geometry, icosphere, CompositeSpec, Surface};

fn composite() -> mesh::CompositeMesh {
    composite_vesicle(&CompositeSpec::new(2.1, 0.04, 2000)).unwrap()
}

#[test]
fn ply_write_then_read_gives_the_same_mesh() {
    let m = composite();
    let s = &m.surface;
    let h = s.mean_curvature_star_perp();
    let k = s.angle_deficits();
    let areas = s.facet_areas();
    let mut buf = Vec::new();
    write_ply(
        &mut buf,
        s,
        &[
            Field {
                name: "H",
                values: &h,
            },
            Field {
                name: "K",
                values: &k,
            },
        ],
        &[Field {
            name: "area",
            values: &areas,
        }],
    )
    .unwrap();
    let back = read_ply(&buf[..]).unwrap();
    assert_eq!(back.positions(), s.positions());
    assert_eq!(back.triangles(), s.triangles());
    assert_eq!(back.regions(), s.regions());
    assert_eq!(back.vertex_classes(), s.vertex_classes());
}

#[test]
fn obj_reader_accepts_index_forms_and_rejects_bad_indices() {
    let s = icosphere(2).unwrap();
    let mut text = String::new();
    for p in s.positions() {
        text += &format!("v {:.17e} {:.17e} {:.17e}\n", p.x, p.y, p.z);
    }
    for (i, t) in s.triangles().iter().enumerate() {
        if i % 2 == 0 {
            text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        } else {
            let n = s.n_vertices() as i64;
            let neg = |v: u32| v as i64 - n;
            text += &format!("f {}/1/1 {}//2 {}\n", t[0] + 1, t[1] + 1, neg(t[2]));
        }
    }
    let back = read_obj(text.as_bytes()).unwrap();
    assert_eq!(back.positions(), s.positions());
    assert_eq!(back.triangles(), s.triangles());
    assert!(matches!(
        read_obj("v 0 0 0\nf 1 2 3\n".as_bytes()),
        Err(mesh::MeshError::Parse {
            format: "OBJ",
            line: 2,
            ..
        })
    ));
}

/// The numbers inside the `DataArray` whose opening tag contains `key`.
fn data_array(text: &str, key: &str) -> Vec<f64> {
    let start = text
        .find(key)
        .unwrap_or_else(|| panic!("no DataArray with {key}"));
    let body = &text[start..];
    let open = body.find('>').unwrap() + 1;
    let close = body.find("</DataArray>").unwrap();
    body[open..close]
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

#[test]
fn vtu_carries_points_triangles_and_fields_exactly() {
    let m = composite();
    let s = &m.surface;
    let h = s.mean_curvature_cotangent();
    let areas = s.facet_areas();
    let mut buf = Vec::new();
    write_vtu(
        &mut buf,
        s,
        &[Field {
            name: "H",
            values: &h,
        }],
        &[Field {
            name: "area",
            values: &areas,
        }],
    )
    .unwrap();
    let text = String::from_utf8(buf).unwrap();
    assert!(text.starts_with("<?xml") && text.trim_end().ends_with("</VTKFile>"));
    assert_eq!(
        text.matches("<DataArray").count(),
        text.matches("</DataArray>").count()
    );
    assert!(text.contains(&format!(
        r#"<Piece NumberOfPoints="{}" NumberOfCells="{}">"#,
        s.n_vertices(),
        s.n_facets()
    )));
    // Positions and values to the last bit (17 significant digits), connectivity, offsets, types.
    let p = data_array(&text, r#"NumberOfComponents="3""#);
    let expected: Vec<f64> = s.positions().iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    assert_eq!(p, expected);
    assert_eq!(data_array(&text, r#"Name="H""#), h);
    assert_eq!(data_array(&text, r#"Name="area""#), areas);
    let conn = data_array(&text, r#"Name="connectivity""#);
    let tri: Vec<f64> = s.triangles().iter().flatten().map(|&v| v as f64).collect();
    assert_eq!(conn, tri);
    let offsets = data_array(&text, r#"Name="offsets""#);
    assert_eq!(offsets.len(), s.n_facets());
    assert_eq!(offsets.last().copied(), Some(3.0 * s.n_facets() as f64));
    assert!(data_array(&text, r#"Name="types""#)
        .iter()
        .all(|&t| t == 5.0));
    let regions = data_array(&text, r#"Name="region""#);
    assert_eq!(
        regions.iter().filter(|&&r| r == 1.0).count(),
        s.regions()
            .iter()
            .filter(|&&r| r == mesh::Region::Solid)
            .count()
    );
    // Bad input: a short field, a name with markup.
    let short = write_vtu(
        Vec::new(),
        s,
        &[Field {
            name: "H",
            values: &h[1..],
        }],
        &[],
    );
    assert!(matches!(short, Err(mesh::MeshError::LengthMismatch { .. })));
    let markup = write_vtu(
        Vec::new(),
        s,
        &[Field {
            name: "a<b",
            values: &h,
        }],
        &[],
    );
    assert!(matches!(markup, Err(mesh::MeshError::Parse { .. })));
}

fn evolver() -> Option<elastic::evolver::Evolver> {
    elastic::evolver::Evolver::find().ok()
}

/// Loads `fe` in Surface Evolver and prints facet count, area, volume and the given quantities.
fn run_evolver(
    ev: &elastic::evolver::Evolver,
    fe: &str,
    quantities: &[&str],
    tag: &str,
) -> Vec<f64> {
    let dir = std::env::temp_dir().join(format!("mesh_fe_{}_{tag}", std::process::id()));
    let mut cmds = String::from("print facet_count\nprint total_area\nprint body[1].volume\n");
    for q in quantities {
        cmds += &format!("print {q}.value\n");
    }
    cmds += "quit\n";
    let out = ev
        .run(&elastic::evolver::Job {
            dir: &dir,
            datafile: fe,
            script: &cmds,
            cpu_budget: Some(std::time::Duration::from_secs(60)),
        })
        .unwrap();
    let values = elastic::evolver::parse::bare_numbers(&out.text);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(
        values.len(),
        3 + quantities.len(),
        "Surface Evolver output:\n{}",
        out.text
    );
    values
}

fn bending_star_perp(s: &Surface) -> f64 {
    // Σ h² A_star / 3 with h = ½ F·N/N·N (eq S6; Surface Evolver's star_perp_sq_mean_curvature).
    let h = s.mean_curvature_star_perp();
    let mut a = vec![0.0; s.n_vertices()];
    geometry::vertex_star_areas(s.positions(), s.topology(), &mut a);
    h.iter().zip(&a).map(|(h, a)| h * h * a / 3.0).sum()
}

#[test]
fn fe_datafile_loads_in_surface_evolver_with_same_geometry() {
    let Some(exe) = evolver() else {
        eprintln!("SKIPPED: evolver-nox-d not found on PATH (apt-get install evolver-nox)");
        return;
    };
    let header = "quantity lastic energy method linear_elastic\n\
                  quantity bend energy method star_perp_sq_mean_curvature global\n";
    let sphere = icosphere(3).unwrap();
    let comp = composite();
    for (tag, s, reference) in [
        ("sphere", &sphere, None),
        (
            "composite",
            &comp.surface,
            Some(&comp.reference_positions[..]),
        ),
    ] {
        let opts = FeOptions {
            header: header.to_string(),
            solid_facet_suffix: "lastic".to_string(),
            poisson_ratio: Some(0.4),
            ..Default::default()
        };
        let mut buf = Vec::new();
        write_fe(&mut buf, s, reference, &opts).unwrap();
        let v = run_evolver(
            &exe,
            &String::from_utf8(buf).unwrap(),
            &["lastic", "bend"],
            tag,
        );
        assert_eq!(v[0] as usize, s.n_facets(), "{tag}: facet count");
        assert!(
            (v[1] - s.area()).abs() < 1e-12 * s.area(),
            "{tag}: area {} vs {}",
            v[1],
            s.area()
        );
        assert!(
            (v[2] - s.volume()).abs() < 1e-12 * s.volume(),
            "{tag}: volume"
        );
        // Unstrained reference: zero strain energy.
        assert!(v[3].abs() < 1e-20, "{tag}: linear_elastic {}", v[3]);
        // Same discrete mean curvature as Surface Evolver.
        let e = bending_star_perp(s);
        assert!(
            (v[4] - e).abs() < 1e-9 * e,
            "{tag}: star_perp {} vs {e}",
            v[4]
        );
    }
}

#[test]
fn fe_reader_reads_surface_evolvers_own_dump_of_a_refined_surface() {
    let Some(exe) = evolver() else {
        eprintln!("SKIPPED: evolver-nox-d not found on PATH (apt-get install evolver-nox)");
        return;
    };
    // Our datafile, refined once by Surface Evolver (every facet into four, new vertex and edge
    // numbers, its own comments and attributes) and dumped in its own syntax.
    let m = composite_vesicle(&CompositeSpec::new(1.4, 0.04, 1000)).unwrap();
    let mut fe = Vec::new();
    write_fe(
        &mut fe,
        &m.surface,
        Some(&m.reference_positions),
        &FeOptions::default(),
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("mesh_fe_dump_{}", std::process::id()));
    let dump = dir.join("dump.fe");
    let cmds = format!(
        "r\ndump \"{}\"\nprint facet_count\nprint total_area\nprint body[1].volume\n\
         print sum(facet where is_solid == 1, area)\nquit\n",
        dump.display()
    );
    let fe = String::from_utf8(fe).unwrap();
    let out = exe
        .run(&elastic::evolver::Job {
            dir: &dir,
            datafile: &fe,
            script: &cmds,
            cpu_budget: Some(std::time::Duration::from_secs(60)),
        })
        .unwrap();
    let text = out.text.clone();
    let v = elastic::evolver::parse::bare_numbers(&text);
    assert_eq!(v.len(), 4, "Surface Evolver output:\n{text}");
    let back = read_fe(std::io::BufReader::new(std::fs::File::open(&dump).unwrap())).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(back.n_facets(), 4 * m.surface.n_facets());
    assert_eq!(back.n_facets(), v[0] as usize);
    // The dump prints 15 significant digits.
    assert!(
        (back.area() - v[1]).abs() < 1e-12 * v[1],
        "area {} vs {}",
        back.area(),
        v[1]
    );
    assert!((back.volume() - v[2]).abs() < 1e-12 * v[2], "volume");
    let solid = back.region_area(mesh::Region::Solid);
    assert!(
        (solid - v[3]).abs() < 1e-12 * v[3],
        "solid area {solid} vs {}",
        v[3]
    );
    back.topology().check_sphere().unwrap();
}
