//! A fluid vesicle at v̄ = 0.9 against Surface Evolver on the same mesh: the energy
//! agrees with Surface Evolver's run on the same mesh to 0.5%.
//!
//! Both programs start from the same prolate icosphere(3) (1280 facets, the start of
//! `minimize/tests/vesicle.rs`) and minimise the same function: star_perp bending with B = 1
//! (paper eq M3, SI eq S6B; ours is 2B × Evolver's `star_perp_sq_mean_curvature`, the factor
//! of `elastic/tests/evolver_agreement.rs`) at fixed total area A (the start's) and fixed
//! volume V = v̄ A^{3/2}/√(36π), v̄ = 0.9. Besides the two minima, each program evaluates its
//! energy at the other's minimum without moving it, which separates the discretisation (the
//! same function?) from the convergence (the same minimum?). Skipped, with a printed reason,
//! where `evolver-nox-d` is absent.

mod common;

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

use common::WorkDir;
use elastic::evolver::{parse, Evolver, EvolverError, Job};
use mesh::io::FeOptions;
use minimize::{Minimizer, Settings, StepMode, VesicleProblem};

/// Target reduced volume v̄ = √(36π) V / A^{3/2}.
const REDUCED_VOLUME: f64 = 0.9;
/// `hessian_seek` iterations Surface Evolver may take at most.
const EVOLVER_BUDGET: usize = 200;
/// Evolver stops when one iteration changes the energy by less than this (absolute; Evolver's
/// energy is E/(2B) ≈ 15 here).
const EVOLVER_ENERGY_CHANGE: f64 = 1e-12;
/// CPU-time budget of one Evolver run.
const EVOLVER_BUDGET_CPU: Duration = Duration::from_secs(45);

/// The extents of the flat coordinates `x` along x, y and z, sorted.
fn extents(x: &[f64]) -> [f64; 3] {
    let mut e = [0.0; 3];
    for (k, ek) in e.iter_mut().enumerate() {
        let c = x.iter().skip(k).step_by(3);
        *ek = c.clone().fold(f64::MIN, |m, v| m.max(*v)) - c.fold(f64::MAX, |m, v| m.min(*v));
    }
    e.sort_by(f64::total_cmp);
    e
}

/// The Surface Evolver datafile of `surface` at the flat coordinates `x`: Evolver's
/// star_perp bending (modulus 1; ours is 2B times it), the total area fixed at `area`, the
/// body's volume fixed at `volume`.
fn datafile(surface: &mesh::Surface, x: &[f64], area: f64, volume: f64) -> String {
    let mut header = String::new();
    let _ = writeln!(
        header,
        "quantity bend energy modulus 1 method star_perp_sq_mean_curvature global"
    );
    let _ = writeln!(
        header,
        "quantity farea fixed = {area:.17e} method facet_area global"
    );
    let options = FeOptions {
        header,
        solid_facet_suffix: String::new(),
        fluid_facet_suffix: String::new(),
        poisson_ratio: None,
        target_volume: Some(volume),
        body_suffix: String::new(),
    };
    let mut s = surface.clone();
    for (p, c) in s.positions_mut().iter_mut().zip(x.chunks(3)) {
        (p.x, p.y, p.z) = (c[0], c[1], c[2]);
    }
    let mut out = Vec::new();
    mesh::io::write_fe(&mut out, &s, None, &options).unwrap();
    String::from_utf8(out).unwrap()
}

/// The end of both scripts (after their `FINAL energy change iterations` line): prints
/// `CONSTRAINTS area volume`, `CLOCK seconds` and every vertex (`VERTEX id x y z`).
const REPORT: &str = "printf \"CONSTRAINTS %.17e %.17e\\n\", farea.value, body[1].volume
printf \"CLOCK %.6f\\n\", clock
foreach vertex vv do printf \"VERTEX %d %.17e %.17e %.17e\\n\", vv.id, vv.x, vv.y, vv.z
quit
";

/// The relaxation script. `m 0; g 1` is one zero-scale iteration: it moves no vertex along
/// the force, only projects onto the area and volume constraints and sets the pressure (the
/// Lagrange multiplier) that `hessian_seek` needs. Then Newton steps `hessian_seek`
/// (`hessian_normal on`: normal motion only, as our normal-only fluid steps) until one step
/// changes the energy by less than [`EVOLVER_ENERGY_CHANGE`] or [`EVOLVER_BUDGET`] steps are
/// done, and `eigenprobe 0` counts the negative eigenvalues of the constrained Hessian there.
///
/// Measured while choosing this (bending modulus 2B, so energies are ours): with gradient steps before Newton (`g 5`, `g 20` at
/// Evolver's optimising scale) the mesh distorts tangentially and `hessian_seek` ends at
/// saddles (`g 5`: E/8πB = 1.19285 with two negative eigenvalues; `g 20`: 1.533 with 43,
/// still moving after 200 steps; `g 1` at the optimising scale: 1.22157, index 2).
fn relax_script() -> String {
    format!(
        "set facet tension 0
hessian_normal on
check_increase off
m 0
g 1
nk := 0
de := 1e300
while nk < {EVOLVER_BUDGET} && abs(de) >= {EVOLVER_ENERGY_CHANGE:e} do {{
  e_old := total_energy;
  hessian_seek;
  de := e_old - total_energy;
  nk := nk + 1;
  printf \"ITER %d %.17e %.17e\\n\", nk, total_energy, de
}}
printf \"FINAL %.17e %.17e %d\\n\", total_energy, de, nk
eigenprobe 0
{REPORT}"
    )
}

/// The evaluation script: the energy of the datafile's positions, nothing moved.
fn evaluate_script() -> String {
    format!(
        "set facet tension 0
recalc
printf \"FINAL %.17e 0 0\\n\", total_energy
{REPORT}"
    )
}

/// What one Evolver run printed.
#[derive(Debug)]
struct EvolverRun {
    energy: f64,
    last_change: f64,
    iterations: usize,
    area: f64,
    volume: f64,
    cpu_seconds: f64,
    seconds: f64,
    /// Final vertex positions, flat.
    positions: Vec<f64>,
    warnings: usize,
    /// Negative eigenvalues of the constrained Hessian (`eigenprobe 0`), when probed.
    negative_eigenvalues: Option<usize>,
}

/// Runs `datafile` with `script` through the shared driver in `dir` with a CPU-time budget and
/// reads its machine-readable lines.
fn run_evolver(
    evolver: &Evolver,
    dir: &Path,
    datafile: &str,
    script: &str,
) -> Result<EvolverRun, EvolverError> {
    let out = evolver.run(&Job {
        dir,
        datafile,
        script,
        cpu_budget: Some(EVOLVER_BUDGET_CPU),
    })?;
    let text = &out.text;
    let fin = parse::last_numbers(text, &["FINAL"], 3)?;
    let cons = parse::last_numbers(text, &["CONSTRAINTS"], 2)?;
    let positions = parse::vertex_rows(text, &["VERTEX"])?.concat();
    Ok(EvolverRun {
        energy: fin[0],
        last_change: fin[1],
        iterations: fin[2] as usize,
        area: cons[0],
        volume: cons[1],
        cpu_seconds: parse::last_numbers(text, &["CLOCK"], 1)?[0],
        seconds: out.seconds,
        positions,
        warnings: parse::count_warnings(text),
        negative_eigenvalues: parse::negative_eigenvalues(text),
    })
}

/// At v̄ = 0.9 our converged E/(8πB) (Newton step < 1e-9, SI
/// section 4) and Surface Evolver's on the same 1280-facet start mesh, the same function and
/// the same constraints agree to 0.5%.
#[test]
fn fluid_vesicle_at_reduced_volume_0p9_agrees_with_surface_evolver() {
    let evolver = match Evolver::find() {
        Ok(evolver) => evolver,
        Err(e) => {
            println!("SKIPPED: {e}");
            return;
        }
    };
    let surface = common::prolate_start(3);
    let params = elastic::Parameters::default();
    let eight_pi_b = 8.0 * PI * params.bending_modulus;
    // Ours = 2B × Evolver's star_perp_sq_mean_curvature (elastic/tests/evolver_agreement.rs).
    let to_ours = 2.0 * params.bending_modulus;
    let v = VesicleProblem::with_step_mode(
        &surface,
        surface.positions(),
        &params,
        REDUCED_VOLUME,
        StepMode::NormalFluid,
    )
    .unwrap();
    let target = |name: &str| {
        v.problem
            .constraints()
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("no `{name}` constraint"))
            .target
    };
    let (area, volume) = (target("fluid_area"), target("volume"));
    assert!(
        ((36.0 * PI).sqrt() * volume / area.powf(1.5) - REDUCED_VOLUME).abs() < 1e-12,
        "volume target is not v̄ = {REDUCED_VOLUME}"
    );

    // Ours.
    let x0 = v.initial_coordinates();
    let t0 = Instant::now();
    let mut solver = Minimizer::new(&v.problem, Settings::default()).unwrap();
    let out = solver.minimize(&v.problem, &x0).unwrap();
    let ours_seconds = t0.elapsed().as_secs_f64();
    let ours = v.report(&out.state.x).unwrap();

    // Evolver, from the same start.
    let dir = WorkDir::new("fluid-evolver-relax");
    let ev = run_evolver(
        &evolver,
        dir.path(),
        &datafile(&surface, &x0, area, volume),
        &relax_script(),
    )
    .unwrap();
    // Evolver at our minimum, nothing moved: the same function on the same positions.
    let dir_eval = WorkDir::new("fluid-evolver-evaluate");
    let at_ours = run_evolver(
        &evolver,
        dir_eval.path(),
        &datafile(&surface, &out.state.x, area, volume),
        &evaluate_script(),
    )
    .unwrap();
    // Our functional at Evolver's minimum.
    let ours_at_evolver = v.report(&ev.positions).unwrap();

    let ev_over = to_ours * ev.energy / eight_pi_b;
    let at_ours_over = to_ours * at_ours.energy / eight_pi_b;
    let rel = (ours.energy_over_8pi_b - ev_over).abs() / ev_over;
    let (ours_ext, ev_ext) = (extents(&out.state.x), extents(&ev.positions));
    println!(
        "{} facets, v̄ = {REDUCED_VOLUME}, A = {area:.12}, V = {volume:.12}",
        surface.n_facets()
    );
    println!(
        "ours:    E/8πB = {:.12}, step {:.2e}, residual {:.1e}, lowest eigenvalue {:?}, {} iterations, {:.2} s",
        ours.energy_over_8pi_b,
        out.state.step,
        out.state.constraint_residual,
        out.lowest_eigenvalue,
        out.iterations,
        ours_seconds
    );
    println!(
        "Evolver: E/8πB = {ev_over:.12}, last ΔE {:.2e}, negative eigenvalues {:?}, {} hessian_seek, {:.2} s wall ({:.2} s CPU), {} warnings",
        ev.last_change, ev.negative_eigenvalues, ev.iterations, ev.seconds, ev.cpu_seconds, ev.warnings
    );
    println!(
        "Evolver area {:+.1e}, volume {:+.1e} (relative to the targets)",
        (ev.area - area) / area,
        (ev.volume - volume) / volume
    );
    println!("relative difference |ours − Evolver| / Evolver = {rel:.3e}");
    println!(
        "same function: Evolver at our minimum {at_ours_over:.12}, ours at Evolver's minimum {:.12}",
        ours_at_evolver.energy_over_8pi_b
    );
    println!("sorted extents: ours {ours_ext:.6?}, Evolver {ev_ext:.6?}");

    // Both converged.
    assert!(out.state.step < 1e-9, "our step {}", out.state.step);
    assert!(out.state.constraint_residual <= 1e-12);
    assert!(
        out.lowest_eigenvalue.is_some_and(|l| l > 0.0),
        "ours not at a minimum: lowest eigenvalue {:?}",
        out.lowest_eigenvalue
    );
    assert!(
        ev.last_change.abs() < EVOLVER_ENERGY_CHANGE,
        "Evolver did not converge in {} steps: last ΔE {:e}",
        ev.iterations,
        ev.last_change
    );
    assert_eq!(
        ev.negative_eigenvalues,
        Some(0),
        "Evolver not at a minimum (negative eigenvalues of eigenprobe 0)"
    );
    assert!(
        (ev.area - area).abs() < 1e-8 * area,
        "Evolver area {}",
        ev.area
    );
    assert!(
        (ev.volume - volume).abs() < 1e-8 * volume,
        "Evolver volume {}",
        ev.volume
    );
    // The same function: Evolver's energy at our positions is ours, and ours at Evolver's.
    assert!(
        (at_ours_over - ours.energy_over_8pi_b).abs() < 1e-9 * at_ours_over,
        "Evolver at our minimum: {at_ours_over} vs {}",
        ours.energy_over_8pi_b
    );
    assert!(
        (ours_at_evolver.energy_over_8pi_b - ev_over).abs() < 1e-9 * ev_over,
        "ours at Evolver's minimum: {} vs {ev_over}",
        ours_at_evolver.energy_over_8pi_b
    );
    // The same prolate shape: the sorted extents of both minima agree.
    for (a, b) in ours_ext.iter().zip(&ev_ext) {
        assert!(
            (a - b).abs() < 1e-2 * b,
            "extents {ours_ext:?} vs {ev_ext:?}"
        );
    }
    assert!(ours_ext[2] > 1.3 * ours_ext[1], "not prolate: {ours_ext:?}");
    // The energies agree to 0.5%.
    assert!(
        rel < 5e-3,
        "ours {} vs Evolver {ev_over}",
        ours.energy_over_8pi_b
    );
}
