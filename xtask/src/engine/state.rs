//! The continuation state of a sweep point: its relaxed coarse mesh (the error-estimate level), which the next
//! point of its chain starts from and this point's fine mesh continues, written beside the results file
//! (`morphology::sweep::Checkpoint`) so that a resumed sweep continues from the very same state.

use minimize::CarriedState;
use morphology::sweep::{Checkpoint, SweepPoint};

use super::{point::point_spec, result::Start};

/// The relaxed coarse mesh of one sweep point and the numbers of it that the point's row reports.
#[derive(Debug, Clone, PartialEq)]
pub struct CoarseState {
    /// The relaxed state (its spec's target facets and the point give the spec back: [`point_spec`]).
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
    /// The point's reduced volume.
    pub reduced_volume: f64,
    /// The relaxed coarse state of the previous point of the chain and its reduced volume, where this one was
    /// continued from it ([`Start::Carried`]): with this state, the secant predictor of the next point
    /// (`minimize::CarriedState::extrapolated`).
    pub previous: Option<(f64, CarriedState)>,
}

impl CoarseState {
    /// The start of the next point of the chain, at reduced volume `v`: the secant predictor from the previous
    /// point's state and this one's where both are of one branch and the step is small, else this state.
    ///
    /// Small: at most the previous step (factor ≤ 1) and at most half the distance to full inflation,
    /// v − v̄₁ ≤ (1 − v̄₁)/2. Toward v̄ = 1 the shape changes ever faster with v̄ and a straight line through two
    /// states is no prediction (measured on the quick grid, steps 0.997 → 0.999: the predicted starts took 1.2-3.4
    /// times the iterations of the plain warm start; at v̄ ≤ 0.99, steps of 0.002-0.003: a quarter to a half).
    pub fn start_for(&self, v: f64) -> CarriedState {
        let v1 = self.reduced_volume;
        self.previous
            .as_ref()
            .filter(|_| v - v1 <= 0.5 * (1.0 - v1))
            .and_then(|(v0, earlier)| {
                let factor = (v - v1) / (v1 - v0);
                (factor <= 1.0).then(|| self.carried.extrapolated(earlier, factor))?
            })
            .unwrap_or_else(|| self.carried.clone())
    }
}

impl Checkpoint for CoarseState {
    /// `[coarse_facets, energy, multiplier, iterations, seconds, facets, start, v̄, has previous, previous v̄,
    /// carried state…, previous carried state…]`.
    fn to_values(&self) -> Vec<f64> {
        let mut v = vec![
            self.carried.spec.target_facets as f64,
            self.energy_over_8pi_b,
            self.fluid_area_multiplier,
            self.iterations as f64,
            self.seconds,
            self.mesh_facets as f64,
            self.start.code(),
            self.reduced_volume,
            f64::from(u8::from(self.previous.is_some())),
            self.previous.as_ref().map_or(0.0, |p| p.0),
        ];
        v.extend(self.carried.to_values());
        if let Some((_, earlier)) = &self.previous {
            v.extend(earlier.to_values());
        }
        v
    }

    fn from_values(point: &SweepPoint, values: &[f64]) -> Option<Self> {
        let [coarse_facets, energy, multiplier, iterations, seconds, facets, start, v, has_previous, v0, rest @ ..] =
            values
        else {
            return None;
        };
        let count = |x: f64| (x >= 0.0 && x.fract() == 0.0 && x < 1e15).then_some(x as usize);
        let coarse_facets = count(*coarse_facets)?;
        let spec = point_spec(point, coarse_facets).ok()?;
        let n = CarriedState::values_len(rest)?;
        let (own, tail) = (rest.get(..n)?, rest.get(n..)?);
        let previous = match *has_previous {
            0.0 if tail.is_empty() => None,
            1.0 => Some((*v0, CarriedState::from_values(spec.clone(), tail).ok()?)),
            _ => return None,
        };
        Some(Self {
            carried: CarriedState::from_values(spec, own).ok()?,
            energy_over_8pi_b: *energy,
            fluid_area_multiplier: *multiplier,
            iterations: count(*iterations)?,
            seconds: *seconds,
            mesh_facets: count(*facets)?,
            start: Start::from_code(*start)?,
            reduced_volume: *v,
            previous,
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
            reduced_volume: 0.99,
            previous: None,
        };
        let back = CoarseState::from_values(&p, &s.to_values()).unwrap();
        assert_eq!(back, s);
        let with_previous = CoarseState {
            previous: Some((
                0.985,
                CarriedState {
                    state: vec![0.0, 0.25, 0.5],
                    ..s.carried.clone()
                },
            )),
            ..s.clone()
        };
        let back = CoarseState::from_values(&p, &with_previous.to_values()).unwrap();
        assert_eq!(back, with_previous);
        // The predictor of the next point, v̄ = 0.993: x + (0.993 − 0.99)/(0.99 − 0.985) (x − x₀).
        let next = with_previous.start_for(0.993);
        assert!(
            (next.state[1] - (0.2 + 0.6 * (0.2 - 0.25))).abs() < 1e-12,
            "{:?}",
            next.state
        );
        // A step past half the distance to v̄ = 1, or longer than the previous one: no prediction.
        assert_eq!(with_previous.start_for(0.996), with_previous.carried);
        assert_eq!(s.start_for(0.995), s.carried);
        let mut bad = s.to_values();
        bad[6] = 7.0;
        assert!(CoarseState::from_values(&p, &bad).is_none());
        assert!(CoarseState::from_values(&p, &bad[..5]).is_none());
    }
}
