//! Scenes: TOML files that say what to compute. `cargo xtask scene FILE.toml [--json]`.
//!
//! Only the stages that the scene's sections ask for are run: a scene with `[membrane]` and `[phase]` computes the
//! phase diagram quantities and nothing else.
//!
//! Schema (all keys are checked; an unknown key is an error):
//! ```toml
//! [membrane]
//! dppc_wt_percent = 50.0          # or dppc_mole_fraction = 0.517 (exactly one of the two)
//! liquidus = "monotone"           # or "paper-polynomial" (default "monotone")
//! # liquidus_csv = "my-liquidus.csv"   # optional; relative paths are relative to the scene file
//! # solidus_mole_fraction = 0.95       # y_A, in (0, 1]
//! # molar_area_ratio = 0.6667          # c = A_S/A_L, > 0
//! [phase]
//! temperatures_c = [34.0, 30.0]
//! # reference_temperature_c = 40.0     # A_eq = 1 here
//! # kappa_per_c = 0.005                # κ_F = κ_S
//! # delta_area_fluid_to_solid = 0.17   # ΔA^{f-s}
//! ```

mod membrane;
mod phase_stage;
mod prediction_stage;
mod sweep_stage;
mod tension_stage;
mod vesicle_stage;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::XtaskError;

pub use crate::engine::{protocol_fingerprint, SWEEP_PROTOCOL_VERSION};
pub use membrane::MembraneSection;
pub use phase_stage::{PhaseOutput, PhaseSection};
pub use prediction_stage::{PredictionOutput, PredictionPoint, PredictionSection, ShapeAtTension};
pub use sweep_stage::{SelectionOutput, SelectionSection, SweepOutput, SweepSection};
pub use tension_stage::{CoolingSection, PropertiesSection, TensionSection, VesicleSection};
pub use vesicle_stage::{DomainSection, ElasticitySection, MeshSection, VesicleOutput};

/// A whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The membrane: composition and phase diagram (needed by `[phase]` and the tension stage only).
    pub membrane: Option<MembraneSection>,
    /// Phase-diagram quantities at a list of temperatures.
    pub phase: Option<PhaseSection>,
    /// The vesicle (diameter for the tension stage).
    pub vesicle: Option<VesicleSection>,
    /// The cooling program; its presence runs the tension stage.
    pub cooling: Option<CoolingSection>,
    /// Tension solver options; its presence runs the tension stage.
    pub tension: Option<TensionSection>,
    /// Overrides of the physical properties of Table 1.
    pub properties: Option<PropertiesSection>,
    /// The solid domain: its presence (or `[mesh]`, `[elasticity]`, `vesicle.reduced_volume`) runs the
    /// vesicle minimisation.
    pub domain: Option<DomainSection>,
    /// Mesh resolution of the minimisation.
    pub mesh: Option<MeshSection>,
    /// Elastic constants of the solid.
    pub elasticity: Option<ElasticitySection>,
    /// A resumable sweep of minimisations over (α, φs, v̄); its presence runs the sweep stage.
    pub sweep: Option<SweepSection>,
    /// Line-energy scales of the shape selection on the sweep's energies (needs `[sweep]`).
    pub selection: Option<SelectionSection>,
    /// The shape prediction for one vesicle at its membrane tension; its presence runs the prediction stage.
    pub prediction: Option<PredictionSection>,
}

/// A scene with the file it came from (for error messages and relative paths).
#[derive(Debug, Clone)]
pub struct LoadedScene {
    /// The parsed scene.
    pub scene: Scene,
    /// The file name as given.
    pub file: String,
    /// Directory of the scene file, for relative paths inside it.
    pub dir: PathBuf,
}

/// Everything a scene computed; serialised as one JSON object with one key per stage that ran.
#[derive(Debug, Clone, Serialize)]
pub struct SceneOutput {
    /// The `[phase]` stage.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase: Option<PhaseOutput>,
    /// The tension stage (`[cooling]` or `[tension]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tension: Option<tension::TensionSummary>,
    /// The vesicle minimisation (`[domain]`, `[mesh]`, `[elasticity]` or `vesicle.reduced_volume`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vesicle: Option<VesicleOutput>,
    /// The sweep (`[sweep]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SweepOutput>,
    /// The shape selection (`[selection]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub selection: Option<Vec<SelectionOutput>>,
    /// The shape prediction (`[prediction]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prediction: Option<PredictionOutput>,
}

/// Reads and parses a scene file; schema errors carry the TOML line and column. Relative paths inside it are
/// relative to its folder.
pub fn load(path: &Path) -> Result<LoadedScene, XtaskError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| XtaskError::Io {
        path: file.clone(),
        message: format!("cannot read the scene file: {e}"),
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse(&utf8(bytes, &file)?, &file, dir)
}

/// Reads and parses a scene from standard input (`scene -`); relative paths inside it are relative to the current
/// directory.
pub fn load_stdin() -> Result<LoadedScene, XtaskError> {
    let file = "<stdin>".to_string();
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut bytes).map_err(|e| {
        XtaskError::Io {
            path: file.clone(),
            message: format!("cannot read the scene: {e}"),
        }
    })?;
    parse(&utf8(bytes, &file)?, &file, PathBuf::from("."))
}

/// The scene text, or a schema error naming the line of the first byte that is not UTF-8.
fn utf8(bytes: Vec<u8>, file: &str) -> Result<String, XtaskError> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        let column = at - bytes[..at].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
        XtaskError::Schema {
            file: file.to_string(),
            message: format!(
                "line {line}, column {column}: the scene is not UTF-8 text (byte 0x{:02x}); save it as UTF-8",
                bytes[at]
            ),
        }
    })
}

/// Parses scene text (see [`load`]).
pub fn parse(text: &str, file: &str, dir: PathBuf) -> Result<LoadedScene, XtaskError> {
    let scene: Scene = toml::from_str(text).map_err(|e| XtaskError::Schema {
        file: file.to_string(),
        message: e.to_string().trim_end().to_string(),
    })?;
    Ok(LoadedScene {
        scene,
        file: file.to_string(),
        dir,
    })
}

/// Which stages a scene runs.
struct Stages {
    phase: bool,
    tension: bool,
    vesicle: bool,
    sweep: bool,
    prediction: bool,
}

impl Stages {
    fn of(sc: &Scene) -> Self {
        Self {
            phase: sc.phase.is_some(),
            tension: sc.cooling.is_some() || sc.tension.is_some(),
            vesicle: sc.domain.is_some()
                || sc.mesh.is_some()
                || sc.elasticity.is_some()
                || sc
                    .vesicle
                    .as_ref()
                    .is_some_and(|v| v.has_minimisation_target()),
            sweep: sc.sweep.is_some(),
            prediction: sc.prediction.is_some(),
        }
    }
}

/// The checks across sections, before anything is built: at least one stage, no section that no stage uses, the
/// `--mesh-out` folder.
fn check_sections(
    ctx: &Ctx,
    sc: &Scene,
    st: &Stages,
    mesh_out: Option<&Path>,
) -> Result<(), XtaskError> {
    if sc.membrane.is_none() && (st.phase || st.tension) {
        let needs = if st.phase {
            "[phase]"
        } else {
            "the tension stage"
        };
        return Err(ctx.invalid(
            "membrane",
            "missing",
            format!("{needs} needs a `[membrane]` section with `dppc_wt_percent` or `dppc_mole_fraction`"),
        ));
    }
    if let Some(v) = &sc.vesicle {
        if !st.tension && !st.vesicle && !st.prediction {
            return Err(ctx.invalid(
                "vesicle",
                "given",
                "no stage uses it: add `[cooling]` for the tension history or `reduced_volume` for a minimisation",
            ));
        }
        let tension_target = v.tension_mn_per_m.is_some() && st.vesicle;
        if let (Some(d), false) = (v.diameter_um, st.tension || st.prediction || tension_target) {
            return Err(ctx.invalid(
                "vesicle.diameter_um",
                d,
                "is used only by the tension stage (`[cooling]` or `[tension]`), which this scene does not run: \
                 remove it",
            ));
        }
    }
    if sc.properties.is_some() && !st.tension {
        return Err(ctx.invalid(
            "properties",
            "given",
            "is only used by the tension stage: add a `[cooling]` or `[tension]` section",
        ));
    }
    if sc.selection.is_some() && !st.sweep {
        return Err(ctx.invalid(
            "selection",
            "given",
            "selects among the energies of a sweep: add a `[sweep]` section",
        ));
    }
    if !(st.phase || st.tension || st.vesicle || st.sweep || st.prediction) {
        return Err(ctx.invalid(
            "scene",
            "no stage",
            "asks for no computation: add `[phase]` (phase diagram), `[cooling]` or `[tension]` (tension history), \
             `[domain]`, `[mesh]`, `[elasticity]` or `vesicle.reduced_volume` (vesicle minimisation), `[sweep]`, or \
             `[prediction]` (the crystal shape at the membrane's tension)",
        ));
    }
    if let Some(p) = mesh_out {
        if !st.vesicle {
            return Err(ctx.invalid(
                "--mesh-out",
                p.display(),
                "needs a vesicle minimisation in the scene",
            ));
        }
        let dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return Err(ctx.invalid(
                "--mesh-out",
                p.display(),
                format!(
                    "its folder {} does not exist: create it first",
                    dir.display()
                ),
            ));
        }
        if p.is_dir() {
            return Err(ctx.invalid("--mesh-out", p.display(), "is a folder: give a file name"));
        }
    }
    Ok(())
}

/// Runs every stage the scene asks for, writing the relaxed vesicle mesh to `mesh_out` (`.vtk`, `.vtu` or `.ply`) if
/// given. The sections are checked against each other, and each stage's inputs validated, before anything is
/// computed; the membrane is built only when a stage needs it.
pub fn run_with(loaded: &LoadedScene, mesh_out: Option<&Path>) -> Result<SceneOutput, XtaskError> {
    let ctx = Ctx { file: &loaded.file };
    let sc = &loaded.scene;
    let st = Stages::of(sc);
    check_sections(&ctx, sc, &st, mesh_out)?;
    let membrane = match &sc.membrane {
        Some(m) if st.phase || st.tension => Some(m.build(&ctx, &loaded.dir)?),
        Some(_) => {
            eprintln!(
                "warning: {}: `[membrane]` is not used by the stages of this scene (vesicle minimisation, sweep) and \
                 is not read",
                loaded.file
            );
            None
        }
        None => None,
    };
    let vesicle_inputs = vesicle_stage::VesicleInputs {
        domain: sc.domain.as_ref(),
        mesh: sc.mesh.as_ref(),
        elasticity: sc.elasticity.as_ref(),
        vesicle: sc.vesicle.as_ref(),
        mesh_out,
    };
    let sweep_inputs = sc.sweep.as_ref().map(|section| sweep_stage::SweepInputs {
        sweep: section,
        selection: sc.selection.as_ref(),
    });
    // Every stage validated before the first one computes.
    let vesicle_plan = if st.vesicle {
        Some(vesicle_inputs.validate(&ctx)?)
    } else {
        None
    };
    let sweep_plan = match &sweep_inputs {
        Some(s) => Some(s.validate(&ctx)?),
        None => None,
    };
    let prediction_plan = match &sc.prediction {
        Some(p) => Some(p.validate(
            &ctx,
            sc.vesicle.as_ref().and_then(|v| v.diameter_um),
            sc.cooling.is_some(),
        )?),
        None => None,
    };
    let phase = match (&sc.phase, &membrane) {
        (Some(section), Some(m)) => Some(section.run(&ctx, m)?),
        _ => None,
    };
    let tension = match (&membrane, st.tension) {
        (Some(m), true) => {
            let inputs = tension_stage::TensionInputs {
                vesicle: sc.vesicle.as_ref(),
                cooling: sc.cooling.as_ref(),
                tension: sc.tension.as_ref(),
                properties: sc.properties.as_ref(),
            };
            Some(inputs.run(&ctx, m)?)
        }
        _ => None,
    };
    let vesicle = match vesicle_plan {
        Some(plan) => Some(vesicle_inputs.run(&ctx, &plan)?),
        None => None,
    };
    let (sweep, selection) = match (sweep_inputs, sweep_plan) {
        (Some(inputs), Some(plan)) => {
            let (s, sel) = inputs.run(plan)?;
            (Some(s), sel)
        }
        _ => (None, None),
    };
    let prediction = match &prediction_plan {
        Some(plan) => Some(prediction_stage::run(&ctx, plan, tension.as_ref())?),
        None => None,
    };
    Ok(SceneOutput {
        phase,
        tension,
        vesicle,
        sweep,
        selection,
        prediction,
    })
}

/// Validation context: knows the file name for error messages.
pub(crate) struct Ctx<'a> {
    pub file: &'a str,
}

impl Ctx<'_> {
    /// An [`XtaskError::Invalid`] for `key` = `value`.
    pub fn invalid(
        &self,
        key: &str,
        value: impl std::fmt::Display,
        valid: impl Into<String>,
    ) -> XtaskError {
        XtaskError::Invalid {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            valid: valid.into(),
        }
    }

    /// `value` must be finite and in [lo, hi].
    pub fn in_closed(&self, key: &str, value: f64, lo: f64, hi: f64) -> Result<f64, XtaskError> {
        if value.is_finite() && value >= lo && value <= hi {
            Ok(value)
        } else {
            Err(self.invalid(
                key,
                value,
                format!("must be a finite number in [{lo}, {hi}]"),
            ))
        }
    }

    /// `value` must be finite and in (lo, hi).
    pub fn in_open(&self, key: &str, value: f64, lo: f64, hi: f64) -> Result<f64, XtaskError> {
        if value.is_finite() && value > lo && value < hi {
            Ok(value)
        } else {
            Err(self.invalid(
                key,
                value,
                format!("must be a finite number in ({lo}, {hi})"),
            ))
        }
    }
}

/// Human-readable summary of a scene's output.
pub fn summary(out: &SceneOutput) -> String {
    let mut s = String::new();
    if let Some(p) = &out.phase {
        s.push_str(&p.summary());
    }
    if let Some(t) = &out.tension {
        s.push_str(&tension_summary(t));
    }
    if let Some(v) = &out.vesicle {
        s.push_str(&format!(
            "vesicle: E/8πB = {:.6} (fluid bending {:.6}, solid bending {:.6}, strain {:.3e})\n  v̄ = {:.6}, φs = \
             {:.4}, ∫_solid K dA = {:.3e}, lowest eigenvalue {}\n  step {:.1e}, constraints {:.1e}, {} iterations, \
             {} facets, {:.1} s\n",
            v.report.energy_over_8pi_b,
            v.report.bending_fluid_over_8pi_b,
            v.report.bending_solid_over_8pi_b,
            v.report.strain_over_8pi_b,
            v.report.reduced_volume,
            v.report.solid_area_fraction,
            v.report.solid_gaussian_curvature,
            v.lowest_eigenvalue.map_or("not computed".into(), |l| format!("{l:.3e}")),
            v.newton_step,
            v.constraint_residual,
            v.iterations,
            v.facets,
            v.seconds
        ));
        match (v.reduced_tension, v.grand_energy_over_8pi_b) {
            (Some(t), Some(g)) => s.push_str(&format!(
                "  held tension τR²/B = {t:.4e}: G/8πB = E/8πB + τ̃A/(2A₀) = {g:.6}\n"
            )),
            (Some(t), None) => s.push_str(&format!(
                "  tension τR²/B = {t:.6e} (fluid-area multiplier)\n"
            )),
            _ => {}
        }
        if let Some(c) = &v.mesh_convergence {
            for l in &c.levels {
                s.push_str(&format!(
                    "  mesh s = {:.3} (outline edge {:.4}): {} facets, E/8πB = {:.8}, {:.1} s\n",
                    l.refinement, l.outline_edge, l.facets, l.energy_over_8pi_b, l.seconds
                ));
            }
            s.push_str(&format!(
                "  Richardson (order {:.2}{}): E∞/8πB = {:.8} ± {:.2e}\n",
                c.order,
                if c.observed_order.is_some() {
                    ", observed"
                } else {
                    ", assumed"
                },
                c.extrapolated_energy_over_8pi_b,
                c.energy_error_estimate
            ));
        }
    }
    if let Some(w) = &out.sweep {
        s.push_str(&w.summary());
    }
    if let Some(sel) = &out.selection {
        s.push_str(&sweep_stage::selection_summary(sel));
    }
    if let Some(p) = &out.prediction {
        s.push_str(&p.summary());
    }
    s
}

fn tension_summary(t: &tension::TensionSummary) -> String {
    let opt =
        |v: Option<f64>, unit: &str| v.map_or("none".to_string(), |v| format!("{v:.3} {unit}"));
    let mut s = format!(
        "tension ({}): k'' = {:.5} 1/s (1/k'' = {:.0} s)\n",
        t.method,
        t.k_double_prime_per_s,
        1.0 / t.k_double_prime_per_s
    );
    s.push_str(&format!(
        "  liquidus entry at {:.2} °C, tension there {}\n",
        t.liquidus_entry_temperature_c,
        opt(t.tension_at_entry_mn_per_m, "mN/m")
    ));
    s.push_str(&format!(
        "  peak {} at {}\n",
        opt(t.peak_tension_mn_per_m, "mN/m"),
        opt(t.peak_temperature_c, "°C")
    ));
    s.push_str(&format!(
        "  final {:.3} mN/m, max {:.3} mN/m, lysis events {}\n",
        t.final_tension_mn_per_m, t.max_tension_mn_per_m, t.lysis_events
    ));
    s.push_str(&format!(
        "  eq 7: ΔT_max = {:.2} K; eq 9: τ_max = {}\n",
        t.delta_t_max_eq7_k,
        opt(t.tau_max_eq9_mn_per_m, "mN/m")
    ));
    s.push_str(&format!(
        "  {} steps, {} right-hand-side evaluations\n",
        t.steps, t.rhs_evaluations
    ));
    s
}

#[cfg(test)]
mod robustness {
    //! Property tests next to the cargo-fuzz targets of `fuzz/` (which need nightly, so CI runs these instead):
    //! random and mutated scene files never panic, and every failure is a typed error.
    use super::*;
    use proptest::prelude::*;

    const VALID: &str = "[membrane]\ndppc_wt_percent = 50.0\nliquidus = \"monotone\"\n[phase]\ntemperatures_c = [34.0, 30.0]\n\
                         [vesicle]\ndiameter_um = 30.0\n[cooling]\nrate_c_per_min = 3.0\nstart_c = 40.0\nend_c = 30.0\n\
                         [tension]\nrtol = 1e-6\noutput_points = 11\n";

    fn run_text(text: &str) -> Result<SceneOutput, XtaskError> {
        let loaded = parse(text, "fuzz.toml", PathBuf::from("."))?;
        run_with(&loaded, None)
    }

    fn value() -> impl Strategy<Value = String> {
        prop_oneof![
            Just("nan".to_string()),
            Just("inf".to_string()),
            Just("-inf".to_string()),
            Just("1e308".to_string()),
            Just("-1e308".to_string()),
            Just("0".to_string()),
            Just("\"text\"".to_string()),
            Just("[]".to_string()),
            Just("true".to_string()),
            (-1e3f64..1e3).prop_map(|v| format!("{v:?}")),
            (-1e-9f64..1e-9).prop_map(|v| format!("{v:e}")),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// Replacing any one value of a valid scene by an arbitrary one never panics and never yields NaN.
        #[test]
        fn mutated_values_never_panic(line in 0usize..18, v in value()) {
            let lines: Vec<String> = VALID
                .lines()
                .enumerate()
                .map(|(i, l)| match l.split_once(" = ") {
                    Some((k, _)) if i == line => format!("{k} = {v}"),
                    _ => l.to_string(),
                })
                .collect();
            if let Ok(out) = run_text(&lines.join("\n")) {
                let json = serde_json::to_string(&out).unwrap();
                prop_assert!(!json.contains("NaN") && !json.contains("inf"), "{}", json);
            }
        }

        /// Arbitrary bytes and truncations never panic.
        #[test]
        fn arbitrary_text_never_panics(cut in 0usize..400, junk in "\\PC{0,40}") {
            let mut text: String = VALID.chars().take(cut).collect();
            text.push_str(&junk);
            let _ = run_text(&text);
        }
    }
}
