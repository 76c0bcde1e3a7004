//! `cargo xtask compare-minimizer --points smoke [--cross-start]` as a user runs it: our minimiser and
//! Surface Evolver on one small composite vesicle (α = 1, φs = 0.08, v̄ = 0.985, t/R = 10⁻³, 1584
//! facets: one command runs both and records the table in a report), and each from
//! the other's final state.

mod common;

use common::*;

use std::process::Command;

#[test]
fn smoke_point_has_both_programs_energies() {
    if elastic::evolver::evolver_executable().is_none() {
        eprintln!(
            "skipped: Surface Evolver (`evolver-nox-d` on PATH or $EVOLVER) is not installed"
        );
        return;
    }
    let dir = std::env::temp_dir().join(format!("xtask-compare-minimizer-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["compare-minimizer", "--points", "smoke", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = assert_success(&out);
    let md = std::fs::read_to_string(dir.join("minimizer_vs_evolver.md")).unwrap();
    assert!(
        md.contains("| ours E/8πB |") && md.contains("| Evolver E/8πB |"),
        "{md}"
    );
    let csv = std::fs::read_to_string(dir.join("minimizer_vs_evolver.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "{csv}");
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // Status texts are quoted and may hold commas: split the numeric tail after the last quote.
    let row = lines[1];
    let cells: Vec<String> = split_csv(row);
    assert_eq!(cells.len(), header.len(), "{row}");
    let num = |name: &str| -> f64 {
        cells[col(name)]
            .parse()
            .unwrap_or_else(|_| panic!("`{name}` = `{}` in {row}\n{stderr}", cells[col(name)]))
    };
    assert_eq!(num("facets"), 1584.0);
    let ours = num("ours_energy_over_8pi_b");
    let theirs = num("evolver_energy_over_8pi_b");
    // Both above the sphere's 1 (bending of a non-spherical closed surface, eq M3) and finite.
    assert!(ours.is_finite() && ours > 1.0 && ours < 2.0, "ours {ours}");
    assert!(
        theirs.is_finite() && theirs > 1.0 && theirs < 2.0,
        "Evolver {theirs}"
    );
    // Same mesh, same physics: the two minima agree to a few per cent on this coarse mesh.
    assert!(
        (ours - theirs).abs() / theirs < 0.05,
        "ours {ours}, Evolver {theirs}"
    );
    assert!(num("ours_step") < 1e-9, "{row}");
    // Evolver's files are kept for inspection.
    let work = dir.join("minimizer_vs_evolver");
    let point = std::fs::read_dir(&work)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    use elastic::evolver::driver::{DATAFILE, LOG, SCRIPT};
    for f in [DATAFILE, SCRIPT, LOG] {
        assert!(point.join(f).is_file(), "{f}");
    }
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains(".tmp-"), "{name}");
    }
}

/// `--cross-start` on the smoke point (about 20 s): Surface Evolver's final stage from our minimum
/// starts at our energy (same functional, paper eqs M2–M3) and cannot lower it by more than the
/// discretisation's rounding (6.9·10⁻⁷ measured); our final stage from Evolver's final state descends
/// from Evolver's energy and converges to the 10⁻⁹ step.
#[test]
fn smoke_point_cross_starts() {
    if elastic::evolver::evolver_executable().is_none() {
        eprintln!(
            "skipped: Surface Evolver (`evolver-nox-d` on PATH or $EVOLVER) is not installed"
        );
        return;
    }
    let dir = std::env::temp_dir().join(format!("xtask-cross-start-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args([
            "compare-minimizer",
            "--points",
            "smoke",
            "--cross-start",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("| Evolver E/8πB |") && stdout.contains("| Ev. from ours: ΔE₀ |"),
        "{stdout}"
    );
    let md = std::fs::read_to_string(dir.join("minimizer_cross_start.md")).unwrap();
    assert!(md.contains("| ours from Ev.: start E/8πB |"), "{md}");
    let csv = std::fs::read_to_string(dir.join("minimizer_cross_start.csv")).unwrap();
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let cells = split_csv(lines[1]);
    assert_eq!(cells.len(), header.len(), "{}", lines[1]);
    let get = |name: &str| -> &str {
        &cells[header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column `{name}`"))]
    };
    let num = |name: &str| -> f64 {
        get(name)
            .parse()
            .unwrap_or_else(|_| panic!("`{name}` = `{}`\n{stderr}", get(name)))
    };
    let ours = num("ours_energy_over_8pi_b");
    let evolver = num("evolver_energy_over_8pi_b");
    // Step 1: Evolver's energy at our minimum is ours, and its Newton steps do not leave it.
    assert!(
        num("from_ours_start_rel_diff").abs() < 1e-12,
        "{}",
        lines[1]
    );
    assert!(
        num("from_ours_start_constraint_residual") < 1e-10,
        "{}",
        lines[1]
    );
    let from_ours = num("from_ours_energy_over_8pi_b");
    assert!(
        from_ours <= ours * (1.0 + 1e-12),
        "{from_ours} above {ours}"
    );
    assert!(
        num("from_ours_rel_diff_vs_ours").abs() < 1e-5,
        "{}",
        lines[1]
    );
    assert!(dir
        .join("minimizer_vs_evolver")
        .read_dir()
        .unwrap()
        .any(|p| p.unwrap().path().join("from_ours/evolver.log").is_file()));
    // Step 2: ours from Evolver's state goes below Evolver's energy and converges.
    assert_eq!(get("from_evolver_status"), "converged", "{}", lines[1]);
    assert!(num("from_evolver_step") < 1e-9, "{}", lines[1]);
    assert!(
        (num("from_evolver_start_energy_over_8pi_b") - evolver).abs() < 1e-9 * evolver,
        "{}",
        lines[1]
    );
    assert!(
        num("from_evolver_energy_over_8pi_b") < evolver,
        "{}",
        lines[1]
    );
}

/// Splits one CSV line with `"`-quoted cells.
fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            c => cells.last_mut().unwrap().push(c),
        }
    }
    cells
}
