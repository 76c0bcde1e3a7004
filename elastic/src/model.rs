//! The energy problem of a composite vesicle on a [`mesh::Surface`]: the energy terms of eqs
//! M2–M4 summed in a [`Total`], and the three constraints `A_solid`, `A_fluid`, `V`.

use crate::error::{ElasticError, Result};
use crate::kernels::star::StarKind;
use crate::{
    BendingEnergy, EnclosedVolume, FacetArea, Functional, HessianPattern, LineEnergy, StrainEnergy,
    Total,
};
use mesh::{CompositeMesh, Outline, Region, Surface};
use nalgebra::Vector3;
use std::sync::Arc;

/// Physical parameters in reduced units (`R = 1`, `B = 1` by default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// Bending modulus `B`, the same on solid and fluid (eqs M2, M3).
    pub bending_modulus: f64,
    /// 2D Young's modulus `Y` of the solid (eq M2); default `B/(t/R)² = 10⁸`.
    pub young_modulus: f64,
    /// Poisson ratio `ν`, default 0.4.
    pub poisson_ratio: f64,
    /// Line tension `σ` on the solid–fluid boundary (eq M4); default 0.
    pub line_tension: f64,
    /// Discretisation of the bending energy; default star_perp (as in the paper).
    pub bending: StarKind,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            bending_modulus: 1.0,
            young_modulus: 1.0 / (crate::DEFAULT_THICKNESS * crate::DEFAULT_THICKNESS),
            poisson_ratio: crate::DEFAULT_POISSON,
            line_tension: 0.0,
            bending: StarKind::StarPerp,
        }
    }
}

/// Flatten positions to the `3n` layout used by every [`Functional`].
///
/// ```
/// use nalgebra::Vector3;
/// assert_eq!(elastic::flatten(&[Vector3::new(1.0, 2.0, 3.0)]), vec![1.0, 2.0, 3.0]);
/// ```
pub fn flatten(positions: &[Vector3<f64>]) -> Vec<f64> {
    positions.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// Facets of `surface` in `region`.
pub fn region_facets(surface: &Surface, region: Region) -> Vec<[u32; 3]> {
    surface
        .triangles()
        .iter()
        .zip(surface.regions())
        .filter(|(_, &r)| r == region)
        .map(|(t, _)| *t)
        .collect()
}

/// The energy problem of a composite vesicle: energy parts and constraint functionals.
///
/// Hessian groups of [`Model::pattern`]: 0 energy, 1 solid area, 2 fluid area, 3 volume.
///
/// ```
/// let s = mesh::icosphere(2).unwrap();
/// let m = elastic::Model::new(&s, s.positions(), &elastic::Parameters::default()).unwrap();
/// let x = elastic::flatten(s.positions());
/// use elastic::Functional;
/// let e = m.energy.value(&x).unwrap();
/// assert!((e - 8.0 * std::f64::consts::PI).abs() < 0.5); // all fluid: 8πB
/// ```
pub struct Model {
    /// Bending (all vertices), strain (solid facets) and line energy, in that order.
    pub energy: Total,
    /// The bending part of `energy`.
    pub bending: Arc<BendingEnergy>,
    /// The strain part of `energy`.
    pub strain: Arc<StrainEnergy>,
    /// The line-energy part of `energy`.
    pub line: Arc<LineEnergy>,
    /// `A_solid`.
    pub solid_area: FacetArea,
    /// `A_fluid`.
    pub fluid_area: FacetArea,
    /// `V`.
    pub volume: EnclosedVolume,
}

impl Model {
    /// Build the problem on `surface`; `reference` holds the flat unstrained positions of the
    /// solid vertices (one entry per vertex; entries of fluid vertices are not read).
    pub fn new(surface: &Surface, reference: &[Vector3<f64>], p: &Parameters) -> Result<Self> {
        let n = surface.n_vertices();
        if reference.len() != n {
            return Err(ElasticError::Length {
                name: "reference positions",
                len: reference.len(),
                expected: n,
            });
        }
        let all = surface.triangles();
        let solid = region_facets(surface, Region::Solid);
        let fluid = region_facets(surface, Region::Fluid);
        let bending = Arc::new(BendingEnergy::new(p.bending, p.bending_modulus, n, all)?);
        let strain = Arc::new(StrainEnergy::from_reference_positions(
            p.young_modulus,
            p.poisson_ratio,
            n,
            &solid,
            &flatten(reference),
        )?);
        let line = Arc::new(LineEnergy::new(
            p.line_tension,
            n,
            surface.topology().boundary_edges(),
        )?);
        let energy = Total::new(vec![bending.clone(), strain.clone(), line.clone()])?;
        Ok(Self {
            energy,
            bending,
            strain,
            line,
            solid_area: FacetArea::new("solid_area", n, &solid)?,
            fluid_area: FacetArea::new("fluid_area", n, &fluid)?,
            volume: EnclosedVolume::new(n, all)?,
        })
    }

    /// The problem on a composite vesicle from `mesh`: its surface and the flat reference
    /// positions of its solid (SI section 4, step 4).
    ///
    /// ```
    /// let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(2.1, 0.04, 1000)).unwrap();
    /// let m = elastic::Model::from_composite(&c, &elastic::Parameters::default()).unwrap();
    /// use elastic::Functional;
    /// // as generated, the solid is exactly its flat reference: no strain
    /// assert!(m.strain.value(&elastic::flatten(c.surface.positions())).unwrap().abs() < 1e-9);
    /// ```
    pub fn from_composite(composite: &CompositeMesh, p: &Parameters) -> Result<Self> {
        Self::new(&composite.surface, &composite.reference_positions, p)
    }

    /// The constraints `[A_solid, A_fluid, V]`.
    pub fn constraints(&self) -> [&dyn Functional; 3] {
        [&self.solid_area, &self.fluid_area, &self.volume]
    }

    /// The shared Hessian pattern (groups: 0 energy, 1 solid area, 2 fluid area, 3 volume).
    pub fn pattern(&self) -> Result<HessianPattern> {
        HessianPattern::new(
            self.energy.n_vertices(),
            &[
                &self.energy,
                &self.solid_area,
                &self.fluid_area,
                &self.volume,
            ],
        )
    }
}

/// Continuum line energy `σ P` with `P` the exact perimeter of the outline of eq M1 (eq M4);
/// the polygonal [`LineEnergy`] converges to it as the boundary is refined.
///
/// ```
/// let o = mesh::Outline::from_alpha(1.0, 0.5).unwrap(); // α = 1: a circle of radius 0.5
/// assert!((elastic::model::continuum_line_energy(2.0, &o) - 2.0 * std::f64::consts::PI).abs() < 1e-9);
/// ```
pub fn continuum_line_energy(sigma: f64, outline: &Outline) -> f64 {
    sigma * outline.perimeter()
}
