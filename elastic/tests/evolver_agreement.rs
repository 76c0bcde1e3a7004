//! Surface Evolver agreement on the same mesh: bending (after the factor
//! 2B), strain, areas and volume, values and gradients, to 1e-9 relative, on a sphere and on a
//! perturbed composite mesh. Skipped, with a printed reason, where `evolver-nox-d` is absent.

mod common;

use common::*;
use elastic::evolver::{compare, evolver_executable};
use elastic::Parameters;

fn work_dir(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("elastic-evolver-{}-{name}", std::process::id()))
}

/// Removes the datafiles when a test ends, passed or failed.
struct Cleanup(Vec<std::path::PathBuf>);
impl Drop for Cleanup {
    fn drop(&mut self) {
        for d in &self.0 {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

#[test]
fn evolver_agrees_on_sphere_and_perturbed_composite() {
    let Some(exe) = evolver_executable() else {
        println!("SKIPPED: evolver-nox-d not found on PATH (set EVOLVER=/path/to/evolver to run this check)");
        return;
    };
    let _cleanup = Cleanup(vec![
        work_dir("sphere"),
        work_dir("composite"),
        work_dir("capped"),
    ]);
    let p = Parameters::default();
    // sphere: all fluid
    let s = mesh::icosphere(3).unwrap();
    let c = compare(
        &s,
        s.positions(),
        &p,
        "icosphere(3)",
        &exe,
        &work_dir("sphere"),
    )
    .unwrap();
    println!("{}", c.to_markdown());
    assert!(c.max_rel_diff() < 1e-9, "{}", c.to_markdown());
    // perturbed composite (mesh's generator: flat solid of eq M1 on a hemisphere), randomly
    // displaced vertices so that strain, both bendings and the constraints are all generic
    let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(2.1, 0.04, 2000)).unwrap();
    let x = perturbed(&flat(&c.surface), 0.2 * c.outline_edge, 17);
    let pos: Vec<nalgebra::Vector3<f64>> = x
        .chunks(3)
        .map(|q| nalgebra::Vector3::new(q[0], q[1], q[2]))
        .collect();
    let mut s = c.surface.clone();
    s.set_positions(&pos).unwrap();
    let p = Parameters {
        young_modulus: 1e8,
        ..Parameters::default()
    };
    let c = compare(
        &s,
        &c.reference_positions,
        &p,
        "perturbed composite (alpha 2.1, phi_s 0.04)",
        &exe,
        &work_dir("composite"),
    )
    .unwrap();
    println!("{}", c.to_markdown());
    assert!(c.rows.iter().all(|r| r.ours > 0.0));
    assert!(c.max_rel_diff() < 1e-9, "{}", c.to_markdown());
    let (s, reference) = capped_sphere(3, 0.6);
    let x = perturbed(&flat(&s), 0.01, 17);
    let pos: Vec<nalgebra::Vector3<f64>> = x
        .chunks(3)
        .map(|q| nalgebra::Vector3::new(q[0], q[1], q[2]))
        .collect();
    let s = mesh::Surface::new(pos, s.triangles().to_vec(), s.regions().to_vec()).unwrap();
    let c = compare(
        &s,
        &reference,
        &p,
        "perturbed capped icosphere(3)",
        &exe,
        &work_dir("capped"),
    )
    .unwrap();
    println!("{}", c.to_markdown());
    assert!(c.max_rel_diff() < 1e-9, "{}", c.to_markdown());
}

#[test]
fn standard_report_for_xtask() {
    let dir = work_dir("report");
    let _cleanup = Cleanup(vec![dir.clone()]);
    match elastic::evolver::standard_report(&dir).unwrap() {
        None => println!("SKIPPED: evolver-nox-d not found on PATH"),
        Some(table) => {
            println!("{table}");
            assert_eq!(table.matches("| bending |").count(), 2);
            // every relative difference printed is below 1e-9
            for line in table
                .lines()
                .filter(|l| l.starts_with("| ") && l.contains('`'))
            {
                let cols: Vec<&str> = line.split('|').map(str::trim).collect();
                for c in &cols[5..7] {
                    assert!(c.parse::<f64>().unwrap() < 1e-9, "{line}");
                }
            }
        }
    }
}
