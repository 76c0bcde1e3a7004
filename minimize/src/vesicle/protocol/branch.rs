//! What a converged relaxation can do next: its reduced tension, its fluid tension along its
//! branch of minima ([`BranchTension`]), and stiffening to a thinner solid.

use std::time::Instant;

use crate::error::MinimizeError;
use crate::solver::{Minimizer, Settings};

use super::stages::{full_space_check, young_of, Continuation};
use super::{Progress, Protocol, Relaxation};

/// The fluid tension of a converged state as the Legendre transform of its own branch
/// of minima: τ = −∂E/∂A\_fluid at fixed V and A\_solid by central differences of
/// re-converged energies at A\_fluid (1 ± h) and (1 ± 2h), each warm-started from the
/// state (so on its branch), Richardson-extrapolated. By the envelope theorem it equals
/// the fluid-area multiplier ν of L = E + Σ ν (c − c₀) on the same mesh, so the two
/// agree to the truncation of the difference and the convergence of the minima; a
/// sweep's energy curve E(v̄) gives the same tension only where its neighbouring points
/// lie on one branch (the paper: "tension is the reduced-volume derivative of the
/// energies of Figure 3").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchTension {
    /// τ R²/B (B = R = 1): −(4 D(h) − D(2h))/3 with D(s) the central difference of E
    /// over A\_fluid (1 ± s).
    pub tension: f64,
    /// |D(h) − D(2h)|/3 (the leading truncation of D(h), a bound for the extrapolated
    /// value) plus the rounding of the energies over the step.
    pub error_estimate: f64,
    /// The fluid-area multiplier of the state re-converged at the unperturbed area in
    /// the same parametrisation as the differences (normal-only fluid steps in the
    /// frames of the converged state): the envelope theorem holds exactly for it.
    pub multiplier: f64,
    /// The fluid-area multiplier of the relaxation's own converged state. It differs
    /// from `multiplier` by the tangential part of the stationarity that normal-only
    /// fluid steps leave (measured: 1.5·10⁻⁵ relative at α = 1.4, φs = 0.04, v̄ = 0.99,
    /// 600 target facets), far below the discretisation error.
    pub state_multiplier: f64,
    /// The relative step h of the fluid area.
    pub relative_step: f64,
    /// Newton iterations of the five re-convergences.
    pub iterations: usize,
    /// Their wall time.
    pub seconds: f64,
}

impl Relaxation {
    /// The reduced tension τR²/B of the converged state from its fluid-area multiplier ν
    /// (L = E + Σ ν (c − c₀), so τ = −∂E/∂A\_fluid = ν at fixed V and A\_solid by the envelope
    /// theorem), with R² = A/4π the radius of the total area held and B the bending modulus:
    /// τR²/B = ν A/(4πB), equal to 3v̄ ∂e/∂v̄ + 2φs ∂e/∂φs with e = E/(8πB)
    /// (`morphology::legendre`). ν is fitted to the fluid's normal forces at the state
    /// (`tension_ensemble::fluid_area_multiplier`; within about 10⁻⁶ of the solver's
    /// [`crate::State::multipliers`], and free of the stiff solid's residual forces), so that the
    /// tension ensemble ([`crate::TensionProtocol`]) at this reduced tension and the same volume
    /// has this state as its stationary point, exactly once the state is settled in its own
    /// step frames ([`Relaxation::settle`]).
    pub fn reduced_tension(&self) -> Result<f64, MinimizeError> {
        let nu = crate::vesicle::tension_ensemble::fluid_area_multiplier(
            &self.problem,
            &self.outcome.state.x,
        )?;
        let area = self.problem.total_area_target();
        Ok(nu * area / (4.0 * std::f64::consts::PI * self.problem.bending_modulus()))
    }

    /// The fluid tension of the converged state along its branch ([`BranchTension`]):
    /// five re-convergences with `settings` (its saddle check is skipped: the states are
    /// continuations of a checked minimum) at relative fluid-area steps 0, ±h, ±2h with the
    /// volume held. The problem's targets are restored afterwards; the converged state
    /// is not changed.
    ///
    /// ```no_run
    /// use minimize::{relax_composite, Protocol};
    /// let protocol = Protocol::new(mesh::CompositeSpec::new(1.4, 0.04, 600), 1e-3, 0.4, 0.99);
    /// let mut r = relax_composite(&protocol, &mut |_| {}).unwrap();
    /// let t = r.fluid_tension_along_branch(&protocol.settings, 5e-5).unwrap();
    /// assert!((t.tension - t.multiplier).abs() < 1e-3 * t.multiplier.abs());
    /// ```
    pub fn fluid_tension_along_branch(
        &mut self,
        settings: &Settings,
        relative_step: f64,
    ) -> Result<BranchTension, MinimizeError> {
        if !(relative_step > 0.0 && relative_step <= 1e-2) {
            return Err(MinimizeError::InvalidInput {
                field: "relative_step",
                value: relative_step.to_string(),
                expected: "in (0, 0.01] (a small relative change of the fluid area)",
            });
        }
        let start = Instant::now();
        let a0 = self.problem.fluid_area_target();
        let k_fluid = self.problem.fluid_area_index();
        let multiplier = self.outcome.state.multipliers.get(k_fluid).copied().ok_or(
            MinimizeError::InvalidInput {
                field: "outcome.state.multipliers",
                value: format!("{} multipliers", self.outcome.state.multipliers.len()),
                expected: "one per constraint of the problem",
            },
        )?;
        let mut settings = settings.clone();
        settings.saddle_check = false;
        let mut solver = Minimizer::new(&self.problem.problem, settings)?;
        let mut energies = [0.0; 5];
        let mut multiplier_resolved = f64::NAN;
        let mut iterations = 0;
        let mut result = Ok(());
        for (k, f) in [-2.0, -1.0, 0.0, 1.0, 2.0].into_iter().enumerate() {
            result = self
                .problem
                .set_fluid_area_at_fixed_volume(a0 * (1.0 + f * relative_step))
                .and_then(|()| solver.minimize(&self.problem.problem, &self.outcome.state.x))
                .map(|out| {
                    iterations += out.iterations;
                    energies[k] = out.state.energy;
                    if f == 0.0 {
                        multiplier_resolved = out
                            .state
                            .multipliers
                            .get(k_fluid)
                            .copied()
                            .unwrap_or(f64::NAN);
                    }
                });
            if result.is_err() {
                break;
            }
        }
        self.problem.set_fluid_area_at_fixed_volume(a0)?;
        result?;
        if !multiplier_resolved.is_finite() {
            return Err(MinimizeError::InvalidInput {
                field: "re-converged multipliers",
                value: multiplier_resolved.to_string(),
                expected: "a finite fluid-area multiplier",
            });
        }
        let d1 = (energies[3] - energies[1]) / (2.0 * relative_step * a0);
        let d2 = (energies[4] - energies[0]) / (4.0 * relative_step * a0);
        // The minima are converged to a 10⁻⁹ step, far below the energies' rounding.
        let rounding =
            64.0 * f64::EPSILON * self.outcome.state.energy.abs().max(1.0) / (relative_step * a0);
        Ok(BranchTension {
            tension: -(4.0 * d1 - d2) / 3.0,
            error_estimate: (d1 - d2).abs() / 3.0 + rounding,
            multiplier: multiplier_resolved,
            state_multiplier: multiplier,
            relative_step,
            iterations,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// Continues a converged relaxation to a thinner solid (smaller t/R, larger
    /// Y = B/t²) at the same v̄ with the stiffness ramp of `protocol` and its final
    /// settings; on success `self` holds the new converged state (on failure the
    /// problem's Y is left at the last stage tried, and `outcome` at the old state).
    pub fn stiffen(
        &mut self,
        protocol: &Protocol,
        thickness_over_radius: f64,
        observer: &mut dyn FnMut(Progress),
    ) -> Result<(), MinimizeError> {
        protocol.validate()?;
        let start = Instant::now();
        let young = young_of(thickness_over_radius)?;
        if !(young >= self.young_modulus) {
            return Err(MinimizeError::InvalidInput {
                field: "thickness_over_radius",
                value: thickness_over_radius.to_string(),
                expected: "at most the current t/R (stiffness continuation goes up)",
            });
        }
        let solver = match self.solver.take() {
            Some(solver) => solver,
            None => Minimizer::new(&self.problem.problem, protocol.stage_settings.clone())?,
        };
        let solver = self.solver.insert(solver);
        let mut c = Continuation {
            protocol,
            problem: &mut self.problem,
            solver,
            x: self.outcome.state.x.clone(),
            stages: Vec::new(),
            iterations: 0,
            converged_once: true,
            failed_stage_budget: None,
        };
        c.solver.set_settings(protocol.stage_settings.clone())?;
        let result = c
            .ramp_young(self.young_modulus, young, observer)
            .and_then(|()| c.finish(observer));
        let (mut stages, iterations) = (c.stages, c.iterations);
        self.stages.append(&mut stages);
        self.iterations += iterations;
        self.seconds += start.elapsed().as_secs_f64();
        let outcome = result?;
        self.report = self.problem.report(&outcome.state.x)?;
        self.solver = None;
        self.full_space_lowest_eigenvalue =
            full_space_check(&self.problem, &protocol.settings, &outcome)?;
        self.outcome = outcome;
        self.young_modulus = young;
        Ok(())
    }
}
