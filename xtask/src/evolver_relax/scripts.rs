//! Surface Evolver's protocol, its datafile and its command scripts.

use std::fmt::Write as _;
use std::time::Duration;

use mesh::io::FeOptions;

use super::points::SharedStart;
use crate::error::XtaskError;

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
    /// `hessian_seek` iterations at the target Y at most; 120 (the benchmark's budget).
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

impl SharedStart {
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
