//! Cross-check with Surface Evolver on identical meshes (issue 5, item 7).
//!
//! [`compare`] writes the mesh as a Surface Evolver datafile with the same quantities
//! (`star_perp_sq_mean_curvature`, `linear_elastic` with the form factors of our flat reference,
//! `facet_area` on the solid and on the fluid facets, `facet_volume`), runs `evolver-nox-d` in
//! batch mode, reads back each quantity's value and its gradient (`v_force` after a zero-scale
//! `g` step, one quantity switched on at a time) and tabulates both programs' numbers
//! ([`Comparison::to_markdown`]). Our bending energy is `2B ×` Surface Evolver's
//! `star_perp_sq_mean_curvature` (see the crate docs); the table applies that factor.
//!
//! The datafile is written here (a small writer private to this module) until the `mesh` crate's
//! `.fe` writer lands.

use crate::error::{ElasticError, Result};
use crate::kernels::star::StarKind;
use crate::{flatten, Functional, Model, Parameters};
use mesh::{Region, Surface};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The Surface Evolver executable used by [`compare`]: `$EVOLVER` if set, else `evolver-nox-d`
/// found on `PATH`. `None` when neither exists.
pub fn evolver_executable() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("EVOLVER") {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("evolver-nox-d"))
            .find(|p| p.is_file())
    })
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

/// The Surface Evolver datafile of `surface` (current positions `x`) with the five quantities
/// declared (moduli 1), form factors from `model`'s strain references, and, after `read`, the
/// batch commands that print each quantity's value and forces.
pub fn datafile(surface: &Surface, model: &Model, p: &Parameters, x: &[f64]) -> String {
    let topo = surface.topology();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// written by elastic::evolver: same mesh and quantities as the elastic crate"
    );
    let _ = writeln!(s, "define facet attribute form_factors real[3]");
    let _ = writeln!(s, "define facet attribute poisson_ratio real");
    for (_, q, method, _) in quantities(p) {
        let global = matches!(q, "bend" | "vol");
        let _ = writeln!(
            s,
            "quantity {q} energy modulus 1 method {method}{}",
            if global { " global" } else { "" }
        );
    }
    let _ = writeln!(s, "\nvertices");
    for v in 0..surface.n_vertices() {
        let _ = writeln!(
            s,
            "{} {:.17e} {:.17e} {:.17e}",
            v + 1,
            x[3 * v],
            x[3 * v + 1],
            x[3 * v + 2]
        );
    }
    let _ = writeln!(s, "\nedges");
    for (e, [a, b]) in topo.edges().iter().enumerate() {
        let _ = writeln!(s, "{} {} {}", e + 1, a + 1, b + 1);
    }
    let _ = writeln!(s, "\nfaces");
    let strain = &model.strain;
    let mut solid_index = 0;
    for (f, (t, region)) in surface
        .triangles()
        .iter()
        .zip(surface.regions())
        .enumerate()
    {
        let _ = write!(s, "{}", f + 1);
        for k in 0..3 {
            let e = topo.facet_edges()[f][k] as usize;
            let [a, _] = topo.edges()[e];
            let sign = if a == t[k] { "" } else { "-" };
            let _ = write!(s, " {sign}{}", e + 1);
        }
        let _ = write!(s, " tension 0");
        match region {
            Region::Solid => {
                let ff = strain.references()[solid_index].form_factors;
                solid_index += 1;
                let _ = write!(
                    s,
                    " lastic sarea form_factors {{{:.17e}, {:.17e}, {:.17e}}} poisson_ratio {:.17e}",
                    ff[0], ff[1], ff[2], p.poisson_ratio
                );
            }
            Region::Fluid => {
                let _ = write!(s, " farea");
            }
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "\nread\nm 0");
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

/// Run Surface Evolver on `datafile` in `dir` and return its standard output.
fn run(exe: &Path, dir: &Path, datafile: &str) -> Result<String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| ElasticError::Evolver(format!("cannot create {}: {e}", dir.display())))?;
    let path = dir.join("compare.fe");
    std::fs::write(&path, datafile)
        .map_err(|e| ElasticError::Evolver(format!("cannot write {}: {e}", path.display())))?;
    let out = Command::new(exe)
        .arg("-x")
        .arg(&path)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| ElasticError::Evolver(format!("cannot run {}: {e}", exe.display())))?;
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    if !stdout.contains("VALUE") {
        return Err(ElasticError::Evolver(format!(
            "{} printed no values (exit {:?}); stderr: {}",
            exe.display(),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    Ok(stdout)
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
    let text = datafile(surface, &model, &params, &x);
    let stdout = run(exe, work_dir, &text)?;
    let ours: [&dyn Functional; 5] = [
        model.bending.as_ref(),
        model.strain.as_ref(),
        &model.solid_area,
        &model.fluid_area,
        &model.volume,
    ];
    let mut rows = Vec::new();
    for ((name, q, method, factor), f) in quantities(&params).into_iter().zip(ours) {
        let mut value = None;
        let mut grad = vec![f64::NAN; 3 * n];
        for line in stdout.lines() {
            let w: Vec<&str> = line.split_whitespace().collect();
            match w.as_slice() {
                ["VALUE", tag, v] if *tag == q => value = v.parse::<f64>().ok(),
                ["FORCE", tag, id, fx, fy, fz] if *tag == q => {
                    let id: usize = id
                        .parse()
                        .map_err(|_| ElasticError::Evolver(format!("bad vertex id in `{line}`")))?;
                    if id == 0 || id > n {
                        return Err(ElasticError::Evolver(format!(
                            "vertex id {id} out of range in `{line}`"
                        )));
                    }
                    for (k, c) in [fx, fy, fz].iter().enumerate() {
                        // v_force is minus the gradient
                        grad[3 * (id - 1) + k] = -c.parse::<f64>().unwrap_or(f64::NAN) * factor;
                    }
                }
                _ => {}
            }
        }
        let evolver = value
            .ok_or_else(|| ElasticError::Evolver(format!("no value printed for `{q}`")))?
            * factor;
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
