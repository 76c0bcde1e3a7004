//! The `[sweep]` and `[selection]` sections: a resumable sweep of composite-vesicle
//! minimisations over (α, φs, v̄) and the line-energy shape selection on its energies (Figure 4).
//!
//! ```toml
//! [sweep]
//! alphas = [1.0, 3.5]                  # eq M1 outline ratios, each in [1, 3.5]
//! solid_area_fractions = [0.08]        # each in (0, 0.3]
//! reduced_volumes = [0.99, 0.995]      # each in (0, 1)
//! facets = 600                         # target facets of the mesh, [200, 200000]
//! output = "sweep.csv"                 # appended point by point; a rerun skips finished points
//! # coarse_facets = 200                # the coarse mesh of the error estimate, [200, facets); default max(facets/4, 200)
//! # thickness_over_radius = 1e-4       # t/R, [1e-6, 0.1]
//! # poisson_ratio = 0.4                # (-1, 0.5)
//! # shard = "0/1"                      # "i/n": this job's share of the chains (cluster job arrays)
//! # retry_failed = false               # run points recorded in OUTPUT.failed.csv (OUTPUT being the full file name) by an earlier run again
//! [selection]
//! bending_kt = 25.0
//! line_energy_kt_per_nm = 1.0
//! diameter_um = 30.0
//! ```
//! A relative `output` is relative to the working directory (like `--mesh-out`). Each line of the file holds one
//! point at both resolutions: `energy_over_8pi_b` (fine mesh) and `energy_error_estimate` = |E_fine − E_coarse|
//! (see `engine` for the derivation), with the solver's diagnostics. Failed points are reported
//! in the JSON (`"status": "failed"` with the error), not written to `output` but recorded in `OUTPUT.failed.csv (OUTPUT being the full file name)`
//! (`morphology::sweep::failures_path`), and not run again unless `retry_failed = true`; the selection leaves out every (φs, v̄) at
//! which an α is missing instead of choosing among the others.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use morphology::{
    sweep::{PointOutcome, SweepPoint},
    LineEnergyScale,
};

use super::{vesicle_stage::check_outline_fits, Ctx};
use crate::{
    engine::{read_rows, run_sweep, selections, sweep_options, PointSettings, POISSON_RATIO},
    error::XtaskError,
};

/// `[sweep]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Outline ratios α, each in [1, 3.5].
    pub alphas: Vec<f64>,
    /// Solid area fractions φs, each in (0, 0.3].
    pub solid_area_fractions: Vec<f64>,
    /// Reduced volumes v̄, each in (0, 1).
    pub reduced_volumes: Vec<f64>,
    /// Target facets of the (fine) mesh, [200, 200000].
    pub facets: usize,
    /// Results file (CSV, appended atomically line by line).
    pub output: PathBuf,
    /// Target facets of the coarse mesh of the error estimate, [200, facets).
    pub coarse_facets: Option<usize>,
    /// t/R, [1e-6, 0.1]; default 1e-4.
    pub thickness_over_radius: Option<f64>,
    /// Poisson ratio, (−1, 0.5); default 0.4.
    pub poisson_ratio: Option<f64>,
    /// `"i/n"`, 0 ≤ i < n; default `"0/1"`.
    pub shard: Option<String>,
    /// Run the points an earlier run recorded as failed again; default false.
    pub retry_failed: Option<bool>,
}

/// `[selection]`: the scales of the line energy (Methods, Figure 4).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelectionSection {
    /// Bending modulus B, k_BT (default 25).
    pub bending_kt: Option<f64>,
    /// Line energy σ, k_BT/nm (default 1).
    pub line_energy_kt_per_nm: Option<f64>,
    /// Vesicle diameter D, µm (default 30).
    pub diameter_um: Option<f64>,
}

/// One point of the `"sweep"` JSON output.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPointOutput {
    /// α.
    pub alpha: f64,
    /// φs.
    pub solid_area_fraction: f64,
    /// v̄.
    pub reduced_volume: f64,
    /// Target facets.
    pub facets: usize,
    /// `"done"` (computed now), `"skipped"` (already in the file) or `"failed"`.
    pub status: &'static str,
    /// E/(8πB) on the fine mesh (null if failed).
    pub energy_over_8pi_b: Option<f64>,
    /// |E_fine − E_coarse| (null if failed).
    pub energy_error_estimate: Option<f64>,
    /// The solver's error (failed points only).
    pub error: Option<String>,
}

/// The `"sweep"` JSON output.
#[derive(Debug, Clone, Serialize)]
pub struct SweepOutput {
    /// The results file.
    pub output: String,
    /// Points computed in this run.
    pub done: usize,
    /// Points already in the file.
    pub skipped: usize,
    /// Points that failed (not written to the results; recorded in `OUTPUT.failed.csv (OUTPUT being the full file name)`).
    pub failed: usize,
    /// Every point of this shard.
    pub points: Vec<SweepPointOutput>,
}

/// One (φs, v̄) of the `"selection"` JSON output: the library's own result (`morphology`'s `serde` feature).
pub type SelectionOutput = morphology::selection::Selection;

pub(crate) struct SweepInputs<'a> {
    pub sweep: &'a SweepSection,
    pub selection: Option<&'a SelectionSection>,
}

fn check_list(
    ctx: &Ctx,
    key: &str,
    values: &[f64],
    ok: impl Fn(f64) -> bool,
    valid: &str,
) -> Result<(), XtaskError> {
    if values.is_empty() {
        return Err(ctx.invalid(key, "[]", format!("needs at least one value; {valid}")));
    }
    for (i, &v) in values.iter().enumerate() {
        if !(v.is_finite() && ok(v)) {
            return Err(ctx.invalid(&format!("{key}[{i}]"), v, valid));
        }
        if values[..i].contains(&v) {
            return Err(ctx.invalid(&format!("{key}[{i}]"), v, "appears twice; each value once"));
        }
    }
    Ok(())
}

fn parse_shard(ctx: &Ctx, text: &str) -> Result<(usize, usize), XtaskError> {
    crate::shard::parse_shard(text).ok_or_else(|| {
        ctx.invalid(
            "sweep.shard",
            format!("\"{text}\""),
            crate::shard::SHARD_RULE,
        )
    })
}

/// The validated inputs of a sweep.
pub(crate) struct SweepPlan {
    points: Vec<SweepPoint>,
    settings: PointSettings,
    shard: (usize, usize),
    scale: Option<LineEnergyScale>,
}

impl SweepInputs<'_> {
    /// Validates every key (the output file included: it must be a results file of this sweep or not exist),
    /// without computing or writing.
    pub(crate) fn validate(&self, ctx: &Ctx) -> Result<SweepPlan, XtaskError> {
        let s = self.sweep;
        check_list(
            ctx,
            "sweep.alphas",
            &s.alphas,
            |a| (1.0..=3.5).contains(&a),
            "each α must be a finite number in [1, 3.5]",
        )?;
        check_list(
            ctx,
            "sweep.solid_area_fractions",
            &s.solid_area_fractions,
            |p| p > 0.0 && p <= 0.3,
            "each φs must be a finite number in (0, 0.3]",
        )?;
        check_list(
            ctx,
            "sweep.reduced_volumes",
            &s.reduced_volumes,
            |v| v > 0.0 && v < 1.0,
            "each v̄ must be a finite number in (0, 1)",
        )?;
        if !(200..=200_000).contains(&s.facets) {
            return Err(ctx.invalid("sweep.facets", s.facets, "must be in [200, 200000]"));
        }
        let coarse = s.coarse_facets.unwrap_or((s.facets / 4).max(200));
        if !(200..s.facets).contains(&coarse) {
            return Err(ctx.invalid(
                "sweep.coarse_facets",
                coarse,
                format!(
                    "must be in [200, sweep.facets = {}) (the coarse mesh of the error estimate)",
                    s.facets
                ),
            ));
        }
        let t = ctx.in_closed(
            "sweep.thickness_over_radius",
            s.thickness_over_radius.unwrap_or(1e-4),
            1e-6,
            0.1,
        )?;
        let nu = ctx.in_open(
            "sweep.poisson_ratio",
            s.poisson_ratio.unwrap_or(POISSON_RATIO),
            -1.0,
            0.5,
        )?;
        let shard = match &s.shard {
            Some(text) => parse_shard(ctx, text)?,
            None => (0, 1),
        };
        if s.output.as_os_str().is_empty() || s.output.is_dir() {
            return Err(ctx.invalid(
                "sweep.output",
                s.output.display(),
                "must be a file name (CSV)",
            ));
        }
        let scale = match self.selection {
            Some(sel) => {
                let b = ctx.in_open(
                    "selection.bending_kt",
                    sel.bending_kt.unwrap_or(25.0),
                    0.0,
                    1e6,
                )?;
                let sigma = ctx.in_open(
                    "selection.line_energy_kt_per_nm",
                    sel.line_energy_kt_per_nm.unwrap_or(1.0),
                    0.0,
                    1e6,
                )?;
                let d = ctx.in_open(
                    "selection.diameter_um",
                    sel.diameter_um.unwrap_or(30.0),
                    0.0,
                    1e6,
                )?;
                Some(
                    LineEnergyScale::try_new(b, sigma, d)
                        .map_err(|e| ctx.invalid("selection", "given", e.to_string()))?,
                )
            }
            None => None,
        };
        for (i, &alpha) in s.alphas.iter().enumerate() {
            for (j, &phi) in s.solid_area_fractions.iter().enumerate() {
                check_outline_fits(
                    ctx,
                    (&format!("sweep.alphas[{i}]"), alpha),
                    (&format!("sweep.solid_area_fractions[{j}]"), phi),
                )?;
            }
        }
        let points = morphology::sweep::grid(
            &s.alphas,
            &s.solid_area_fractions,
            &s.reduced_volumes,
            s.facets,
        );
        let settings = PointSettings {
            thickness_over_radius: t,
            poisson_ratio: nu,
            coarse_facets: coarse,
        };
        let options = sweep_options(&settings, shard, false);
        morphology::sweep::check_results_file(&s.output, &options)?;
        Ok(SweepPlan {
            points,
            settings,
            shard,
            scale,
        })
    }

    /// Runs (or resumes) the sweep and the selection of a validated plan ([`Self::validate`]).
    pub(crate) fn run(
        &self,
        plan: SweepPlan,
    ) -> Result<(SweepOutput, Option<Vec<SelectionOutput>>), XtaskError> {
        let s = self.sweep;
        let SweepPlan {
            points,
            settings,
            shard,
            scale,
        } = plan;
        let report = run_sweep(
            "sweep",
            &points,
            &s.output,
            &settings,
            shard,
            s.retry_failed.unwrap_or(false),
        )?;
        let rows = read_rows(&s.output, &points, &settings)?;
        let find = |p: &SweepPoint| rows.iter().find(|r| r.point.key() == p.key());
        let (done, skipped, failed) = report.counts();
        let out_points = report
            .points
            .iter()
            .map(|(p, o)| {
                let row = find(p);
                let (status, error) = match o {
                    PointOutcome::Done(_) => ("done", None),
                    PointOutcome::Skipped => ("skipped", None),
                    PointOutcome::Failed(f) => ("failed", Some(f.to_string())),
                };
                SweepPointOutput {
                    alpha: p.alpha,
                    solid_area_fraction: p.solid_area_fraction,
                    reduced_volume: p.reduced_volume,
                    facets: p.facets,
                    status,
                    energy_over_8pi_b: row.map(|r| r.result.energy_over_8pi_b),
                    energy_error_estimate: row.map(|r| r.result.energy_error_estimate),
                    error,
                }
            })
            .collect();
        let selection = match scale {
            Some(scale) => Some(selections(&rows, &s.alphas, &scale)?.0),
            None => None,
        };
        Ok((
            SweepOutput {
                output: s.output.display().to_string(),
                done,
                skipped,
                failed,
                points: out_points,
            },
            selection,
        ))
    }
}

impl SweepOutput {
    /// Human-readable summary.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "sweep -> {}: {} done, {} skipped (already in the file), {} failed\n",
            self.output, self.done, self.skipped, self.failed
        );
        for p in &self.points {
            match (p.energy_over_8pi_b, p.energy_error_estimate) {
                (Some(e), Some(err)) => s.push_str(&format!(
                    "  α = {}, φs = {}, v̄ = {}: E/8πB = {e:.5} ± {err:.1e} ({})\n",
                    p.alpha, p.solid_area_fraction, p.reduced_volume, p.status
                )),
                _ => s.push_str(&format!(
                    "  α = {}, φs = {}, v̄ = {}: {} {}\n",
                    p.alpha,
                    p.solid_area_fraction,
                    p.reduced_volume,
                    p.status,
                    p.error.as_deref().unwrap_or("")
                )),
            }
        }
        s
    }
}

/// Human-readable summary of a selection.
pub fn selection_summary(sel: &[SelectionOutput]) -> String {
    let mut s = String::from("selection (total energy = elastic + σP):\n");
    for x in sel {
        s.push_str(&format!(
            "  φs = {}, v̄ = {}: preferred α = {}{}{}\n",
            x.solid_area_fraction,
            x.reduced_volume,
            x.preferred_alpha,
            if x.distinguishable {
                String::new()
            } else {
                format!(
                    " (not distinguishable from α = {} within the error)",
                    x.runner_up_alpha.unwrap_or(x.preferred_alpha)
                )
            },
            x.continuous_alpha
                .map_or(String::new(), |a| format!(", continuous α* = {a:.2}"))
        ));
    }
    s
}
