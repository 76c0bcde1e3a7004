//! Jiggle test (Surface Evolver's `j`): random perturbations of a stated size,
//! re-minimisation, and whether the same energy is reached.

use crate::error::MinimizeError;
use crate::solver::problem::Problem;
use crate::solver::{Minimizer, Outcome};

/// Result of one jiggle: the energies before and after and the re-minimised outcome.
#[derive(Debug, Clone)]
pub struct JiggleReport {
    /// Energy of the state that was jiggled.
    pub energy_before: f64,
    /// Energy after re-minimising the perturbed state.
    pub energy_after: f64,
    /// Whether |after − before| ≤ tolerance · max(1, |before|).
    pub same_minimum: bool,
    /// The re-minimisation.
    pub outcome: Outcome,
}

/// A small deterministic generator (SplitMix64), so jiggles are reproducible.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

impl Minimizer {
    /// Perturbs every free coordinate of `x` by a uniform random amount in
    /// [−amplitude, amplitude], re-minimises, and compares the energies with
    /// relative `tolerance`.
    pub fn jiggle(
        &mut self,
        problem: &Problem,
        x: &[f64],
        amplitude: f64,
        seed: u64,
        tolerance: f64,
    ) -> Result<JiggleReport, MinimizeError> {
        if !(amplitude > 0.0 && amplitude.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "jiggle amplitude",
                value: amplitude.to_string(),
                expected: "finite and > 0",
            });
        }
        self.check_shape(problem, x)?;
        let energy_before = problem.energy(x)?;
        let mut rng = SplitMix64::new(seed);
        let mut xt = x.to_vec();
        for (i, fixed) in problem.fixed().iter().enumerate() {
            if !fixed {
                xt[i] += amplitude * rng.symmetric();
            }
        }
        let outcome = self.minimize(problem, &xt)?;
        let energy_after = outcome.state.energy;
        let same_minimum =
            (energy_after - energy_before).abs() <= tolerance * energy_before.abs().max(1.0);
        Ok(JiggleReport {
            energy_before,
            energy_after,
            same_minimum,
            outcome,
        })
    }
}
