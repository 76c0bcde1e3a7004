//! The continuation from a spheroidal start to the target point, on one grid.

use super::error::{AxisymmetricError, Result};
use super::grid::{Grading, Grid};
use super::model::{ensemble_targets, Meridian};
use super::newton::newton;
use std::f64::consts::PI;

/// One point of the v̄ ensemble in the paper's reduced units (R = 1, B = 1, A = 4π).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// t/R; the Young modulus is `Y = B/t²`.
    pub thickness_over_radius: f64,
    /// φs, the solid's reference area over 4π (0: a fluid vesicle).
    pub solid_area_fraction: f64,
    /// v̄ = √(36π) V/A^{3/2}.
    pub reduced_volume: f64,
    /// ν (paper: 0.4).
    pub poisson_ratio: f64,
}

impl Point {
    /// The point at t/R, φs and v̄ with ν = 0.4.
    ///
    /// ```
    /// let p = tests::axisymmetric::Point::new(1e-2, 0.08, 0.995);
    /// assert_eq!(p.young_modulus(), 1e4);
    /// assert!((p.reference_radius() - 2.0 * 0.08f64.sqrt()).abs() < 1e-15);
    /// ```
    pub fn new(thickness_over_radius: f64, solid_area_fraction: f64, reduced_volume: f64) -> Self {
        Self {
            thickness_over_radius,
            solid_area_fraction,
            reduced_volume,
            poisson_ratio: 0.4,
        }
    }

    /// `Y = B/t²` (B = R = 1).
    pub fn young_modulus(&self) -> f64 {
        self.thickness_over_radius.powi(-2)
    }

    /// The radius `ρ₀ = 2√φs` of the flat reference disk of area `4πφs`.
    pub fn reference_radius(&self) -> f64 {
        2.0 * self.solid_area_fraction.sqrt()
    }

    /// The grading of the meridian at this point: a layer of width `√(tR)` at the rim with
    /// a spacing a tenth of the far one (uniform for a fluid vesicle).
    pub fn grading(&self) -> Grading {
        Grading {
            layer_width: self.thickness_over_radius.sqrt(),
            rim_ratio: if self.solid_area_fraction > 0.0 {
                0.1
            } else {
                1.0
            },
        }
    }

    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<()> {
        let checks = [
            (
                "thickness_over_radius",
                self.thickness_over_radius,
                self.thickness_over_radius > 0.0 && self.thickness_over_radius <= 1.0,
                "in (0, 1]",
            ),
            (
                "solid_area_fraction",
                self.solid_area_fraction,
                (0.0..=0.5).contains(&self.solid_area_fraction),
                "in [0, 0.5]",
            ),
            (
                "reduced_volume",
                self.reduced_volume,
                self.reduced_volume >= 0.8 && self.reduced_volume < 1.0,
                "in [0.8, 1)",
            ),
            (
                "poisson_ratio",
                self.poisson_ratio,
                self.poisson_ratio > -1.0 && self.poisson_ratio < 1.0,
                "in (-1, 1)",
            ),
        ];
        for (field, value, ok, expected) in checks {
            if !ok {
                return Err(AxisymmetricError::InvalidInput {
                    field,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }

    /// The grid of `segments` segments split between solid and fluid (continuous spacing at
    /// the rim), its levels refined by `2^level`.
    pub fn grid(&self, segments: usize, level: u32) -> Result<Grid> {
        self.validate()?;
        let g = self.grading();
        let (solid, fluid) = g.split(segments, self.reference_radius());
        Grid::new(self.reference_radius(), solid << level, fluid << level, g)
    }
}

/// The start of the continuation: a sphere deformed by the Legendre mode `±0.1 P₂(cos θ)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// Elongated along the axis (the solid at a tip).
    Prolate,
    /// Flattened along the axis (the solid on a flat face).
    Oblate,
}

/// A converged axisymmetric state.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// E/(8πB).
    pub energy_over_8pi_b: f64,
    /// Bending energy / (8πB).
    pub bending_over_8pi_b: f64,
    /// Strain energy / (8πB).
    pub strain_over_8pi_b: f64,
    /// The last Newton step (largest coordinate change).
    pub step: f64,
    /// Newton iterations over the whole continuation.
    pub iterations: usize,
    /// The pressure `p = −∂E/∂V` (the volume multiplier; units B/R³).
    pub pressure: f64,
    /// The fluid's tension `∂E/∂A_fluid` (units B/R²).
    pub fluid_tension: f64,
    /// The nodes `[r, z]` from the solid's pole to the fluid's.
    pub nodes: Vec<[f64; 2]>,
    /// The reference radii of the solid nodes `0..=rim`.
    pub reference_radii: Vec<f64>,
    /// The rim's node index.
    pub rim: usize,
    /// The start it was continued from.
    pub start: Start,
}

impl Solution {
    /// The solid's sag: the height of its pole above the rim plane, `z₀ − z_rim`.
    pub fn solid_sag(&self) -> f64 {
        self.nodes[0][1] - self.nodes[self.rim][1]
    }

    /// The reduced volume √(36π) V/A^{3/2} of the nodes (a check of the constraints).
    pub fn reduced_volume(&self) -> f64 {
        let (mut a, mut v) = (0.0, 0.0);
        for w in self.nodes.windows(2) {
            let p = [w[0][0], w[0][1], w[1][0], w[1][1]];
            a += super::elements::area(&p);
            v += super::elements::volume(&p);
        }
        (36.0 * PI).sqrt() * v / a.powf(1.5)
    }
}

/// The meridian `r = 1 + ε P₂(cos θ)` sampled at `samples + 1` points from the top pole.
fn legendre_curve(eps: f64, samples: usize) -> Vec<[f64; 2]> {
    (0..=samples)
        .map(|k| {
            let th = PI * k as f64 / samples as f64;
            let c = th.cos();
            let rad = 1.0 + eps * 0.5 * (3.0 * c * c - 1.0);
            [rad * th.sin(), rad * c]
        })
        .collect()
}

/// The reduced volume of a sampled meridian.
fn curve_reduced_volume(curve: &[[f64; 2]]) -> f64 {
    let (mut a, mut v) = (0.0, 0.0);
    for w in curve.windows(2) {
        let p = [w[0][0], w[0][1], w[1][0], w[1][1]];
        a += super::elements::area(&p);
        v += super::elements::volume(&p);
    }
    (36.0 * PI).sqrt() * v / a.powf(1.5)
}

/// The start's nodes on `grid` (flat `[r₀, z₀, …]`, total area about 4π): the Legendre shape
/// whose polygon on the grid has reduced volume `reduced_volume` (the amplitude found by
/// bisection), prolate or oblate.
fn start_nodes(grid: &Grid, start: Start, reduced_volume: f64) -> Vec<f64> {
    let sign = match start {
        Start::Prolate => 1.0,
        Start::Oblate => -1.0,
    };
    let polygon_reduced_volume = |x: &[f64]| {
        let nodes: Vec<[f64; 2]> = x.chunks(2).map(|c| [c[0], c[1]]).collect();
        curve_reduced_volume(&nodes)
    };
    let (mut lo, mut hi) = (0.0, 0.5);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if polygon_reduced_volume(&legendre_nodes(grid, sign * mid)) > reduced_volume {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    legendre_nodes(grid, sign * 0.5 * (lo + hi))
}

/// The nodes of `grid` on the Legendre shape of amplitude `eps` at the grid's arc lengths.
fn legendre_nodes(grid: &Grid, eps: f64) -> Vec<f64> {
    let samples = 20_000;
    let curve = legendre_curve(eps, samples);
    let mut arc = vec![0.0];
    let mut area = 0.0;
    for w in curve.windows(2) {
        let l = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
        arc.push(arc[arc.len() - 1] + l);
        area += PI * (w[0][0] + w[1][0]) * l;
    }
    let scale = (4.0 * PI / area).sqrt();
    let total = arc[samples] * scale;
    let at = |s: f64| -> [f64; 2] {
        let s = s / scale;
        let k = arc.partition_point(|&a| a < s).clamp(1, samples);
        let f = (s - arc[k - 1]) / (arc[k] - arc[k - 1]);
        let p = [
            curve[k - 1][0] + f * (curve[k][0] - curve[k - 1][0]),
            curve[k - 1][1] + f * (curve[k][1] - curve[k - 1][1]),
        ];
        [scale * p[0], scale * (p[1] - curve[0][1])]
    };
    let rho0 = grid.reference_radii[grid.solid_segments()];
    let mut arcs: Vec<f64> = grid.reference_radii.clone();
    let mut s = rho0;
    for w in &grid.fluid_fractions {
        s += w * (total - rho0);
        arcs.push(s);
    }
    let n = arcs.len() - 1;
    let mut x: Vec<f64> = arcs.iter().flat_map(|&s| at(s)).collect();
    x[0] = 0.0;
    x[1] = 0.0;
    x[2 * n] = 0.0;
    x
}

/// Settings of the continuation.
const INITIAL_YOUNG: f64 = 1e2;
const STAGE_TOLERANCE: f64 = 1e-9;
const FINAL_TOLERANCE: f64 = 1e-12;

/// Solves `point` on `grid` from `start` (of the target's reduced volume): Newton at
/// Y = min(Y, 10²), the stiffness raised by √10 a stage (halved in log on a failure) to
/// Y = B/t², and a final run to a step below 10⁻¹².
pub fn solve_on(point: &Point, grid: Grid, start: Start) -> Result<Solution> {
    point.validate()?;
    let mut x = start_nodes(&grid, start, point.reduced_volume);
    let target_young = point.young_modulus();
    let mut young = target_young.min(INITIAL_YOUNG);
    let targets = ensemble_targets(point.solid_area_fraction, point.reduced_volume);
    let mut model = Meridian::new(grid, young, point.poisson_ratio, targets);
    let mut lambda = super::newton::least_squares_multipliers(&model, &x)?;
    let mut iterations = 0;
    let fail = |what: String, step: f64| AxisymmetricError::NoConvergence { what, step };
    let run = newton(&model, &mut x, &mut lambda, STAGE_TOLERANCE, 200)?;
    iterations += run.iterations;
    if !run.converged {
        return Err(fail(format!("first stage at Y = {young:e}"), run.step));
    }
    let mut factor = 10f64.sqrt();
    while young < target_young {
        let next = (young * factor).min(target_young);
        let trial = Meridian::new(model.grid.clone(), next, point.poisson_ratio, model.targets);
        let (mut tx, mut tl) = (x.clone(), lambda.clone());
        let run = newton(&trial, &mut tx, &mut tl, STAGE_TOLERANCE, 50);
        match run {
            Ok(r) if r.converged => {
                iterations += r.iterations;
                (x, lambda, model, young) = (tx, tl, trial, next);
                factor = (factor * factor).min(10f64.sqrt());
            }
            _ => {
                factor = factor.sqrt();
                if factor < 1.0 + 1e-4 {
                    return Err(fail(format!("stiffness ramp at Y = {young:e}"), f64::NAN));
                }
            }
        }
    }
    let run = newton(&model, &mut x, &mut lambda, FINAL_TOLERANCE, 100)?;
    iterations += run.iterations;
    if !run.converged {
        return Err(fail("final run".to_string(), run.step));
    }
    Ok(finish(&model, x, &lambda, run.step, iterations, start))
}

/// Solves `point` on `grid` from a solution on another grid of the same point: its solid
/// interpolated (cubic Hermite in the reference radius) and its fluid (in arc length) onto
/// the new nodes, then Newton at the final stiffness to a step below 10⁻¹² (mesh continuation).
pub fn solve_from(point: &Point, grid: Grid, coarse: &Solution) -> Result<Solution> {
    point.validate()?;
    // cubic Hermite interpolation with finite-difference tangents (curvature carried over)
    let interpolate = |nodes: &[[f64; 2]], at: &[f64], s: f64| -> [f64; 2] {
        let last = at.len() - 1;
        let k = at.partition_point(|&a| a < s).clamp(1, last);
        let tangent = |i: usize, c: usize| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(last));
            (nodes[b][c] - nodes[a][c]) / (at[b] - at[a])
        };
        let h = at[k] - at[k - 1];
        let u = ((s - at[k - 1]) / h).clamp(0.0, 1.0);
        let (h00, h10) = (
            2.0 * u * u * u - 3.0 * u * u + 1.0,
            u * u * u - 2.0 * u * u + u,
        );
        let (h01, h11) = (-2.0 * u * u * u + 3.0 * u * u, u * u * u - u * u);
        let at_c = |c: usize| {
            h00 * nodes[k - 1][c]
                + h10 * h * tangent(k - 1, c)
                + h01 * nodes[k][c]
                + h11 * h * tangent(k, c)
        };
        [at_c(0), at_c(1)]
    };
    let rim = coarse.rim;
    let mut x = Vec::new();
    let solid_ref = &coarse.reference_radii;
    if rim == 0 {
        x.extend([0.0, 0.0]);
    } else {
        for &s in &grid.reference_radii {
            x.extend(interpolate(&coarse.nodes[..=rim], solid_ref, s));
        }
    }
    let fluid = &coarse.nodes[rim..];
    let mut arc = vec![0.0];
    for w in fluid.windows(2) {
        let l = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
        arc.push(arc[arc.len() - 1] + l);
    }
    let total = arc[arc.len() - 1];
    let mut f = 0.0;
    for w in &grid.fluid_fractions {
        f += w;
        x.extend(interpolate(fluid, &arc, f.min(1.0) * total));
    }
    let n = grid.segments();
    x[0] = 0.0;
    x[1] = 0.0;
    x[2 * n] = 0.0;
    let targets = ensemble_targets(point.solid_area_fraction, point.reduced_volume);
    let model = Meridian::new(grid, point.young_modulus(), point.poisson_ratio, targets);
    let mut lambda = super::newton::least_squares_multipliers(&model, &x)?;
    let run = newton(&model, &mut x, &mut lambda, FINAL_TOLERANCE, 200)?;
    if !run.converged {
        return Err(AxisymmetricError::NoConvergence {
            what: "mesh continuation".to_string(),
            step: run.step,
        });
    }
    Ok(finish(
        &model,
        x,
        &lambda,
        run.step,
        run.iterations,
        coarse.start,
    ))
}

/// The solution record of a converged `(x, λ)`.
fn finish(
    model: &Meridian,
    x: Vec<f64>,
    lambda: &[f64],
    step: f64,
    iterations: usize,
    start: Start,
) -> Solution {
    let (bend, strain) = model.energy_parts(&x);
    let k = lambda.len();
    Solution {
        energy_over_8pi_b: (bend + strain) / (8.0 * PI),
        bending_over_8pi_b: bend / (8.0 * PI),
        strain_over_8pi_b: strain / (8.0 * PI),
        step,
        iterations,
        pressure: lambda[k - 1],
        fluid_tension: -lambda[k - 2],
        nodes: x.chunks(2).map(|c| [c[0], c[1]]).collect(),
        reference_radii: model.grid.reference_radii.clone(),
        rim: model.rim(),
        start,
    }
}

/// Solves `point` on the grid of `segments` segments from both starts and keeps the lower
/// energy (the axisymmetric minimum; a start that fails is skipped unless both do).
pub fn solve(point: &Point, segments: usize) -> Result<Solution> {
    point.validate()?;
    let grid = point.grid(segments, 0)?;
    let a = solve_on(point, grid.clone(), Start::Prolate);
    let b = solve_on(point, grid, Start::Oblate);
    match (a, b) {
        (Ok(a), Ok(b)) => Ok(if b.energy_over_8pi_b < a.energy_over_8pi_b {
            b
        } else {
            a
        }),
        (Ok(a), Err(_)) => Ok(a),
        (Err(_), Ok(b)) => Ok(b),
        (Err(e), Err(_)) => Err(e),
    }
}
