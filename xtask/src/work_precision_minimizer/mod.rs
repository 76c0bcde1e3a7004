//! Error against CPU time for the composite-vesicle minimiser (`cargo xtask work-precision`).
//!
//! For each grid point (α, φs, v̄) at one t/R, the mesh levels are
//! [`mesh::CompositeSpec::uniformly_refined`] refinements s of one base spec (background target
//! [`Config::base_target_facets`], outline edge h0 = [`Config::base_outline_edge`]), so the mesh size of
//! a level is h = h0/s. At each measured level the point is relaxed
//! - **cold**: [`minimize::relax_composite`] from the two-cap start (volume ramp and stiffness ramp from
//!   Y = 10⁴, SI section 4 step 5);
//! - **warm**: [`minimize::relax_composite_from`] the converged state of the neighbouring reduced volume
//!   v̄ − [`Config::neighbour_step`] on the same mesh (a sweep along v̄, the way `morphology::sweep`
//!   continues a chain); the neighbour's own relaxation is not counted in the warm CPU time;
//! - by **Surface Evolver** (when `evolver-nox-d` is installed and [`Config::evolver`] is on) on the same
//!   mesh and the same two-cap start with the paper's protocol ([`crate::evolver_relax`]).
//!
//! The error of a level is |E_L − E∞| of the energy E/(8πB) (paper eqs M2–M3), with E∞ the Richardson
//! value ([`minimize::richardson`]) of the reference ladder [`Config::reference`]: three finer refinements,
//! each relaxed from the level before it (mesh continuation); a reference level equal to a measured level
//! reuses its cold energy. CPU time is the process's user + system time
//! ([`elastic::evolver::process_cpu_seconds`]) around one relaxation, the relaxations run one after the
//! other with the sparse factorisation sequential ([`minimize::Par::Seq`]); Evolver's is its own CPU
//! clock.

mod relax;
mod table;

use std::path::Path;

use crate::{
    error::XtaskError,
    output::{prepare_dir, write_atomic},
};

pub use relax::{level_spec, run_cold, run_evolver_level, run_warm, Measured};
pub use table::{plot, to_csv, to_markdown, CSV_COLUMNS};

/// One grid point: outline α (eq M1), solid fraction φs and target reduced volume v̄.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPoint {
    /// Outline parameter α of eq M1.
    pub alpha: f64,
    /// Solid area fraction φs.
    pub phi_s: f64,
    /// Target reduced volume v̄ = √(36π) V / A^{3/2}.
    pub reduced_volume: f64,
}

/// What a run measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StartKind {
    /// Our minimiser from the two-cap start.
    Cold,
    /// Our minimiser from the neighbouring v̄'s converged state on the same mesh.
    Warm,
    /// Surface Evolver from the two-cap start.
    Evolver,
    /// A level of the reference ladder that is not a measured level (mesh continuation).
    Reference,
}

impl StartKind {
    /// The name in the CSV's `start` column.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cold => "cold",
            Self::Warm => "warm",
            Self::Evolver => "evolver",
            Self::Reference => "reference",
        }
    }
}

/// The configuration of a work-precision run.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The grid points, in the order they run.
    pub points: Vec<GridPoint>,
    /// Reduced thickness t/R = √(B/Y)/R.
    pub thickness_over_radius: f64,
    /// Background facet target of the base spec (refinement s = 1).
    pub base_target_facets: usize,
    /// Outline edge h0 of the base spec, in units of R.
    pub base_outline_edge: f64,
    /// Refinements s of the measured levels, coarse to fine.
    pub levels: Vec<f64>,
    /// Refinements of the three-level reference ladder, coarse to fine.
    pub reference: [f64; 3],
    /// The warm start's neighbour is at v̄ − this.
    pub neighbour_step: f64,
    /// Run Surface Evolver on the measured levels when it is installed.
    pub evolver: bool,
    /// Surface Evolver's protocol (its CPU budget per run included).
    pub evolver_protocol: crate::evolver_relax::EvolverProtocol,
}

impl Config {
    /// The grid: α ∈ {1, 2.1, 3.5}, φs ∈ {0.02, 0.08}, v̄ ∈ {0.985, 0.997}, t/R = 10⁻³; levels s = 1, √2, 2
    /// of target 200 with h0 = 0.08 (targets 200, 400, 800); reference s = 2, 2√2, 4 (h0/4 = 0.02 below the
    /// fluid boundary layer √(tR) = 0.032).
    pub fn grid() -> Self {
        let mut points = Vec::new();
        for &reduced_volume in &[0.985, 0.997] {
            for &phi_s in &[0.08, 0.02] {
                for &alpha in &[1.0, 2.1, 3.5] {
                    points.push(GridPoint {
                        alpha,
                        phi_s,
                        reduced_volume,
                    });
                }
            }
        }
        let r2 = std::f64::consts::SQRT_2;
        Self {
            points,
            thickness_over_radius: 1e-3,
            base_target_facets: 200,
            base_outline_edge: 0.08,
            levels: vec![1.0, r2, 2.0],
            reference: [2.0, 2.0 * r2, 4.0],
            neighbour_step: 0.002,
            evolver: true,
            evolver_protocol: crate::evolver_relax::EvolverProtocol::default(),
        }
    }

    /// [`Config::grid`] on its first point alone (α = 1, φs = 0.08, v̄ = 0.985).
    pub fn quick() -> Self {
        let mut c = Self::grid();
        c.points.truncate(1);
        c
    }

    /// The mesh size h = h0/s of refinement `s`.
    pub fn mesh_size(&self, s: f64) -> f64 {
        self.base_outline_edge / s
    }
}

/// One row of the table: one point × level × start.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The grid point.
    pub point: GridPoint,
    /// Refinement s of the level.
    pub refinement: f64,
    /// Mesh size h = h0/s.
    pub mesh_size: f64,
    /// How the level was relaxed.
    pub start: StartKind,
    /// The run.
    pub run: Measured,
    /// |E − E∞| / (8πB), when both exist.
    pub error: Option<f64>,
    /// E∞/(8πB) of the point's reference ladder.
    pub reference: Option<f64>,
    /// The Richardson error estimate of the finest reference level.
    pub reference_estimate: Option<f64>,
    /// The order observed on the reference ladder (None: order 2 was used).
    pub observed_order: Option<f64>,
}

/// Runs `config`, writes `out/work_precision_minimizer.{csv,md,png,svg}` (rewritten after every point, so
/// an interrupted run keeps the points done) and returns the markdown.
pub fn write_minimizer_work_precision(config: &Config, out: &Path) -> Result<String, XtaskError> {
    prepare_dir(out)?;
    let evolver = if config.evolver {
        let exe = elastic::evolver::evolver_executable();
        if exe.is_none() {
            eprintln!(
                "[work-precision] Surface Evolver (`evolver-nox-d` on PATH or $EVOLVER) is not installed: \
                 its rows are skipped"
            );
        }
        exe
    } else {
        None
    };
    let mut rows: Vec<Row> = Vec::new();
    let mut md = String::new();
    for (i, p) in config.points.iter().enumerate() {
        eprintln!(
            "[work-precision] minimiser point {}/{}: α = {}, φs = {}, v̄ = {}, t/R = {:e}",
            i + 1,
            config.points.len(),
            p.alpha,
            p.phi_s,
            p.reduced_volume,
            config.thickness_over_radius
        );
        rows.extend(point_rows(config, p, evolver.as_deref(), out)?);
        md = to_markdown(config, &rows);
        write_atomic(
            &out.join("work_precision_minimizer.csv"),
            to_csv(config, &rows).as_bytes(),
        )?;
        write_atomic(&out.join("work_precision_minimizer.md"), md.as_bytes())?;
        plot(config, &rows, &out.join("work_precision_minimizer"))?;
    }
    Ok(md)
}

/// All rows of one point: the measured levels (cold, warm, Evolver), the extra reference levels, and the
/// errors against the reference ladder's Richardson value.
fn point_rows(
    config: &Config,
    p: &GridPoint,
    evolver: Option<&Path>,
    out: &Path,
) -> Result<Vec<Row>, XtaskError> {
    let mut rows = Vec::new();
    let row = |s: f64, start: StartKind, run: Measured| Row {
        point: *p,
        refinement: s,
        mesh_size: config.mesh_size(s),
        start,
        run,
        error: None,
        reference: None,
        reference_estimate: None,
        observed_order: None,
    };
    // The last cold (or reference) relaxation at or below the next reference level, for continuation.
    let mut last: Option<(f64, minimize::Relaxation)> = None;
    let neighbour = GridPoint {
        reduced_volume: p.reduced_volume - config.neighbour_step,
        ..*p
    };
    for &s in &config.levels {
        let spec = level_spec(config, p, s)?;
        let (cold, relaxed) = run_cold(config, p, &spec, "cold");
        let facets = cold.facets;
        rows.push(row(s, StartKind::Cold, cold));
        // The neighbour's relaxation is no row: its cost is not the warm start's.
        let (_, near) = run_cold(config, &neighbour, &spec, "neighbour");
        let warm = match &near {
            Some(near) => run_warm(config, p, &spec, near),
            None => Measured::failed(
                facets,
                "the neighbouring v̄ did not converge: no warm start".into(),
            ),
        };
        drop(near);
        rows.push(row(s, StartKind::Warm, warm));
        if let Some(exe) = evolver {
            let work = out.join("work_precision_minimizer_evolver");
            rows.push(row(
                s,
                StartKind::Evolver,
                run_evolver_level(config, p, &spec, s, exe, &work)?,
            ));
        }
        if let Some(r) = relaxed {
            if s <= config.reference[0] + 1e-12 {
                last = Some((s, r));
            }
        }
    }
    let mut reference_energies = Vec::new();
    for &s in &config.reference {
        let measured = rows
            .iter()
            .find(|r| r.start == StartKind::Cold && (r.refinement - s).abs() < 1e-9);
        if let Some(r) = measured {
            reference_energies.push(r.run.energy_over_8pi_b);
            continue;
        }
        let spec = level_spec(config, p, s)?;
        let (run, relaxed) = match &last {
            Some((_, coarse)) => relax::run_continued(config, p, &spec, coarse),
            None => run_cold(config, p, &spec, "reference"),
        };
        reference_energies.push(run.energy_over_8pi_b);
        rows.push(row(s, StartKind::Reference, run));
        if let Some(r) = relaxed {
            last = Some((s, r));
        }
    }
    let h: Vec<f64> = config
        .reference
        .iter()
        .map(|&s| config.mesh_size(s))
        .collect();
    let energies: Option<Vec<f64>> = reference_energies.into_iter().collect();
    let richardson = energies.and_then(|e| minimize::richardson(&h, &e).ok());
    match &richardson {
        Some(r) => eprintln!(
            "  reference: E∞/8πB = {:.9}, estimate {:.2e}, observed order {}",
            r.extrapolated,
            r.error_estimate,
            r.observed_order
                .map_or_else(|| "none (order 2 used)".into(), |p| format!("{p:.2}"))
        ),
        None => eprintln!("  reference: a level of the ladder failed, no E∞ and no errors"),
    }
    if let Some(r) = richardson {
        for row in &mut rows {
            row.reference = Some(r.extrapolated);
            row.reference_estimate = Some(r.error_estimate);
            row.observed_order = r.observed_order;
            row.error = row
                .run
                .energy_over_8pi_b
                .map(|e| (e - r.extrapolated).abs())
                .filter(|e| e.is_finite());
        }
    }
    Ok(rows)
}
