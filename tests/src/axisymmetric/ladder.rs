//! Refinement ladders: the same point on grids refined by 2, the observed order and the
//! Richardson value ([`minimize::richardson`]).

use super::error::Result;
use super::solve::{solve, solve_from, solve_on, Point, Solution, Start};

/// One level of a ladder.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// Segments of the meridian.
    pub nodes: usize,
    /// The mesh size `h = 1/N` (relative; halves from level to level).
    pub mesh_size: f64,
    /// The converged state.
    pub solution: Solution,
    /// Wall time of the level.
    pub seconds: f64,
}

/// A refinement ladder and its extrapolation.
#[derive(Debug, Clone, PartialEq)]
pub struct Ladder {
    /// Coarse to fine.
    pub levels: Vec<Level>,
    /// The order observed on the last three levels, if monotone.
    pub observed_order: Option<f64>,
    /// E∞/(8πB).
    pub extrapolated: f64,
    /// The discretisation error of the finest level.
    pub error_estimate: f64,
}

/// Solves `point` on `levels` grids of `base`, 2·`base`, 4·`base`, … segments (the coarsest from
/// both starts, each finer one from the level before, [`solve_from`]) and extrapolates the last
/// three.
pub fn ladder(point: &Point, base: usize, levels: u32) -> Result<Ladder> {
    ladder_from(point, base, levels, None)
}

/// As [`ladder`], the coarsest level from `start` only when given.
pub fn ladder_from(
    point: &Point,
    base: usize,
    levels: u32,
    start: Option<Start>,
) -> Result<Ladder> {
    let mut out = Vec::new();
    for level in 0..levels {
        let clock = std::time::Instant::now();
        let solution = match out.last() {
            None => match start {
                Some(start) => solve_on(point, point.grid(base, 0)?, start)?,
                None => solve(point, base)?,
            },
            Some(coarse) => {
                let coarse: &Level = coarse;
                solve_from(point, point.grid(base, level)?, &coarse.solution)?
            }
        };
        let nodes = solution.nodes.len() - 1;
        out.push(Level {
            nodes,
            mesh_size: 1.0 / nodes as f64,
            solution,
            seconds: clock.elapsed().as_secs_f64(),
        });
    }
    let tail = &out[out.len().saturating_sub(3)..];
    let h: Vec<f64> = tail.iter().map(|l| l.mesh_size).collect();
    let e: Vec<f64> = tail.iter().map(|l| l.solution.energy_over_8pi_b).collect();
    let r = minimize::richardson(&h, &e)?;
    Ok(Ladder {
        levels: out,
        observed_order: r.observed_order,
        extrapolated: r.extrapolated,
        error_estimate: r.error_estimate,
    })
}
