//! The tension-controlled ensemble: minimise the grand energy G = E + τA at fixed
//! enclosed volume V, the solid's area held at its flat reference (its strain needs it), the
//! fluid area free.
//!
//! # Units and signs (one convention for both ensembles)
//! - Energies in units of the bending modulus B; lengths in units of R with 4πR² = A₀, the
//!   total area of the generated mesh (the area the v̄ ensemble holds, so both ensembles share
//!   R). The reduced tension is τ̃ = τR²/B; on the mesh the term's weight is
//!   τ = τ̃ B/R² = 4π τ̃ B/A₀ ([`tension_weight`]).
//! - The v̄ ensemble holds A and V with L = E + Σ ν (c − c₀); by the envelope theorem
//!   ∂E*/∂A\_fluid = −ν, so its tension is τ = −∂E*/∂A\_fluid = ν\_fluid and
//!   τR²/B = ν A/(4πB) = 3v̄ ∂e/∂v̄ + 2φs ∂e/∂φs with e = E/(8πB)
//!   ([`crate::Relaxation::reduced_tension`], `morphology::legendre`). Positive τ pulls the
//!   membrane taut: raising it lowers A and raises v̄.
//! - The tension ensemble minimises G = E\_bend + E\_strain + τ A at fixed V and A\_solid.
//!   G is the Legendre transform of E*(A): G(τ) = min\_A [E*(A) + τA], and a stationary point
//!   of one is a stationary point of the other at τ = ν (the two are exact partners on one
//!   mesh: the same state, energy and v̄). Reported as g = G/(8πB) = e + τ̃ a/2 with
//!   a = A/A₀ (τA/(8πB) = τ̃ A/(8πR²)).
//! - The pressure difference Δp = p\_in − p\_out is the conjugate of V: Δp = ∂G*/∂V = −ν\_V
//!   (ν\_V the volume constraint's multiplier), reported as Δp R³/B. For a fluid sphere of
//!   radius R\_V the bending energy 8πB is scale invariant and Δp = 2τ/R\_V (Laplace).
//! - The held volume is V = v̄₀ A₀^{3/2}/√(36π): v̄₀ is the reduced volume the vesicle would
//!   have at the reference area A₀; the reached v̄ = √(36π) V/A^{3/2} = v̄₀ a^{−3/2}.
//!
//! A stationary point of G is a minimum at fixed τ only if it is one at fixed A and
//! E*(A) is convex there (∂τ/∂v̄ > 0 along the branch): a state of the v̄ ensemble where τ
//! falls with v̄ is a saddle of G, which the saddle check reports.

use std::f64::consts::PI;

use crate::error::MinimizeError;
use crate::solver::problem::Problem;
use crate::solver::State;
use crate::vesicle::{StepMode, VesicleProblem, VesicleReport};

/// The weight τ = 4π τ̃ B/A₀ of the term τ·A on the mesh for the reduced tension
/// τ̃ = τR²/B, with 4πR² = A₀ (module docs).
///
/// ```
/// // On the unit sphere's area, τ = τ̃ B.
/// let w = minimize::tension_weight(100.0, 4.0 * std::f64::consts::PI, 2.0);
/// assert!((w - 200.0).abs() < 1e-12);
/// ```
pub fn tension_weight(reduced_tension: f64, reference_area: f64, bending_modulus: f64) -> f64 {
    4.0 * PI * reduced_tension * bending_modulus / reference_area
}

/// The volume V = v̄₀ A₀^{3/2}/√(36π) held at reference reduced volume v̄₀ and reference area
/// A₀ (the definition of v̄ at the area A₀).
///
/// ```
/// let v = minimize::held_volume(1.0, 4.0 * std::f64::consts::PI);
/// assert!((v - 4.0 * std::f64::consts::PI / 3.0).abs() < 1e-12);
/// ```
pub fn held_volume(reference_reduced_volume: f64, reference_area: f64) -> f64 {
    reference_reduced_volume * reference_area.powf(1.5) / (36.0 * PI).sqrt()
}

/// What a converged state of the tension ensemble reports (module docs for the units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionReport {
    /// The elastic energies (E without the τA term, over 8πB), the reached v̄ and
    /// φs = A\_solid/A of the state.
    pub vesicle: VesicleReport,
    /// τ̃ = τR²/B, the imposed reduced tension.
    pub reduced_tension: f64,
    /// G/(8πB) = E/(8πB) + τ̃ A/(2A₀).
    pub grand_energy_over_8pi_b: f64,
    /// A/A₀, the total area over the reference area.
    pub area_over_reference: f64,
    /// Δp R³/B = −ν\_V R³/B, the pressure difference from the volume multiplier.
    pub reduced_pressure: f64,
}

/// The energy problem of the tension ensemble on a fixed mesh: a [`VesicleProblem`] whose
/// fluid area is free under the term τ·A\_fluid (module docs). τA\_solid is a constant (the
/// solid area is held) and enters G only in the report.
#[derive(Debug)]
pub struct TensionProblem {
    vesicle: VesicleProblem,
    reduced_tension: f64,
    reference_area: f64,
    /// Index of the term τ·A\_fluid.
    term: usize,
}

impl TensionProblem {
    /// The tension ensemble on the mesh of the v̄-ensemble `problem` (its mesh, solid
    /// reference, Y, A\_solid and V targets and step mode) at the state `x`, with the
    /// reference area A₀ = the total area `problem` holds.
    ///
    /// ```
    /// let s = mesh::icosphere(2).unwrap();
    /// let p = elastic::Parameters::default();
    /// let v = minimize::VesicleProblem::new(&s, s.positions(), &p, 0.9).unwrap();
    /// let x = v.initial_coordinates();
    /// let t = minimize::TensionProblem::from_volume_problem(&v, &x, 10.0).unwrap();
    /// assert_eq!(t.reduced_tension(), 10.0);
    /// assert!(minimize::TensionProblem::from_volume_problem(&v, &x, f64::NAN).is_err());
    /// ```
    pub fn from_volume_problem(
        problem: &VesicleProblem,
        x: &[f64],
        reduced_tension: f64,
    ) -> Result<Self, MinimizeError> {
        check_tension(reduced_tension)?;
        let reference_area = problem.total_area_target();
        let weight = tension_weight(reduced_tension, reference_area, problem.bending_modulus());
        let vesicle = problem.in_space_with(x, problem.step_mode(), Some(weight))?;
        Self::wrap(vesicle, reduced_tension, reference_area)
    }

    fn wrap(
        vesicle: VesicleProblem,
        reduced_tension: f64,
        reference_area: f64,
    ) -> Result<Self, MinimizeError> {
        let term = vesicle
            .fluid_tension_term()
            .ok_or_else(|| MinimizeError::BadFunction {
                name: "fluid tension".into(),
                reason: "the problem holds the fluid area instead".into(),
            })?;
        Ok(Self {
            vesicle,
            reduced_tension,
            reference_area,
            term,
        })
    }

    /// The same problem at `x` in another step mode (the full-space check and polish).
    pub fn in_space(&self, x: &[f64], mode: StepMode) -> Result<Self, MinimizeError> {
        let vesicle = self.vesicle.in_space_with(x, mode, Some(self.weight()))?;
        Self::wrap(vesicle, self.reduced_tension, self.reference_area)
    }

    fn weight(&self) -> f64 {
        let b = self.vesicle.bending_modulus();
        tension_weight(self.reduced_tension, self.reference_area, b)
    }

    /// The problem handed to the minimiser (its energy is G − τA\_solid).
    pub fn problem(&self) -> &Problem {
        &self.vesicle.problem
    }

    /// The step mode of the problem.
    pub fn step_mode(&self) -> StepMode {
        self.vesicle.step_mode()
    }

    /// τ̃ = τR²/B.
    pub fn reduced_tension(&self) -> f64 {
        self.reduced_tension
    }

    /// A₀ = 4πR², the unit of area.
    pub fn reference_area(&self) -> f64 {
        self.reference_area
    }

    /// The enclosed volume held.
    pub fn volume_target(&self) -> f64 {
        self.vesicle.problem.constraints()[self.vesicle.volume_index()].target
    }

    /// Sets τ̃ (continuation in tension).
    pub fn set_reduced_tension(&mut self, reduced_tension: f64) -> Result<(), MinimizeError> {
        check_tension(reduced_tension)?;
        self.reduced_tension = reduced_tension;
        let weight = self.weight();
        self.vesicle.problem.set_weight(self.term, weight)
    }

    /// Holds the volume V = v̄₀ A₀^{3/2}/√(36π) ([`held_volume`]).
    pub fn set_reference_reduced_volume(&mut self, v: f64) -> Result<(), MinimizeError> {
        if !(v > 0.0 && v <= 1.0) {
            return Err(MinimizeError::InvalidInput {
                field: "reference_reduced_volume",
                value: v.to_string(),
                expected: "in (0, 1]",
            });
        }
        let k = self.vesicle.volume_index();
        let volume = held_volume(v, self.reference_area);
        self.vesicle.problem.set_target(k, volume)
    }

    /// Sets Y (no effect on a fluid vesicle).
    pub fn set_young_modulus(&mut self, young: f64) -> Result<(), MinimizeError> {
        self.vesicle.set_young_modulus(young)
    }

    /// The report of the state `s` (its coordinates and multipliers).
    pub fn report(&self, s: &State) -> Result<TensionReport, MinimizeError> {
        let vesicle = self.vesicle.report(&s.x)?;
        let fluid_area = self.problem().terms()[self.term].value(&s.x)?;
        let area = fluid_area / (1.0 - vesicle.solid_area_fraction);
        let a = area / self.reference_area;
        let nu_v = s
            .multipliers
            .get(self.vesicle.volume_index())
            .copied()
            .ok_or_else(|| MinimizeError::InvalidInput {
                field: "state.multipliers",
                value: format!("{} multipliers", s.multipliers.len()),
                expected: "one per constraint of the problem",
            })?;
        let r = (self.reference_area / (4.0 * PI)).sqrt();
        let b = self.vesicle.bending_modulus();
        let report = TensionReport {
            vesicle,
            reduced_tension: self.reduced_tension,
            grand_energy_over_8pi_b: vesicle.energy_over_8pi_b + 0.5 * self.reduced_tension * a,
            area_over_reference: a,
            reduced_pressure: -nu_v * r.powi(3) / b,
        };
        if !(report.grand_energy_over_8pi_b.is_finite() && report.reduced_pressure.is_finite()) {
            return Err(MinimizeError::NonFinite {
                what: "grand energy or pressure",
                iteration: s.iteration,
                last: Box::new(s.clone()),
            });
        }
        Ok(report)
    }

    /// The lowest eigenvalue of the constrained Hessian of G at `s` in the full space
    /// ([`VesicleProblem::full_space_lowest_eigenvalue`]).
    pub fn full_space_lowest_eigenvalue(&self, s: &State) -> Result<Option<f64>, MinimizeError> {
        self.vesicle
            .full_space_lowest_eigenvalue(&s.x, &s.multipliers)
    }
}

/// The multipliers of the constraints that act on the fluid (fluid area, volume, gauge) at a
/// converged state `x` of the v̄ ensemble, by least squares over the normal components of the
/// stationarity ∇E + Σ ν\_k ∇c\_k = 0 at the fluid-interior vertices only, each weighted by
/// the inverse of its star area, with the normals at `x`; the fluid-area multiplier.
///
/// Why not the solver's multipliers: those fit every free coordinate, and at a state converged
/// to a 10⁻¹¹ step the stiff solid (Y = B/t²) still leaves residual forces Y·10⁻¹¹ that move the
/// fit by about 10⁻⁶ relative (measured: α = 1, φs = 0.02, v̄ = 0.99, t/R = 10⁻³: −5.4118328,
/// −5.4118415 and −5.4118354 from three re-runs of the same state). The fluid has no stiff
/// term, and its normal forces are what the normal-only fluid steps make vanish, so this fit
/// is the tension at which `x` is a stationary point of G (to the step tolerance). The tension
/// ensemble turns a multiplier error δτ into δv̄ = δτ/(∂τ/∂v̄), which is why it matters.
pub(crate) fn fluid_area_multiplier(
    vesicle: &VesicleProblem,
    x: &[f64],
) -> Result<f64, MinimizeError> {
    use nalgebra::{DMatrix, DVector, Vector3};
    let surface = vesicle.surface();
    let n = surface.n_vertices();
    let problem = &vesicle.problem;
    let k_fluid = vesicle.fluid_area_index();
    let p = |v: u32| {
        let v = v as usize;
        Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2])
    };
    let mut normals = vec![Vector3::zeros(); n];
    let mut star = vec![0.0; n];
    for &[a, b, c] in surface.triangles() {
        let w = (p(b) - p(a)).cross(&(p(c) - p(a)));
        for v in [a, b, c] {
            normals[v as usize] += w;
            star[v as usize] += w.norm() / 6.0;
        }
    }
    let fluid: Vec<usize> = (surface.vertex_classes().iter().enumerate())
        .filter(|(_, c)| **c == mesh::VertexClass::Fluid)
        .map(|(v, _)| v)
        .collect();
    // Normal components at the fluid vertices of a gradient, weighted by 1/√(star area).
    let project = |g: &[f64]| -> DVector<f64> {
        DVector::from_iterator(
            fluid.len(),
            fluid.iter().map(|&v| {
                let gv = Vector3::new(g[3 * v], g[3 * v + 1], g[3 * v + 2]);
                normals[v].normalize().dot(&gv) / star[v].sqrt()
            }),
        )
    };
    let mut g = vec![0.0; 3 * n];
    let mut rhs = DVector::zeros(fluid.len());
    for term in problem.terms() {
        term.gradient(x, &mut g)?;
        rhs -= term.weight * project(&g);
    }
    // The constraints seen by the fluid (the solid area is not), each column scaled to unit norm.
    let mut columns = Vec::new();
    let mut fluid_column = None;
    for (k, c) in problem.constraints().iter().enumerate() {
        c.gradient(x, &mut g)?;
        let col = project(&g);
        let norm = col.norm();
        if norm > 0.0 && norm.is_finite() {
            if k == k_fluid {
                fluid_column = Some((columns.len(), norm));
            }
            columns.push(col / norm);
        }
    }
    let Some((i, scale)) = fluid_column else {
        return Err(MinimizeError::InvalidInput {
            field: "fluid vertices",
            value: format!("{} fluid-interior vertices", fluid.len()),
            expected: "a vesicle whose fluid-area constraint acts on fluid-interior vertices",
        });
    };
    let a = DMatrix::from_columns(&columns);
    let solution =
        a.svd(true, true)
            .solve(&rhs, 1e-12)
            .map_err(|e| MinimizeError::InvalidInput {
                field: "fluid multipliers",
                value: e.to_string(),
                expected: "a solvable least-squares fit",
            })?;
    let nu = solution[i] / scale;
    if nu.is_finite() {
        Ok(nu)
    } else {
        Err(MinimizeError::NonFinite {
            what: "fluid-area multiplier",
            iteration: 0,
            last: Box::new(crate::solver::State {
                x: x.to_vec(),
                energy: f64::NAN,
                multipliers: Vec::new(),
                iteration: 0,
                step: f64::NAN,
                gradient: f64::NAN,
                constraint_residual: f64::NAN,
            }),
        })
    }
}

fn check_tension(reduced_tension: f64) -> Result<(), MinimizeError> {
    if reduced_tension.is_finite() {
        Ok(())
    } else {
        Err(MinimizeError::InvalidInput {
            field: "reduced_tension",
            value: reduced_tension.to_string(),
            expected: "a finite τR²/B",
        })
    }
}
