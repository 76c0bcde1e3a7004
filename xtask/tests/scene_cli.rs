//! The scene runner as a user meets it: the binary, real files, exit codes and messages.

mod common;

use common::*;

use std::process::Command;

fn xtask() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_xtask"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).arg("scene");
    c
}

/// Writes `text` to a fresh scene file and runs it with `--json`.
fn run_text(name: &str, text: &str) -> std::process::Output {
    let dir = std::env::temp_dir().join(format!("xtask-scene-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    xtask().arg(&path).arg("--json").output().unwrap()
}

/// Runs the example scene `name` with `--json`, asserts success and parses the output.
fn scene_json(name: &str) -> serde_json::Value {
    scene_json_with(name, &[])
}

/// As [`scene_json`], with `extra` arguments after `--json`.
fn scene_json_with(name: &str, extra: &[&std::ffi::OsStr]) -> serde_json::Value {
    let out = xtask()
        .arg(scenes_dir().join(name))
        .arg("--json")
        .args(extra)
        .output()
        .unwrap();
    assert_success(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn assert_bad(out: &std::process::Output, needles: &[&str]) {
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit code; stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "no partial output on stdout");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
}

/// The README's example: `cargo xtask scene scenes/si-example-50wt.toml --json` gives the SI section 2 numbers.
#[test]
fn readme_scene_example_reproduces_si_example() {
    let v = scene_json("si-example-50wt.toml");
    let points = v["phase"]["points"].as_array().unwrap();
    let p34 = points.iter().find(|p| p["temperature_c"] == 34.0).unwrap();
    assert!((p34["fluid_mole_fraction"].as_f64().unwrap() - 0.432).abs() < 0.005);
    assert!((p34["solid_area_fraction"].as_f64().unwrap() - 0.12).abs() < 0.01);
    assert!((p34["equilibrium_area"].as_f64().unwrap() - 0.95).abs() < 0.005);
    assert!(p34["d_solid_area_fraction_dt"].as_f64().unwrap() < 0.0);
    assert!(v["phase"]["liquidus_temperature_c"].as_f64().unwrap() > 36.0);
    // Only the requested stage ran.
    assert_eq!(v.as_object().unwrap().len(), 1);
}

#[test]
fn every_example_scene_runs() {
    // A fresh working directory: scenes that write results (the selection sweep's
    // resumable CSV) must not find a previous run's file, nor leave one in the tree.
    let work = std::env::temp_dir().join(format!("xtask-example-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&work).unwrap();
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let out = xtask().current_dir(&work).arg(&path).output().unwrap();
            assert!(
                out.status.success(),
                "{}: {}",
                path.display(),
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(!out.stdout.is_empty());
        }
    }
    std::fs::remove_dir_all(&work).unwrap();
}

/// z ≥ y_A = 0.95: no two-phase region on this tie line.
#[test]
fn composition_at_solidus_is_rejected() {
    let out = run_text(
        "z.toml",
        "[membrane]\ndppc_mole_fraction = 0.95\n[phase]\ntemperatures_c = [30.0]\n",
    );
    assert_bad(&out, &["membrane.dppc_mole_fraction", "0.95", "(0, 0.95)"]);
    let out = run_text(
        "w.toml",
        "[membrane]\ndppc_wt_percent = 96.0\n[phase]\ntemperatures_c = [30.0]\n",
    );
    assert_bad(&out, &["membrane.dppc_wt_percent", "96", "solidus"]);
}

/// A string where a number belongs: the TOML error names the key, the line and the column.
#[test]
fn string_for_number_is_rejected_with_line_and_column() {
    let out = run_text(
        "s.toml",
        "[membrane]\ndppc_wt_percent = \"fifty\"\n[phase]\ntemperatures_c = [30.0]\n",
    );
    assert_bad(
        &out,
        &["line 2", "column", "dppc_wt_percent", "invalid type"],
    );
}

#[test]
fn unknown_key_is_rejected() {
    let out = run_text(
        "u.toml",
        "[membrane]\ndppc_wt_percent = 50.0\ncholesterol = 0.1\n[phase]\ntemperatures_c = [30.0]\n",
    );
    assert_bad(&out, &["unknown field `cholesterol`", "dppc_wt_percent"]);
    let out = run_text("u2.toml", "[membrane]\ndppc_wt_percent = 50.0\n[phses]\n");
    assert_bad(&out, &["unknown field `phses`"]);
}

#[test]
fn missing_or_double_composition_is_rejected() {
    assert_bad(
        &run_text("m.toml", "[membrane]\n[phase]\ntemperatures_c = [30.0]\n"),
        &["missing composition"],
    );
    assert_bad(
        &run_text(
            "d.toml",
            "[membrane]\ndppc_wt_percent = 50.0\ndppc_mole_fraction = 0.5\n[phase]\ntemperatures_c = [30.0]\n",
        ),
        &["exactly one"],
    );
    assert_bad(
        &run_text("n.toml", "[phase]\ntemperatures_c = [30.0]\n"),
        &["`membrane`", "[phase] needs a `[membrane]` section"],
    );
}

#[test]
fn temperature_outside_the_model_is_rejected() {
    let out = run_text(
        "t.toml",
        "[membrane]\ndppc_wt_percent = 30.0\n[phase]\ntemperatures_c = [30.0, 10.0]\n",
    );
    assert_bad(&out, &["phase.temperatures_c[1]", "10", "16.90"]);
    let out = run_text(
        "nan.toml",
        "[membrane]\ndppc_wt_percent = nan\n[phase]\ntemperatures_c = [30.0]\n",
    );
    assert_bad(&out, &["membrane.dppc_wt_percent", "NaN"]);
    // The paper polynomial refuses the range where it is negative.
    let out = run_text(
        "p.toml",
        "[membrane]\ndppc_wt_percent = 30.0\nliquidus = \"paper-polynomial\"\n[phase]\ntemperatures_c = [19.5]\n",
    );
    assert_bad(&out, &["phase.temperatures_c[0]", "19.5", "21.30"]);
}

#[test]
fn missing_liquidus_file_is_rejected() {
    let out = run_text(
        "f.toml",
        "[membrane]\ndppc_wt_percent = 50.0\nliquidus_csv = \"nope.csv\"\n[phase]\ntemperatures_c = [30.0]\n",
    );
    assert_bad(&out, &["membrane.liquidus_csv", "nope.csv", "no such file"]);
}

#[test]
fn unknown_liquidus_model_is_rejected() {
    let out = run_text(
        "l.toml",
        "[membrane]\ndppc_wt_percent = 50.0\nliquidus = \"spline\"\n",
    );
    assert_bad(
        &out,
        &["unknown variant `spline`", "monotone", "paper-polynomial"],
    );
}

/// The tension stage: JSON keys of the issue, k'' of eq 6 for 30 µm, and the history rows.
#[test]
fn tension_scene_reports_the_required_keys() {
    let v = scene_json("figure5-30um-30wt.toml");
    let t = &v["tension"];
    for key in [
        "k_double_prime_per_s",
        "liquidus_entry_temperature_c",
        "tension_at_entry_mn_per_m",
        "peak_tension_mn_per_m",
        "peak_temperature_c",
        "final_tension_mn_per_m",
        "max_tension_mn_per_m",
        "delta_t_max_eq7_k",
        "tau_max_eq9_mn_per_m",
        "steps",
        "rhs_evaluations",
        "history",
    ] {
        assert!(t.get(key).is_some(), "missing `{key}` in {t}");
    }
    // Eq 6: k'' = 0.0013 /s for D = 30 µm (paper's digits).
    assert!((t["k_double_prime_per_s"].as_f64().unwrap() - 0.0013).abs() < 5e-5);
    let rows = t["history"].as_array().unwrap();
    assert!(rows.len() >= 91);
    for key in [
        "time_s",
        "temperature_c",
        "solid_area_fraction",
        "tension_mn_per_m",
    ] {
        assert!(rows[1].get(key).is_some(), "history row lacks `{key}`");
    }
    // The phase stage was not asked for and did not run.
    assert!(v.get("phase").is_none());
}

#[test]
fn bad_tension_inputs_are_rejected() {
    let base = "[membrane]\ndppc_wt_percent = 50.0\n";
    let cases: [(&str, &[&str]); 7] = [
        (
            "[vesicle]\ndiameter_um = -5.0\n[cooling]\n",
            &["vesicle.diameter_um", "-5", "(0, 10000]"],
        ),
        (
            "[cooling]\nrate_c_per_min = 0.3\n",
            &["vesicle.diameter_um", "missing"],
        ),
        (
            "[vesicle]\ndiameter_um = 30.0\n[cooling]\nend_c = 25.0\nhold_c = 38.0\n",
            &["cooling.hold_c", "not both"],
        ),
        (
            "[vesicle]\ndiameter_um = 30.0\n[cooling]\nend_c = 45.0\n",
            &["cooling.end_c", "below cooling.start_c"],
        ),
        (
            "[vesicle]\ndiameter_um = 30.0\n[cooling]\nrate_c_per_min = 0.0\n",
            &["cooling.rate_c_per_min", "(0, 1000)"],
        ),
        (
            "[vesicle]\ndiameter_um = 30.0\n[tension]\nmethod = \"euler\"\n",
            &["tension.method", "rodas4"],
        ),
        (
            "[vesicle]\ndiameter_um = 30.0\n[tension]\nrtol = 1.0\n",
            &["tension.rtol", "[0.0000000000001, 0.01]"],
        ),
    ];
    for (i, (extra, needles)) in cases.iter().enumerate() {
        let out = run_text(&format!("bad-tension-{i}.toml"), &format!("{base}{extra}"));
        assert_bad(&out, needles);
    }
}

/// A fluid vesicle (φs = 0) at v̄ = 0.9 relaxes to the prolate shape: the `"vesicle"` JSON keys, a converged
/// Newton step, a positive lowest eigenvalue, and the mesh written for ParaView.
#[test]
fn fluid_vesicle_scene_converges_and_writes_the_mesh() {
    let mesh_out = std::env::temp_dir().join(format!("xtask-prolate-{}.vtk", std::process::id()));
    let v = scene_json_with(
        "fluid-vesicle-prolate.toml",
        &["--mesh-out".as_ref(), mesh_out.as_os_str()],
    );
    let ves = &v["vesicle"];
    for key in [
        "energy_over_8pi_b",
        "bending_fluid_over_8pi_b",
        "bending_solid_over_8pi_b",
        "strain_over_8pi_b",
        "reduced_volume",
        "solid_area_fraction",
        "solid_gaussian_curvature",
        "lowest_eigenvalue",
        "iterations",
        "facets",
        "seconds",
    ] {
        assert!(ves.get(key).is_some(), "missing `{key}` in {ves}");
    }
    // Prolate fluid vesicle at v̄ = 0.9: E/(8πB) ≈ 1.19 (Helfrich; 1.1927 on 1280 facets, 1.1904 on 5120).
    let e = ves["energy_over_8pi_b"].as_f64().unwrap();
    assert!((e - 1.19).abs() < 0.01, "{e}");
    assert!((ves["reduced_volume"].as_f64().unwrap() - 0.9).abs() < 1e-9);
    assert!(ves["newton_step"].as_f64().unwrap() < 1e-9);
    assert!(ves["lowest_eigenvalue"].as_f64().unwrap() > 0.0);
    let vtk = std::fs::read_to_string(&mesh_out).unwrap();
    assert!(vtk.starts_with("# vtk DataFile") && vtk.contains("DATASET UNSTRUCTURED_GRID"));
    std::fs::remove_file(&mesh_out).unwrap();
    // The issue's `--mesh-out FILE.vtu`: the same mesh as VTK XML.
    let vtu_out = mesh_out.with_extension("vtu");
    scene_json_with(
        "fluid-vesicle-prolate.toml",
        &["--mesh-out".as_ref(), vtu_out.as_os_str()],
    );
    let vtu = std::fs::read_to_string(&vtu_out).unwrap();
    assert!(vtu.starts_with("<?xml") && vtu.contains(r#"type="UnstructuredGrid""#));
    for (name, _) in xtask::mesh_out::VERTEX_FIELDS {
        assert!(vtu.contains(&format!(r#"Name="{name}""#)), "{name}");
        assert!(vtk.contains(&format!("SCALARS {name} double 1")), "{name}");
    }
    std::fs::remove_file(&vtu_out).unwrap();
    // A name without a mesh extension gets `.vtu`, the default format.
    let bare = mesh_out.with_extension("");
    scene_json_with(
        "fluid-vesicle-prolate.toml",
        &["--mesh-out".as_ref(), bare.as_os_str()],
    );
    assert!(!bare.exists());
    let default = mesh_out.with_extension("vtu");
    let vtu = std::fs::read_to_string(&default).unwrap();
    assert!(vtu.contains(r#"Name="bending_energy_density_b_per_r2""#));
    std::fs::remove_file(&default).unwrap();
}

/// `[mesh] refinements`: the base mesh and a uniformly refined one (s = 1.5, about 2.25 times the facets), and the
/// Richardson estimate of the mesh-convergence check (order 2 with two levels) in the JSON.
#[test]
fn refinements_give_a_richardson_error_bar() {
    let v = scene_json("composite-vesicle-convergence.toml");
    let c = &v["vesicle"]["mesh_convergence"];
    let levels = c["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2, "{c}");
    let f = |i: usize, k: &str| levels[i][k].as_f64().unwrap();
    assert_eq!(f(0, "refinement"), 1.0);
    assert_eq!(f(1, "refinement"), 1.5);
    assert!((f(0, "outline_edge") / f(1, "outline_edge") - 1.5).abs() < 1e-12);
    let ratio = f(1, "facets") / f(0, "facets");
    assert!((1.8..2.8).contains(&ratio), "facet ratio {ratio}");
    // The base level is the scene's own result.
    assert_eq!(
        f(0, "energy_over_8pi_b"),
        v["vesicle"]["energy_over_8pi_b"].as_f64().unwrap()
    );
    // Order 2 over h = h0/s: E∞ = E₂ + (E₂ − E₁)/(1.5² − 1), error at least |E₂ − E₁|.
    let (e1, e2) = (f(0, "energy_over_8pi_b"), f(1, "energy_over_8pi_b"));
    assert!(c["observed_order"].is_null());
    assert_eq!(c["order"].as_f64().unwrap(), 2.0);
    let e_inf = c["extrapolated_energy_over_8pi_b"].as_f64().unwrap();
    assert!((e_inf - (e2 + (e2 - e1) / 1.25)).abs() < 1e-12, "{e_inf}");
    assert!(c["energy_error_estimate"].as_f64().unwrap() >= (e2 - e1).abs());
    // Without refinements the key is absent.
    let v = scene_json("fluid-vesicle-prolate.toml");
    assert!(v["vesicle"].get("mesh_convergence").is_none());
}

#[test]
fn bad_vesicle_inputs_are_rejected() {
    let base = "[membrane]\ndppc_wt_percent = 50.0\n";
    let composite =
        "[vesicle]\nreduced_volume = 0.99\n[domain]\nsolid_area_fraction = 0.02\n[mesh]\n";
    let refinements = [
        (
            "[vesicle]\nreduced_volume = 0.9\n[mesh]\nrefinements = [2.0]\n".to_string(),
            "solid_area_fraction > 0",
        ),
        (format!("{composite}refinements = [0.5]\n"), "(1, 5]"),
        (
            format!("{composite}refinements = [2.0, 1.5]\n"),
            "increasing",
        ),
        (
            format!("{composite}refinements = [1.5, 2.0, 3.0]\n"),
            "one or two",
        ),
        (
            format!("{composite}facets = 100000\nrefinements = [2.0]\n"),
            "200000",
        ),
    ];
    for (i, (extra, needle)) in refinements.iter().enumerate() {
        let out = run_text(
            &format!("bad-refinement-{i}.toml"),
            &format!("{base}{extra}"),
        );
        assert_bad(&out, &["mesh.refinements", needle]);
    }
    let cases: [(&str, &[&str]); 5] = [
        (
            "[vesicle]\nreduced_volume = 1.0\n",
            &["vesicle.reduced_volume", "(0, 1)"],
        ),
        (
            "[vesicle]\nreduced_volume = 0.99\n[domain]\nsolid_area_fraction = 0.5\n",
            &["domain.solid_area_fraction", "[0, 0.3]"],
        ),
        (
            "[vesicle]\nreduced_volume = 0.99\n[domain]\nalpha = 4.0\nsolid_area_fraction = 0.02\n",
            &["domain.alpha", "[1, 3.5]"],
        ),
        (
            "[domain]\nsolid_area_fraction = 0.02\n",
            &["vesicle.reduced_volume", "missing"],
        ),
        (
            "[vesicle]\nreduced_volume = 0.99\n[elasticity]\npoisson_ratio = 0.5\n",
            &["elasticity.poisson_ratio", "(-1, 0.5)"],
        ),
    ];
    for (i, (extra, needles)) in cases.iter().enumerate() {
        let out = run_text(&format!("bad-vesicle-{i}.toml"), &format!("{base}{extra}"));
        assert_bad(&out, needles);
    }
    let path = std::env::temp_dir()
        .join(format!("xtask-scene-tests-{}", std::process::id()))
        .join("ok.toml");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, format!("{base}[vesicle]\nreduced_volume = 0.9\n")).unwrap();
    let out = xtask()
        .arg(&path)
        .args(["--mesh-out", "relaxed.stl"])
        .output()
        .unwrap();
    assert_bad(&out, &["--mesh-out", "relaxed.stl", ".vtk"]);
}
