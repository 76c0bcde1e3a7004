//! Cross-check with Surface Evolver on identical meshes.
//!
//! [`compare`] writes the mesh as a Surface Evolver datafile with the same quantities
//! (`star_perp_sq_mean_curvature`, `linear_elastic` with the form factors of our flat reference,
//! `facet_area` on the solid and on the fluid facets, `facet_volume`), runs it in batch mode
//! through the [`driver`](super::driver), reads back each quantity's value and its gradient
//! (`v_force` after a zero-scale `g` step, one quantity switched on at a time) and tabulates both
//! programs' numbers ([`Comparison::to_markdown`]). Our bending energy is `2B ×` Surface Evolver's
//! `star_perp_sq_mean_curvature` (see the crate docs); the table applies that factor.
//!
//! The datafile is written by `mesh`'s [`write_fe`](mesh::io::write_fe) with our quantity
//! declarations; the commands go in a separate `-f` script.

use super::driver::{Evolver, Job};
use super::error::EvolverError;
use super::parse;
use crate::error::Result;
use crate::kernels::star::StarKind;
use crate::{flatten, Functional, Model, Parameters};
use mesh::io::FeOptions;
use mesh::Surface;
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The Surface Evolver executable used by [`compare`]: `$EVOLVER` if set, else `evolver-nox-d`
/// found on `PATH` ([`Evolver::find`]). `None` when neither exists.
pub fn evolver_executable() -> Option<PathBuf> {
    Evolver::find().ok().map(|ev| ev.exe)
}

/// One row of the comparison: a quantity's value and gradient in both programs.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonRow {
    /// Our name of the quantity.
    pub quantity: String,
    /// Surface Evolver's method.
    pub method: &'static str,
    /// Our value.
    pub ours: f64,
    /// Surface Evolver's value, converted to our convention (bending × 2B).
    pub evolver: f64,
    /// `|ours − evolver| / |ours|`.
    pub value_rel_diff: f64,
    /// `max_i |∇ours_i − ∇evolver_i| / max_i |∇ours_i|`.
    pub gradient_rel_diff: f64,
}

/// The comparison table for one mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Label of the mesh.
    pub mesh: String,
    /// Number of vertices.
    pub n_vertices: usize,
    /// Number of facets.
    pub n_facets: usize,
    /// One row per quantity.
    pub rows: Vec<ComparisonRow>,
}

impl Comparison {
    /// Largest relative difference over all values and gradients.
    pub fn max_rel_diff(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.value_rel_diff.max(r.gradient_rel_diff))
            .fold(0.0, f64::max)
    }

    /// A markdown table.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Mesh `{}`: {} vertices, {} facets\n",
            self.mesh, self.n_vertices, self.n_facets
        );
        let _ = writeln!(s, "| quantity | Surface Evolver method | ours | Surface Evolver | rel. diff (value) | rel. diff (gradient) |");
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "| {} | `{}` | {:.15e} | {:.15e} | {:.2e} | {:.2e} |",
                r.quantity, r.method, r.ours, r.evolver, r.value_rel_diff, r.gradient_rel_diff
            );
        }
        s
    }
}

/// Surface Evolver's names for our quantities: (our name, SE quantity name, SE method, factor
/// from SE's value to ours).
fn quantities(p: &Parameters) -> [(&'static str, &'static str, &'static str, f64); 5] {
    [
        (
            "bending",
            "bend",
            "star_perp_sq_mean_curvature",
            2.0 * p.bending_modulus,
        ),
        ("strain", "lastic", "linear_elastic", p.young_modulus),
        ("solid_area", "sarea", "facet_area", 1.0),
        ("fluid_area", "farea", "facet_area", 1.0),
        ("volume", "vol", "facet_volume", 1.0),
    ]
}

/// The Surface Evolver datafile of `surface` (at its current positions), written by
/// [`mesh::io::write_fe`] with the five quantities declared (moduli 1), the solid's form factors
/// from `reference` and the Poisson ratio of `p`.
pub fn datafile(surface: &Surface, reference: &[Vector3<f64>], p: &Parameters) -> Result<String> {
    let mut header = String::new();
    for (_, q, method, _) in quantities(p) {
        let global = matches!(q, "bend" | "vol");
        let _ = writeln!(
            header,
            "quantity {q} energy modulus 1 method {method}{}",
            if global { " global" } else { "" }
        );
    }
    let options = FeOptions {
        header,
        solid_facet_suffix: "lastic sarea".to_string(),
        fluid_facet_suffix: "farea".to_string(),
        poisson_ratio: Some(p.poisson_ratio),
        target_volume: None,
        body_suffix: String::new(),
    };
    let mut out = Vec::new();
    mesh::io::write_fe(&mut out, surface, Some(reference), &options)
        .map_err(|e| EvolverError::Datafile(e.to_string()))?;
    String::from_utf8(out).map_err(|e| EvolverError::Datafile(e.to_string()).into())
}

/// The batch commands: no facet tension, no volume constraint (so that `v_force` is the bare
/// gradient), then for each quantity alone (the others at modulus 0) a zero-scale `g` step and
/// the printout of its value and of every vertex force.
pub fn commands(p: &Parameters) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "set facet tension 0\nunset body[1] target\nm 0");
    let qs = quantities(p);
    for (i, (_, q, _, _)) in qs.iter().enumerate() {
        for (j, (_, r, _, _)) in qs.iter().enumerate() {
            let _ = writeln!(s, "{r}.modulus := {}", if i == j { 1 } else { 0 });
        }
        let _ = writeln!(s, "g 1");
        let _ = writeln!(s, "printf \"VALUE {q} %.17e\\n\", {q}.value");
        let _ = writeln!(
            s,
            "foreach vertex vv do printf \"FORCE {q} %d %.17e %.17e %.17e\\n\", vv.id, vv.v_force[1], vv.v_force[2], vv.v_force[3]"
        );
    }
    let _ = writeln!(s, "quit");
    s
}

/// Compare our energies, constraint values and gradients with Surface Evolver's on `surface`
/// at its current positions, the solid's reference shape being `reference` (see [`Model::new`]).
/// `work_dir` receives the datafile. Only the star_perp bending discretisation exists in both
/// programs; `params.bending` is ignored.
pub fn compare(
    surface: &Surface,
    reference: &[Vector3<f64>],
    params: &Parameters,
    label: &str,
    exe: &Path,
    work_dir: &Path,
) -> Result<Comparison> {
    let params = Parameters {
        bending: StarKind::StarPerp,
        ..*params
    };
    let model = Model::new(surface, reference, &params)?;
    let x = flatten(surface.positions());
    let n = surface.n_vertices();
    let text = datafile(surface, reference, &params)?;
    let evolver = Evolver {
        exe: exe.to_path_buf(),
    };
    let script = commands(&params);
    let stdout = evolver
        .run(&Job {
            dir: work_dir,
            datafile: &text,
            script: &script,
            cpu_budget: None,
        })?
        .text;
    let ours: [&dyn Functional; 5] = [
        model.bending.as_ref(),
        model.strain.as_ref(),
        &model.solid_area,
        &model.fluid_area,
        &model.volume,
    ];
    let mut rows = Vec::new();
    for ((name, q, method, factor), f) in quantities(&params).into_iter().zip(ours) {
        let evolver = parse::last_numbers(&stdout, &["VALUE", q], 1)?[0] * factor;
        let forces = parse::vertex_rows(&stdout, &["FORCE", q])?;
        if forces.len() != n {
            return Err(EvolverError::Parse {
                expected: format!("`FORCE {q}` lines for the {n} vertices"),
                found: format!("lines for {}", forces.len()),
            }
            .into());
        }
        // v_force is minus the gradient.
        let grad: Vec<f64> = forces.iter().flatten().map(|f| -f * factor).collect();
        let mut g = vec![0.0; 3 * n];
        let value = f.value_gradient(&x, &mut g)?;
        let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let gdiff = g
            .iter()
            .zip(&grad)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f64, |m, v| if v.is_nan() { f64::NAN } else { m.max(v) });
        let rel = |d: f64, s: f64| if s == 0.0 { d } else { d / s };
        rows.push(ComparisonRow {
            quantity: name.to_string(),
            method,
            ours: value,
            evolver,
            value_rel_diff: rel((value - evolver).abs(), value.abs()),
            gradient_rel_diff: rel(gdiff, gmax),
        });
    }
    Ok(Comparison {
        mesh: label.to_string(),
        n_vertices: n,
        n_facets: surface.n_facets(),
        rows,
    })
}

/// Deterministic pseudo-random displacement of every coordinate by up to `±amplitude`.
fn jiggle(surface: &Surface, amplitude: f64, seed: u64) -> Result<Surface> {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    };
    let pos: Vec<Vector3<f64>> = surface
        .positions()
        .iter()
        .map(|p| p + amplitude * Vector3::new(next(), next(), next()))
        .collect();
    let mut s = surface.clone();
    s.set_positions(&pos)
        .map_err(|e| EvolverError::Datafile(format!("perturbed mesh: {e}")))?;
    Ok(s)
}

/// The standard cross-check for `cargo xtask compare-evolver`: an icosphere (all fluid) and a
/// randomly perturbed composite vesicle (α = 2.1, φs = 0.04, ~2,000 background facets, default
/// parameters `B = 1`, `Y = 10⁸`, `ν = 0.4`). Returns the markdown tables, or `Ok(None)` when
/// Surface Evolver is not installed (see [`evolver_executable`]).
pub fn standard_report(work_dir: &Path) -> Result<Option<String>> {
    let Some(exe) = evolver_executable() else {
        return Ok(None);
    };
    let p = Parameters::default();
    let sphere = mesh::icosphere(3).map_err(|e| EvolverError::Datafile(e.to_string()))?;
    let mut out = String::new();
    let c = compare(
        &sphere,
        sphere.positions(),
        &p,
        "icosphere(3), unit sphere",
        &exe,
        &work_dir.join("sphere"),
    )?;
    out.push_str(&c.to_markdown());
    let composite = mesh::composite_vesicle(&mesh::CompositeSpec::new(2.1, 0.04, 2000))
        .map_err(|e| EvolverError::Datafile(e.to_string()))?;
    let s = jiggle(&composite.surface, 0.2 * composite.outline_edge, 17)?;
    let c = compare(
        &s,
        &composite.reference_positions,
        &p,
        "composite α = 2.1, φs = 0.04, perturbed",
        &exe,
        &work_dir.join("composite"),
    )?;
    out.push('\n');
    out.push_str(&c.to_markdown());
    Ok(Some(out))
}
