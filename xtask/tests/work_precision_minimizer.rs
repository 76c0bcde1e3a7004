//! The minimiser's work-precision report on a tiny configuration: one point, three small cold levels, the
//! reference ladder of three finer ones, warm starts from the neighbouring v̄; the files it writes, their
//! columns and what the numbers must satisfy.

use xtask::work_precision_minimizer::{
    write_minimizer_work_precision, Config, GridPoint, CSV_COLUMNS,
};

fn tiny() -> Config {
    Config {
        points: vec![GridPoint {
            alpha: 1.0,
            phi_s: 0.08,
            reduced_volume: 0.985,
        }],
        thickness_over_radius: 1e-2,
        base_target_facets: 200,
        base_outline_edge: 0.16,
        levels: vec![1.0, 1.5, 2.0],
        reference: [2.0, 3.0, 4.0],
        neighbour_step: 0.002,
        evolver: false,
        ..Config::grid()
    }
}

#[test]
fn tiny_ladder_writes_parseable_files_with_falling_errors_and_cheaper_warm_starts() {
    let dir = std::env::temp_dir().join(format!("xtask-wp-minimizer-{}", std::process::id()));
    let config = tiny();
    let md = write_minimizer_work_precision(&config, &dir).unwrap();
    for ext in ["csv", "md", "png", "svg"] {
        let path = dir.join(format!("work_precision_minimizer.{ext}"));
        assert!(
            std::fs::metadata(&path)
                .map(|m| m.len() > 0)
                .unwrap_or(false),
            "{} missing or empty",
            path.display()
        );
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("work_precision_minimizer.md")).unwrap(),
        md
    );
    assert!(md.contains("| cold error |"), "{md}");

    let mut reader = csv::Reader::from_path(dir.join("work_precision_minimizer.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, CSV_COLUMNS);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let records: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let num = |r: &csv::StringRecord, name: &str| -> f64 {
        r[col(name)]
            .parse()
            .unwrap_or_else(|_| panic!("`{name}` = `{}` in {r:?}", &r[col(name)]))
    };
    let of = |start: &str| -> Vec<&csv::StringRecord> {
        records
            .iter()
            .filter(|r| &r[col("start")] == start)
            .collect()
    };
    let (cold, warm) = (of("cold"), of("warm"));
    // Three levels cold and warm, and the reference levels that are not measured ones (s = 3, 4).
    assert_eq!(cold.len(), 3, "{records:?}");
    assert_eq!(warm.len(), 3, "{records:?}");
    assert_eq!(of("reference").len(), 2, "{records:?}");
    assert!(of("evolver").is_empty());
    for r in &records {
        assert_eq!(&r[col("status")], "converged", "{r:?}");
        let error = num(r, "error");
        assert!(error.is_finite() && error >= 0.0, "{r:?}");
        assert!(num(r, "cpu_seconds") >= 0.0, "{r:?}");
        assert!(num(r, "facets") > 0.0, "{r:?}");
        let e = num(r, "energy_over_8pi_b");
        // Above the sphere's 1 (eq M3), and |E − E∞| is what the row says.
        assert!(e > 1.0 && e < 2.0, "{r:?}");
        let reference = num(r, "reference_energy_over_8pi_b");
        assert!((error - (e - reference).abs()).abs() < 1e-12, "{r:?}");
        assert!(num(r, "reference_error_estimate") >= 0.0, "{r:?}");
    }
    // Refinement: more facets and a smaller error at every cold level.
    for w in cold.windows(2) {
        assert!(num(w[1], "facets") > num(w[0], "facets"), "{cold:?}");
        assert!(num(w[1], "error") < num(w[0], "error"), "{cold:?}");
    }
    // The warm start reaches the same minimum on each mesh with fewer Newton iterations.
    for (c, w) in cold.iter().zip(&warm) {
        assert_eq!(num(c, "refinement"), num(w, "refinement"));
        assert!(
            num(w, "iterations") < num(c, "iterations"),
            "warm {w:?} cold {c:?}"
        );
        let (ec, ew) = (num(c, "energy_over_8pi_b"), num(w, "energy_over_8pi_b"));
        assert!((ec - ew).abs() < 1e-4, "cold {ec}, warm {ew}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Contradicting or unknown selections are usage errors (exit code 2) naming the flag, before any computation
/// and before any file is written.
#[test]
fn bad_selections_exit_2_and_name_the_flag() {
    let dir = std::env::temp_dir().join(format!("xtask-wp-minimizer-bad-{}", std::process::id()));
    for (args, flag) in [
        (
            vec!["--minimizer-only", "--tension-only"],
            "--minimizer-only",
        ),
        (
            vec!["--minimizer-only", "--reduced-volume", "0.99"],
            "--reduced-volume",
        ),
        (vec!["--tension-only", "--quick"], "--quick"),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_xtask"))
            .arg("work-precision")
            .args(&args)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
        assert!(!dir.exists(), "{args:?} created {}", dir.display());
    }
}
