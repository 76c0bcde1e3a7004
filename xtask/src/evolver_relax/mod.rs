//! `cargo xtask compare-minimizer`: our constrained Newton minimiser and Surface Evolver 2.70 side by
//! side on the same composite-vesicle mesh and the same physics.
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
//! Evolver runs through `elastic`'s driver ([`elastic::evolver::Evolver`]); the datafile
//! (`mesh::io::write_fe`), the command script and Evolver's full output of every point are kept in
//! `DIR/minimizer_vs_evolver/<point>/` (`start.fe`, `commands.cmd`, `evolver.log`) for inspection
//! and re-runs.
//!
//! The sections: points (the point sets and the shared start), scripts (Evolver's
//! protocol, datafile and command scripts), process (one Evolver run), parse (its output), runs
//! (both programs on one point), cross (the cross-starts), tables (markdown and CSV) and cli.
//!
//! `--cross-start` asks whether each program's final state is a converged state of the other
//! (the benchmark asks for our energy within 1 % of Evolver's where it converges). After the
//! comparison of a point:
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
//! A point with a point of lower v̄ at equal α, φs, t/R and mesh earlier in the run is also
//! relaxed *warm*, as a sweep over v̄ runs ours: [`minimize::relax_composite_carried`] from that
//! point's converged state ([`run_ours_warm`]), timed as the cold run. Its columns (iterations,
//! CPU time, E/8πB, Evolver's cold CPU time over ours warm) sit beside the cold ones; in the
//! `paper` set every v̄ = 0.995 point starts from the v̄ = 0.985 point of its α and φs; `pairs` runs
//! the same grid with each such pair consecutive, so that a run cut short has whole pairs.
//!
//! Both go to `DIR/minimizer_cross_start.{md,csv}`; Evolver's files of step 1 are in
//! `DIR/minimizer_vs_evolver/<point>/from_ours/`.

mod cli;
mod cross;
mod parse;
mod points;
mod process;
mod runs;
mod scripts;
mod tables;
#[cfg(test)]
mod tests;

pub use cli::{compare_minimizer, minimizer_table, Options};
pub use cross::{
    cross_point, run_evolver_from, run_ours_from, CrossRow, OursFromEvolver,
    CROSS_START_ITERATIONS, SAME_MINIMUM,
};
pub use parse::{parse_output, EvolverRun, EvolverStatus};
pub use points::{points, timing_point, Point, PointSet, SharedStart};
pub use process::run_evolver;
pub use runs::{compare_on, compare_point, run_ours, run_ours_warm, OursRun, Row, WarmRun};
pub use scripts::{cross_start_script, evolver_script, EvolverProtocol};
pub use tables::{cross_to_csv, cross_to_markdown, to_csv, to_markdown};
