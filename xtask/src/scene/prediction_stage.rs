//! The `[prediction]` section: which shape the crystal of one vesicle takes, decided at the membrane's tension.
//!
//! The tension comes from the scene's cooling program (the tension stage, eq 5: τ when the crystal reaches each
//! φs or each temperature asked for) or is given directly (`tension_mn_per_m`). At each decision point every
//! outline α is relaxed in the tension ensemble ([`minimize::relax_tension`]: E_el + τA at fixed volume, each
//! shape at its own v̄) on two meshes, and the shapes are compared by
//!
//! g = G/(8πB) + σP/(8πB),  G/(8πB) = e + (τ̃/2)(A/A_V − 1) = e + (τ̃/2)(v̄^{-2/3} − 1),
//!
//! with the error estimate of the two-level rule of the sweeps (|g_f − g_c| · max(1, 1/(r − 1)), r the facet
//! ratio) and the selection of Figure 4 ([`morphology::selection::select`]: preferred α, runner-up, whether the
//! gap exceeds the errors). σ* is the line energy below which a non-compact shape would win.
//!
//! # Units
//! R = D/2 is the radius of the sphere of the vesicle's volume (the volume is held), τ̃ = τR²/B with B in k_BT at
//! 25 °C. The minimiser works in units of its reference sphere (area A₀ = 4π, volume v̄₀ · 4π/3 with v̄₀ =
//! `start_reduced_volume`), whose radius is R₀ = R v̄₀^{-1/3}, so it is given τ̃ v̄₀^{-2/3}, the solid area fraction
//! φs v̄₀^{2/3} of A₀ (φs = A_s/A_V, the fraction of the sphere of the vesicle's volume) and t/R₀ = (t/R) v̄₀^{1/3}.
//! The physical problem is then the same for every v̄₀; only the start of the continuation and the mesh differ.

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use minimize::{relax_tension, TensionProtocol, TensionRelaxation};
use morphology::{
    selection::{select, EnergyPoint},
    LineEnergyScale,
};
use tension::TensionSummary;

use super::Ctx;
use crate::error::XtaskError;

/// `[prediction]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictionSection {
    /// Outline ratios α to compare (eq M1), each in [1, 4], at least two, the first the most compact
    /// (default [1.0, 1.4, 2.1]).
    pub alphas: Option<Vec<f64>>,
    /// Solid area fractions φs at which to decide, each in (0, 0.3]; with a cooling program, each must be
    /// reached by it. Exactly one of this and `temperatures_c` (with `tension_mn_per_m`: this one).
    pub solid_area_fractions: Option<Vec<f64>>,
    /// Temperatures at which to decide, °C, each reached by the cooling program inside the two-phase region.
    pub temperatures_c: Option<Vec<f64>>,
    /// A membrane tension, mN/m, in [0, 100], instead of a cooling program (needs `[vesicle] diameter_um` and
    /// `solid_area_fractions`; no `[membrane]` or `[cooling]`).
    pub tension_mn_per_m: Option<f64>,
    /// Bending modulus B, k_BT, in (0, 10⁴] (default 25, the paper's).
    pub bending_kt: Option<f64>,
    /// Line energy σ of the solid edge, k_BT/nm, in [0, 10³] (default 1, the paper's).
    pub line_energy_kt_per_nm: Option<f64>,
    /// Target facets of the fine mesh, in [300, 10⁵] (default 800).
    pub facets: Option<usize>,
    /// Target facets of the error-estimate mesh, in [200, facets) (default the larger of facets/4 and 200).
    pub coarse_facets: Option<usize>,
    /// Solid thickness over vesicle radius t/R, in [10⁻⁵, 0.1] (default 10⁻³).
    pub thickness_over_radius: Option<f64>,
    /// Poisson ratio ν of the solid, in [0, 0.5) (default 0.4).
    pub poisson_ratio: Option<f64>,
    /// Reduced volume of the start state of the tension continuation, in [0.9, 0.999] (default 0.995).
    pub start_reduced_volume: Option<f64>,
}

/// Where a decision point comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Decide {
    Fraction(f64),
    Temperature(f64),
}

/// The validated section.
#[derive(Debug, Clone)]
pub(crate) struct PredictionPlan {
    alphas: Vec<f64>,
    decide: Vec<Decide>,
    tension_mn_per_m: Option<f64>,
    scale: LineEnergyScale,
    facets: usize,
    coarse_facets: usize,
    thickness_over_radius: f64,
    poisson_ratio: f64,
    start_reduced_volume: f64,
}

impl PredictionSection {
    /// Checks every key against its range; `diameter_um` is the vesicle's and `has_cooling` whether the scene
    /// runs the tension stage.
    pub(crate) fn validate(
        &self,
        ctx: &Ctx,
        diameter_um: Option<f64>,
        has_cooling: bool,
    ) -> Result<PredictionPlan, XtaskError> {
        let alphas = self.alphas.clone().unwrap_or_else(|| vec![1.0, 1.4, 2.1]);
        if alphas.len() < 2 {
            return Err(ctx.invalid(
                "prediction.alphas",
                format!("{alphas:?}"),
                "needs at least two shapes to choose between",
            ));
        }
        for (i, &a) in alphas.iter().enumerate() {
            ctx.in_closed(&format!("prediction.alphas[{i}]"), a, 1.0, 4.0)?;
            if i > 0 && a <= alphas[i - 1] {
                return Err(ctx.invalid(
                    &format!("prediction.alphas[{i}]"),
                    a,
                    "must be strictly increasing (the first is the most compact shape)",
                ));
            }
        }
        let decide = self.decision_points(ctx, has_cooling)?;
        let tension_mn_per_m = match (self.tension_mn_per_m, has_cooling) {
            (Some(t), true) => {
                return Err(ctx.invalid(
                    "prediction.tension_mn_per_m",
                    t,
                    "gives the tension directly: remove it or the `[cooling]` program",
                ))
            }
            (Some(t), false) => {
                Some(ctx.in_closed("prediction.tension_mn_per_m", t, 0.0, 100.0)?)
            }
            (None, true) => None,
            (None, false) => return Err(ctx.invalid(
                "prediction",
                "no tension",
                "needs a tension: a `[membrane]` and `[cooling]` program, or `tension_mn_per_m`",
            )),
        };
        let d = diameter_um.ok_or_else(|| {
            ctx.invalid(
                "vesicle.diameter_um",
                "missing",
                "the prediction needs the vesicle's diameter (µm, in (0, 10⁴])",
            )
        })?;
        let bending = self.bending_kt.unwrap_or(25.0);
        ctx.in_closed("prediction.bending_kt", bending, f64::MIN_POSITIVE, 1e4)?;
        let sigma = self.line_energy_kt_per_nm.unwrap_or(1.0);
        ctx.in_closed("prediction.line_energy_kt_per_nm", sigma, 0.0, 1e3)?;
        let facets = self.facets.unwrap_or(800);
        if !(300..=100_000).contains(&facets) {
            return Err(ctx.invalid("prediction.facets", facets, "must be in [300, 100000]"));
        }
        let coarse_facets = self.coarse_facets.unwrap_or((facets / 4).max(200));
        if !(200..facets).contains(&coarse_facets) {
            return Err(ctx.invalid(
                "prediction.coarse_facets",
                coarse_facets,
                format!("must be in [200, {facets}) (below `facets`)"),
            ));
        }
        Ok(PredictionPlan {
            alphas,
            decide,
            tension_mn_per_m,
            scale: LineEnergyScale {
                bending_kt: bending,
                line_energy_kt_per_nm: sigma,
                diameter_um: d,
            },
            facets,
            coarse_facets,
            thickness_over_radius: ctx.in_closed(
                "prediction.thickness_over_radius",
                self.thickness_over_radius.unwrap_or(1e-3),
                1e-5,
                0.1,
            )?,
            poisson_ratio: {
                let nu = self.poisson_ratio.unwrap_or(0.4);
                if !(nu.is_finite() && (0.0..0.5).contains(&nu)) {
                    return Err(ctx.invalid("prediction.poisson_ratio", nu, "must be in [0, 0.5)"));
                }
                nu
            },
            start_reduced_volume: ctx.in_closed(
                "prediction.start_reduced_volume",
                self.start_reduced_volume.unwrap_or(0.995),
                0.9,
                0.999,
            )?,
        })
    }

    /// The φs or temperatures at which to decide: exactly one list, non-empty.
    fn decision_points(&self, ctx: &Ctx, has_cooling: bool) -> Result<Vec<Decide>, XtaskError> {
        let out: Vec<Decide> = match (&self.solid_area_fractions, &self.temperatures_c) {
            (Some(f), None) => f
                .iter()
                .enumerate()
                .map(|(i, &phi)| {
                    let key = format!("prediction.solid_area_fractions[{i}]");
                    if phi.is_finite() && phi > 0.0 && phi <= 0.3 {
                        Ok(Decide::Fraction(phi))
                    } else {
                        Err(ctx.invalid(&key, phi, "must be a finite number in (0, 0.3]"))
                    }
                })
                .collect::<Result<_, _>>()?,
            (None, Some(t)) if has_cooling => t
                .iter()
                .enumerate()
                .map(|(i, &c)| {
                    ctx.in_closed(&format!("prediction.temperatures_c[{i}]"), c, -20.0, 100.0)
                        .map(Decide::Temperature)
                })
                .collect::<Result<_, _>>()?,
            (None, Some(_)) => {
                return Err(ctx.invalid(
                    "prediction.temperatures_c",
                    "given",
                    "needs a cooling program: with `tension_mn_per_m` decide at `solid_area_fractions`",
                ))
            }
            (Some(_), Some(_)) => {
                return Err(ctx.invalid(
                    "prediction.temperatures_c",
                    "given with solid_area_fractions",
                    "give exactly one of `solid_area_fractions` and `temperatures_c`",
                ))
            }
            (None, None) => {
                return Err(ctx.invalid(
                    "prediction.solid_area_fractions",
                    "missing",
                    "give the solid area fractions (or, with a cooling program, the temperatures) at which to decide",
                ))
            }
        };
        if out.is_empty() {
            return Err(ctx.invalid(
                "prediction.solid_area_fractions",
                "[]",
                "needs at least one decision point",
            ));
        }
        Ok(out)
    }
}

/// One shape at one decision point, relaxed at the held tension.
#[derive(Debug, Clone, Serialize)]
pub struct ShapeAtTension {
    /// Outline ratio α.
    pub alpha: f64,
    /// The reduced volume the shape took (fine mesh).
    pub reduced_volume: f64,
    /// Elastic energy E_el/(8πB) (fine mesh).
    pub elastic_energy_over_8pi_b: f64,
    /// G/(8πB) = e + (τ̃/2)(A/A_V − 1), A_V the area of the sphere of the vesicle's volume (fine mesh, module
    /// docs): the elastic energy plus the work of the tension on the excess area.
    pub free_energy_over_8pi_b: f64,
    /// σP/(8πB).
    pub line_energy_over_8pi_b: f64,
    /// Its error estimate (two levels).
    pub free_energy_error_estimate: f64,
    /// Lowest eigenvalue of the full-space Hessian of the fine state (positive: a minimum).
    pub lowest_eigenvalue: Option<f64>,
    /// True if either mesh is at its inflation limit: a closed mesh of N facets with a flat patch cannot inflate
    /// beyond about v̄ ≈ 1 − 7.5/N (docs/measurements/toward-full-inflation.md), so there the mesh, not the
    /// tension, sets v̄, and the energies are the mesh's. Flagged from v̄ ≥ 1 − 9/N.
    pub at_mesh_inflation_limit: bool,
    /// Facets of the fine and coarse meshes.
    pub facets: [usize; 2],
    /// Newton iterations on the fine and coarse meshes.
    pub iterations: [usize; 2],
    /// Wall seconds of the two relaxations.
    pub seconds: f64,
}

/// One decision point.
#[derive(Debug, Clone, Serialize)]
pub struct PredictionPoint {
    /// Temperature, °C (null with a tension given directly).
    pub temperature_c: Option<f64>,
    /// Solid area fraction φs.
    pub solid_area_fraction: f64,
    /// Membrane tension τ, mN/m.
    pub tension_mn_per_m: f64,
    /// τR²/B (R = D/2).
    pub reduced_tension: f64,
    /// Every shape, in increasing α (those that were computed).
    pub shapes: Vec<ShapeAtTension>,
    /// The α of lowest g; null if some shape could not be computed.
    pub preferred_alpha: Option<f64>,
    /// Its shape class (compact, star, flower).
    pub shape_class: Option<String>,
    /// The runner-up α.
    pub runner_up_alpha: Option<f64>,
    /// g(runner-up) − g(preferred), in 8πB.
    pub margin_over_8pi_b: Option<f64>,
    /// Whether the margin exceeds the combined error of the two.
    pub distinguishable: Option<bool>,
    /// σ*, k_BT/nm: below it some non-compact shape has the lower g than the most compact one.
    pub critical_line_energy_kt_per_nm: Option<f64>,
    /// Why the point was not decided (a shape that did not converge).
    pub not_computed: Option<String>,
    /// Wall seconds of the point's relaxations (summed; they run in parallel).
    pub seconds: f64,
}

/// The `prediction` object of the scene's JSON.
#[derive(Debug, Clone, Serialize)]
pub struct PredictionOutput {
    /// Vesicle diameter D, µm.
    pub diameter_um: f64,
    /// Bending modulus B, k_BT.
    pub bending_kt: f64,
    /// Line energy σ, k_BT/nm.
    pub line_energy_kt_per_nm: f64,
    /// t/R of the solid.
    pub thickness_over_radius: f64,
    /// Target facets of the fine and coarse meshes.
    pub target_facets: [usize; 2],
    /// The decision points.
    pub points: Vec<PredictionPoint>,
    /// Wall seconds of the stage.
    pub seconds: f64,
}

/// (T, φs, τ) at one decision point.
#[derive(Debug, Clone, Copy)]
struct Tension {
    temperature_c: Option<f64>,
    solid_area_fraction: f64,
    tension_mn_per_m: f64,
}

impl PredictionPlan {
    /// The decision points' tensions: read from the history of the cooling program, or the given tension.
    fn tensions(
        &self,
        ctx: &Ctx,
        history: Option<&TensionSummary>,
    ) -> Result<Vec<Tension>, XtaskError> {
        let Some(summary) = history else {
            let tau = self.tension_mn_per_m.unwrap_or(0.0);
            return Ok(self
                .decide
                .iter()
                .map(|d| match *d {
                    Decide::Fraction(phi) | Decide::Temperature(phi) => Tension {
                        temperature_c: None,
                        solid_area_fraction: phi,
                        tension_mn_per_m: tau,
                    },
                })
                .collect());
        };
        self.decide
            .iter()
            .enumerate()
            .map(|(i, d)| at_decision(ctx, summary, i, *d))
            .collect()
    }
}

/// The first moment of the history at which the crystal reaches φs (or the temperature falls to T), linear
/// between history rows; an error naming the key when the program never gets there.
fn at_decision(
    ctx: &Ctx,
    summary: &TensionSummary,
    i: usize,
    d: Decide,
) -> Result<Tension, XtaskError> {
    let h = &summary.history;
    let (key, value, get): (String, f64, fn(&tension::HistoryRow) -> f64) = match d {
        Decide::Fraction(phi) => (format!("prediction.solid_area_fractions[{i}]"), phi, |r| {
            r.solid_area_fraction
        }),
        // Cooling lowers T: track −T so that both searches look for the first rise past the target.
        Decide::Temperature(t) => (format!("prediction.temperatures_c[{i}]"), -t, |r| {
            -r.temperature_c
        }),
    };
    let found = h.windows(2).find_map(|w| {
        let (a, b) = (get(&w[0]), get(&w[1]));
        (a <= value && value <= b && b > a).then(|| {
            let s = (value - a) / (b - a);
            let lerp = |f: fn(&tension::HistoryRow) -> f64| f(&w[0]) + s * (f(&w[1]) - f(&w[0]));
            Tension {
                temperature_c: Some(lerp(|r| r.temperature_c)),
                solid_area_fraction: lerp(|r| r.solid_area_fraction),
                tension_mn_per_m: lerp(|r| r.tension_mn_per_m),
            }
        })
    });
    let found = found.filter(|t| t.solid_area_fraction > 0.0);
    found.ok_or_else(|| {
        let phi_max = h.iter().map(|r| r.solid_area_fraction).fold(0.0, f64::max);
        let t_min = h
            .iter()
            .map(|r| r.temperature_c)
            .fold(f64::INFINITY, f64::min);
        let reach = match d {
            Decide::Fraction(_) => format!("the cooling program reaches φs in (0, {phi_max:.4}]"),
            Decide::Temperature(_) => format!(
                "the crystal exists from {:.2} °C (liquidus entry) down to {t_min:.2} °C",
                summary.liquidus_entry_temperature_c
            ),
        };
        ctx.invalid(&key, value.abs(), format!("is never reached: {reach}"))
    })
}

/// One relaxation job: decision point `point`, shape `alpha`, fine or coarse mesh.
struct Job {
    point: usize,
    alpha: f64,
    facets: usize,
    fine: bool,
}

/// Runs the stage: the decision points' tensions, then every (point, α, mesh) relaxation in parallel.
pub(crate) fn run(
    ctx: &Ctx,
    plan: &PredictionPlan,
    history: Option<&TensionSummary>,
) -> Result<PredictionOutput, XtaskError> {
    let t0 = Instant::now();
    let tensions = plan.tensions(ctx, history)?;
    let radius_um = 0.5 * plan.scale.diameter_um;
    let unit = morphology::legendre::tension_mn_per_m(1.0, plan.scale.bending_kt, radius_um);
    let jobs: Vec<Job> = (0..tensions.len())
        .flat_map(|point| {
            plan.alphas.iter().flat_map(move |&alpha| {
                [(plan.facets, true), (plan.coarse_facets, false)].map(|(facets, fine)| Job {
                    point,
                    alpha,
                    facets,
                    fine,
                })
            })
        })
        .collect();
    eprintln!(
        "[prediction] {} decision points × {} shapes × 2 meshes = {} relaxations in the tension ensemble",
        tensions.len(),
        plan.alphas.len(),
        jobs.len()
    );
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<TensionRelaxation, XtaskError>> = jobs
        .par_iter()
        .map(|j| {
            let t = tensions[j.point];
            let r = relax_job(plan, j, t.solid_area_fraction, t.tension_mn_per_m / unit);
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            eprintln!(
                "[prediction] {n}/{}: φs = {:.4}, τR²/B = {:.3e}, α = {}, {} target facets: {} ({:.1} s elapsed)",
                jobs.len(),
                t.solid_area_fraction,
                t.tension_mn_per_m / unit,
                j.alpha,
                j.facets,
                match &r {
                    Ok(x) => format!("v̄ = {:.6}, {} iterations", x.report.vesicle.reduced_volume, x.iterations),
                    Err(e) => format!("failed: {e}"),
                },
                t0.elapsed().as_secs_f64()
            );
            r
        })
        .collect();
    let points = tensions
        .iter()
        .enumerate()
        .map(|(k, t)| decide(plan, &jobs, &results, k, t, t.tension_mn_per_m / unit))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(PredictionOutput {
        diameter_um: plan.scale.diameter_um,
        bending_kt: plan.scale.bending_kt,
        line_energy_kt_per_nm: plan.scale.line_energy_kt_per_nm,
        thickness_over_radius: plan.thickness_over_radius,
        target_facets: [plan.facets, plan.coarse_facets],
        points,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// One relaxation in the tension ensemble at τ̃ = τR²/B (R = D/2, converted to the minimiser's reference sphere:
/// module docs), sequential factorisations (the jobs run in parallel).
fn relax_job(
    plan: &PredictionPlan,
    job: &Job,
    phi: f64,
    reduced_tension: f64,
) -> Result<TensionRelaxation, XtaskError> {
    // The vesicle in the minimiser's units (module docs): A_V = A₀ v̄₀^{2/3} and R = R₀ v̄₀^{1/3}, so φs = A_s/A_V and
    // t/R are given as φs v̄₀^{2/3} and (t/R) v̄₀^{1/3} of the reference sphere.
    let v0 = plan.start_reduced_volume;
    let point = morphology::sweep::SweepPoint {
        alpha: job.alpha,
        solid_area_fraction: phi * v0.powf(2.0 / 3.0),
        reduced_volume: v0,
        facets: plan.facets,
    };
    let settings = crate::engine::PointSettings {
        thickness_over_radius: plan.thickness_over_radius * v0.cbrt(),
        poisson_ratio: plan.poisson_ratio,
        coarse_facets: plan.coarse_facets,
    };
    let volume = crate::engine::point_protocol(&point, job.facets, &settings)
        .map_err(|e| XtaskError::Compute(e.to_string()))?;
    let mut protocol = TensionProtocol::new(volume, reduced_tension * v0.powf(-2.0 / 3.0));
    protocol.step_settings.par = minimize::Par::Seq;
    relax_tension(&protocol, &mut |_| {}).map_err(|e| {
        XtaskError::Compute(format!(
            "α = {}, φs = {phi}, τR²/B = {reduced_tension:e}, {} target facets: {e}",
            job.alpha, job.facets
        ))
    })
}

/// The shapes of decision point `k` compared by g, or the reason the point could not be decided.
fn decide(
    plan: &PredictionPlan,
    jobs: &[Job],
    results: &[Result<TensionRelaxation, XtaskError>],
    k: usize,
    t: &Tension,
    reduced_tension: f64,
) -> Result<PredictionPoint, XtaskError> {
    let phi = t.solid_area_fraction;
    let mut shapes = Vec::new();
    let mut failures = Vec::new();
    for &alpha in &plan.alphas {
        let level = |fine: bool| {
            jobs.iter()
                .position(|j| j.point == k && j.alpha == alpha && j.fine == fine)
                .map(|i| &results[i])
        };
        match (level(true), level(false)) {
            (Some(Ok(f)), Some(Ok(c))) => {
                shapes.push(shape(plan, alpha, phi, reduced_tension, f, c)?)
            }
            (Some(Err(XtaskError::Compute(why))), _) | (_, Some(Err(XtaskError::Compute(why)))) => {
                failures.push(why.clone())
            }
            (Some(Err(e)), _) | (_, Some(Err(e))) => failures.push(e.to_string()),
            _ => failures.push(format!("α = {alpha}: no relaxation")),
        }
    }
    let mut point = PredictionPoint {
        temperature_c: t.temperature_c,
        solid_area_fraction: phi,
        tension_mn_per_m: t.tension_mn_per_m,
        reduced_tension,
        preferred_alpha: None,
        shape_class: None,
        runner_up_alpha: None,
        margin_over_8pi_b: None,
        distinguishable: None,
        critical_line_energy_kt_per_nm: None,
        not_computed: (!failures.is_empty()).then(|| failures.join("; ")),
        seconds: shapes.iter().map(|s| s.seconds).sum(),
        shapes,
    };
    if point.not_computed.is_some() {
        return Ok(point);
    }
    let points: Vec<EnergyPoint> = point
        .shapes
        .iter()
        .map(|s| EnergyPoint {
            alpha: s.alpha,
            solid_area_fraction: phi,
            reduced_volume: 1.0,
            energy_over_8pi_b: s.free_energy_over_8pi_b,
            energy_error_estimate: s.free_energy_error_estimate,
        })
        .collect();
    let morph = |e: morphology::MorphologyError| XtaskError::Compute(e.to_string());
    let sel = select(&points, &plan.scale).map_err(morph)?;
    let s = sel
        .first()
        .ok_or_else(|| XtaskError::Compute(format!("no shape to select at φs = {phi}")))?;
    point.preferred_alpha = Some(s.preferred_alpha);
    point.shape_class = Some(shape_label(s.preferred_alpha).to_string());
    point.runner_up_alpha = s.runner_up_alpha;
    point.margin_over_8pi_b = s.margin_over_8pi_b;
    point.distinguishable = Some(s.distinguishable);
    point.critical_line_energy_kt_per_nm =
        morphology::processing::critical_line_energy(&points, plan.alphas[0], &plan.scale)
            .map_err(morph)?;
    Ok(point)
}

/// One shape's row from its fine and coarse relaxations.
fn shape(
    plan: &PredictionPlan,
    alpha: f64,
    phi: f64,
    reduced_tension: f64,
    fine: &TensionRelaxation,
    coarse: &TensionRelaxation,
) -> Result<ShapeAtTension, XtaskError> {
    // A/A_V = (A/A₀)(A₀/A_V) with A_V = A₀ v̄₀^{2/3} the area of the sphere of the held volume, and τ̃ in R = D/2.
    let v0 = plan.start_reduced_volume;
    let g = |r: &TensionRelaxation| {
        let rep = &r.report;
        rep.vesicle.energy_over_8pi_b
            + 0.5 * reduced_tension * (rep.area_over_reference * v0.powf(-2.0 / 3.0) - 1.0)
    };
    let (gf, gc) = (g(fine), g(coarse));
    let (nf, nc) = (
        fine.mesh.surface.n_facets() as f64,
        coarse.mesh.surface.n_facets() as f64,
    );
    // The sweeps' two-level rule (error |g_f − g_c| · max(1, 1/(r − 1)), r the facet ratio).
    let error = minimize::richardson_two_level(gc, gf, nf / nc)
        .map_err(|e| XtaskError::Compute(format!("α = {alpha}: {e}")))?
        .error_estimate;
    let line = morphology::line_energy::line_energy_over_8pi_b(alpha, phi, &plan.scale)
        .map_err(|e| XtaskError::Compute(e.to_string()))?;
    Ok(ShapeAtTension {
        alpha,
        reduced_volume: fine.report.vesicle.reduced_volume,
        elastic_energy_over_8pi_b: fine.report.vesicle.energy_over_8pi_b,
        free_energy_over_8pi_b: gf,
        line_energy_over_8pi_b: line,
        free_energy_error_estimate: error,
        lowest_eigenvalue: fine.full_space_lowest_eigenvalue,
        at_mesh_inflation_limit: [fine, coarse].iter().any(|r| {
            r.report.vesicle.reduced_volume >= 1.0 - 9.0 / r.mesh.surface.n_facets() as f64
        }),
        facets: [fine.mesh.surface.n_facets(), coarse.mesh.surface.n_facets()],
        iterations: [fine.iterations, coarse.iterations],
        seconds: fine.seconds + coarse.seconds,
    })
}

/// The paper's three shape classes by α: compact (α ≤ 1.15, the circle included), star, flower.
fn shape_label(alpha: f64) -> &'static str {
    use mesh::outline::ShapeClass::*;
    match mesh::outline::shape_class(alpha) {
        Circle | Compact => "compact",
        SixArmedStar => "star",
        PetaledFlower => "flower",
    }
}

impl PredictionOutput {
    /// The text summary: one block per decision point.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "prediction: D = {} µm, B = {} kT, σ = {} kT/nm, t/R = {:e}, target facets {}/{}, {:.1} s\n",
            self.diameter_um,
            self.bending_kt,
            self.line_energy_kt_per_nm,
            self.thickness_over_radius,
            self.target_facets[0],
            self.target_facets[1],
            self.seconds
        );
        for p in &self.points {
            s.push_str(&format!(
                "  {}φs = {:.4}, τ = {:.4} mN/m (τR²/B = {:.3e}): {}\n",
                p.temperature_c
                    .map_or(String::new(), |t| format!("T = {t:.2} °C, ")),
                p.solid_area_fraction,
                p.tension_mn_per_m,
                p.reduced_tension,
                match (&p.not_computed, p.preferred_alpha) {
                    (Some(why), _) => format!("not computed ({why})"),
                    (None, Some(a)) => format!(
                        "{} (α = {a}){}, σ* = {}",
                        p.shape_class.as_deref().unwrap_or("?"),
                        if p.distinguishable == Some(true) {
                            ""
                        } else {
                            ", not distinguishable from the runner-up"
                        },
                        p.critical_line_energy_kt_per_nm
                            .map_or("none".into(), |c| format!("{c:.3} kT/nm"))
                    ),
                    (None, None) => "undecided".into(),
                }
            ));
            for sh in &p.shapes {
                s.push_str(&format!(
                    "    α = {}: v̄ = {:.6}, e = {:.6}, G/8πB = {:.6} ± {:.2e}, line {:.4}, {} facets, {:.1} s{}\n",
                    sh.alpha,
                    sh.reduced_volume,
                    sh.elastic_energy_over_8pi_b,
                    sh.free_energy_over_8pi_b,
                    sh.free_energy_error_estimate,
                    sh.line_energy_over_8pi_b,
                    sh.facets[0],
                    sh.seconds,
                    if sh.at_mesh_inflation_limit {
                        " (mesh at its inflation limit: refine it)"
                    } else {
                        ""
                    }
                ));
            }
        }
        s
    }
}
