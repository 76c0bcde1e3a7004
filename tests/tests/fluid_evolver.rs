//! A fluid vesicle at v̄ = 0.9 against Surface Evolver on the same mesh (issue 6, acceptance
//! item 1: "its energy agrees with Surface Evolver run on the same mesh to 0.5%").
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
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use mesh::io::FeOptions;
use minimize::{Minimizer, Settings, StepMode, VesicleProblem};

/// Target reduced volume v̄ = √(36π) V / A^{3/2}.
const REDUCED_VOLUME: f64 = 0.9;
/// `hessian_seek` iterations Surface Evolver may take at most.
const EVOLVER_BUDGET: usize = 200;
/// Evolver stops when one iteration changes the energy by less than this (absolute; Evolver's
/// energy is E/(2B) ≈ 15 here).
const EVOLVER_ENERGY_CHANGE: f64 = 1e-12;
/// Wall-clock budget of one Evolver run.
const EVOLVER_TIMEOUT: Duration = Duration::from_secs(45);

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

/// A scratch directory removed when the test ends, passed or failed.
struct WorkDir(PathBuf);

impl WorkDir {
    fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("fluid-evolver-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
}

impl Drop for WorkDir {
    fn drop(&mut self) {
        if std::env::var_os("FLUID_EVOLVER_KEEP").is_none() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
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

/// Runs `exe -x -f script datafile` in `dir` with a wall-clock budget (the pattern of
/// `xtask/src/evolver_relax.rs`) and parses its machine-readable lines.
fn run_evolver(exe: &Path, dir: &Path, fe: &str, script: &str) -> Result<EvolverRun, String> {
    let fe_path = dir.join("vesicle.fe");
    let cmd_path = dir.join("script.cmd");
    let log_path = dir.join("evolver.log");
    std::fs::write(&fe_path, fe).map_err(|e| format!("{}: {e}", fe_path.display()))?;
    std::fs::write(&cmd_path, script).map_err(|e| format!("{}: {e}", cmd_path.display()))?;
    let log = std::fs::File::create(&log_path).map_err(|e| e.to_string())?;
    let err = log.try_clone().map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let mut child = Command::new(exe)
        .arg("-x")
        .arg("-f")
        .arg(&cmd_path)
        .arg(&fe_path)
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(err)
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    loop {
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            break;
        }
        if t0.elapsed() > EVOLVER_TIMEOUT {
            // Our own child, by its handle.
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("timeout after {EVOLVER_TIMEOUT:?}"));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let seconds = t0.elapsed().as_secs_f64();
    let mut text = String::new();
    std::fs::File::open(&log_path)
        .and_then(|mut f| f.read_to_string(&mut text))
        .map_err(|e| e.to_string())?;
    let num = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
    let (mut fin, mut cons, mut clock) = (None, None, f64::NAN);
    let mut vertices: Vec<Option<[f64; 3]>> = Vec::new();
    let mut warnings = 0;
    let mut negative_eigenvalues = None;
    for line in text.lines() {
        if line.contains("WARNING") || line.contains("ERROR") {
            warnings += 1;
        }
        match line.split_whitespace().collect::<Vec<_>>().as_slice() {
            ["FINAL", e, de, k] => fin = Some((num(e), num(de), k.parse().unwrap_or(0))),
            ["CONSTRAINTS", a, v] => cons = Some((num(a), num(v))),
            ["CLOCK", c] => clock = num(c),
            ["Eigencounts:", below, "<,", ..] => negative_eigenvalues = below.parse().ok(),
            ["VERTEX", id, x, y, z] => {
                let id: usize = id.parse().map_err(|_| format!("bad vertex `{line}`"))?;
                if id == 0 {
                    return Err(format!("vertex id 0 in `{line}`"));
                }
                if vertices.len() < id {
                    vertices.resize(id, None);
                }
                vertices[id - 1] = Some([num(x), num(y), num(z)]);
            }
            _ => {}
        }
    }
    let tail = || text.lines().rev().take(20).collect::<Vec<_>>().join(" | ");
    let (energy, last_change, iterations) =
        fin.ok_or_else(|| format!("no FINAL line; log tail: {}", tail()))?;
    let (area, volume) = cons.ok_or_else(|| format!("no CONSTRAINTS line; {}", tail()))?;
    let positions = vertices
        .into_iter()
        .collect::<Option<Vec<_>>>()
        .ok_or("a vertex was not printed")?
        .concat();
    Ok(EvolverRun {
        energy,
        last_change,
        iterations,
        area,
        volume,
        cpu_seconds: clock,
        seconds,
        positions,
        warnings,
        negative_eigenvalues,
    })
}

/// Issue 6, acceptance item 1: at v̄ = 0.9 our converged E/(8πB) (Newton step < 1e-9, SI
/// section 4) and Surface Evolver's on the same 1280-facet start mesh, the same function and
/// the same constraints agree to 0.5%.
#[test]
fn fluid_vesicle_at_reduced_volume_0p9_agrees_with_surface_evolver() {
    let Some(exe) = elastic::evolver::evolver_executable() else {
        match std::env::var_os("EVOLVER") {
            Some(p) => println!("SKIPPED: EVOLVER = {} is not a file", p.to_string_lossy()),
            None => println!("SKIPPED: evolver-nox-d not found on PATH (set EVOLVER=/path/to/evolver to run this check)"),
        }
        return;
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
    let dir = WorkDir::new("relax");
    let ev = run_evolver(
        &exe,
        &dir.0,
        &datafile(&surface, &x0, area, volume),
        &relax_script(),
    )
    .unwrap();
    // Evolver at our minimum, nothing moved: the same function on the same positions.
    let dir_eval = WorkDir::new("evaluate");
    let at_ours = run_evolver(
        &exe,
        &dir_eval.0,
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
    // Issue 6: the energies agree to 0.5%.
    assert!(
        rel < 5e-3,
        "ours {} vs Evolver {ev_over}",
        ours.energy_over_8pi_b
    );
}
