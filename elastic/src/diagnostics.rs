//! Diagnostics: integrated Gaussian curvature over solid and fluid, per-vertex energy densities
//! for the VTK output, and the split of the energy into fluid bending, solid bending, strain and
//! line energy (SI: after relaxation `∫_solid K dA ≈ 0` and `∫_fluid K dA ≈ 4π`).

use crate::error::{ElasticError, Result};
use crate::functional::check_len;
use crate::kernels::facet;
use crate::{Functional, Model};
use mesh::{Region, Surface, VertexClass};
use std::f64::consts::PI;

/// Integrated Gaussian curvature (angle deficits `2π − Σθ`) by vertex class. The three add up to
/// `2πχ = 4π` on a closed sphere-like surface (discrete Gauss–Bonnet).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianCurvature {
    /// Sum over vertices all of whose facets are solid: `∫_solid K dA` (≈ 0 for a developable
    /// solid).
    pub solid: f64,
    /// Sum over the solid–fluid boundary vertices (the kink of the boundary curve).
    pub boundary: f64,
    /// Sum over vertices all of whose facets are fluid.
    pub fluid: f64,
}

impl GaussianCurvature {
    /// Everything that is not interior to the solid: `∫_fluid K dA` including the boundary.
    pub fn fluid_with_boundary(&self) -> f64 {
        self.fluid + self.boundary
    }
    /// The total (4π for a sphere).
    pub fn total(&self) -> f64 {
        self.solid + self.boundary + self.fluid
    }
}

/// Angle deficit per vertex at positions `x`.
pub fn angle_deficits(surface: &Surface, x: &[f64], out: &mut [f64]) -> Result<()> {
    check_len("positions", x, surface.n_vertices())?;
    if out.len() != surface.n_vertices() {
        return Err(ElasticError::Length {
            name: "angle deficits",
            len: out.len(),
            expected: surface.n_vertices(),
        });
    }
    out.iter_mut().for_each(|o| *o = 2.0 * PI);
    for &t in surface.triangles() {
        let a = facet::corner_angles(&facet::gather(x, t));
        for k in 0..3 {
            out[t[k] as usize] -= a[k];
        }
    }
    Ok(())
}

/// Integrated Gaussian curvature split by vertex class.
///
/// ```
/// let s = mesh::icosphere(2).unwrap();
/// let k = elastic::diagnostics::gaussian_curvature(&s, &elastic::flatten(s.positions())).unwrap();
/// assert!((k.total() - 4.0 * std::f64::consts::PI).abs() < 1e-10);
/// assert_eq!(k.solid, 0.0);
/// ```
pub fn gaussian_curvature(surface: &Surface, x: &[f64]) -> Result<GaussianCurvature> {
    let mut k = vec![0.0; surface.n_vertices()];
    angle_deficits(surface, x, &mut k)?;
    let mut g = GaussianCurvature {
        solid: 0.0,
        boundary: 0.0,
        fluid: 0.0,
    };
    for (kv, class) in k.iter().zip(surface.vertex_classes()) {
        match class {
            VertexClass::SolidInterior => g.solid += kv,
            VertexClass::Boundary => g.boundary += kv,
            VertexClass::Fluid => g.fluid += kv,
        }
    }
    Ok(g)
}

/// The energy split into its physical parts (same units as the energy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergySplit {
    /// Bending energy of the fluid (eq M3).
    pub fluid_bending: f64,
    /// Bending energy of the solid (second term of eq M2).
    pub solid_bending: f64,
    /// Strain energy of the solid (first term of eq M2).
    pub strain: f64,
    /// Line energy σP (eq M4).
    pub line: f64,
}

impl EnergySplit {
    /// The sum of the parts (equals `model.energy.value(x)`).
    pub fn total(&self) -> f64 {
        self.fluid_bending + self.solid_bending + self.strain + self.line
    }
}

/// Split the energy of `model` at `x`. Each vertex's bending energy `B e_v = Σ_f B e_v A_f/A_v` is
/// shared among its facets in proportion to their area (that is how `h² A_v/3` sums facet areas),
/// and each facet's share goes to the facet's region.
pub fn energy_split(surface: &Surface, model: &Model, x: &[f64]) -> Result<EnergySplit> {
    let n = surface.n_vertices();
    let mut ev = vec![0.0; n];
    let mut area = vec![0.0; n];
    model.bending.vertex_energies(x, &mut ev)?;
    model.bending.star_areas(x, &mut area)?;
    let (mut solid, mut fluid) = (0.0, 0.0);
    for (&t, r) in surface.triangles().iter().zip(surface.regions()) {
        let af = facet::area(&facet::gather(x, t));
        let share: f64 = t
            .iter()
            .map(|&v| ev[v as usize] * af / area[v as usize])
            .sum();
        match r {
            Region::Solid => solid += share,
            Region::Fluid => fluid += share,
        }
    }
    Ok(EnergySplit {
        fluid_bending: fluid,
        solid_bending: solid,
        strain: model.strain.value(x)?,
        line: model.line.value(x)?,
    })
}

/// Per-vertex fields for visualisation (VTK point data).
#[derive(Debug, Clone, PartialEq)]
pub struct VertexDensities {
    /// Bending energy density `(B/2)(2H)²` = vertex energy over the vertex area `A_v/3`.
    pub bending: Vec<f64>,
    /// Strain energy density: each solid facet's energy shared equally by its corners, over `A_v/3`.
    pub strain: Vec<f64>,
    /// Mean curvature `h` of the bending discretisation.
    pub mean_curvature: Vec<f64>,
    /// Gaussian curvature: angle deficit over `A_v/3`.
    pub gaussian_curvature: Vec<f64>,
}

/// Per-vertex energy densities and curvatures at `x`.
///
/// ```
/// let s = mesh::icosphere(3).unwrap();
/// let m = elastic::Model::new(&s, s.positions(), &elastic::Parameters::default()).unwrap();
/// let d = elastic::diagnostics::vertex_densities(&s, &m, &elastic::flatten(s.positions())).unwrap();
/// // unit sphere: (B/2)(2H)² = 2 and K = 1 on average over the vertices
/// let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
/// assert!((mean(&d.bending) - 2.0).abs() < 0.02);
/// assert!((mean(&d.gaussian_curvature) - 1.0).abs() < 0.02);
/// assert!(d.strain.iter().all(|&e| e == 0.0)); // no solid
/// ```
pub fn vertex_densities(surface: &Surface, model: &Model, x: &[f64]) -> Result<VertexDensities> {
    let n = surface.n_vertices();
    let mut bending = vec![0.0; n];
    let mut area = vec![0.0; n];
    let mut h = vec![0.0; n];
    let mut k = vec![0.0; n];
    model.bending.vertex_energies(x, &mut bending)?;
    model.bending.star_areas(x, &mut area)?;
    model.bending.mean_curvatures(x, &mut h)?;
    angle_deficits(surface, x, &mut k)?;
    let mut strain = vec![0.0; n];
    let mut fe = vec![0.0; model.strain.facets().len()];
    model.strain.facet_energies(x, &mut fe)?;
    for (t, e) in model.strain.facets().iter().zip(&fe) {
        for &v in t {
            strain[v as usize] += e / 3.0;
        }
    }
    for v in 0..n {
        let av = area[v] / 3.0;
        bending[v] /= av;
        strain[v] /= av;
        k[v] /= av;
    }
    Ok(VertexDensities {
        bending,
        strain,
        mean_curvature: h,
        gaussian_curvature: k,
    })
}
