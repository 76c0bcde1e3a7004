//! `cargo xtask reproduce-figures` as a user runs it.

mod common;

use common::*;

use std::process::Command;

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

#[test]
fn reproduce_figures_writes_data_and_report() {
    // The phase, tension and mesh stages (seconds); the minimisation sweep behind
    // Figures 3, 4, S3 and S4 (minutes) is exercised by `sweep_cli.rs`.
    let dir = std::env::temp_dir().join(format!("xtask-repro-{}", std::process::id()));
    let out = xtask()
        .args([
            "reproduce-figures",
            "--only",
            "fig1b,fig1c,fig5,fig2,figS5,work-precision,evolver",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert_success(&out);
    let csv = std::fs::read_to_string(dir.join("fig1c_phase.csv")).unwrap();
    assert!(csv.starts_with("dppc_wt_percent,temperature_c,solid_area_fraction,equilibrium_area\n"));
    assert_eq!(csv.lines().count(), 1 + 3 * 361);
    let fig5 = std::fs::read_to_string(dir.join("fig5_tension.csv")).unwrap();
    assert!(fig5.starts_with(
        "diameter_um,dppc_wt_percent,time_s,temperature_c,solid_area_fraction,tension_mn_per_m\n"
    ));
    assert!(std::fs::read_to_string(dir.join("fig2_tension_grid.csv"))
        .unwrap()
        .starts_with(
            "dppc_wt_percent,diameter_um,solid_area_fraction,temperature_c,tension_mn_per_m\n"
        ));
    for stem in [
        "fig1b_liquidus",
        "fig1c_phase",
        "fig5_tension",
        "fig2_tension_contours",
    ] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{stem}.png is a PNG");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("<text") && svg.contains("Figure"),
            "{stem}.svg has labels"
        );
    }
    // The Figure S5 meshes as VTK XML beside the pictures, with the labels and every mesh field.
    for alpha in ["1.0", "1.4", "2.1", "3.5"] {
        let name = format!("figS5_alpha{alpha}_phi0.08.vtu");
        let vtu = std::fs::read_to_string(dir.join(&name)).unwrap();
        assert!(vtu.contains(r#"Name="region""#), "{name}");
        for (field, _) in xtask::mesh_out::VERTEX_FIELDS {
            assert!(
                vtu.contains(&format!(r#"Name="{field}""#)),
                "{name}: {field}"
            );
        }
    }
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    assert!(report.contains("x_A at 34 °C"));
    assert!(report.contains("k'' (1/s), D = 30 µm"));
    // Every Figure 5 statement holds on the computed curves.
    assert!(
        report.contains("Figure 5 statements") && !report.contains("| **no** |"),
        "{report}"
    );
    // No temporary files are left behind.
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains(".tmp-"), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unwritable_output_folder_is_reported_before_computing() {
    // A path below a regular file can never be created, even as root.
    let file = std::env::temp_dir().join(format!("xtask-not-a-dir-{}", std::process::id()));
    std::fs::write(&file, b"x").unwrap();
    let out = xtask()
        .args(["reproduce-figures", "--out"])
        .arg(file.join("figs"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("output folder cannot be used"), "{err}");
    assert!(!err.contains("[fig1c]"), "nothing was computed: {err}");
    std::fs::remove_file(&file).unwrap();
}

#[test]
fn unknown_figure_is_a_usage_error() {
    let out = xtask()
        .args(["reproduce-figures", "--only", "fig9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown figure `fig9`"));
}

/// The figures built on the Figure 3 sweep (3, 4, S4 and the predicted Figure 2) from a finished quick sweep: the
/// results file of a real quick run (`tests/data/quick_fig3_sweep.csv`, written by this code, and one of its
/// continuation states) is put where the run resumes, so no point is recomputed and the test takes seconds.
#[test]
fn sweep_figures_and_the_predicted_processing_space_from_a_finished_sweep() {
    let dir = std::env::temp_dir().join(format!("xtask-repro-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/quick_fig3_sweep.csv");
    std::fs::copy(&fixture, dir.join("fig3_sweep.csv")).unwrap();
    // The coarse state of the point the Legendre check relaxes again (the sweep writes one per point; the fixture
    // keeps that one), so that the check rebuilds the sweep's own fine state from it.
    let states = dir.join("fig3_sweep.csv.states");
    std::fs::create_dir_all(&states).unwrap();
    for e in std::fs::read_dir(fixture.with_extension("csv.states")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), states.join(e.file_name())).unwrap();
    }
    let out = xtask()
        .args([
            "reproduce-figures",
            "--only",
            "fig3,fig4,figS4,fig2-shapes",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = assert_success(&out);
    assert!(!stderr.contains("ETA"), "no point was recomputed: {stderr}");
    let csv = std::fs::read_to_string(dir.join("fig2_predicted_shapes.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "dppc_wt_percent,diameter_um,solid_area_fraction,tension_mn_per_m,reduced_tension,reduced_volume,\
         inflation,preferred_alpha,distinguishable,margin_over_8pi_b,critical_line_energy_kt_per_nm"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    // 3 compositions × 12 diameters × the φs levels 0.02-0.08 of the tension grid that the sweep covers.
    assert_eq!(rows.len(), 3 * 12 * 7);
    for r in &rows {
        assert!(r.iter().all(|v| v.is_finite()), "{r:?}");
        assert!([30.0, 50.0, 70.0].contains(&r[0]));
        assert!((0.02..=0.08 + 1e-12).contains(&r[2]));
        assert!(r[3] > 0.0 && r[4] > 0.0, "taut vesicles: {r:?}");
        assert!((0.99..=0.999).contains(&r[5]));
        assert!([-1.0, 0.0, 1.0].contains(&r[6]));
        assert!([1.0, 1.4, 2.1].contains(&r[7]));
        assert!(r[10] >= 0.0);
        // The reduced tension is τR²/B with R = D/2 and B = 25 kT (kT at 25 °C).
        let unit = 25.0 * 1.380_649e-23 * 298.15 / (0.5 * r[1] * 1e-6_f64).powi(2) * 1e3;
        assert!((r[4] * unit / r[3] - 1.0).abs() < 1e-9, "{r:?}");
    }
    for stem in [
        "fig2_predicted_shapes",
        "fig2_critical_line_energy",
        "fig3_elastic_energy",
        "fig4abc_total_energy",
        "figS4_state_diagram",
    ] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{stem}.png is a PNG");
    }
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    let section = report
        .split("## Figure 2, predicted")
        .nth(1)
        .expect("the predicted Figure 2 section");
    for statement in ["30 wt%", "50 wt%", "70 wt%", "small (about 10 µm) vesicles"] {
        assert!(section.contains(statement), "{statement}: {section}");
    }
    assert!(report.contains("## Figure 3: trends checked"));
    // The sweep's time, summed from the file's per-point solver times (both resolutions), with a row per α.
    let sweep = std::fs::read_to_string(&fixture).unwrap();
    let mut lines = sweep.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (fine, coarse) = (col("seconds"), col("coarse_seconds"));
    let total: f64 = lines
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            c[fine] + c[coarse]
        })
        .sum();
    let timing = report
        .split("## Figure 3 sweep")
        .nth(1)
        .expect("the sweep section");
    assert!(
        timing.contains(&format!("Summed solver time: {total:.0} s")),
        "{total}: {timing}"
    );
    for alpha in ["| 1 | 8 |", "| 1.4 | 8 |", "| 2.1 | 8 |"] {
        assert!(timing.contains(alpha), "{alpha}: {timing}");
    }
    // The Legendre check, with at least one point relaxed again from the sweep's coarse state (deterministic: the
    // same energy to 10⁻⁹ relative) and its tension along its own branch equal to its multiplier.
    let legendre = report
        .split("## Tension as the Legendre transform of the energy")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("the Legendre section");
    let branch = legendre
        .split("### Along each state's own branch")
        .nth(1)
        .expect("the branch table");
    let rows: Vec<&str> = branch
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| α"))
        .collect();
    assert!(!rows.is_empty(), "{branch}");
    for r in &rows {
        assert!(
            r.contains("| yes (") && r.contains(") | yes |"),
            "reproduced and agrees: {r}"
        );
    }
    assert!(legendre.contains("**PASS**"), "{legendre}");
    let csv = std::fs::read_to_string(dir.join("fig3_legendre_tension.csv")).unwrap();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .ends_with(",error_estimate,first_law_ratio"));
    std::fs::remove_dir_all(&dir).unwrap();
}
