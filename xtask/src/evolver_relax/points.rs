//! The points of the comparison (α, φs, v̄, t/R, mesh size) and the start both programs share.

use std::f64::consts::PI;

use mesh::{CompositeMesh, CompositeSpec, Region};

use crate::error::XtaskError;

/// Which set of points to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointSet {
    /// The timing row, then α ∈ {1.0, 2.1}, φs = 0.08, v̄ = 0.985, t/R = 10⁻³, mesh target 600.
    Quick,
    /// The timing row, then the benchmark grid: α ∈ {1.0, 1.4, 2.1, 3.5}, φs ∈ {0.02, 0.08},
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
    /// The grid of `Paper` without the timing row, each v̄ = 0.985 point followed by the v̄ = 0.995
    /// point of its α and φs (the cheaper α first), so that a run cut short has whole warm-start
    /// pairs.
    Pairs,
}

impl PointSet {
    /// The set named `s` on the command line.
    pub(super) fn parse(s: &str) -> Result<Self, XtaskError> {
        match s {
            "quick" => Ok(Self::Quick),
            "paper" => Ok(Self::Paper),
            "smoke" => Ok(Self::Smoke),
            "converged" => Ok(Self::Converged),
            "pairs" => Ok(Self::Pairs),
            other => Err(XtaskError::Usage(format!(
                "`--points` = `{other}` is invalid: expected `quick`, `paper`, `smoke`, `converged` or \
`pairs`"
            ))),
        }
    }

    /// The set's name on the command line.
    pub(super) fn name(self) -> &'static str {
        match self {
            Self::Quick => "quick",
            Self::Paper => "paper",
            Self::Smoke => "smoke",
            Self::Converged => "converged",
            Self::Pairs => "pairs",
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
    /// The point's folder name under `minimizer_vs_evolver/`.
    pub(super) fn label(&self) -> String {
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

/// The timing row: α = 1.0, φs = 0.08, v̄ = 0.985 on a mesh of about 2.5·10³ facets at
/// Y = 10⁸ (t/R = 10⁻⁴), where Surface Evolver was measured at 30–45 s per point. The default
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

/// The points of `set`, the timing row first (except for `Smoke`, `Converged` and `Pairs`).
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
        PointSet::Pairs => [1.0, 1.4, 2.1, 3.5]
            .iter()
            .flat_map(|&a| [0.02, 0.08].map(|phi| (a, phi)))
            .flat_map(|(a, phi)| grid(&[a], &[phi], &[0.985, 0.995], 1e-4, 2500))
            .collect(),
        PointSet::Smoke => vec![Point {
            thickness_over_radius: 1e-3,
            target_facets: 300,
            timing_row: false,
            ..timing_point()
        }],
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
}
