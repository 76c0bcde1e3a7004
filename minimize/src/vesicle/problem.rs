//! The vesicle problem of SI section 4, step 5 on a fixed mesh ([`VesicleProblem`]), its step
//! modes ([`StepMode`]) and its report ([`VesicleReport`]).

use std::f64::consts::PI;
use std::sync::Arc;

use elastic::{
    flatten, region_facets, BendingEnergy, EnclosedVolume, FacetArea, Functional, LineEnergy,
    Parameters, StrainEnergy,
};
use mesh::{Region, Surface, VertexClass};
use nalgebra::Vector3;

use crate::error::MinimizeError;
use crate::solver::function::FunctionError;
use crate::solver::gauge::{rigid_body_constraints, rigid_body_gauge};
use crate::solver::problem::{Problem, StepFrames};

use super::elastic_function::{elastic_err, ElasticFunction, FoldGuard};
use super::frames::{HalfTurnFrames, MirrorFrames, NormalFrames};
use super::symmetry::{half_turn_images, MirrorSymmetry};

/// How Newton steps move the vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepMode {
    /// All coordinates move; rigid motions gauge-fixed by six fixed coordinates.
    FullCoordinates,
    /// Fluid vertices move along their normal only (tangential modes removed from the
    /// Newton system); solid and boundary vertices move freely; rigid motions fixed by
    /// six linear constraints. Combine with [`VesicleProblem::tangential_average`]
    /// between runs (Surface Evolver's `V`).
    NormalFluid,
    /// [`StepMode::NormalFluid`] restricted to shapes symmetric under the two mirror
    /// planes x = 0 and y = 0 ([`MirrorFrames`]; the composite mesh is built with
    /// them): every orbit of up to four vertices moves with one representative, a
    /// quarter of the unknowns. Symmetry fixes the rigid motions except the
    /// translation along z, which one linear constraint holds. It removes the soft
    /// mode that rotates a bent circular domain's bending direction (α = 1: the
    /// energy depends on that direction only through the mesh, measured lowest
    /// eigenvalue 10⁻³ at Y = 10⁴, and Newton creeps along the curved valley for
    /// hundreds of iterations); a minimum of the reduced problem is a critical point
    /// of the full one (symmetric criticality), and the full-space saddle check
    /// ([`VesicleProblem::full_space_lowest_eigenvalue`]) tells whether it is a
    /// minimum there too.
    NormalFluidMirrored,
    /// [`StepMode::NormalFluid`] with the rigid motion of the *solid* held instead of
    /// the whole vesicle's ([`crate::rigid_body_constraints_on`]): also removes the
    /// three relabelling modes (the solid sliding and spinning over the fluid mesh).
    /// The full-space saddle check and polish of mirror-reduced states use it.
    NormalFluidSolidGauge,
    /// [`StepMode::NormalFluidSolidGauge`] restricted to shapes symmetric under the half turn
    /// (x, y, z) → (−x, −y, z) about the z axis ([`HalfTurnFrames`]), a subgroup of the mirror
    /// symmetry: half the unknowns, and the soft bending-direction mode of a circular domain is
    /// free (a bent domain keeps the half turn at any bending direction). The half turn fixes the
    /// rigid motions except the translation along and the rotation about z, and the solid's
    /// relabelling modes except its spin about z; the solid's translation along z and spin about
    /// z are held. The first stage of the full-space polish of a mirror-reduced saddle.
    NormalFluidHalfTurn,
}

/// The six linear constraints holding the solid's rigid motion at `x` (translations x, y, z,
/// then rotations about x, y, z), or the whole vesicle's when fewer than three vertices are
/// solid.
fn solid_gauge(
    x: &[f64],
    frames: &NormalFrames,
) -> Result<Vec<(crate::LinearFunction, f64, f64)>, MinimizeError> {
    let solid: Vec<bool> = frames.fluid.iter().map(|f| !f).collect();
    if solid.iter().filter(|s| **s).count() >= 3 {
        crate::solver::gauge::rigid_body_constraints_on(x, &solid)
    } else {
        rigid_body_constraints(x)
    }
}

/// The gauge and the step frames of `mode` (see [`StepMode`]) on `surface` at `x`; the orbits
/// of the symmetric modes from `symmetry` if given, else found from the positions (a surface
/// not built with a known symmetry).
fn add_step_mode(
    problem: &mut Problem,
    surface: &Surface,
    x: &[f64],
    mode: StepMode,
    symmetry: Option<&MirrorSymmetry>,
) -> Result<(), MinimizeError> {
    let n = surface.n_vertices();
    match mode {
        StepMode::FullCoordinates => problem.fix(&rigid_body_gauge(x, 3)?)?,
        StepMode::NormalFluidMirrored => {
            let symmetry = match symmetry {
                Some(s) => s.clone(),
                None => MirrorSymmetry::detect(surface.positions(), 1e-9)?,
            };
            // Symmetry leaves only the translation along z.
            let z: Vec<f64> = (0..3 * n)
                .map(|i| if i % 3 == 2 { 1.0 } else { 0.0 })
                .collect();
            let target: f64 = x.iter().skip(2).step_by(3).sum();
            let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
            problem.add_constraint_with_scale(
                "z gauge",
                Box::new(crate::LinearFunction(z)),
                target,
                n as f64 * xmax,
            )?;
            problem.set_step_frames(Box::new(MirrorFrames {
                inner: NormalFrames::on(surface),
                symmetry,
            }))?;
        }
        StepMode::NormalFluidHalfTurn => {
            let images = match symmetry {
                Some(s) => s.half_turn_images(),
                None => half_turn_images(surface.positions(), 1e-9)?,
            };
            let frames = NormalFrames::on(surface);
            let mut gauge = solid_gauge(x, &frames)?;
            // Translations x, y, z, then rotations about x, y, z: the half turn keeps the
            // translation along z and the rotation about z.
            for (f, t, scale) in [gauge.swap_remove(5), gauge.swap_remove(2)] {
                problem.add_constraint_with_scale("rigid gauge", Box::new(f), t, scale)?;
            }
            problem.set_step_frames(Box::new(HalfTurnFrames::new(frames, images)))?;
        }
        StepMode::NormalFluid | StepMode::NormalFluidSolidGauge => {
            let frames = NormalFrames::on(surface);
            let gauge = if mode == StepMode::NormalFluidSolidGauge {
                solid_gauge(x, &frames)?
            } else {
                rigid_body_constraints(x)?
            };
            for (f, t, scale) in gauge {
                problem.add_constraint_with_scale("rigid gauge", Box::new(f), t, scale)?;
            }
            problem.set_step_frames(Box::new(frames))?;
        }
    }
    Ok(())
}

/// Reported quantities of a vesicle state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct VesicleReport {
    /// Total energy / (8πB).
    pub energy_over_8pi_b: f64,
    /// Bending energy of the fluid vertices (and half of the boundary vertices) / (8πB).
    pub bending_fluid_over_8pi_b: f64,
    /// Bending energy of the solid-interior vertices (and half the boundary) / (8πB).
    pub bending_solid_over_8pi_b: f64,
    /// Strain energy / (8πB).
    pub strain_over_8pi_b: f64,
    /// Reduced volume √(36π) V / A^{3/2}.
    pub reduced_volume: f64,
    /// A\_solid / A.
    pub solid_area_fraction: f64,
    /// Σ of angle deficits over solid-interior vertices (integrated Gaussian curvature).
    pub solid_gaussian_curvature: f64,
}

/// The energy problem of a (composite) vesicle on a fixed mesh.
pub struct VesicleProblem {
    /// The problem handed to the minimiser.
    pub problem: Problem,
    surface: Surface,
    bending: Arc<BendingEnergy>,
    bending_modulus: f64,
    strain: Option<(usize, Arc<StrainEnergy>)>,
    volume_index: usize,
    area_indices: Vec<usize>,
    total_area: f64,
    reference: Vec<Vector3<f64>>,
    parameters: Parameters,
    mode: StepMode,
    /// The term τ·A\_fluid of the tension ensemble, which replaces the fluid-area
    /// constraint ([`crate::TensionProblem`]); `None` in the v̄ ensemble.
    fluid_tension: Option<usize>,
    /// The mesh's mirror symmetry, where it is known from the mesh's construction
    /// ([`Self::with_symmetry`]); `None`: the symmetric step modes find it from the positions.
    symmetry: Option<MirrorSymmetry>,
}

impl std::fmt::Debug for VesicleProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VesicleProblem")
            .field("problem", &self.problem)
            .field("total_area", &self.total_area)
            .finish()
    }
}

impl VesicleProblem {
    /// The problem on `surface` with the solid's flat `reference` positions (one per
    /// vertex; fluid entries unused), parameters `p`, and targets A\_solid and A\_fluid
    /// equal to the reference solid area and the current fluid area, V set by
    /// `reduced_volume` v̄ = √(36π) V / A^{3/2}. Without solid facets the problem is a
    /// fluid vesicle (no strain term, no solid-area constraint).
    pub fn new(
        surface: &Surface,
        reference: &[Vector3<f64>],
        p: &Parameters,
        reduced_volume: f64,
    ) -> Result<Self, MinimizeError> {
        Self::with_step_mode(
            surface,
            reference,
            p,
            reduced_volume,
            StepMode::FullCoordinates,
        )
    }

    /// As [`Self::new`] with a choice of [`StepMode`].
    pub fn with_step_mode(
        surface: &Surface,
        reference: &[Vector3<f64>],
        p: &Parameters,
        reduced_volume: f64,
        mode: StepMode,
    ) -> Result<Self, MinimizeError> {
        Self::build(surface, reference, p, reduced_volume, mode, None, None)
    }

    /// As [`Self::with_step_mode`] on a mesh whose mirror symmetry is known (for a composite
    /// mesh, from its construction: [`MirrorSymmetry::of_mesh`]); the symmetric step modes
    /// then take their orbits from `symmetry` instead of finding them from the positions
    /// (which a state with coinciding vertices would defeat).
    ///
    /// ```
    /// use minimize::{vesicle::MirrorSymmetry, StepMode, VesicleProblem};
    /// let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.0, 0.08, 300)).unwrap();
    /// let symmetry = MirrorSymmetry::of_mesh(&c).unwrap();
    /// let p = elastic::Parameters::default();
    /// let v = VesicleProblem::with_symmetry(&c.surface, &c.reference_positions, &p, 0.9,
    ///     StepMode::NormalFluidMirrored, symmetry).unwrap();
    /// assert_eq!(v.step_mode(), StepMode::NormalFluidMirrored);
    /// ```
    pub fn with_symmetry(
        surface: &Surface,
        reference: &[Vector3<f64>],
        p: &Parameters,
        reduced_volume: f64,
        mode: StepMode,
        symmetry: MirrorSymmetry,
    ) -> Result<Self, MinimizeError> {
        if symmetry.images.len() != surface.n_vertices() {
            return Err(MinimizeError::InvalidInput {
                field: "mirror symmetry",
                value: format!(
                    "{} vertices (the surface has {})",
                    symmetry.images.len(),
                    surface.n_vertices()
                ),
                expected: "the symmetry of this surface's mesh",
            });
        }
        Self::build(
            surface,
            reference,
            p,
            reduced_volume,
            mode,
            None,
            Some(symmetry),
        )
    }

    /// As [`Self::with_step_mode`]; with `fluid_tension` = Some(τ) the fluid area is not held
    /// but enters the energy as the term τ·A\_fluid (the tension ensemble).
    pub(crate) fn build(
        surface: &Surface,
        reference: &[Vector3<f64>],
        p: &Parameters,
        reduced_volume: f64,
        mode: StepMode,
        fluid_tension: Option<f64>,
        symmetry: Option<MirrorSymmetry>,
    ) -> Result<Self, MinimizeError> {
        if !(reduced_volume > 0.0 && reduced_volume <= 1.0) {
            return Err(MinimizeError::InvalidInput {
                field: "reduced_volume",
                value: reduced_volume.to_string(),
                expected: "in (0, 1]",
            });
        }
        if !(p.young_modulus >= 0.0 && p.young_modulus.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "young_modulus",
                value: p.young_modulus.to_string(),
                expected: "finite and >= 0",
            });
        }
        let n = surface.n_vertices();
        let dim = 3 * n;
        let x = flatten(surface.positions());
        let solid = region_facets(surface, Region::Solid);
        let fluid = region_facets(surface, Region::Fluid);
        let mut problem = Problem::new(dim)?;
        let bending = Arc::new(
            BendingEnergy::new(p.bending, p.bending_modulus, n, surface.triangles())
                .map_err(elastic_err("bending"))?,
        );
        problem.add_term(
            "bending",
            Box::new(ElasticFunction::new(bending.clone())?),
            1.0,
        )?;
        let mut strain = None;
        let mut area_indices = Vec::new();
        let solid_ref_area = if solid.is_empty() {
            0.0
        } else {
            let s = Arc::new(
                StrainEnergy::from_reference_positions(
                    1.0,
                    p.poisson_ratio,
                    n,
                    &solid,
                    &flatten(reference),
                )
                .map_err(elastic_err("strain"))?,
            );
            let idx = problem.add_term(
                "strain",
                Box::new(ElasticFunction::new(s.clone())?),
                p.young_modulus,
            )?;
            strain = Some((idx, s));
            let ref_flat = flatten(reference);
            let a = FacetArea::new("solid_area", n, &solid).map_err(elastic_err("solid_area"))?;
            let a_ref = a.value(&ref_flat).map_err(elastic_err("solid_area"))?;
            area_indices.push(problem.add_constraint(
                "solid_area",
                Box::new(ElasticFunction::new(Arc::new(a))?),
                a_ref,
            )?);
            if p.line_tension != 0.0 {
                let line = Arc::new(
                    LineEnergy::new(p.line_tension, n, surface.topology().boundary_edges())
                        .map_err(elastic_err("line"))?,
                );
                problem.add_term("line", Box::new(ElasticFunction::new(line)?), 1.0)?;
            }
            a_ref
        };
        let fa = FacetArea::new("fluid_area", n, &fluid).map_err(elastic_err("fluid_area"))?;
        let fluid_area = fa.value(&x).map_err(elastic_err("fluid_area"))?;
        let fa = Box::new(ElasticFunction::new(Arc::new(fa))?);
        let fluid_tension = match fluid_tension {
            Some(tension) => Some(problem.add_term("fluid tension", fa, tension)?),
            None => {
                area_indices.push(problem.add_constraint("fluid_area", fa, fluid_area)?);
                None
            }
        };
        let total_area = solid_ref_area + fluid_area;
        let volume = EnclosedVolume::new(n, surface.triangles()).map_err(elastic_err("volume"))?;
        let v_target = reduced_volume * total_area.powf(1.5) / (36.0 * PI).sqrt();
        let volume_index = problem.add_constraint(
            "volume",
            Box::new(ElasticFunction::new(Arc::new(volume))?),
            v_target,
        )?;
        problem.add_term("fold guard", Box::new(FoldGuard::new(surface)), 0.0)?;
        add_step_mode(&mut problem, surface, &x, mode, symmetry.as_ref())?;
        let mut star = vec![0.0; n];
        mesh::geometry::vertex_star_areas(surface.positions(), surface.topology(), &mut star);
        let metric: Vec<f64> = star.iter().flat_map(|a| [a / 3.0; 3]).collect();
        problem.set_metric(metric)?;
        Ok(Self {
            problem,
            surface: surface.clone(),
            bending,
            bending_modulus: p.bending_modulus,
            strain,
            volume_index,
            area_indices,
            total_area,
            reference: reference.to_vec(),
            parameters: *p,
            mode,
            fluid_tension,
            symmetry,
        })
    }

    /// The step mode the problem was built with.
    pub fn step_mode(&self) -> StepMode {
        self.mode
    }

    /// The lowest eigenvalue of the constrained Hessian of the Lagrangian at `x` in
    /// the *full* space of normal-only fluid steps (no symmetry), the solid's rigid
    /// motion and with it the relabelling modes held ([`VesicleProblem::full_space`]):
    /// the saddle check of a state found in a symmetry-reduced space
    /// ([`StepMode::NormalFluidMirrored`]). `multipliers` are that run's; their
    /// area and volume entries are reused (the gauge multipliers vanish at a critical
    /// point).
    pub fn full_space_lowest_eigenvalue(
        &self,
        x: &[f64],
        multipliers: &[f64],
    ) -> Result<Option<f64>, MinimizeError> {
        let full = self.full_space(x)?;
        let mut nu = vec![0.0; full.problem.constraints().len()];
        for &i in self.area_indices.iter().chain([&self.volume_index]) {
            nu[i] = multipliers.get(i).copied().unwrap_or(0.0);
        }
        let mut solver = crate::Minimizer::new(&full.problem, crate::Settings::default())?;
        let pairs = solver.lowest_eigenpairs(&full.problem, x, &nu, 1)?;
        Ok(pairs.first().map(|p| p.0))
    }

    /// The same problem (mesh, reference, targets, Y) with normal-only fluid steps in
    /// the full space, the solid's rigid motion held at its value at `x`
    /// ([`StepMode::NormalFluidSolidGauge`]).
    pub fn full_space(&self, x: &[f64]) -> Result<VesicleProblem, MinimizeError> {
        self.in_space(x, StepMode::NormalFluidSolidGauge)
    }

    /// The same problem at `x` in the half-turn-symmetric subspace
    /// ([`StepMode::NormalFluidHalfTurn`]); `x` must be half-turn symmetric (a mirror-reduced
    /// state is).
    pub fn half_turn_space(&self, x: &[f64]) -> Result<VesicleProblem, MinimizeError> {
        self.in_space(x, StepMode::NormalFluidHalfTurn)
    }

    fn in_space(&self, x: &[f64], mode: StepMode) -> Result<VesicleProblem, MinimizeError> {
        let tension = self.fluid_tension.map(|k| self.problem.terms()[k].weight);
        self.in_space_with(x, mode, tension)
    }

    /// The same mesh, reference, Y, A\_solid and V targets at `x` in step mode `mode`, the fluid
    /// area held at this problem's target (`fluid_tension` None; a v̄-ensemble problem) or
    /// free under the tension term τ·A\_fluid (Some(τ)).
    pub(crate) fn in_space_with(
        &self,
        x: &[f64],
        mode: StepMode,
        fluid_tension: Option<f64>,
    ) -> Result<VesicleProblem, MinimizeError> {
        let mut surface = self.surface.clone();
        let positions: Vec<Vector3<f64>> = x
            .chunks(3)
            .map(|p| Vector3::new(p[0], p[1], p[2]))
            .collect();
        surface
            .set_positions(&positions)
            .map_err(MinimizeError::Mesh)?;
        let p = &self.parameters;
        let symmetry = self.symmetry.clone();
        let mut out = Self::build(
            &surface,
            &self.reference,
            p,
            0.5,
            mode,
            fluid_tension,
            symmetry,
        )?;
        let held = self.problem.constraints();
        if self.strain.is_some() {
            out.problem
                .set_target(out.area_indices[0], held[self.area_indices[0]].target)?;
        }
        // A fluid area not held in one of the two stays at its value at `x`.
        if self.fluid_tension.is_none() && fluid_tension.is_none() {
            let target = held[self.fluid_area_index()].target;
            out.problem.set_target(out.fluid_area_index(), target)?;
        }
        out.problem
            .set_target(out.volume_index, held[self.volume_index].target)?;
        out.total_area = self.total_area;
        if let Some((idx, _)) = self.strain {
            out.set_young_modulus(self.problem.terms()[idx].weight)?;
        }
        Ok(out)
    }

    /// Sets Y (stiffness continuation); no effect on a fluid vesicle.
    pub fn set_young_modulus(&mut self, young: f64) -> Result<(), MinimizeError> {
        if let Some((idx, _)) = self.strain {
            self.problem.set_weight(idx, young)?;
        }
        Ok(())
    }

    /// Sets the target reduced volume (continuation in v̄).
    pub fn set_reduced_volume(&mut self, reduced_volume: f64) -> Result<(), MinimizeError> {
        if !(reduced_volume > 0.0 && reduced_volume <= 1.0) {
            return Err(MinimizeError::InvalidInput {
                field: "reduced_volume",
                value: reduced_volume.to_string(),
                expected: "in (0, 1]",
            });
        }
        let v = reduced_volume * self.total_area.powf(1.5) / (36.0 * PI).sqrt();
        self.problem.set_target(self.volume_index, v)
    }

    /// Sets the fluid-area target (and with it the total area that v̄ refers to),
    /// keeping the target reduced volume: used when a run starts from another
    /// embedding of the mesh than the one whose areas define the problem.
    pub fn set_fluid_area(
        &mut self,
        fluid_area: f64,
        reduced_volume: f64,
    ) -> Result<(), MinimizeError> {
        if !(fluid_area > 0.0 && fluid_area.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "fluid_area",
                value: fluid_area.to_string(),
                expected: "finite and > 0",
            });
        }
        self.set_fluid_area_at_fixed_volume(fluid_area)?;
        self.set_reduced_volume(reduced_volume)
    }

    /// Index of the fluid-area constraint among the problem's constraints (its multiplier
    /// is the fluid tension τ = −∂E/∂A\_fluid at fixed V and A\_solid).
    pub fn fluid_area_index(&self) -> usize {
        *self
            .area_indices
            .last()
            .expect("every vesicle has a fluid area")
    }

    /// The current fluid-area target.
    pub fn fluid_area_target(&self) -> f64 {
        self.problem.constraints()[self.fluid_area_index()].target
    }

    /// Sets the fluid-area target and leaves the volume target where it is (so v̄ changes
    /// with the total area): the perturbation whose energy change defines the fluid
    /// tension τ = −∂E/∂A\_fluid at fixed V and A\_solid.
    pub fn set_fluid_area_at_fixed_volume(&mut self, fluid_area: f64) -> Result<(), MinimizeError> {
        if !(fluid_area > 0.0 && fluid_area.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "fluid_area",
                value: fluid_area.to_string(),
                expected: "finite and > 0",
            });
        }
        let idx = self.fluid_area_index();
        let old = self.problem.constraints()[idx].target;
        self.problem.set_target(idx, fluid_area)?;
        self.total_area += fluid_area - old;
        Ok(())
    }

    /// The bending modulus B (the energy unit of the reports, 8πB).
    pub fn bending_modulus(&self) -> f64 {
        self.bending_modulus
    }

    /// The total area A\_solid + A\_fluid that v̄ refers to (the targets, in the v̄ ensemble).
    pub fn total_area_target(&self) -> f64 {
        self.total_area
    }

    /// The mesh the problem was built on (topology and vertex classes).
    pub(crate) fn surface(&self) -> &Surface {
        &self.surface
    }

    /// Index of the volume constraint (its multiplier ν\_V is minus the pressure difference).
    pub(crate) fn volume_index(&self) -> usize {
        self.volume_index
    }

    /// Index of the tension term τ·A\_fluid of a tension-ensemble problem.
    pub(crate) fn fluid_tension_term(&self) -> Option<usize> {
        self.fluid_tension
    }

    /// Number of area constraints (1 for a fluid vesicle, 2 with a solid).
    pub fn area_constraints(&self) -> usize {
        self.area_indices.len()
    }

    /// The flat coordinates of the mesh's current positions.
    pub fn initial_coordinates(&self) -> Vec<f64> {
        flatten(self.surface.positions())
    }

    /// Tangential vertex averaging of the fluid vertices (Surface Evolver's `V`): each
    /// fluid vertex moves by `fraction` of the way to its ring centroid, projected onto
    /// its tangent plane. Changes the energy only at the level of the discretisation
    /// error; re-minimise (and restore the constraints) afterwards.
    pub fn tangential_average(&self, x: &mut [f64], fraction: f64) {
        let topo = self.surface.topology();
        let classes = self.surface.vertex_classes();
        let old = x.to_vec();
        let frames = NormalFrames {
            triangles: self.surface.triangles().to_vec(),
            fluid: vec![true; classes.len()],
        };
        let mut b = vec![[0.0; 9]; classes.len()];
        frames.frames(&old, &mut b);
        for (v, c) in classes.iter().enumerate() {
            if *c != VertexClass::Fluid {
                continue;
            }
            let ring = topo.ring(v);
            if ring.is_empty() {
                continue;
            }
            let mut centroid = Vector3::zeros();
            for &u in ring {
                let u = u as usize;
                centroid += Vector3::new(old[3 * u], old[3 * u + 1], old[3 * u + 2]);
            }
            centroid /= ring.len() as f64;
            let here = Vector3::new(old[3 * v], old[3 * v + 1], old[3 * v + 2]);
            let n = Vector3::new(b[v][0], b[v][1], b[v][2]);
            let mut d = centroid - here;
            d -= n * n.dot(&d);
            for a in 0..3 {
                x[3 * v + a] += fraction * d[a];
            }
        }
    }

    /// Energies and geometry of the state `x`.
    pub fn report(&self, x: &[f64]) -> Result<VesicleReport, MinimizeError> {
        let eight_pi_b = 8.0 * PI * self.bending_modulus;
        let n = self.surface.n_vertices();
        let mut per_vertex = vec![0.0; n];
        self.bending
            .vertex_energies(x, &mut per_vertex)
            .map_err(elastic_err("bending"))?;
        let classes = self.surface.vertex_classes();
        let (mut fluid, mut solid) = (0.0, 0.0);
        for (e, c) in per_vertex.iter().zip(classes) {
            match c {
                VertexClass::Fluid => fluid += e,
                VertexClass::SolidInterior => solid += e,
                VertexClass::Boundary => {
                    fluid += 0.5 * e;
                    solid += 0.5 * e;
                }
            }
        }
        let strain = match &self.strain {
            Some((idx, s)) => {
                self.problem.terms()[*idx].weight * s.value(x).map_err(elastic_err("strain"))?
            }
            None => 0.0,
        };
        let positions: Vec<Vector3<f64>> = x
            .chunks(3)
            .map(|p| Vector3::new(p[0], p[1], p[2]))
            .collect();
        let topo = self.surface.topology();
        let area = mesh::geometry::total_area(&positions, topo);
        let solid_area = mesh::geometry::region_area(&positions, topo, Region::Solid);
        let mut deficits = vec![0.0; n];
        mesh::geometry::angle_deficits(&positions, topo, &mut deficits);
        let solid_gaussian_curvature = deficits
            .iter()
            .zip(classes)
            .filter(|(_, c)| **c == VertexClass::SolidInterior)
            .map(|(d, _)| d)
            .sum();
        // The elastic energy E: in the tension ensemble, all terms but τ·A_fluid.
        let energy = match self.fluid_tension {
            None => self.problem.energy(x)?,
            Some(k) => (self.problem.terms().iter().enumerate())
                .filter(|(i, _)| *i != k)
                .map(|(_, t)| Ok(t.weight * t.value(x)?))
                .sum::<Result<f64, FunctionError>>()?,
        };
        Ok(VesicleReport {
            energy_over_8pi_b: energy / eight_pi_b,
            bending_fluid_over_8pi_b: fluid / eight_pi_b,
            bending_solid_over_8pi_b: solid / eight_pi_b,
            strain_over_8pi_b: strain / eight_pi_b,
            reduced_volume: mesh::geometry::reduced_volume(&positions, topo),
            solid_area_fraction: solid_area / area,
            solid_gaussian_curvature,
        })
    }
}
