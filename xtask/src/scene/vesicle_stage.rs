//! The `[domain]`, `[mesh]` and `[elasticity]` sections (with `[vesicle] reduced_volume`): one constrained
//! minimisation of a composite vesicle (issue 6), or of a fluid vesicle when `solid_area_fraction = 0`.

use std::{path::Path, time::Instant};

use serde::{Deserialize, Serialize};

use minimize::{
    relax_composite, Minimizer, Progress, Protocol, Settings, StepMode, VesicleProblem,
    VesicleReport,
};

use super::Ctx;
use crate::error::XtaskError;

/// `[domain]`: the solid's outline (eq M1) and area fraction.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSection {
    /// Diameter-to-core ratio α, [1, 3.5] (ignored when φs = 0).
    pub alpha: Option<f64>,
    /// Solid area fraction φs, [0, 0.3]; 0 is a fluid vesicle.
    pub solid_area_fraction: Option<f64>,
}

/// `[mesh]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSection {
    /// Target (background) facet count, [500, 200000].
    pub facets: Option<usize>,
}

/// `[elasticity]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticitySection {
    /// t/R = √(B/Y)/R, [1e-6, 0.1] (paper: 1e-4).
    pub thickness_over_radius: Option<f64>,
    /// Poisson ratio ν, (−1, 0.5) (paper: 0.4).
    pub poisson_ratio: Option<f64>,
}

/// The `"vesicle"` JSON output.
#[derive(Debug, Clone, Serialize)]
pub struct VesicleOutput {
    /// Total elastic energy / (8πB).
    pub energy_over_8pi_b: f64,
    /// Fluid bending energy / (8πB).
    pub bending_fluid_over_8pi_b: f64,
    /// Solid bending energy / (8πB).
    pub bending_solid_over_8pi_b: f64,
    /// Strain energy / (8πB).
    pub strain_over_8pi_b: f64,
    /// Reduced volume reached.
    pub reduced_volume: f64,
    /// Solid area fraction.
    pub solid_area_fraction: f64,
    /// Integrated Gaussian curvature of the solid interior (≈ 0 for a developable solid).
    pub solid_gaussian_curvature: f64,
    /// Lowest eigenvalue of the Hessian of the Lagrangian on the constraint tangent space (null if not computed).
    pub lowest_eigenvalue: Option<f64>,
    /// Final Newton step (infinity norm).
    pub newton_step: f64,
    /// Largest relative constraint residual.
    pub constraint_residual: f64,
    /// Newton/gradient iterations over all continuation stages.
    pub iterations: usize,
    /// Facets of the mesh.
    pub facets: usize,
    /// Wall time, seconds.
    pub seconds: f64,
}

pub(crate) struct VesicleInputs<'a> {
    pub domain: Option<&'a DomainSection>,
    pub mesh: Option<&'a MeshSection>,
    pub elasticity: Option<&'a ElasticitySection>,
    pub reduced_volume: Option<f64>,
    pub mesh_out: Option<&'a Path>,
}

impl VesicleInputs<'_> {
    pub(crate) fn run(&self, ctx: &Ctx) -> Result<VesicleOutput, XtaskError> {
        let d = self.domain.cloned().unwrap_or_default();
        let phi = ctx.in_closed(
            "domain.solid_area_fraction",
            d.solid_area_fraction.unwrap_or(0.0),
            0.0,
            0.3,
        )?;
        let alpha = ctx.in_closed("domain.alpha", d.alpha.unwrap_or(1.0), 1.0, 3.5)?;
        let v = self.reduced_volume.ok_or_else(|| {
            ctx.invalid(
                "vesicle.reduced_volume",
                "missing",
                "the minimisation needs a target reduced volume in (0, 1)",
            )
        })?;
        let v = ctx.in_open("vesicle.reduced_volume", v, 0.0, 1.0)?;
        let facets = self.mesh.and_then(|m| m.facets).unwrap_or(2500);
        if !(500..=200_000).contains(&facets) {
            return Err(ctx.invalid("mesh.facets", facets, "must be in [500, 200000]"));
        }
        let e = self.elasticity.cloned().unwrap_or_default();
        let t = ctx.in_closed(
            "elasticity.thickness_over_radius",
            e.thickness_over_radius.unwrap_or(1e-4),
            1e-6,
            0.1,
        )?;
        let nu = ctx.in_open(
            "elasticity.poisson_ratio",
            e.poisson_ratio.unwrap_or(0.4),
            -1.0,
            0.5,
        )?;
        if let Some(p) = self.mesh_out {
            let ext = p.extension().and_then(|x| x.to_str()).unwrap_or("");
            if !matches!(ext, "vtk" | "ply") {
                return Err(ctx.invalid(
                    "--mesh-out",
                    p.display(),
                    "the relaxed mesh is written as legacy VTK (`.vtk`, opens in ParaView) or PLY (`.ply`)",
                ));
            }
        }
        let start = Instant::now();
        let compute =
            |e: minimize::MinimizeError| XtaskError::Compute(format!("vesicle minimisation: {e}"));
        let (surface, x, report, outcome, iterations) = if phi == 0.0 {
            let (surface, problem, outcome) = relax_fluid(facets, v).map_err(compute)?;
            let report = problem.report(&outcome.state.x).map_err(compute)?;
            let it = outcome.iterations;
            (surface, outcome.state.x.clone(), report, outcome, it)
        } else {
            let protocol = Protocol::new(mesh::CompositeSpec::new(alpha, phi, facets), t, nu, v);
            let r = relax_composite(&protocol, &mut |p| {
                if let Progress::Stage(s) = p {
                    eprintln!(
                        "[vesicle] {:?}: converged {} in {} iterations, {:.1} s, E/8πB = {:.6}",
                        s.stage, s.converged, s.iterations, s.seconds, s.energy_over_8pi_b
                    );
                }
            })
            .map_err(compute)?;
            let x = r.outcome.state.x.clone();
            (r.mesh.surface.clone(), x, r.report, r.outcome, r.iterations)
        };
        if let Some(p) = self.mesh_out {
            write_mesh(p, &surface, &x)?;
        }
        let VesicleReport {
            energy_over_8pi_b,
            bending_fluid_over_8pi_b,
            bending_solid_over_8pi_b,
            strain_over_8pi_b,
            reduced_volume,
            solid_area_fraction,
            solid_gaussian_curvature,
        } = report;
        Ok(VesicleOutput {
            energy_over_8pi_b,
            bending_fluid_over_8pi_b,
            bending_solid_over_8pi_b,
            strain_over_8pi_b,
            reduced_volume,
            solid_area_fraction,
            solid_gaussian_curvature,
            lowest_eigenvalue: outcome.lowest_eigenvalue,
            newton_step: outcome.state.step,
            constraint_residual: outcome.state.constraint_residual,
            iterations,
            facets: surface.n_facets(),
            seconds: start.elapsed().as_secs_f64(),
        })
    }
}

/// A fluid vesicle on a geodesic sphere, stretched into an ellipsoid below the target v̄ and relaxed with normal-only
/// fluid steps.
fn relax_fluid(
    facets: usize,
    reduced_volume: f64,
) -> Result<(mesh::Surface, VesicleProblem, minimize::Outcome), minimize::MinimizeError> {
    let frequency = ((facets as f64 / 20.0).sqrt().round() as u32).max(2);
    let mesh_err = |e: mesh::MeshError| minimize::MinimizeError::Mesh {
        reason: e.to_string(),
    };
    let mut surface = mesh::geodesic_sphere(frequency).map_err(mesh_err)?;
    for p in surface.positions_mut() {
        p.z *= 1.25;
        p.x *= 0.95;
    }
    let reference = surface.positions().to_vec();
    let problem = VesicleProblem::with_step_mode(
        &surface,
        &reference,
        &elastic::Parameters::default(),
        reduced_volume,
        StepMode::NormalFluid,
    )?;
    let x0 = problem.initial_coordinates();
    let mut solver = Minimizer::new(&problem.problem, Settings::default())?;
    let outcome = solver.minimize_with(&problem.problem, &x0, &mut |_| {})?;
    let mut relaxed = surface.clone();
    relaxed
        .set_positions(&unflatten(&outcome.state.x))
        .map_err(mesh_err)?;
    Ok((relaxed, problem, outcome))
}

/// Writes the relaxed mesh with its mean and Gaussian curvature and phase labels.
fn write_mesh(path: &Path, surface: &mesh::Surface, x: &[f64]) -> Result<(), XtaskError> {
    let io = |e: String| XtaskError::Io {
        path: path.display().to_string(),
        message: format!("cannot write the mesh: {e}"),
    };
    let mut s = surface.clone();
    s.set_positions(&unflatten(x))
        .map_err(|e| io(e.to_string()))?;
    let h = s.mean_curvature_cotangent();
    let k = s.angle_deficits();
    let solid: Vec<f64> = s
        .regions()
        .iter()
        .map(|r| if *r == mesh::Region::Solid { 1.0 } else { 0.0 })
        .collect();
    let point = [
        mesh::io::Field {
            name: "mean_curvature",
            values: &h,
        },
        mesh::io::Field {
            name: "angle_deficit",
            values: &k,
        },
    ];
    let cell = [mesh::io::Field {
        name: "solid",
        values: &solid,
    }];
    let mut buf = Vec::new();
    let res = if path.extension().is_some_and(|e| e == "ply") {
        mesh::io::write_ply(&mut buf, &s, &point, &cell)
    } else {
        mesh::io::write_vtk(&mut buf, &s, &point, &cell)
    };
    res.map_err(|e| io(e.to_string()))?;
    crate::output::write_atomic(path, &buf)
}

/// Vertex positions from flat coordinates (the inverse of `elastic::flatten`).
fn unflatten(x: &[f64]) -> Vec<nalgebra::Vector3<f64>> {
    x.chunks_exact(3)
        .map(|c| nalgebra::Vector3::new(c[0], c[1], c[2]))
        .collect()
}
