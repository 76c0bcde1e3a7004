//! The graded node layout of the meridian: fine at the solid's rim, where the boundary
//! layers of width `√(tR)` (solid and fluid) carry the energy, coarser towards the poles.
//!
//! On each side of the rim the spacing at distance `d` from it is
//! `h(d) = h_far (1 − (1 − q) e^{−d/ℓ})` (`q = h_rim/h_far`): node `i` of `n` sits where the
//! node count `G(d) = ∫₀^d dd'/h = (d + ℓ ln((1 − (1−q) e^{−d/ℓ})/q))/h_far` is `i/n` of the
//! side's total. The map from the node index fraction to the position does not depend on `n`,
//! so doubling `n` halves a smooth mesh size and the discretisation error is a power of `1/n`.

use super::error::{AxisymmetricError, Result};

/// The layout of one resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Reference (flat) radii of the solid nodes, `S₀ = 0 < … < S_M = ρ₀` (the rim).
    pub reference_radii: Vec<f64>,
    /// Length fractions of the fluid segments from the rim to the fluid's pole (sum 1).
    pub fluid_fractions: Vec<f64>,
}

/// Grading of the layout: layer width `ℓ` and the rim-to-far spacing ratio `q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grading {
    /// Width ℓ of the refined layer at the rim (units of R).
    pub layer_width: f64,
    /// Spacing at the rim over the spacing far from it, in (0, 1].
    pub rim_ratio: f64,
}

impl Grading {
    /// The node count `G(d)` up to the factor `1/h_far`.
    fn count(&self, d: f64) -> f64 {
        let (l, q) = (self.layer_width, self.rim_ratio);
        d + l * ((1.0 - (1.0 - q) * (-d / l).exp()) / q).ln()
    }

    /// The distance from the rim where the count is `fraction` of the count at `length`.
    fn position(&self, fraction: f64, length: f64) -> f64 {
        let target = fraction * self.count(length);
        let (mut lo, mut hi) = (0.0, length);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.count(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Positions (distances from the rim) of `n + 1` nodes over a side of `length`.
    fn side(&self, n: usize, length: f64) -> Vec<f64> {
        (0..=n)
            .map(|i| match i {
                0 => 0.0,
                i if i == n => length,
                i => self.position(i as f64 / n as f64, length),
            })
            .collect()
    }

    /// How to split `segments` between the solid (reference radius `rho0`) and the fluid
    /// (nominal meridian length `π − ρ₀`) so that the spacing is continuous at the rim.
    pub fn split(&self, segments: usize, rho0: f64) -> (usize, usize) {
        let (gs, gf) = (self.count(rho0), self.count(std::f64::consts::PI - rho0));
        if rho0 == 0.0 {
            return (0, segments.max(2));
        }
        let solid = ((segments as f64 * gs / (gs + gf)).round() as usize).max(2);
        (solid, segments.saturating_sub(solid).max(2))
    }
}

impl Grid {
    /// `solid` segments over the reference disk of radius `rho0`, `fluid` segments over the fluid.
    ///
    /// ```
    /// use tests::axisymmetric::grid::{Grading, Grid};
    /// let g = Grid::new(0.5, 40, 80, Grading { layer_width: 0.1, rim_ratio: 0.2 }).unwrap();
    /// assert_eq!(g.reference_radii.len(), 41);
    /// assert!((g.fluid_fractions.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    /// // finer at the rim than at the pole
    /// let s = &g.reference_radii;
    /// assert!(s[40] - s[39] < 0.3 * (s[1] - s[0]));
    /// ```
    pub fn new(rho0: f64, solid: usize, fluid: usize, grading: Grading) -> Result<Self> {
        if !(0.0..2.0).contains(&rho0) {
            return Err(AxisymmetricError::InvalidInput {
                field: "reference radius",
                value: rho0,
                expected: "in [0, 2)",
            });
        }
        if (rho0 > 0.0 && solid < 2) || (rho0 == 0.0 && solid != 0) || fluid < 2 {
            return Err(AxisymmetricError::InvalidInput {
                field: "segments",
                value: solid.min(fluid) as f64,
                expected: "at least 2 on each side of the rim (no solid segment without a solid)",
            });
        }
        if !(grading.layer_width > 0.0 && grading.rim_ratio > 0.0 && grading.rim_ratio <= 1.0) {
            return Err(AxisymmetricError::InvalidInput {
                field: "grading",
                value: grading.rim_ratio.min(grading.layer_width),
                expected: "layer width > 0 and rim ratio in (0, 1]",
            });
        }
        let mut reference_radii = if solid == 0 {
            vec![0.0]
        } else {
            grading
                .side(solid, rho0)
                .iter()
                .rev()
                .map(|d| rho0 - d)
                .collect()
        };
        let length = std::f64::consts::PI - rho0;
        let d = grading.side(fluid, length);
        let fluid_fractions = d.windows(2).map(|w| (w[1] - w[0]) / length).collect();
        reference_radii[0] = 0.0;
        reference_radii[solid] = rho0;
        Ok(Self {
            reference_radii,
            fluid_fractions,
        })
    }

    /// Number of solid segments M (the rim is node M).
    pub fn solid_segments(&self) -> usize {
        self.reference_radii.len() - 1
    }

    /// Total number of segments N (nodes 0..=N).
    pub fn segments(&self) -> usize {
        self.solid_segments() + self.fluid_fractions.len()
    }
}
