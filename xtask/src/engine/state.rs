//! The continuation state of a sweep point: its relaxed coarse mesh (the error-estimate level), which the next
//! point of its chain starts from and this point's fine mesh continues, written beside the results file
//! (`morphology::sweep::Checkpoint`) so that a resumed sweep continues from the very same state.

use minimize::CarriedState;
use morphology::sweep::{Checkpoint, SweepPoint};

use super::{point::point_spec, result::Start};

/// The relaxed coarse mesh of one sweep point and the numbers of it that the point's row reports.
#[derive(Debug, Clone, PartialEq)]
pub struct CoarseState {
    /// Target facets of the coarse mesh (with the point, its spec: [`point_spec`]).
    pub coarse_facets: usize,
    /// The relaxed state.
    pub carried: CarriedState,
    /// E/(8πB) on the coarse mesh.
    pub energy_over_8pi_b: f64,
    /// Multiplier of the fluid-area constraint.
    pub fluid_area_multiplier: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Wall time, s.
    pub seconds: f64,
    /// Facets of the coarse mesh.
    pub mesh_facets: usize,
    /// Where the coarse run started.
    pub start: Start,
}

impl Checkpoint for CoarseState {
    /// `[coarse_facets, energy, multiplier, iterations, seconds, facets, start, carried state…]`.
    fn to_values(&self) -> Vec<f64> {
        let mut v = vec![
            self.coarse_facets as f64,
            self.energy_over_8pi_b,
            self.fluid_area_multiplier,
            self.iterations as f64,
            self.seconds,
            self.mesh_facets as f64,
            self.start.code(),
        ];
        v.extend(self.carried.to_values());
        v
    }

    fn from_values(point: &SweepPoint, values: &[f64]) -> Option<Self> {
        let [coarse_facets, energy, multiplier, iterations, seconds, facets, start, carried @ ..] =
            values
        else {
            return None;
        };
        let count = |x: f64| (x >= 0.0 && x.fract() == 0.0 && x < 1e15).then_some(x as usize);
        let coarse_facets = count(*coarse_facets)?;
        let spec = point_spec(point, coarse_facets).ok()?;
        Some(Self {
            coarse_facets,
            carried: CarriedState::from_values(spec, carried).ok()?,
            energy_over_8pi_b: *energy,
            fluid_area_multiplier: *multiplier,
            iterations: count(*iterations)?,
            seconds: *seconds,
            mesh_facets: count(*facets)?,
            start: Start::from_code(*start)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A state read back is the state written, to the bit; other numbers are no state.
    #[test]
    fn round_trip_is_exact() {
        let p = SweepPoint {
            alpha: 1.4,
            solid_area_fraction: 0.08,
            reduced_volume: 0.99,
            facets: 800,
        };
        let s = CoarseState {
            coarse_facets: 200,
            carried: CarriedState {
                spec: point_spec(&p, 200).unwrap(),
                state: vec![0.1, 0.2, 1.0 / 3.0],
                mirrored_state: None,
                polished_half_turn: false,
                young_modulus: 1e6,
            },
            energy_over_8pi_b: 1.0437,
            fluid_area_multiplier: -3.5e-2,
            iterations: 31,
            seconds: 0.25,
            mesh_facets: 3264,
            start: Start::Carried,
        };
        let back = CoarseState::from_values(&p, &s.to_values()).unwrap();
        assert_eq!(back, s);
        let mut bad = s.to_values();
        bad[6] = 7.0;
        assert!(CoarseState::from_values(&p, &bad).is_none());
        assert!(CoarseState::from_values(&p, &bad[..5]).is_none());
    }
}
