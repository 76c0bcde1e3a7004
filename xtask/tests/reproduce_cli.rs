//! `cargo xtask reproduce-figures` as a user runs it.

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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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
