//! The discrete meridian problem: energy, constraints and the bordered Newton (KKT) system.
//!
//! Unknowns are the node coordinates `(r_i, z_i)`, `i = 0..=N`, with `r₀ = r_N = 0` (the
//! poles) and `z₀ = 0` (the translation gauge) fixed. The energy is the bending energy of every
//! node (the poles' with [`elements::pole_bending`]) plus the strain energy of every solid segment; the constraints are the
//! fluid's tangential gauge (one per pair of consecutive fluid segments), the solid area
//! (held at its flat reference area `π ρ₀² = 4πφs`, as the 3D problem holds it), the fluid
//! area `4π(1 − φs)` and the enclosed volume `v̄ 4π/3` (total area 4π).

use super::elements::{self, Moduli};
use super::grid::Grid;
use elastic::kernels::hessian;
use std::f64::consts::PI;

/// The targets of the global constraints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// The solid's area (its flat reference area `π ρ₀²`); unused without a solid.
    pub solid_area: f64,
    /// The fluid's area.
    pub fluid_area: f64,
    /// The enclosed volume.
    pub volume: f64,
}

/// The meridian problem at one resolution, stiffness and set of targets.
#[derive(Debug, Clone)]
pub struct Meridian {
    /// The node layout.
    pub grid: Grid,
    /// The strain moduli (Young modulus included).
    pub moduli: Moduli,
    /// Constraint targets.
    pub targets: Targets,
    /// Free index of every coordinate (`None` for the fixed `r₀`, `z₀`, `r_N`).
    free: Vec<Option<usize>>,
    n_free: usize,
}

/// One assembled Newton system: the residual `[∇E + Jᵀλ; c − t]` and the lower-and-upper
/// entries `(row, col, value)` of `[H_L Jᵀ; J 0]`, duplicates summed.
pub struct Kkt {
    /// The residual.
    pub residual: Vec<f64>,
    /// The matrix entries.
    pub entries: Vec<(usize, usize, f64)>,
}

impl Meridian {
    /// The problem on `grid` with Young modulus `young` (B = 1) and Poisson ratio `poisson`.
    pub fn new(grid: Grid, young: f64, poisson: f64, targets: Targets) -> Self {
        let n = grid.segments();
        let mut free = vec![None; 2 * (n + 1)];
        let mut n_free = 0;
        for (c, slot) in free.iter_mut().enumerate() {
            if c != 0 && c != 1 && c != 2 * n {
                *slot = Some(n_free);
                n_free += 1;
            }
        }
        Self {
            grid,
            moduli: Moduli {
                k: young / (2.0 * (1.0 + poisson)),
                c: poisson / (1.0 - poisson),
            },
            targets,
            free,
            n_free,
        }
    }

    /// Number of free coordinates.
    pub fn n_free(&self) -> usize {
        self.n_free
    }

    /// Index of the rim node (M; 0 without a solid).
    pub fn rim(&self) -> usize {
        self.grid.solid_segments()
    }

    fn has_solid(&self) -> bool {
        self.rim() > 0
    }

    /// Number of constraints: the fluid gauge, then solid area (with a solid), fluid area, volume.
    pub fn n_constraints(&self) -> usize {
        self.grid.fluid_fractions.len() - 1 + usize::from(self.has_solid()) + 2
    }

    /// The free coordinates of `x` (all coordinates, flat `[r₀, z₀, r₁, …]`).
    pub fn gather(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.n_free];
        for (c, f) in self.free.iter().enumerate() {
            if let Some(f) = f {
                out[*f] = x[c];
            }
        }
        out
    }

    /// Adds `step` (over the free coordinates) to `x`.
    pub fn add_step(&self, x: &mut [f64], step: &[f64], scale: f64) {
        for (c, f) in self.free.iter().enumerate() {
            if let Some(f) = f {
                x[c] += scale * step[*f];
            }
        }
    }

    fn local<const K: usize>(x: &[f64], nodes: &[usize]) -> [f64; K] {
        let mut p = [0.0; K];
        for (k, c) in nodes.iter().flat_map(|n| [2 * n, 2 * n + 1]).enumerate() {
            p[k] = x[c];
        }
        p
    }

    /// Bending and strain energy of `x`.
    pub fn energy_parts(&self, x: &[f64]) -> (f64, f64) {
        let n = self.grid.segments();
        let bend: f64 = (1..n)
            .map(|i| elements::bending(&Self::local::<6>(x, &[i - 1, i, i + 1])))
            .sum::<f64>()
            + elements::pole_bending(&Self::local::<4>(x, &[0, 1]))
            + elements::pole_bending(&Self::local::<4>(x, &[n - 1, n]));
        let s = &self.grid.reference_radii;
        let strain: f64 = (0..self.rim())
            .map(|j| {
                elements::strain(
                    &Self::local::<4>(x, &[j, j + 1]),
                    s[j],
                    s[j + 1],
                    &self.moduli,
                )
            })
            .sum();
        (bend, strain)
    }

    /// The global constraint values `[A_solid (with a solid), A_fluid, V]` of `x`.
    pub fn global_values(&self, x: &[f64]) -> Vec<f64> {
        let n = self.grid.segments();
        let seg = |j: usize| Self::local::<4>(x, &[j, j + 1]);
        let a_s: f64 = (0..self.rim()).map(|j| elements::area(&seg(j))).sum();
        let a_f: f64 = (self.rim()..n).map(|j| elements::area(&seg(j))).sum();
        let v: f64 = (0..n).map(|j| elements::volume(&seg(j))).sum();
        let mut out = Vec::new();
        if self.has_solid() {
            out.push(a_s);
        }
        out.extend([a_f, v]);
        out
    }

    /// The Newton system at `x` with multipliers `lambda` (one per constraint, in order).
    pub fn assemble(&self, x: &[f64], lambda: &[f64]) -> Kkt {
        let nf = self.n_free;
        let mut residual = vec![0.0; nf + self.n_constraints()];
        let mut entries = Vec::new();
        let n = self.grid.segments();
        let s = &self.grid.reference_radii;
        let m = self.moduli;
        // (weight on the Lagrangian, constraint row if any, nodes, value/gradient/Hessian)
        let mut add =
            |weight: f64, row: Option<usize>, nodes: &[usize], v: f64, g: &[f64], h: &[&[f64]]| {
                let idx: Vec<Option<usize>> = nodes
                    .iter()
                    .flat_map(|n| [2 * n, 2 * n + 1])
                    .map(|c| self.free[c])
                    .collect();
                for (a, ia) in idx.iter().enumerate() {
                    let Some(ia) = *ia else { continue };
                    residual[ia] += weight * g[a];
                    if let Some(r) = row {
                        entries.push((nf + r, ia, g[a]));
                        entries.push((ia, nf + r, g[a]));
                    }
                    for (b, ib) in idx.iter().enumerate() {
                        if let Some(ib) = *ib {
                            entries.push((ia, ib, weight * h[a][b]));
                        }
                    }
                }
                if let Some(r) = row {
                    residual[nf + r] += v;
                }
            };
        for i in 1..n {
            let nodes = [i - 1, i, i + 1];
            let (v, g, h) = hessian(|p| elements::bending(&p), &Self::local::<6>(x, &nodes));
            add(1.0, None, &nodes, v, &g, &h.each_ref().map(|r| &r[..]));
        }
        for nodes in [[0, 1], [n - 1, n]] {
            let (v, g, h) = hessian(|p| elements::pole_bending(&p), &Self::local::<4>(x, &nodes));
            add(1.0, None, &nodes, v, &g, &h.each_ref().map(|r| &r[..]));
        }
        for j in 0..self.rim() {
            let nodes = [j, j + 1];
            let (v, g, h) = hessian(
                |p| elements::strain(&p, s[j], s[j + 1], &m),
                &Self::local::<4>(x, &nodes),
            );
            add(1.0, None, &nodes, v, &g, &h.each_ref().map(|r| &r[..]));
        }
        let w = &self.grid.fluid_fractions;
        let rim = self.rim();
        for j in 0..w.len() - 1 {
            let nodes = [rim + j, rim + j + 1, rim + j + 2];
            let (v, g, h) = hessian(
                |p| elements::spacing(&p, w[j], w[j + 1]),
                &Self::local::<6>(x, &nodes),
            );
            add(
                lambda[j],
                Some(j),
                &nodes,
                v,
                &g,
                &h.each_ref().map(|r| &r[..]),
            );
        }
        let t = self.targets;
        let mut shifts = Vec::new();
        // The global constraints, one row each: the solid's area (when there is a solid), the
        // fluid's area, the enclosed volume; each a sum over its segments.
        let mut constraints = Vec::with_capacity(3);
        if self.has_solid() {
            constraints.push((0..rim, t.solid_area, false));
        }
        constraints.push((rim..n, t.fluid_area, false));
        constraints.push((0..n, t.volume, true));
        // Their rows follow the fluid spacing rows.
        for (row, (segments, target, is_volume)) in (w.len() - 1..).zip(constraints) {
            shifts.push((row, target));
            for j in segments {
                let nodes = [j, j + 1];
                let (v, g, h) = hessian(
                    |p| {
                        if is_volume {
                            elements::volume(&p)
                        } else {
                            elements::area(&p)
                        }
                    },
                    &Self::local::<4>(x, &nodes),
                );
                add(
                    lambda[row],
                    Some(row),
                    &nodes,
                    v,
                    &g,
                    &h.each_ref().map(|r| &r[..]),
                );
            }
        }
        for (row, target) in shifts {
            residual[nf + row] -= target;
        }
        entries.sort_unstable_by_key(|e| (e.1, e.0));
        entries.dedup_by(|b, a| {
            let same = a.0 == b.0 && a.1 == b.1;
            if same {
                a.2 += b.2;
            }
            same
        });
        Kkt { residual, entries }
    }
}

/// The targets of the paper's v̄ ensemble at total area 4π: solid `4πφs`, fluid `4π(1 − φs)`,
/// volume `v̄ 4π/3` (so that `v̄ = √(36π) V/A^{3/2}`).
///
/// ```
/// let t = tests::axisymmetric::model::ensemble_targets(0.25, 1.0);
/// assert!((t.solid_area + t.fluid_area - 4.0 * std::f64::consts::PI).abs() < 1e-14);
/// ```
pub fn ensemble_targets(phi_s: f64, reduced_volume: f64) -> Targets {
    Targets {
        solid_area: 4.0 * PI * phi_s,
        fluid_area: 4.0 * PI * (1.0 - phi_s),
        volume: reduced_volume * 4.0 * PI / 3.0,
    }
}
