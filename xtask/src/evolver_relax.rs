//! `cargo xtask compare-minimizer`: our constrained Newton minimiser and Surface Evolver 2.70 side by
//! side on the same composite-vesicle mesh and the same physics (issue 6, acceptance item 2 and
//! "Benches and report").
//!
//! For every point (α, φs, v̄, t/R, mesh size) both programs start from the same positions, the
//! two-cap embedding of the generated mesh at the target v̄
//! ([`minimize::embedding::two_cap_embedding`]), with the solid's flat reference of the generated
//! mesh (SI section 4, step 4). The physics is that of paper eqs M2–M3 and SI eqs S6A/S6B:
//! star_perp bending with modulus B = 1 for solid and fluid, `linear_elastic` strain on the solid with
//! Y = B/t², ν = 0.4, R = 1, at fixed A_solid, A_fluid (the generated mesh's areas, A = 4π) and
//! V = v̄ A^{3/2}/√(36π). Our bending energy is 2B × Surface Evolver's
//! `star_perp_sq_mean_curvature` (see `elastic`'s README), so the Evolver quantity gets modulus 2B and
//! its `total_energy` is directly comparable with ours.
//!
//! Surface Evolver runs the paper's protocol (SI section 4 step 5 and Methods, "Energy
//! minimization"): Y is ramped from 10⁴ by factors of √10 to its target; at every stage one vertex
//! averaging `V` of the fluid (the solid's vertices fixed meanwhile: averaging the solid strains it
//! away from its reference), a few conjugate-gradient steps `g` and up to a few Newton steps
//! `hessian_seek`; at the target Y up to 120 `hessian_seek` iterations, stopping when the full
//! Newton step (the largest vertex displacement of the iteration divided by `last_hessian_scale`) is
//! below 10⁻⁹. Evolver's other defaults are kept (`hessian_normal` on, `check_increase` off).
//! Measured on the quick points while choosing this: `hessian_normal off` ended higher with 14 times
//! more warnings; plain `g 5` per stage left the solid's in-plane strain unrelaxed (`hessian_seek`
//! moves vertices along the normals only) and the energy rose with Y to 1.42 at α = 2.1, where
//! `conj_grad on` with `g 20` reaches 1.059 with a 2·10⁻¹⁰ step in 23 s. Each Evolver run has a
//! CPU-time budget (its own user + system time, so that other jobs on the machine do not cut it short;
//! measured: a 60 s wall-clock budget timed out on the smoke point while two sweeps shared the 2 cores);
//! a run that exceeds it, produces non-finite numbers or whose energy explodes is recorded as a
//! timeout or a blow-up, never as a number.
//!
//! The datafile (`mesh::io::write_fe`), the command script and Evolver's full output of every point
//! are kept in `DIR/minimizer_vs_evolver/<point>/` for inspection and re-runs.
//!
//! `--cross-start` asks whether each program's final state is a converged state of the other
//! (issue 6, item 2: "within 1 % of Evolver where it converges"). After the comparison of a point:
//! 1. *Evolver from our minimum*: our final positions, with the same flat reference (form factors)
//!    and targets, are written as a datafile at the target Y and Evolver runs only its final stage,
//!    up to [`EvolverProtocol::final_newton`] `hessian_seek` to the 10⁻⁹ step ([`cross_start_script`]:
//!    no `V` and no conjugate-gradient steps, which would move the vertices before the test). Its
//!    `total_energy` before the first iteration equals ours when both evaluate the same function
//!    (paper eqs M2–M3).
//! 2. *Ours from Evolver's final state*: our final stage (the protocol's [`minimize::Settings`],
//!    10⁻⁹ step and saddle check, [`CROSS_START_ITERATIONS`] iterations) from Evolver's final
//!    positions of the comparison run, in the full space with normal-only fluid steps
//!    ([`minimize::StepMode::NormalFluidSolidGauge`], the mode of the protocol's full-space polish:
//!    Evolver's state has no mirror symmetry to 10⁻⁹).
//!
//! Both go to `DIR/minimizer_cross_start.{md,csv}`; Evolver's files of step 1 are in
//! `DIR/minimizer_vs_evolver/<point>/from_ours/`.

use std::{
    f64::consts::PI,
    fmt::Write as _,
    io::Read as _,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    time::{Duration, Instant},
};

use mesh::{io::FeOptions, CompositeMesh, CompositeSpec, Region};

use crate::{
    error::XtaskError,
    output::{prepare_dir, write_atomic},
};

/// Which set of points to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointSet {
    /// The timing row, then α ∈ {1.0, 2.1}, φs = 0.08, v̄ = 0.985, t/R = 10⁻³, mesh target 600.
    Quick,
    /// The timing row, then the grid: α ∈ {1.0, 1.4, 2.1, 3.5}, φs ∈ {0.02, 0.08},
    /// v̄ ∈ {0.985, 0.995}, t/R = 10⁻⁴, mesh target 2500.
    Paper,
    /// One small point (α = 1, φs = 0.08, v̄ = 0.985, t/R = 10⁻³, h0 = 0.08, target 300: 1584
    /// facets) with a short Evolver budget (30 final Newton iterations, 60 s), for the command-line
    /// test.
    Smoke,
    /// The four points of `Paper` where Surface Evolver came to the 10⁻⁹ step in the measured
    /// comparison (t/R = 10⁻⁴, target 2500): (α, φs, v̄) = (1.4, 0.02, 0.985), (2.1, 0.02, 0.985),
    /// (2.1, 0.08, 0.985), (2.1, 0.02, 0.995) (final steps 2.1·10⁻¹⁰, 6.3·10⁻¹⁰, 3.0·10⁻⁹,
    /// 4.9·10⁻¹⁰); no timing row. The set of `--cross-start`.
    Converged,
}

impl PointSet {
    fn parse(s: &str) -> Result<Self, XtaskError> {
        match s {
            "quick" => Ok(Self::Quick),
            "paper" => Ok(Self::Paper),
            "smoke" => Ok(Self::Smoke),
            "converged" => Ok(Self::Converged),
            other => Err(XtaskError::Usage(format!(
                "`--points` = `{other}` is invalid: expected `quick`, `paper`, `smoke` or `converged`"
            ))),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Quick => "quick",
            Self::Paper => "paper",
            Self::Smoke => "smoke",
            Self::Converged => "converged",
        }
    }
}

/// One point of the comparison: the mesh and the physics both programs minimise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Outline parameter α of eq M1.
    pub alpha: f64,
    /// Solid area fraction φs.
    pub phi_s: f64,
    /// Target reduced volume v̄ = √(36π) V / A^{3/2}.
    pub reduced_volume: f64,
    /// Reduced thickness t/R = √(B/Y)/R.
    pub thickness_over_radius: f64,
    /// `CompositeSpec` background facet target (the real facet count is reported).
    pub target_facets: usize,
    /// `CompositeSpec::outline_edge` h0 (`None`: the mesh's default, min(h_bg/2, P/96)).
    pub outline_edge: Option<f64>,
    /// Whether this is the side-by-side timing row on the ~2.5·10³-facet mesh.
    pub timing_row: bool,
}

impl Point {
    fn label(&self) -> String {
        let h0 = self
            .outline_edge
            .map_or_else(String::new, |h| format!("_h{h}"));
        format!(
            "a{}_phi{}_v{}_t{:e}_n{}{h0}",
            self.alpha,
            self.phi_s,
            self.reduced_volume,
            self.thickness_over_radius,
            self.target_facets
        )
    }

    /// The mesh specification (shared by both programs).
    pub fn spec(&self) -> CompositeSpec {
        let mut spec = CompositeSpec::new(self.alpha, self.phi_s, self.target_facets);
        spec.outline_edge = self.outline_edge;
        spec
    }
}

/// The timing row: α = 1.0, φs = 0.08, v̄ = 0.985 on a mesh of about 2.5·10³ facets at the issue's
/// Y = 10⁸ (t/R = 10⁻⁴), where the issue measured Surface Evolver at 30–45 s per point. The default
/// band (h0 = P/96 = 0.037) alone gives 3.3·10³ facets at any background target, so the outline edge
/// is set to h0 = 0.08 ≈ h_bg/2 with target 1000: 2568 facets (measured).
pub fn timing_point() -> Point {
    Point {
        alpha: 1.0,
        phi_s: 0.08,
        reduced_volume: 0.985,
        thickness_over_radius: 1e-4,
        target_facets: 1000,
        outline_edge: Some(0.08),
        timing_row: true,
    }
}

/// The points of `set`, the timing row first (except for `Smoke` and `Converged`).
pub fn points(set: PointSet) -> Vec<Point> {
    let grid = |alphas: &[f64], phis: &[f64], vs: &[f64], t: f64, target: usize| {
        // v̄ outermost and α innermost, so that an interrupted run has every α of Figure 3 first.
        let mut out = Vec::new();
        for &reduced_volume in vs {
            for &phi_s in phis {
                for &alpha in alphas {
                    out.push(Point {
                        alpha,
                        phi_s,
                        reduced_volume,
                        thickness_over_radius: t,
                        target_facets: target,
                        outline_edge: None,
                        timing_row: false,
                    });
                }
            }
        }
        out
    };
    match set {
        PointSet::Quick => std::iter::once(timing_point())
            .chain(grid(&[1.0, 2.1], &[0.08], &[0.985], 1e-3, 600))
            .collect(),
        PointSet::Paper => std::iter::once(timing_point())
            .chain(grid(
                &[1.0, 1.4, 2.1, 3.5],
                &[0.02, 0.08],
                &[0.985, 0.995],
                1e-4,
                2500,
            ))
            .collect(),
        PointSet::Converged => [
            (1.4, 0.02, 0.985),
            (2.1, 0.02, 0.985),
            (2.1, 0.08, 0.985),
            (2.1, 0.02, 0.995),
        ]
        .iter()
        .flat_map(|&(a, phi, v)| grid(&[a], &[phi], &[v], 1e-4, 2500))
        .collect(),
        PointSet::Smoke => vec![Point {
            thickness_over_radius: 1e-3,
            target_facets: 300,
            timing_row: false,
            ..timing_point()
        }],
    }
}

/// Surface Evolver's protocol (the paper's: SI section 4 step 5 and Methods).
#[derive(Debug, Clone, PartialEq)]
pub struct EvolverProtocol {
    /// First Young modulus of the stiffness ramp (capped at the target); 10⁴.
    pub initial_young_modulus: f64,
    /// Growth of Y per stage; √10.
    pub young_factor: f64,
    /// Conjugate-gradient steps `g` per stage, after a vertex averaging `V` of the fluid; 20.
    pub gradient_steps: usize,
    /// `hessian_seek` iterations per intermediate stage at most; 10.
    pub stage_newton: usize,
    /// An intermediate stage ends early when the full Newton step is below this; 10⁻⁶.
    pub stage_step: f64,
    /// `hessian_seek` iterations at the target Y at most; 120 (the budget).
    pub final_newton: usize,
    /// Convergence: full Newton step below this; 10⁻⁹ (the paper's criterion).
    pub step_tolerance: f64,
    /// CPU-time budget of one Evolver run (user + system time of the process); 300 s. A wall-clock
    /// cap of ten times as much guards against a process that hangs without computing.
    pub timeout: Duration,
}

impl Default for EvolverProtocol {
    fn default() -> Self {
        Self {
            initial_young_modulus: 1e4,
            young_factor: 10f64.sqrt(),
            gradient_steps: 20,
            stage_newton: 10,
            stage_step: 1e-6,
            final_newton: 120,
            step_tolerance: 1e-9,
            timeout: Duration::from_secs(300),
        }
    }
}

impl EvolverProtocol {
    /// The stiffness stages: Y₀ = min(10⁴, Y), then ×√10 up to and including the target Y.
    pub fn young_stages(&self, young: f64) -> Vec<f64> {
        let mut y = self.initial_young_modulus.min(young);
        let mut out = vec![y];
        while y < young * (1.0 - 1e-12) {
            y = (y * self.young_factor).min(young);
            out.push(y);
        }
        out
    }
}

/// The geometry and targets shared by both programs for one point.
#[derive(Debug)]
pub struct SharedStart {
    /// The generated mesh (topology, flat reference of the solid).
    pub mesh: CompositeMesh,
    /// The start positions (two-cap embedding at the target v̄).
    pub start: Vec<nalgebra::Vector3<f64>>,
    /// Solid-area target: the generated mesh's (flat, unstrained) solid area.
    pub solid_area: f64,
    /// Fluid-area target: the generated mesh's fluid area.
    pub fluid_area: f64,
    /// Volume target v̄ A^{3/2}/√(36π), A = solid + fluid area.
    pub volume: f64,
}

impl SharedStart {
    /// Builds the mesh of `p` and the common start.
    pub fn new(p: &Point) -> Result<Self, XtaskError> {
        let mesh = mesh::composite_vesicle(&p.spec())
            .map_err(|e| XtaskError::Compute(format!("mesh of {}: {e}", p.label())))?;
        let start = minimize::embedding::two_cap_embedding(&mesh, p.reduced_volume);
        let solid_area = mesh.surface.region_area(Region::Solid);
        let fluid_area = mesh.surface.region_area(Region::Fluid);
        let area = solid_area + fluid_area;
        let volume = p.reduced_volume * area.powf(1.5) / (36.0 * PI).sqrt();
        Ok(Self {
            mesh,
            start,
            solid_area,
            fluid_area,
            volume,
        })
    }

    /// The Surface Evolver datafile: the start positions, the solid's flat form factors, the five
    /// quantities (bending with modulus 2B, strain with modulus Y₀, the two fixed areas) and the
    /// target volume.
    pub fn datafile(&self, initial_young: f64, poisson_ratio: f64) -> Result<String, XtaskError> {
        self.datafile_at(&self.start, initial_young, poisson_ratio)
    }

    /// As [`Self::datafile`] with the vertices at `positions` (one per vertex of the mesh) and the
    /// strain modulus `young`; the solid's form factors stay those of the flat reference.
    pub fn datafile_at(
        &self,
        positions: &[nalgebra::Vector3<f64>],
        young: f64,
        poisson_ratio: f64,
    ) -> Result<String, XtaskError> {
        let initial_young = young;
        let mut header = String::new();
        let _ = writeln!(header, "define vertex attribute ox real[3]");
        let _ = writeln!(
            header,
            "quantity bend energy modulus 2 method star_perp_sq_mean_curvature global"
        );
        let _ = writeln!(
            header,
            "quantity lastic energy modulus {initial_young:.17e} method linear_elastic"
        );
        let _ = writeln!(
            header,
            "quantity sarea fixed = {:.17e} method facet_area",
            self.solid_area
        );
        let _ = writeln!(
            header,
            "quantity farea fixed = {:.17e} method facet_area",
            self.fluid_area
        );
        let options = FeOptions {
            header,
            solid_facet_suffix: "lastic sarea".to_string(),
            fluid_facet_suffix: "farea".to_string(),
            poisson_ratio: Some(poisson_ratio),
            target_volume: Some(self.volume),
            body_suffix: String::new(),
        };
        let mut surface = self.mesh.surface.clone();
        surface
            .set_positions(positions)
            .map_err(|e| XtaskError::Compute(format!("start positions: {e}")))?;
        let mut out = Vec::new();
        mesh::io::write_fe(
            &mut out,
            &surface,
            Some(&self.mesh.reference_positions),
            &options,
        )
        .map_err(|e| XtaskError::Compute(format!("writing the Evolver datafile: {e}")))?;
        String::from_utf8(out).map_err(|e| XtaskError::Compute(e.to_string()))
    }
}

/// Settings and procedures shared by [`evolver_script`] and [`cross_start_script`]: Evolver's
/// defaults kept (`hessian_normal on`, `check_increase off`), conjugate gradient on, `fluid_average`
/// (`V` with the solid fixed) and `newton` (one `hessian_seek` that prints its `NEWTON` line and the
/// full Newton step, displacement / `last_hessian_scale`).
const SCRIPT_DEFINITIONS: &str = "set facet tension 0
hessian_normal on
check_increase off
conj_grad on
newton_total := 0
full_step := 1e300
moved := 0
blown := 0
fluid_average := { foreach facet ff where is_solid == 1 do { foreach ff.vertex vv do fix vv }; V; unfix vertex }
save_positions := { foreach vertex vv do { vv.ox[1] := vv.x; vv.ox[2] := vv.y; vv.ox[3] := vv.z } }
newton := {
  save_positions;
  hessian_seek;
  newton_total := newton_total + 1;
  moved := max(vertex, maximum(abs(x - ox[1]), maximum(abs(y - ox[2]), abs(z - ox[3]))));
  if last_hessian_scale > 0 then full_step := moved / last_hessian_scale else full_step := 1e300;
  if !(total_energy < 1e7) then blown := 1;
  printf \"NEWTON %g %d %.17e %.17e %.17e\\n\", lastic.modulus, newton_total, total_energy, moved, last_hessian_scale
}";

/// The end of every script: the `FINAL`, `CONSTRAINTS`, `CLOCK` and `VERTEX` lines, then `quit`.
const SCRIPT_REPORT: &str = "printf \"FINAL %.17e %.17e %.17e %d %d %d\\n\", total_energy, full_step, last_hessian_scale, newton_total, nk, blown
printf \"CONSTRAINTS %.17e %.17e %.17e\\n\", sarea.value, farea.value, body[1].volume
printf \"CLOCK %.6f\\n\", clock
foreach vertex vv do printf \"VERTEX %d %.17e %.17e %.17e\\n\", vv.id, vv.x, vv.y, vv.z
quit";

/// The Surface Evolver command script of [`EvolverProtocol`] for target Young modulus `young`.
///
/// It prints one machine-readable line per Newton iteration
/// (`NEWTON stage k energy displacement scale`), one per stage (`STAGE y energy newton`) and, at the
/// end, `FINAL energy step scale newton_total newton_final blown`, the constraint values
/// (`CONSTRAINTS solid fluid volume`), `CLOCK seconds` and the final positions (`VERTEX id x y z`).
pub fn evolver_script(protocol: &EvolverProtocol, young: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// Surface Evolver protocol of SI section 4 step 5: Y ramp, g + hessian_seek, V.\n{SCRIPT_DEFINITIONS}"
    );
    let stages = protocol.young_stages(young);
    let last = stages.len() - 1;
    for (i, y) in stages.iter().enumerate() {
        let budget = if i == last {
            protocol.final_newton
        } else {
            protocol.stage_newton
        };
        let tol = if i == last {
            protocol.step_tolerance
        } else {
            protocol.stage_step
        };
        let _ = writeln!(
            s,
            "lastic.modulus := {y:.17e}
if blown == 0 then {{ fluid_average; g {g}; full_step := 1e300; nk := 0; while nk < {budget} && full_step >= {tol:e} && blown == 0 do {{ newton; nk := nk + 1 }} }}
printf \"STAGE %g %.17e %d\\n\", lastic.modulus, total_energy, nk",
            g = protocol.gradient_steps,
        );
    }
    let _ = writeln!(s, "{SCRIPT_REPORT}");
    s
}

/// The command script of `--cross-start` step 1: Surface Evolver's final stage only, at the target
/// Young modulus `young`, from the positions of the datafile (our minimum). It prints
/// `START energy solid fluid volume` (the energy and constraint values before any move), then runs
/// one gradient iteration at scale 0 (`m 0; g 1`: `hessian_seek` needs the pressures a regular
/// iteration sets, "ERROR 1606: Pressures invalid"; at scale 0 it only projects onto the
/// constraints, which our state meets to 10⁻¹²), then at most [`EvolverProtocol::final_newton`]
/// `hessian_seek` until the full Newton step is below [`EvolverProtocol::step_tolerance`] or an
/// iteration does not move (`hessian_seek` found no descent along its direction: every further one
/// is the same), then the lines of [`evolver_script`] and `MOVES n step`: the iterations that moved
/// and the full Newton step of the last of them. No `V` and no conjugate-gradient steps: both would
/// move the vertices before the test.
pub fn cross_start_script(protocol: &EvolverProtocol, young: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// Surface Evolver's final stage (SI section 4 step 5) from our minimum: hessian_seek only.
{SCRIPT_DEFINITIONS}
lastic.modulus := {young:.17e}
printf \"START %.17e %.17e %.17e %.17e\\n\", total_energy, sarea.value, farea.value, body[1].volume
m 0
g 1
nk := 0
moves := 0
moved_step := 1e300
stuck := 0
while nk < {budget} && full_step >= {tol:e} && blown == 0 && stuck == 0 do {{ newton; nk := nk + 1; if moved > 0 && last_hessian_scale > 0 then {{ moves := moves + 1; moved_step := full_step }} else stuck := 1 }}
printf \"STAGE %g %.17e %d\\n\", lastic.modulus, total_energy, nk
printf \"MOVES %d %.17e\\n\", moves, moved_step
{SCRIPT_REPORT}",
        budget = protocol.final_newton,
        tol = protocol.step_tolerance,
    );
    s
}

/// How a Surface Evolver run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum EvolverStatus {
    /// Reached the full-Newton-step tolerance.
    Converged,
    /// Ran its whole Newton budget without reaching the tolerance.
    Budget,
    /// The energy became non-finite or exploded (> 10⁷), or the run printed no final line.
    BlewUp(String),
    /// Exceeded the CPU-time budget (seconds of CPU time) and was stopped.
    Timeout(f64),
    /// Surface Evolver could not be started.
    Failed(String),
}

impl EvolverStatus {
    fn text(&self) -> String {
        match self {
            Self::Converged => "converged".into(),
            Self::Budget => "budget".into(),
            Self::BlewUp(why) => format!("blew up: {why}"),
            Self::Timeout(s) => format!("timeout after {s:.0} s of CPU time"),
            Self::Failed(why) => format!("failed: {why}"),
        }
    }
}

/// The result of one Surface Evolver run.
#[derive(Debug, Clone, PartialEq)]
pub struct EvolverRun {
    /// How it ended.
    pub status: EvolverStatus,
    /// Final `total_energy` / (8πB), when finite.
    pub energy_over_8pi_b: Option<f64>,
    /// Full Newton step of the last iteration (displacement / scale), when defined.
    pub step: Option<f64>,
    /// `last_hessian_scale` of the last iteration.
    pub scale: Option<f64>,
    /// `hessian_seek` iterations over all stages.
    pub newton_total: usize,
    /// `hessian_seek` iterations at the target Y.
    pub newton_final: usize,
    /// Largest relative residual of A_solid, A_fluid, V.
    pub constraint_residual: Option<f64>,
    /// Wall time of the process.
    pub seconds: f64,
    /// Evolver's own CPU clock at the end.
    pub cpu_seconds: Option<f64>,
    /// Lines of Evolver's output containing `WARNING` or `ERROR`.
    pub warnings: usize,
    /// Final vertex positions (flat, 3 per vertex), when every vertex was printed.
    pub positions: Option<Vec<f64>>,
    /// |our energy functional at Evolver's final positions − Evolver's energy| / Evolver's energy:
    /// checks that both programs minimise the same function.
    pub energy_check: Option<f64>,
    /// Strain energy / (8πB) of the final positions, evaluated with our functional.
    pub strain_over_8pi_b: Option<f64>,
    /// `total_energy` / (8πB) before the first move, when the script prints it
    /// ([`cross_start_script`]'s `START` line).
    pub start_energy_over_8pi_b: Option<f64>,
    /// Largest relative residual of A_solid, A_fluid, V before the first move (`START` line).
    pub start_constraint_residual: Option<f64>,
    /// [`cross_start_script`]'s `MOVES` line: the `hessian_seek` iterations that moved the vertices
    /// and the full Newton step of the last of them (`None` if none moved).
    pub moves: Option<(usize, Option<f64>)>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Runs `exe` on `fe` with `cmd` (files in `dir`), at most `timeout` of its CPU time (and ten times
/// that of wall time), and parses the output (kept in `dir/evolver.log`).
pub fn run_evolver(
    exe: &Path,
    dir: &Path,
    datafile: &str,
    script: &str,
    targets: [f64; 3],
    step_tolerance: f64,
    timeout: Duration,
) -> Result<EvolverRun, XtaskError> {
    let fe = dir.join("start.fe");
    let cmd = dir.join("relax.cmd");
    let log = dir.join("evolver.log");
    write_atomic(&fe, datafile.as_bytes())?;
    write_atomic(&cmd, script.as_bytes())?;
    let io = |p: &Path, e: std::io::Error| XtaskError::Io {
        path: p.display().to_string(),
        message: e.to_string(),
    };
    let log_file = std::fs::File::create(&log).map_err(|e| io(&log, e))?;
    let err_file = log_file.try_clone().map_err(|e| io(&log, e))?;
    let t0 = Instant::now();
    let mut child = match Command::new(exe)
        .arg("-x")
        .arg("-f")
        .arg(&cmd)
        .arg(&fe)
        .stdin(Stdio::null())
        .stdout(log_file)
        .stderr(err_file)
        .spawn()
    {
        Ok(c) => c,
        Err(e) => {
            return Ok(EvolverRun::failed(EvolverStatus::Failed(format!(
                "cannot run {}: {e}",
                exe.display()
            ))))
        }
    };
    let mut timed_out = None;
    let mut printed = 0usize;
    loop {
        match child.try_wait() {
            Ok(Some(_)) => break,
            Ok(None) => {}
            Err(e) => return Err(io(exe, e)),
        }
        // Without /proc (not Linux) the budget falls back to wall time.
        let cpu = process_cpu_seconds(child.id()).unwrap_or_else(|| t0.elapsed().as_secs_f64());
        if cpu > timeout.as_secs_f64() || t0.elapsed() > 10 * timeout {
            // Our own child, by its handle.
            let _ = child.kill();
            let _ = child.wait();
            timed_out = Some(cpu);
            break;
        }
        std::thread::sleep(Duration::from_millis(250));
        printed = echo_stages(&log, printed);
    }
    let seconds = t0.elapsed().as_secs_f64();
    let mut text = String::new();
    std::fs::File::open(&log)
        .and_then(|mut f| f.read_to_string(&mut text))
        .map_err(|e| io(&log, e))?;
    echo_stages(&log, printed);
    let mut run = parse_output(&text, targets, step_tolerance);
    run.seconds = seconds;
    if let Some(cpu) = timed_out {
        run.status = EvolverStatus::Timeout(cpu);
    }
    Ok(run)
}

/// User + system CPU seconds of a running process from `/proc/PID/stat` (fields 14 and 15, in the
/// kernel's USER_HZ = 100 ticks per second on Linux); `None` where that file does not exist.
fn process_cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may contain spaces: count from after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k)?.parse::<f64>().ok();
    // After ')': state is field 3, so utime (14) and stime (15) are at offsets 11 and 12.
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// Prints the `STAGE` lines of the log after the first `already` ones to stderr; returns the count.
fn echo_stages(log: &Path, already: usize) -> usize {
    let Ok(text) = std::fs::read_to_string(log) else {
        return already;
    };
    let stages: Vec<&str> = text.lines().filter(|l| l.starts_with("STAGE ")).collect();
    for l in stages.iter().skip(already) {
        let w: Vec<&str> = l.split_whitespace().collect();
        if let [_, y, e, k] = w.as_slice() {
            let e: f64 = e.parse().unwrap_or(f64::NAN);
            eprintln!(
                "    evolver stage Y = {y}: E/8πB = {:.9}, {k} hessian_seek",
                e / (8.0 * PI)
            );
        }
    }
    stages.len().max(already)
}

impl EvolverRun {
    fn failed(status: EvolverStatus) -> Self {
        Self {
            status,
            energy_over_8pi_b: None,
            step: None,
            scale: None,
            newton_total: 0,
            newton_final: 0,
            constraint_residual: None,
            seconds: 0.0,
            cpu_seconds: None,
            warnings: 0,
            positions: None,
            energy_check: None,
            strain_over_8pi_b: None,
            start_energy_over_8pi_b: None,
            start_constraint_residual: None,
            moves: None,
        }
    }
}

/// Parses the machine-readable lines of [`evolver_script`]'s output; `targets` are A_solid, A_fluid,
/// V; the run converged when its last full Newton step is below `step_tolerance`.
pub fn parse_output(text: &str, targets: [f64; 3], step_tolerance: f64) -> EvolverRun {
    let num = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
    let mut run = EvolverRun::failed(EvolverStatus::BlewUp("no final line printed".into()));
    let mut last_newton: Option<(f64, f64, f64)> = None;
    let mut final_seen = false;
    let mut vertices: Vec<Option<[f64; 3]>> = Vec::new();
    let residual = |values: [&str; 3]| {
        let r = values
            .iter()
            .zip(targets)
            .map(|(v, t)| ((num(v) - t) / t).abs())
            .fold(0.0f64, |m, r| if r.is_nan() { f64::NAN } else { m.max(r) });
        finite(r)
    };
    for line in text.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if line.contains("WARNING") || line.contains("ERROR") {
            run.warnings += 1;
        }
        match w.as_slice() {
            ["NEWTON", _, n, e, moved, scale] => {
                run.newton_total = n.parse().unwrap_or(run.newton_total);
                last_newton = Some((num(e), num(moved), num(scale)));
            }
            ["FINAL", e, step, scale, total, k, blown] => {
                final_seen = true;
                let (e, step, scale) = (num(e), num(step), num(scale));
                run.newton_total = total.parse().unwrap_or(run.newton_total);
                run.newton_final = k.parse().unwrap_or(0);
                run.energy_over_8pi_b = finite(e / (8.0 * PI));
                run.scale = finite(scale);
                run.step = finite(step).filter(|s| *s < 1e299);
                run.status = if *blown != "0" || run.energy_over_8pi_b.is_none() {
                    EvolverStatus::BlewUp(if e.is_finite() {
                        format!("energy {:.3e}", e / (8.0 * PI))
                    } else {
                        "non-finite energy".into()
                    })
                } else if run.step.is_some_and(|s| s < step_tolerance) {
                    EvolverStatus::Converged
                } else {
                    EvolverStatus::Budget
                };
            }
            ["CONSTRAINTS", a, b, c] => run.constraint_residual = residual([a, b, c]),
            ["MOVES", k, step] => {
                let step = finite(num(step)).filter(|s| *s < 1e299);
                run.moves = k.parse().ok().map(|k| (k, step));
            }
            ["START", e, a, b, c] => {
                run.start_energy_over_8pi_b = finite(num(e) / (8.0 * PI));
                run.start_constraint_residual = residual([a, b, c]);
            }
            ["CLOCK", c] => run.cpu_seconds = finite(num(c)),
            ["VERTEX", id, x, y, z] => {
                if let Ok(id) = id.parse::<usize>() {
                    if id >= 1 {
                        if vertices.len() < id {
                            vertices.resize(id, None);
                        }
                        vertices[id - 1] = Some([num(x), num(y), num(z)]);
                    }
                }
            }
            _ => {}
        }
    }
    if !vertices.is_empty()
        && vertices
            .iter()
            .all(|v| v.is_some_and(|p| p.iter().all(|c| c.is_finite())))
    {
        run.positions = Some(vertices.iter().flatten().flatten().copied().collect());
    }
    if !final_seen {
        if let Some((e, _, _)) = last_newton {
            run.energy_over_8pi_b = None;
            run.status = EvolverStatus::BlewUp(if e.is_finite() {
                format!("no final line; last E/8πB {:.6}", e / (8.0 * PI))
            } else {
                "no final line; non-finite energy".into()
            });
        }
    }
    run
}

/// The result of our minimiser on one point.
#[derive(Debug, Clone, PartialEq)]
pub struct OursRun {
    /// `None` when converged, else the typed error's message.
    pub error: Option<String>,
    /// E/(8πB) of the converged state.
    pub energy_over_8pi_b: Option<f64>,
    /// Last full Newton step (infinity norm).
    pub step: Option<f64>,
    /// Largest relative constraint residual.
    pub constraint_residual: Option<f64>,
    /// Lowest eigenvalue of the constrained Hessian (saddle check).
    pub lowest_eigenvalue: Option<f64>,
    /// Integrated Gaussian curvature of the solid interior.
    pub solid_gaussian_curvature: Option<f64>,
    /// Strain energy / (8πB) of the converged state.
    pub strain_over_8pi_b: Option<f64>,
    /// Newton iterations over all stages (of a failed run: up to the failure).
    pub iterations: usize,
    /// Wall time over all stages, mesh included.
    pub seconds: f64,
    /// CPU time (user + system, all threads of this process) over the same run; `None` without
    /// `/proc`.
    pub cpu_seconds: Option<f64>,
    /// Final vertex positions (flat, 3 per vertex) of the converged state.
    pub positions: Option<Vec<f64>>,
}

/// Runs [`minimize::relax_composite`] on `p` and checks that it minimised the mesh of `shared`.
pub fn run_ours(p: &Point, shared: &SharedStart) -> OursRun {
    let protocol = minimize::Protocol::new(
        p.spec(),
        p.thickness_over_radius,
        elastic::DEFAULT_POISSON,
        p.reduced_volume,
    );
    let t0 = Instant::now();
    let cpu0 = process_cpu_seconds(std::process::id());
    let mut stage_iterations = 0;
    let result = minimize::relax_composite(&protocol, &mut |progress| {
        if let minimize::Progress::Stage(s) = progress {
            stage_iterations += s.iterations;
            eprintln!(
                "    ours stage {:?}: {}, {} iterations, {:.1} s, E/8πB = {:.9}",
                s.stage,
                if s.converged { "converged" } else { "failed" },
                s.iterations,
                s.seconds,
                s.energy_over_8pi_b
            );
        }
    });
    let seconds = t0.elapsed().as_secs_f64();
    let cpu_seconds = cpu0
        .zip(process_cpu_seconds(std::process::id()))
        .map(|(a, b)| b - a);
    match result {
        Ok(r) => {
            let same = r.mesh.surface.triangles() == shared.mesh.surface.triangles()
                && r.mesh.reference_positions == shared.mesh.reference_positions;
            let s = &r.outcome.state;
            OursRun {
                error: (!same).then(|| "minimised a different mesh than Evolver's".to_string()),
                energy_over_8pi_b: finite(r.report.energy_over_8pi_b),
                step: finite(s.step),
                constraint_residual: finite(s.constraint_residual),
                lowest_eigenvalue: r.outcome.lowest_eigenvalue.and_then(finite),
                solid_gaussian_curvature: finite(r.report.solid_gaussian_curvature),
                strain_over_8pi_b: finite(r.report.strain_over_8pi_b),
                iterations: r.iterations,
                seconds: r.seconds,
                cpu_seconds,
                positions: Some(s.x.clone()),
            }
        }
        Err(e) => {
            let last = e.last_state();
            OursRun {
                error: Some(e.to_string()),
                energy_over_8pi_b: None,
                step: last.and_then(|s| finite(s.step)),
                constraint_residual: last.and_then(|s| finite(s.constraint_residual)),
                lowest_eigenvalue: None,
                solid_gaussian_curvature: None,
                strain_over_8pi_b: None,
                iterations: stage_iterations,
                seconds,
                cpu_seconds,
                positions: None,
            }
        }
    }
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The point.
    pub point: Point,
    /// Facets of the mesh.
    pub facets: usize,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Our minimiser.
    pub ours: OursRun,
    /// Surface Evolver.
    pub evolver: EvolverRun,
}

impl Row {
    /// (ours − Evolver) / |Evolver| of E/8πB, when both are finite (ours converged).
    pub fn rel_diff(&self) -> Option<f64> {
        match (self.ours.energy_over_8pi_b, self.evolver.energy_over_8pi_b) {
            (Some(a), Some(b)) if b != 0.0 => finite((a - b) / b.abs()),
            _ => None,
        }
    }
}

/// Our energy functional (star_perp bending, strain with Y, ν = 0.4) at Evolver's final positions:
/// its difference from Evolver's final energy (relative) and its strain part / (8πB).
fn energy_check(shared: &SharedStart, run: &EvolverRun, young: f64) -> Option<(f64, f64)> {
    use elastic::Functional as _;
    let x = run.positions.as_ref()?;
    let e = run.energy_over_8pi_b? * 8.0 * PI;
    if x.len() != 3 * shared.mesh.surface.n_vertices() {
        return None;
    }
    let params = elastic::Parameters {
        young_modulus: young,
        poisson_ratio: elastic::DEFAULT_POISSON,
        ..elastic::Parameters::default()
    };
    let model = elastic::Model::new(
        &shared.mesh.surface,
        &shared.mesh.reference_positions,
        &params,
    )
    .ok()?;
    let ours = model.energy.value(x).ok()?;
    let strain = model.strain.value(x).ok()?;
    Some((
        finite(((ours - e) / e).abs())?,
        finite(strain / (8.0 * PI))?,
    ))
}

/// Runs both programs on `p`, Evolver's files in `work`.
pub fn compare_point(
    p: &Point,
    exe: &Path,
    protocol: &EvolverProtocol,
    work: &Path,
) -> Result<Row, XtaskError> {
    compare_on(p, &SharedStart::new(p)?, exe, protocol, work)
}

/// [`compare_point`] on the mesh and start `shared` of `p`.
pub fn compare_on(
    p: &Point,
    shared: &SharedStart,
    exe: &Path,
    protocol: &EvolverProtocol,
    work: &Path,
) -> Result<Row, XtaskError> {
    let young = 1.0 / (p.thickness_over_radius * p.thickness_over_radius);
    let stages = protocol.young_stages(young);
    let dir = work.join(p.label());
    prepare_dir(&dir)?;
    let fe = shared.datafile(stages[0], elastic::DEFAULT_POISSON)?;
    let script = evolver_script(protocol, young);
    eprintln!(
        "  {} facets, {} vertices; Surface Evolver ({} stiffness stages, budget {} s):",
        shared.mesh.surface.n_facets(),
        shared.mesh.surface.n_vertices(),
        stages.len(),
        protocol.timeout.as_secs()
    );
    let evolver = run_evolver(
        exe,
        &dir,
        &fe,
        &script,
        [shared.solid_area, shared.fluid_area, shared.volume],
        protocol.step_tolerance,
        protocol.timeout,
    )?;
    let mut evolver = evolver;
    if let Some((check, strain)) = energy_check(shared, &evolver, young) {
        evolver.energy_check = Some(check);
        evolver.strain_over_8pi_b = Some(strain);
    }
    eprintln!(
        "  Surface Evolver: {}, E/8πB = {}, {} hessian_seek, {:.1} s; ours:",
        evolver.status.text(),
        opt(evolver.energy_over_8pi_b, 10),
        evolver.newton_total,
        evolver.seconds
    );
    let ours = run_ours(p, shared);
    eprintln!(
        "  ours: {}, E/8πB = {}, step {}, {} iterations, {:.1} s",
        ours.error.as_deref().unwrap_or("converged"),
        opt(ours.energy_over_8pi_b, 10),
        sci(ours.step),
        ours.iterations,
        ours.seconds
    );
    Ok(Row {
        point: *p,
        facets: shared.mesh.surface.n_facets(),
        vertices: shared.mesh.surface.n_vertices(),
        ours,
        evolver,
    })
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".into(), |v| format!("{v:.digits$}"))
}

fn sci(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |v| format!("{v:.1e}"))
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v}"))
}

fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "'"))
}

/// The CSV table (full precision; empty cells where a value does not exist).
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "alpha,phi_s,reduced_volume,thickness_over_radius,target_facets,facets,vertices,timing_row,\
ours_status,ours_energy_over_8pi_b,ours_step,ours_constraint_residual,ours_lowest_eigenvalue,\
ours_solid_gaussian_curvature,ours_strain_over_8pi_b,ours_iterations,ours_seconds,ours_cpu_seconds,\
evolver_status,evolver_energy_over_8pi_b,evolver_step,evolver_scale,evolver_newton_total,\
evolver_newton_final,evolver_seconds,evolver_cpu_seconds,evolver_met_step,evolver_constraint_residual,\
evolver_warnings,evolver_energy_check,evolver_strain_over_8pi_b,rel_diff_ours_minus_evolver\n",
    );
    for r in rows {
        let p = &r.point;
        let o = &r.ours;
        let e = &r.evolver;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            p.target_facets,
            r.facets,
            r.vertices,
            p.timing_row,
            quoted(o.error.as_deref().unwrap_or("converged")),
            cell(o.energy_over_8pi_b),
            cell(o.step),
            cell(o.constraint_residual),
            cell(o.lowest_eigenvalue),
            cell(o.solid_gaussian_curvature),
            cell(o.strain_over_8pi_b),
            o.iterations,
            o.seconds,
            cell(o.cpu_seconds),
            quoted(&e.status.text()),
            cell(e.energy_over_8pi_b),
            cell(e.step),
            cell(e.scale),
            e.newton_total,
            e.newton_final,
            e.seconds,
            cell(e.cpu_seconds),
            e.status == EvolverStatus::Converged,
            cell(e.constraint_residual),
            e.warnings,
            cell(e.energy_check),
            cell(e.strain_over_8pi_b),
            cell(r.rel_diff()),
        );
    }
    s
}

/// The markdown table with a legend.
pub fn to_markdown(rows: &[Row], protocol: &EvolverProtocol, set: PointSet) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Our minimiser and Surface Evolver 2.70 (`evolver-nox-d`) on the same mesh, start and physics \
(points `{}`; B = R = 1, ν = 0.4, Y = B/t², fixed A_solid, A_fluid, V). Ours: `minimize::relax_composite` \
(Y ramp from 10⁴, Newton to a 10⁻⁹ step, saddle check). Evolver: Y ramp from {:e} by ×{:.4} per stage, each \
stage `V` (fluid vertices), `g {}` (conjugate gradient), up to {} `hessian_seek`; at the target Y up to {} `hessian_seek` until the full Newton \
step (max vertex displacement / `last_hessian_scale`) < {:e}; budget {} s of CPU time per run. \
\"step\" is the infinity norm of the last full Newton step; \"resid.\" the largest relative residual of \
A_solid, A_fluid, V; ΔE = (ours − Evolver)/Evolver of E/8πB. The first row (†) is the side-by-side timing \
on one ≈2.5·10³-facet mesh at the issue's Y = 10⁸. The time ratio is Evolver's CPU time (its `clock`) over \
ours (user + system time of all our threads), so that other jobs on the machine do not change it.\n",
        set.name(),
        protocol.initial_young_modulus,
        protocol.young_factor,
        protocol.gradient_steps,
        protocol.stage_newton,
        protocol.final_newton,
        protocol.step_tolerance,
        protocol.timeout.as_secs()
    );
    let _ = writeln!(
        s,
        "| α | φs | v̄ | t/R | facets | ours E/8πB | ours step | ours resid. | ours λ_min | ours its | ours s \
| ours CPU s | Evolver E/8πB | Evolver step | Evolver scale | Evolver Newton | Evolver s | Evolver CPU s | Evolver < 10⁻⁹ \
| Evolver resid. | ΔE | CPU time ratio |"
    );
    let _ = writeln!(
        s,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|"
    );
    for r in rows {
        let p = &r.point;
        let o = &r.ours;
        let e = &r.evolver;
        let ours_e = match (&o.error, o.energy_over_8pi_b) {
            (None, Some(v)) => format!("{v:.8}"),
            (Some(err), _) => format!("failed: {err}"),
            (None, None) => "—".into(),
        };
        let ev_e = match (&e.status, e.energy_over_8pi_b) {
            (EvolverStatus::Converged | EvolverStatus::Budget, Some(v)) => format!("{v:.8}"),
            (status, _) => status.text(),
        };
        let met = match e.status {
            EvolverStatus::Converged => "yes",
            EvolverStatus::Budget => "no",
            _ => "—",
        };
        let ratio = match (o.error.is_none(), e.cpu_seconds, o.cpu_seconds) {
            (true, Some(ec), Some(oc)) if oc > 0.0 => format!("{:.1}", ec / oc),
            (true, _, _) if o.seconds > 0.0 => format!("{:.1} (wall)", e.seconds / o.seconds),
            _ => "—".into(),
        };
        let cpu = |c: Option<f64>| c.map_or_else(|| "—".into(), |c| format!("{c:.1}"));
        let _ = writeln!(
            s,
            "| {}{} | {} | {} | {:e} | {} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} |",
            p.alpha,
            if p.timing_row { " †" } else { "" },
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            r.facets,
            ours_e,
            sci(o.step),
            sci(o.constraint_residual),
            o.lowest_eigenvalue.map_or_else(|| "—".into(), |v| format!("{v:.2e}")),
            o.iterations,
            o.seconds,
            cpu(o.cpu_seconds),
            ev_e,
            sci(e.step),
            e.scale.map_or_else(|| "—".into(), |v| format!("{v:.2}")),
            e.newton_total,
            e.seconds,
            cpu(e.cpu_seconds),
            met,
            sci(e.constraint_residual),
            r.rel_diff().map_or_else(|| "—".into(), |v| format!("{v:+.2e}")),
            ratio,
        );
    }
    let _ = writeln!(
        s,
        "\nWhere the energy goes (both evaluated with our functionals): strain / 8πB of the final states \
and our solid's integrated Gaussian curvature (angle deficits of the solid-interior vertices).\n\n\
| α | φs | v̄ | t/R | ours strain/8πB | Evolver strain/8πB | ours ∫K dA, solid |\n|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in rows {
        let p = &r.point;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:e} | {} | {} | {} |",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            sci(r.ours.strain_over_8pi_b),
            sci(r.evolver.strain_over_8pi_b),
            sci(r.ours.solid_gaussian_curvature),
        );
    }
    let checks: Vec<f64> = rows.iter().filter_map(|r| r.evolver.energy_check).collect();
    if let Some(worst) = checks.iter().copied().reduce(f64::max) {
        let _ = writeln!(
            s,
            "\nSame function: our energy functional evaluated at Evolver's final positions differs from \
Evolver's `total_energy` by at most {worst:.1e} (relative) over {} rows.",
            checks.len()
        );
    }
    let warnings: usize = rows.iter().map(|r| r.evolver.warnings).sum();
    let _ = writeln!(
        s,
        "Evolver printed {warnings} warnings over {} runs (non-positive-definite Hessians, constraint \
projections not converging in 10 steps); its logs are in `minimizer_vs_evolver/<point>/evolver.log`.",
        rows.len()
    );
    s
}

/// Two final energies count as the same minimum when they differ by at most this, relative.
pub const SAME_MINIMUM: f64 = 1e-6;

/// Iteration budget of our final stage from Evolver's state: the protocol's final settings have 200,
/// enough from a converged stiffness stage (3 iterations in the smoke run) but not from a state whose
/// strain is unrelaxed (measured on the smoke point: 257 iterations to the 10⁻⁹ step).
pub const CROSS_START_ITERATIONS: usize = 1000;

/// Our final stage started from another program's final state (`--cross-start` step 2).
#[derive(Debug, Clone, PartialEq)]
pub struct OursFromEvolver {
    /// `None` when converged, else the typed error's message.
    pub error: Option<String>,
    /// E/(8πB) of the start (Evolver's final positions), with our functional.
    pub start_energy_over_8pi_b: Option<f64>,
    /// E/(8πB) of the converged state, or of the last accepted state when `error` is set.
    pub energy_over_8pi_b: Option<f64>,
    /// Last full Newton step (infinity norm).
    pub step: Option<f64>,
    /// Lowest eigenvalue of the constrained Hessian (saddle check) of the converged state.
    pub lowest_eigenvalue: Option<f64>,
    /// Strain energy / (8πB) of the final state.
    pub strain_over_8pi_b: Option<f64>,
    /// Newton iterations (saddle escapes included).
    pub iterations: usize,
    /// Wall time.
    pub seconds: f64,
}

/// Flat coordinates (3 per vertex) as positions.
fn vectors(x: &[f64]) -> Vec<nalgebra::Vector3<f64>> {
    x.chunks(3)
        .map(|c| nalgebra::Vector3::new(c[0], c[1], c[2]))
        .collect()
}

/// Our final stage on the mesh of `shared` from the positions `x` (flat, 3 per vertex): the
/// problem of the protocol at the target Y (B = R = 1, ν = 0.4, targets A_solid, A_fluid and V of
/// `shared`), full space with normal-only fluid steps and the solid's rigid motion held
/// ([`minimize::StepMode::NormalFluidSolidGauge`]), the protocol's final [`minimize::Settings`]
/// (10⁻⁹ step, saddle check, SI section 4 step 5) with [`CROSS_START_ITERATIONS`] iterations.
pub fn run_ours_from(p: &Point, shared: &SharedStart, x: &[f64]) -> OursFromEvolver {
    let t0 = Instant::now();
    let mut run = OursFromEvolver {
        error: None,
        start_energy_over_8pi_b: None,
        energy_over_8pi_b: None,
        step: None,
        lowest_eigenvalue: None,
        strain_over_8pi_b: None,
        iterations: 0,
        seconds: 0.0,
    };
    let result = ours_from(p, shared, x, &mut run);
    if let Err(e) = result {
        run.error = Some(e);
    }
    run.seconds = t0.elapsed().as_secs_f64();
    run
}

fn ours_from(
    p: &Point,
    shared: &SharedStart,
    x: &[f64],
    run: &mut OursFromEvolver,
) -> Result<(), String> {
    let n = shared.mesh.surface.n_vertices();
    if x.len() != 3 * n {
        return Err(format!(
            "start has {} coordinates, the mesh {} vertices",
            x.len(),
            n
        ));
    }
    let mut surface = shared.mesh.surface.clone();
    surface
        .set_positions(&vectors(x))
        .map_err(|e| format!("start positions: {e}"))?;
    let protocol = minimize::Protocol::new(
        p.spec(),
        p.thickness_over_radius,
        elastic::DEFAULT_POISSON,
        p.reduced_volume,
    );
    let params = elastic::Parameters {
        young_modulus: 1.0 / (p.thickness_over_radius * p.thickness_over_radius),
        poisson_ratio: elastic::DEFAULT_POISSON,
        ..elastic::Parameters::default()
    };
    let mut problem = minimize::VesicleProblem::with_step_mode(
        &surface,
        &shared.mesh.reference_positions,
        &params,
        p.reduced_volume,
        minimize::StepMode::NormalFluidSolidGauge,
    )
    .map_err(|e| e.to_string())?;
    problem
        .set_fluid_area(shared.fluid_area, p.reduced_volume)
        .map_err(|e| e.to_string())?;
    // The same targets as Evolver's and our protocol's (constraints: solid area, fluid area,
    // volume, then the gauge).
    let targets = [shared.solid_area, shared.fluid_area, shared.volume];
    for (c, t) in problem.problem.constraints().iter().zip(targets) {
        let close = ((c.target - t) / t).abs() < 1e-12;
        if !close {
            return Err(format!(
                "constraint `{}` has target {:e}, the shared start {t:e}",
                c.name, c.target
            ));
        }
    }
    run.start_energy_over_8pi_b = problem
        .report(x)
        .ok()
        .and_then(|r| finite(r.energy_over_8pi_b));
    let settings = minimize::Settings {
        max_iterations: CROSS_START_ITERATIONS,
        ..protocol.settings.clone()
    };
    let mut solver =
        minimize::Minimizer::new(&problem.problem, settings).map_err(|e| e.to_string())?;
    let mut last_print = Instant::now();
    let result = solver.minimize_with(&problem.problem, x, &mut |r| {
        run.iterations = run.iterations.max(r.iteration);
        if last_print.elapsed() > Duration::from_secs(10) {
            last_print = Instant::now();
            eprintln!(
                "    ours from Evolver: iteration {}, E/8πB = {:.10}, step {:.1e}",
                r.iteration,
                r.energy / (8.0 * PI),
                r.newton_step
            );
        }
    });
    match result {
        Ok(out) => {
            let report = problem.report(&out.state.x).map_err(|e| e.to_string())?;
            run.iterations = out.iterations;
            run.energy_over_8pi_b = finite(report.energy_over_8pi_b);
            run.step = finite(out.state.step);
            run.lowest_eigenvalue = out.lowest_eigenvalue.and_then(finite);
            run.strain_over_8pi_b = finite(report.strain_over_8pi_b);
            Ok(())
        }
        Err(e) => {
            if let Some(last) = e.last_state() {
                run.energy_over_8pi_b = finite(last.energy / (8.0 * PI));
                run.step = finite(last.step);
                run.strain_over_8pi_b = problem
                    .report(&last.x)
                    .ok()
                    .and_then(|r| finite(r.strain_over_8pi_b));
            }
            Err(e.to_string())
        }
    }
}

/// Surface Evolver's final stage ([`cross_start_script`]) from the positions `x` (flat, 3 per
/// vertex) on the mesh of `shared` at the target Y; files in `dir`. The final positions are
/// re-scored with our functional ([`EvolverRun::energy_check`]).
pub fn run_evolver_from(
    p: &Point,
    shared: &SharedStart,
    x: &[f64],
    exe: &Path,
    protocol: &EvolverProtocol,
    dir: &Path,
) -> Result<EvolverRun, XtaskError> {
    if x.len() != 3 * shared.mesh.surface.n_vertices() {
        return Ok(EvolverRun::failed(EvolverStatus::Failed(format!(
            "start has {} coordinates, the mesh {} vertices",
            x.len(),
            shared.mesh.surface.n_vertices()
        ))));
    }
    let young = 1.0 / (p.thickness_over_radius * p.thickness_over_radius);
    prepare_dir(dir)?;
    let fe = shared.datafile_at(&vectors(x), young, elastic::DEFAULT_POISSON)?;
    let mut run = run_evolver(
        exe,
        dir,
        &fe,
        &cross_start_script(protocol, young),
        [shared.solid_area, shared.fluid_area, shared.volume],
        protocol.step_tolerance,
        protocol.timeout,
    )?;
    if let Some((check, strain)) = energy_check(shared, &run, young) {
        run.energy_check = Some(check);
        run.strain_over_8pi_b = Some(strain);
    }
    Ok(run)
}

/// How Evolver's cross-start run ended, in the table's words.
fn cross_status(e: &EvolverRun) -> String {
    match (&e.status, e.moves) {
        (EvolverStatus::Converged, _) => "10⁻⁹ step".into(),
        (EvolverStatus::Budget, Some((k, _))) if k < e.newton_final => {
            format!("no descent at iteration {}", k + 1)
        }
        (status, _) => status.text(),
    }
}

/// One row of the cross-start table: the comparison run of a point and both cross-starts.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossRow {
    /// The comparison run (positions dropped).
    pub row: Row,
    /// Step 1, Evolver from our minimum (`None` when ours did not converge).
    pub evolver_from_ours: Option<EvolverRun>,
    /// Step 2, ours from Evolver's final state (`None` when Evolver printed no final positions).
    pub ours_from_evolver: Option<OursFromEvolver>,
}

/// (a − b) / |b| when both exist.
fn rel(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b != 0.0 => finite((a - b) / b.abs()),
        _ => None,
    }
}

impl CrossRow {
    /// (Evolver's `total_energy` at our minimum − our energy) / ours: the same functional.
    pub fn evolver_start_diff(&self) -> Option<f64> {
        let e = self.evolver_from_ours.as_ref()?;
        rel(e.start_energy_over_8pi_b, self.row.ours.energy_over_8pi_b)
    }

    /// (Evolver's final energy from our minimum − ours) / ours.
    pub fn evolver_final_diff(&self) -> Option<f64> {
        let e = self.evolver_from_ours.as_ref()?;
        rel(e.energy_over_8pi_b, self.row.ours.energy_over_8pi_b)
    }

    /// Evolver met its 10⁻⁹ step from our minimum and stayed within [`SAME_MINIMUM`] of it.
    pub fn evolver_stays(&self) -> bool {
        self.evolver_from_ours
            .as_ref()
            .is_some_and(|e| e.status == EvolverStatus::Converged)
            && self
                .evolver_final_diff()
                .is_some_and(|d| d.abs() <= SAME_MINIMUM)
    }

    /// (our final energy from Evolver's state − our minimum) / our minimum.
    pub fn ours_final_diff(&self) -> Option<f64> {
        let o = self.ours_from_evolver.as_ref()?;
        rel(o.energy_over_8pi_b, self.row.ours.energy_over_8pi_b)
    }

    /// Ours converged from Evolver's state to within [`SAME_MINIMUM`] of our minimum.
    pub fn ours_reaches(&self) -> bool {
        self.ours_from_evolver
            .as_ref()
            .is_some_and(|o| o.error.is_none())
            && self
                .ours_final_diff()
                .is_some_and(|d| d.abs() <= SAME_MINIMUM)
    }

    /// Where Evolver's run from our minimum ended, relative to it: `yes` ([`Self::evolver_stays`]),
    /// `stays, no descent` (within [`SAME_MINIMUM`], stopped because `hessian_seek` found no lower
    /// energy), `lower` / `higher` (by more than [`SAME_MINIMUM`]), `no` (no final energy).
    pub fn evolver_verdict(&self) -> &'static str {
        let stuck = self
            .evolver_from_ours
            .as_ref()
            .is_some_and(|e| cross_status(e).starts_with("no descent"));
        verdict(self.evolver_final_diff(), self.evolver_stays(), stuck)
    }

    /// Where our run from Evolver's state ended, relative to our minimum: `yes`
    /// ([`Self::ours_reaches`]), `lower` / `higher` (converged, by more than [`SAME_MINIMUM`]), `no`
    /// (not converged).
    pub fn ours_verdict(&self) -> &'static str {
        let converged = self
            .ours_from_evolver
            .as_ref()
            .is_some_and(|o| o.error.is_none());
        if !converged {
            return "no";
        }
        verdict(self.ours_final_diff(), self.ours_reaches(), false)
    }
}

fn verdict(diff: Option<f64>, same: bool, stuck: bool) -> &'static str {
    match diff {
        _ if same => "yes",
        Some(d) if d.abs() <= SAME_MINIMUM && stuck => "stays, no descent",
        Some(d) if d < -SAME_MINIMUM => "lower",
        Some(d) if d > SAME_MINIMUM => "higher",
        _ => "no",
    }
}

/// Runs both cross-starts of `row` (the comparison of `p` on `shared`), Evolver's files in
/// `work/<point>/from_ours/`.
pub fn cross_point(
    p: &Point,
    shared: &SharedStart,
    mut row: Row,
    exe: &Path,
    protocol: &EvolverProtocol,
    work: &Path,
) -> Result<CrossRow, XtaskError> {
    let evolver_from_ours = match (&row.ours.error, &row.ours.positions) {
        (None, Some(x)) => {
            eprintln!("  cross-start 1: Surface Evolver's final stage from our minimum");
            let dir = work.join(p.label()).join("from_ours");
            let run = run_evolver_from(p, shared, x, exe, protocol, &dir)?;
            eprintln!(
                "  Evolver from ours: {}, start E/8πB = {}, final {}, step {}, {} hessian_seek, {:.1} s",
                run.status.text(),
                opt(run.start_energy_over_8pi_b, 12),
                opt(run.energy_over_8pi_b, 12),
                sci(run.step),
                run.newton_total,
                run.seconds
            );
            Some(run)
        }
        _ => None,
    };
    let ours_from_evolver = row.evolver.positions.as_ref().map(|x| {
        eprintln!("  cross-start 2: our final stage from Surface Evolver's final state");
        let run = run_ours_from(p, shared, x);
        eprintln!(
            "  ours from Evolver: {}, start E/8πB = {}, final {}, step {}, {} iterations, {:.1} s",
            run.error.as_deref().unwrap_or("converged"),
            opt(run.start_energy_over_8pi_b, 12),
            opt(run.energy_over_8pi_b, 12),
            sci(run.step),
            run.iterations,
            run.seconds
        );
        run
    });
    row.ours.positions = None;
    row.evolver.positions = None;
    Ok(CrossRow {
        row,
        evolver_from_ours: evolver_from_ours.map(|mut e| {
            e.positions = None;
            e
        }),
        ours_from_evolver,
    })
}

/// The cross-start CSV (full precision; empty cells where a value does not exist).
pub fn cross_to_csv(rows: &[CrossRow]) -> String {
    let mut s = String::from(
        "alpha,phi_s,reduced_volume,thickness_over_radius,target_facets,facets,\
ours_status,ours_energy_over_8pi_b,ours_step,evolver_status,evolver_energy_over_8pi_b,evolver_step,\
rel_diff_ours_minus_evolver,\
from_ours_status,from_ours_start_energy_over_8pi_b,from_ours_start_rel_diff,\
from_ours_start_constraint_residual,from_ours_energy_over_8pi_b,from_ours_step,from_ours_newton,\
from_ours_moving_newton,from_ours_last_moving_step,\
from_ours_seconds,from_ours_warnings,from_ours_energy_check,from_ours_strain_over_8pi_b,\
from_ours_rel_diff_vs_ours,from_ours_stays,from_ours_verdict,\
from_evolver_status,from_evolver_start_energy_over_8pi_b,from_evolver_energy_over_8pi_b,\
from_evolver_step,from_evolver_lowest_eigenvalue,from_evolver_strain_over_8pi_b,\
from_evolver_iterations,from_evolver_seconds,from_evolver_rel_diff_vs_ours,from_evolver_reaches_ours,\
from_evolver_verdict\n",
    );
    for c in rows {
        let r = &c.row;
        let p = &r.point;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            p.target_facets,
            r.facets,
            quoted(r.ours.error.as_deref().unwrap_or("converged")),
            cell(r.ours.energy_over_8pi_b),
            cell(r.ours.step),
            quoted(&r.evolver.status.text()),
            cell(r.evolver.energy_over_8pi_b),
            cell(r.evolver.step),
            cell(r.rel_diff()),
        );
        match &c.evolver_from_ours {
            Some(e) => {
                let _ = write!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},",
                    quoted(&cross_status(e)),
                    cell(e.start_energy_over_8pi_b),
                    cell(c.evolver_start_diff()),
                    cell(e.start_constraint_residual),
                    cell(e.energy_over_8pi_b),
                    cell(e.step),
                    e.newton_final,
                    e.moves.map_or_else(String::new, |(k, _)| k.to_string()),
                    cell(e.moves.and_then(|(_, step)| step)),
                    e.seconds,
                    e.warnings,
                    cell(e.energy_check),
                    cell(e.strain_over_8pi_b),
                    cell(c.evolver_final_diff()),
                    c.evolver_stays(),
                    quoted(c.evolver_verdict()),
                );
            }
            None => s.push_str("\"not run: ours did not converge\",,,,,,,,,,,,,,false,\"no\","),
        }
        match &c.ours_from_evolver {
            Some(o) => {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{}",
                    quoted(o.error.as_deref().unwrap_or("converged")),
                    cell(o.start_energy_over_8pi_b),
                    cell(o.energy_over_8pi_b),
                    cell(o.step),
                    cell(o.lowest_eigenvalue),
                    cell(o.strain_over_8pi_b),
                    o.iterations,
                    o.seconds,
                    cell(c.ours_final_diff()),
                    c.ours_reaches(),
                    quoted(c.ours_verdict()),
                );
            }
            None => s.push_str("\"not run: no Evolver final state\",,,,,,,,,false,\"no\"\n"),
        }
    }
    s
}

/// The cross-start markdown table with a legend.
pub fn cross_to_markdown(rows: &[CrossRow], protocol: &EvolverProtocol, set: PointSet) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Cross-starts (points `{}`; t/R, mesh and physics as in the comparison table). **Evolver from ours**: \
our final positions (same flat reference, targets, Y) as a datafile, then Evolver's final stage only: up to {} \
`hessian_seek` until the full Newton step < {:e} (no `V`, no `g`), budget {} s. E₀ is Evolver's `total_energy` \
before the first move; ΔE₀ = (E₀ − ours)/ours checks that both evaluate the same function. **Ours from Evolver**: \
our final stage (10⁻⁹ step, saddle check, at most {} iterations; full space, normal-only fluid steps, the solid's \
rigid motion held) from Evolver's final state of the comparison run. ΔE = (final − our minimum)/our minimum; \"same\" is \"yes\" when the \
run converged (Evolver: met the 10⁻⁹ step) with |ΔE| ≤ {:e}, \"stays, no descent\" when Evolver stayed within it but \
stopped because `hessian_seek` found no lower energy, \"lower\"/\"higher\" when the converged run ended further away. ΔE(ours−Ev.) is the comparison's (ours − Evolver)/Evolver. Evolver's \"step\" is the full Newton step of its last \
`hessian_seek` that moved; \"no descent\" means a `hessian_seek` found no lower energy along its direction (no \
move, `last_hessian_scale` ≤ 0), where the run stops.\n",
        set.name(),
        protocol.final_newton,
        protocol.step_tolerance,
        protocol.timeout.as_secs(),
        CROSS_START_ITERATIONS,
        SAME_MINIMUM,
    );
    let _ = writeln!(
        s,
        "| α | φs | v̄ | facets | ours E/8πB | Evolver E/8πB | Evolver step | ΔE(ours−Ev.) \
| Ev. from ours: ΔE₀ | end | final E/8πB | step | moving / all hessian_seek | s | ΔE | same \
| ours from Ev.: start E/8πB | final E/8πB | step | its | λ_min | s | ΔE | same |"
    );
    let _ = writeln!(
        s,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    let pct = |v: Option<f64>| v.map_or_else(|| "—".into(), |v| format!("{v:+.2e}"));
    for c in rows {
        let r = &c.row;
        let p = &r.point;
        let ours_e = match (&r.ours.error, r.ours.energy_over_8pi_b) {
            (None, Some(v)) => format!("{v:.10}"),
            (Some(err), _) => format!("failed: {err}"),
            (None, None) => "—".into(),
        };
        let ev_e = match (&r.evolver.status, r.evolver.energy_over_8pi_b) {
            (EvolverStatus::Converged | EvolverStatus::Budget, Some(v)) => format!("{v:.10}"),
            (status, _) => status.text(),
        };
        let _ = write!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            r.facets,
            ours_e,
            ev_e,
            sci(r.evolver.step),
            pct(r.rel_diff()),
        );
        match &c.evolver_from_ours {
            Some(e) => {
                let fin = match (&e.status, e.energy_over_8pi_b) {
                    (EvolverStatus::Converged | EvolverStatus::Budget, Some(v)) => {
                        format!("{v:.10}")
                    }
                    (status, _) => status.text(),
                };
                let moving = e.moves.map_or(e.newton_final, |(k, _)| k);
                let step = e.moves.map_or(e.step, |(_, step)| step);
                let _ = write!(
                    s,
                    " {} | {} | {} | {} | {} / {} | {:.1} | {} | {} |",
                    pct(c.evolver_start_diff()),
                    cross_status(e),
                    fin,
                    sci(step),
                    moving,
                    e.newton_final,
                    e.seconds,
                    pct(c.evolver_final_diff()),
                    c.evolver_verdict(),
                );
            }
            None => s.push_str(" not run: ours did not converge | | | | | | | no |"),
        }
        match &c.ours_from_evolver {
            Some(o) => {
                let fin = match (&o.error, o.energy_over_8pi_b) {
                    (None, Some(v)) => format!("{v:.10}"),
                    (Some(err), Some(v)) => format!("failed at {v:.10}: {err}"),
                    (Some(err), None) => format!("failed: {err}"),
                    (None, None) => "—".into(),
                };
                let _ = writeln!(
                    s,
                    " {} | {} | {} | {} | {} | {:.1} | {} | {} |",
                    opt(o.start_energy_over_8pi_b, 10),
                    fin,
                    sci(o.step),
                    o.iterations,
                    o.lowest_eigenvalue
                        .map_or_else(|| "—".into(), |v| format!("{v:.2e}")),
                    o.seconds,
                    pct(c.ours_final_diff()),
                    c.ours_verdict(),
                );
            }
            None => s.push_str(" not run: no Evolver final state | | | | | | | no |\n"),
        }
    }
    s
}

/// Runs the points of `set`, writes `out/minimizer_vs_evolver.{md,csv}` (rewritten after every point,
/// so an interrupted run keeps the rows done) and returns the markdown; `Ok(None)` when Surface
/// Evolver is not installed (see [`elastic::evolver::evolver_executable`]). With `cross_start`, each
/// point is followed by both cross-starts ([`cross_point`]), written to
/// `out/minimizer_cross_start.{md,csv}` and appended to the returned markdown.
pub fn minimizer_table(
    out: &Path,
    points_set: PointSet,
    cross_start: bool,
) -> Result<Option<String>, XtaskError> {
    let Some(exe) = elastic::evolver::evolver_executable() else {
        return Ok(None);
    };
    prepare_dir(out)?;
    let protocol = match points_set {
        PointSet::Smoke => EvolverProtocol {
            final_newton: 30,
            timeout: Duration::from_secs(60),
            ..EvolverProtocol::default()
        },
        _ => EvolverProtocol::default(),
    };
    let work = out.join("minimizer_vs_evolver");
    let pts = points(points_set);
    let mut rows = Vec::new();
    let mut cross_rows = Vec::new();
    let mut md = String::new();
    let mut cross_md = String::new();
    for (i, p) in pts.iter().enumerate() {
        eprintln!(
            "[compare-minimizer] point {}/{}: α = {}, φs = {}, v̄ = {}, t/R = {:e}, target {}",
            i + 1,
            pts.len(),
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            p.thickness_over_radius,
            p.target_facets
        );
        let shared = SharedStart::new(p)?;
        let row = compare_on(p, &shared, &exe, &protocol, &work)?;
        let positions = cross_start.then(|| row.clone());
        rows.push(Row {
            ours: OursRun {
                positions: None,
                ..row.ours
            },
            evolver: EvolverRun {
                positions: None,
                ..row.evolver
            },
            ..row
        });
        md = to_markdown(&rows, &protocol, points_set);
        write_atomic(&out.join("minimizer_vs_evolver.md"), md.as_bytes())?;
        write_atomic(
            &out.join("minimizer_vs_evolver.csv"),
            to_csv(&rows).as_bytes(),
        )?;
        if let Some(row) = positions {
            cross_rows.push(cross_point(p, &shared, row, &exe, &protocol, &work)?);
            cross_md = cross_to_markdown(&cross_rows, &protocol, points_set);
            write_atomic(&out.join("minimizer_cross_start.md"), cross_md.as_bytes())?;
            write_atomic(
                &out.join("minimizer_cross_start.csv"),
                cross_to_csv(&cross_rows).as_bytes(),
            )?;
        }
    }
    if cross_start {
        md.push('\n');
        md.push_str(&cross_md);
    }
    Ok(Some(md))
}

/// Command-line options of `compare-minimizer`.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Output folder (default `figures`).
    pub out: PathBuf,
    /// Point set (default `quick`).
    pub points: PointSet,
    /// Run both cross-starts after each point (`--cross-start`; default off).
    pub cross_start: bool,
}

impl Options {
    /// Parses `[--out DIR] [--points quick|paper|smoke|converged] [--cross-start]`.
    pub fn parse(args: &[String]) -> Result<Self, XtaskError> {
        let mut o = Self {
            out: PathBuf::from("figures"),
            points: PointSet::Quick,
            cross_start: false,
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut value = |flag: &str| {
                it.next()
                    .ok_or_else(|| XtaskError::Usage(format!("`{flag}` needs a value")))
            };
            match a.as_str() {
                "--out" => o.out = PathBuf::from(value("--out")?),
                "--points" => o.points = PointSet::parse(value("--points")?)?,
                "--cross-start" => o.cross_start = true,
                other => {
                    return Err(XtaskError::Usage(format!(
                        "unknown option `{other}` for `compare-minimizer`: expected `--out DIR`, \
`--points quick|paper|smoke|converged` or `--cross-start`"
                    )))
                }
            }
        }
        Ok(o)
    }
}

/// `cargo xtask compare-minimizer`.
pub fn compare_minimizer(args: &[String]) -> Result<(), XtaskError> {
    let o = Options::parse(args)?;
    let start = Instant::now();
    match minimizer_table(&o.out, o.points, o.cross_start)? {
        Some(md) => {
            println!("{md}");
            eprintln!(
                "wrote {}/minimizer_vs_evolver.{{md,csv}}{} in {:.1} s",
                o.out.display(),
                if o.cross_start {
                    " and minimizer_cross_start.{md,csv}"
                } else {
                    ""
                },
                start.elapsed().as_secs_f64()
            );
            Ok(())
        }
        None => Err(XtaskError::Compute(
            "Surface Evolver not found: install `evolver-nox-d` on PATH or set EVOLVER to its path"
                .into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's ramp (SI section 4 step 5): 10⁴ to 10⁸ by √10 is nine stages, ending exactly at Y.
    #[test]
    fn young_ramp_of_the_paper_has_nine_stages() {
        let p = EvolverProtocol::default();
        let s = p.young_stages(1e8);
        assert_eq!(s.len(), 9);
        assert_eq!(s[0], 1e4);
        assert_eq!(*s.last().unwrap(), 1e8);
        assert!(s
            .windows(2)
            .all(|w| (w[1] / w[0] - 10f64.sqrt()).abs() < 1e-9));
        // A target below 10⁴ is a single stage at the target.
        assert_eq!(p.young_stages(5e3), vec![5e3]);
    }

    const TARGETS: [f64; 3] = [1.0, 11.0, 4.0];

    #[test]
    fn evolver_output_with_small_step_is_converged() {
        let text = "NEWTON 1e8 3 2.6e1 1e-10 1.0\nFINAL 2.6e1 5e-10 1.0 3 3 0\n\
CONSTRAINTS 1.0 11.0000000011 4.0\nCLOCK 2.5\nWARNING 1825: Hessian not positive definite.\n";
        let r = parse_output(text, TARGETS, 1e-9);
        assert_eq!(r.status, EvolverStatus::Converged);
        assert!((r.energy_over_8pi_b.unwrap() - 26.0 / (8.0 * PI)).abs() < 1e-15);
        assert_eq!((r.newton_total, r.newton_final, r.warnings), (3, 3, 1));
        assert!((r.constraint_residual.unwrap() - 1e-10).abs() < 1e-12);
        assert_eq!(r.cpu_seconds, Some(2.5));
    }

    #[test]
    fn cpu_seconds_of_a_running_process_grow_with_its_work() {
        // This test process: its CPU time grows while it computes (one 10 ms tick at least; the wall-clock
        // cap only stops a broken reader from spinning forever).
        let me = std::process::id();
        let before = process_cpu_seconds(me).expect("Linux /proc");
        let t = Instant::now();
        let (mut x, mut after) = (0.0f64, before);
        while after <= before && t.elapsed() < Duration::from_secs(60) {
            for _ in 0..100_000 {
                x = (x + 1.0).sqrt();
            }
            after = process_cpu_seconds(me).unwrap();
        }
        assert!(x > 1.0);
        assert!(after > before, "{before} -> {after}");
        assert!(process_cpu_seconds(u32::MAX).is_none());
    }

    #[test]
    fn evolver_output_over_budget_or_blown_up_is_not_a_number() {
        let budget = parse_output("FINAL 2.6e1 1e-5 0.5 120 120 0\n", TARGETS, 1e-9);
        assert_eq!(budget.status, EvolverStatus::Budget);
        let nan = parse_output("FINAL nan 1e-5 0.5 7 7 1\n", TARGETS, 1e-9);
        assert!(matches!(nan.status, EvolverStatus::BlewUp(_)), "{nan:?}");
        assert_eq!(nan.energy_over_8pi_b, None);
        // Killed mid-run: Newton lines but no final line.
        let cut = parse_output("NEWTON 1e8 1 3e1 1e-2 0.1\n", TARGETS, 1e-9);
        assert!(matches!(cut.status, EvolverStatus::BlewUp(_)), "{cut:?}");
        assert_eq!(cut.energy_over_8pi_b, None);
        // An undefined step (scale 0) never counts as converged.
        let zero = parse_output("FINAL 2.6e1 1e300 0 5 5 0\n", TARGETS, 1e-9);
        assert_eq!(zero.status, EvolverStatus::Budget);
        assert_eq!(zero.step, None);
    }

    #[test]
    fn bad_point_set_names_the_valid_ones() {
        let e = Options::parse(&["--points".into(), "all".into()]).unwrap_err();
        assert!(e.to_string().contains("`all`") && e.to_string().contains("quick"));
        let o = Options::parse(&[
            "--points".into(),
            "paper".into(),
            "--out".into(),
            "x".into(),
        ])
        .unwrap();
        assert_eq!((o.points, o.out), (PointSet::Paper, PathBuf::from("x")));
    }

    /// `--cross-start` is off by default, on with the flag, and `converged` is the four points where
    /// Evolver met the 10⁻⁹ step (t/R = 10⁻⁴, target 2500).
    #[test]
    fn cross_start_option_and_converged_points() {
        let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(!Options::parse(&[]).unwrap().cross_start);
        let o = Options::parse(&args(&["--points", "converged", "--cross-start"])).unwrap();
        assert_eq!((o.points, o.cross_start), (PointSet::Converged, true));
        let e = Options::parse(&args(&["--cross"])).unwrap_err().to_string();
        assert!(
            e.contains("`--cross`") && e.contains("--cross-start"),
            "{e}"
        );
        let e = Options::parse(&args(&["--points", "x"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("converged"), "{e}");
        let pts = points(PointSet::Converged);
        let key: Vec<(f64, f64, f64)> = pts
            .iter()
            .map(|p| (p.alpha, p.phi_s, p.reduced_volume))
            .collect();
        assert_eq!(
            key,
            [
                (1.4, 0.02, 0.985),
                (2.1, 0.02, 0.985),
                (2.1, 0.08, 0.985),
                (2.1, 0.02, 0.995)
            ]
        );
        assert!(pts.iter().all(|p| p.thickness_over_radius == 1e-4
            && p.target_facets == 2500
            && !p.timing_row
            && p.outline_edge.is_none()));
        // Every one of them is a point of the paper set.
        assert!(pts.iter().all(|p| points(PointSet::Paper).contains(p)));
    }

    /// The cross-start script runs only the final stage at the target Y: no ramp, no `V`, no `g`,
    /// the energy printed before the first move.
    #[test]
    fn cross_start_script_is_the_final_stage_only() {
        let p = EvolverProtocol::default();
        let s = cross_start_script(&p, 1e8);
        let body: Vec<&str> = s
            .lines()
            .skip_while(|l| !l.starts_with("lastic.modulus :="))
            .collect();
        assert!(body[0].contains("1.00000000000000000e8"), "{}", body[0]);
        assert!(body[1].starts_with("printf \"START "), "{}", body[1]);
        let text = body.join("\n");
        assert!(
            text.contains("while nk < 120 && full_step >= 1e-9"),
            "{text}"
        );
        assert!(text.contains("m 0\ng 1\n"), "{text}");
        assert!(
            !text.contains("fluid_average;") && !text.contains("g 20"),
            "{text}"
        );
        assert_eq!(s.matches("lastic.modulus :=").count(), 1);
        assert!(s.trim_end().ends_with("quit"));
        // The comparison script keeps its ramp: nine stages to 10⁸, each with V and g.
        let full = evolver_script(&p, 1e8);
        assert_eq!(full.matches("fluid_average; g 20;").count(), 9);
        assert!(!full.contains("START"));
    }

    #[test]
    fn start_line_is_parsed() {
        let text = "START 2.6e1 1.0 11.0 4.000000004\nNEWTON 1e8 1 2.5e1 1e-10 1.0\n\
FINAL 2.5e1 5e-10 1.0 1 1 0\n";
        let r = parse_output(text, TARGETS, 1e-9);
        assert!((r.start_energy_over_8pi_b.unwrap() - 26.0 / (8.0 * PI)).abs() < 1e-15);
        assert!((r.start_constraint_residual.unwrap() - 1e-9).abs() < 1e-15);
        assert_eq!(r.status, EvolverStatus::Converged);
        let r = parse_output(
            "MOVES 3 9.4e-8\nFINAL 2.5e1 1e300 -1e-14 4 4 0\n",
            TARGETS,
            1e-9,
        );
        assert_eq!((r.moves, r.step), (Some((3, Some(9.4e-8))), None));
        assert_eq!(cross_status(&r), "no descent at iteration 4");
        // The comparison script prints no START line.
        let r = parse_output("FINAL 2.5e1 5e-10 1.0 1 1 0\n", TARGETS, 1e-9);
        assert_eq!(r.start_energy_over_8pi_b, None);
    }

    /// A cross-start row whose two runs failed (or were not run) has no NaN, the header's number of
    /// cells, and "same" is `no`.
    #[test]
    fn cross_table_of_failed_runs_has_no_nan() {
        let ours = OursRun {
            error: None,
            energy_over_8pi_b: Some(1.03),
            step: Some(1e-12),
            constraint_residual: Some(1e-13),
            lowest_eigenvalue: Some(1e-3),
            solid_gaussian_curvature: Some(0.1),
            strain_over_8pi_b: Some(1e-4),
            iterations: 300,
            seconds: 30.0,
            cpu_seconds: None,
            positions: None,
        };
        let mut from_ours = EvolverRun::failed(EvolverStatus::Timeout(300.0));
        from_ours.start_energy_over_8pi_b = Some(1.03 * (1.0 + 1e-13));
        let rows = [
            CrossRow {
                row: Row {
                    point: points(PointSet::Converged)[0],
                    facets: 8016,
                    vertices: 4010,
                    ours: ours.clone(),
                    evolver: EvolverRun::failed(EvolverStatus::BlewUp("x".into())),
                },
                evolver_from_ours: Some(from_ours),
                ours_from_evolver: Some(OursFromEvolver {
                    error: Some("no convergence in 200 iterations".into()),
                    start_energy_over_8pi_b: Some(1.05),
                    energy_over_8pi_b: Some(1.031),
                    step: Some(1e-4),
                    lowest_eigenvalue: None,
                    strain_over_8pi_b: None,
                    iterations: 200,
                    seconds: 60.0,
                }),
            },
            CrossRow {
                row: Row {
                    point: points(PointSet::Converged)[1],
                    facets: 10524,
                    vertices: 5264,
                    ours: OursRun {
                        error: Some("failed".into()),
                        energy_over_8pi_b: None,
                        ..ours
                    },
                    evolver: EvolverRun::failed(EvolverStatus::Timeout(300.0)),
                },
                evolver_from_ours: None,
                ours_from_evolver: None,
            },
        ];
        assert!((rows[0].evolver_start_diff().unwrap() - 1e-13).abs() < 1e-14);
        assert!(!rows[0].evolver_stays() && !rows[0].ours_reaches());
        assert_eq!(
            (rows[0].evolver_verdict(), rows[0].ours_verdict()),
            ("no", "no")
        );
        assert_eq!(verdict(Some(-2e-4), false, false), "lower");
        assert_eq!(verdict(Some(-7e-10), false, true), "stays, no descent");
        assert_eq!(verdict(Some(-7e-10), false, false), "no");
        assert_eq!(verdict(Some(3e-6), false, true), "higher");
        assert_eq!(verdict(Some(1e-9), true, false), "yes");
        assert!((rows[0].ours_final_diff().unwrap() - 0.001 / 1.03).abs() < 1e-12);
        let csv = cross_to_csv(&rows);
        assert!(!csv.to_lowercase().contains("nan"), "{csv}");
        let count = |l: &str| {
            let mut quoted = false;
            1 + l
                .chars()
                .filter(|c| {
                    if *c == '"' {
                        quoted = !quoted;
                    }
                    *c == ',' && !quoted
                })
                .count()
        };
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        for l in &lines[1..] {
            assert_eq!(count(l), count(lines[0]), "{l}");
        }
        let md = cross_to_markdown(&rows, &EvolverProtocol::default(), PointSet::Converged);
        assert!(!md.to_lowercase().contains("nan"), "{md}");
        let table: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
        assert_eq!(table.len(), 4);
        let cols = table[0].matches('|').count();
        assert!(table.iter().all(|l| l.matches('|').count() == cols), "{md}");
        assert!(
            md.contains("failed at 1.0310000000") && md.contains("not run: ours did not converge")
        );
    }

    #[test]
    fn csv_has_no_nan_for_a_failed_run() {
        let rows = [Row {
            point: timing_point(),
            facets: 2568,
            vertices: 1286,
            ours: OursRun {
                error: Some("no convergence in 40 iterations: step 1e-3, \"x\"".into()),
                energy_over_8pi_b: None,
                step: Some(1e-3),
                constraint_residual: None,
                lowest_eigenvalue: None,
                solid_gaussian_curvature: None,
                strain_over_8pi_b: None,
                iterations: 40,
                seconds: 1.0,
                cpu_seconds: Some(0.9),
                positions: None,
            },
            evolver: EvolverRun::failed(EvolverStatus::Timeout(300.0)),
        }];
        let csv = to_csv(&rows);
        assert!(!csv.to_lowercase().contains("nan"), "{csv}");
        let md = to_markdown(&rows, &EvolverProtocol::default(), PointSet::Quick);
        assert!(
            md.contains("timeout after 300 s of CPU time") && md.contains("failed: no convergence")
        );
        assert!(!md.to_lowercase().contains("nan"), "{md}");
    }
}
