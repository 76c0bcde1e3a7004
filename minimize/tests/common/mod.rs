//! Synthetic problems with known answers, shared by the integration tests.
#![allow(dead_code)]

use minimize::{EvaluationError, SmoothFunction};

/// ½ xᵀAx − bᵀx with A given by lower-triangle triplets.
pub struct Quadratic {
    pub n: usize,
    pub entries: Vec<(usize, usize, f64)>,
    pub b: Vec<f64>,
}

impl Quadratic {
    pub fn matvec(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for &(i, j, v) in &self.entries {
            y[i] += v * x[j];
            if i != j {
                y[j] += v * x[i];
            }
        }
        y
    }
    pub fn dense(&self) -> nalgebra::DMatrix<f64> {
        let mut a = nalgebra::DMatrix::zeros(self.n, self.n);
        for &(i, j, v) in &self.entries {
            a[(i, j)] += v;
            if i != j {
                a[(j, i)] += v;
            }
        }
        a
    }
}

impl SmoothFunction for Quadratic {
    fn dim(&self) -> usize {
        self.n
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        self.entries.iter().map(|&(i, j, _)| (i, j)).collect()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok({
            let ax = self.matvec(x);
            0.5 * ax.iter().zip(x).map(|(a, x)| a * x).sum::<f64>()
                - self.b.iter().zip(x).map(|(b, x)| b * x).sum::<f64>()
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        let ax = self.matvec(x);
        for i in 0..self.n {
            g[i] = ax[i] - self.b[i];
        }
        Ok(())
    }
    fn hessian_values(&self, _x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        for (h, e) in h.iter_mut().zip(&self.entries) {
            *h = e.2;
        }
        Ok(())
    }
}

/// aᵀx (a linear constraint with a dense gradient).
pub struct Linear(pub Vec<f64>);

impl SmoothFunction for Linear {
    fn dim(&self) -> usize {
        self.0.len()
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok(self.0.iter().zip(x).map(|(a, x)| a * x).sum())
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.copy_from_slice(&self.0);
        Ok(())
    }
    fn hessian_values(&self, _x: &[f64], _h: &mut [f64]) -> Result<(), EvaluationError> {
        Ok(())
    }
}

/// Σ x_i² (a sphere constraint).
pub struct SquaredNorm(pub usize);

impl SmoothFunction for SquaredNorm {
    fn dim(&self) -> usize {
        self.0
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        (0..self.0).map(|i| (i, i)).collect()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok(x.iter().map(|v| v * v).sum())
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        for i in 0..self.0 {
            g[i] = 2.0 * x[i];
        }
        Ok(())
    }
    fn hessian_values(&self, _x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        h.fill(2.0);
        Ok(())
    }
}

/// Extended Rosenbrock Σ_pairs 100 (x₂ᵢ₊₁ − x₂ᵢ²)² + (1 − x₂ᵢ)²: unique minimum 0 at all ones.
pub struct ExtendedRosenbrock(pub usize);

impl SmoothFunction for ExtendedRosenbrock {
    fn dim(&self) -> usize {
        self.0
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        (0..self.0 / 2)
            .flat_map(|k| [(2 * k, 2 * k), (2 * k + 1, 2 * k), (2 * k + 1, 2 * k + 1)])
            .collect()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok({
            (0..self.0 / 2)
                .map(|k| {
                    let (a, b) = (x[2 * k], x[2 * k + 1]);
                    100.0 * (b - a * a).powi(2) + (1.0 - a).powi(2)
                })
                .sum()
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        for k in 0..self.0 / 2 {
            let (a, b) = (x[2 * k], x[2 * k + 1]);
            g[2 * k] = -400.0 * a * (b - a * a) - 2.0 * (1.0 - a);
            g[2 * k + 1] = 200.0 * (b - a * a);
        }
        Ok(())
    }
    fn hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        for k in 0..self.0 / 2 {
            let (a, b) = (x[2 * k], x[2 * k + 1]);
            h[3 * k] = 1200.0 * a * a - 400.0 * b + 2.0;
            h[3 * k + 1] = -400.0 * a;
            h[3 * k + 2] = 200.0;
        }
        Ok(())
    }
}

/// Σ |p_{i+1} − p_i|² around a closed polygon in the plane (x = [x0, y0, x1, y1, …]).
pub struct PolygonSprings(pub usize);

impl SmoothFunction for PolygonSprings {
    fn dim(&self) -> usize {
        2 * self.0
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let n = self.0;
        (0..n)
            .flat_map(|i| {
                let j = (i + 1) % n;
                (0..2).flat_map(move |c| {
                    [
                        (2 * i + c, 2 * i + c),
                        (2 * j + c, 2 * j + c),
                        (2 * j + c, 2 * i + c),
                    ]
                })
            })
            .collect()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok({
            let n = self.0;
            (0..n)
                .map(|i| {
                    let j = (i + 1) % n;
                    (x[2 * j] - x[2 * i]).powi(2) + (x[2 * j + 1] - x[2 * i + 1]).powi(2)
                })
                .sum()
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.fill(0.0);
        let n = self.0;
        for i in 0..n {
            let j = (i + 1) % n;
            for c in 0..2 {
                let d = x[2 * j + c] - x[2 * i + c];
                g[2 * j + c] += 2.0 * d;
                g[2 * i + c] -= 2.0 * d;
            }
        }
        Ok(())
    }
    fn hessian_values(&self, _x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        for k in 0..h.len() / 3 {
            h[3 * k] = 2.0;
            h[3 * k + 1] = 2.0;
            h[3 * k + 2] = -2.0;
        }
        Ok(())
    }
}

/// Signed polygon area ½ Σ (x_i y_{i+1} − x_{i+1} y_i) (shoelace).
pub struct PolygonArea(pub usize);

impl SmoothFunction for PolygonArea {
    fn dim(&self) -> usize {
        2 * self.0
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let n = self.0;
        (0..n)
            .flat_map(|i| {
                let j = (i + 1) % n;
                [(2 * i, 2 * j + 1), (2 * j, 2 * i + 1)]
            })
            .collect()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok({
            let n = self.0;
            0.5 * (0..n)
                .map(|i| {
                    let j = (i + 1) % n;
                    x[2 * i] * x[2 * j + 1] - x[2 * j] * x[2 * i + 1]
                })
                .sum::<f64>()
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.fill(0.0);
        let n = self.0;
        for i in 0..n {
            let j = (i + 1) % n;
            g[2 * i] += 0.5 * x[2 * j + 1];
            g[2 * j + 1] += 0.5 * x[2 * i];
            g[2 * j] -= 0.5 * x[2 * i + 1];
            g[2 * i + 1] -= 0.5 * x[2 * j];
        }
        Ok(())
    }
    fn hessian_values(&self, _x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        for k in 0..h.len() / 2 {
            h[2 * k] = 0.5;
            h[2 * k + 1] = -0.5;
        }
        Ok(())
    }
}

/// Regular icosahedron: 12 vertices (circumradius 1) and 20 faces, outward oriented, as flat
/// coordinates and `usize` faces: the vertices (0, ±1, ±φ) and their cyclic permutations, the
/// faces every triple of mutual nearest neighbours.
pub fn icosahedron() -> (Vec<f64>, Vec<[usize; 3]>) {
    let phi = 0.5 * (1.0 + 5f64.sqrt());
    let norm = (1.0 + phi * phi).sqrt();
    let mut p: Vec<[f64; 3]> = Vec::new();
    for (a, b) in [(1.0, phi), (1.0, -phi), (-1.0, phi), (-1.0, -phi)] {
        p.extend([[0.0, a, b], [a, b, 0.0], [b, 0.0, a]]);
    }
    let p: Vec<[f64; 3]> = p.iter().map(|q| q.map(|c| c / norm)).collect();
    let d2 = |i: usize, j: usize| (0..3).map(|k| (p[i][k] - p[j][k]).powi(2)).sum::<f64>();
    let edge = 4.0 / (norm * norm);
    let near = |i: usize, j: usize| (d2(i, j) - edge).abs() < 1e-9;
    let mut faces = Vec::new();
    for a in 0..12 {
        for b in a + 1..12 {
            for c in b + 1..12 {
                if near(a, b) && near(b, c) && near(a, c) {
                    // Outward: (pb − pa) × (pc − pa) along pa.
                    let u: Vec<f64> = (0..3).map(|k| p[b][k] - p[a][k]).collect();
                    let v: Vec<f64> = (0..3).map(|k| p[c][k] - p[a][k]).collect();
                    let n = [
                        u[1] * v[2] - u[2] * v[1],
                        u[2] * v[0] - u[0] * v[2],
                        u[0] * v[1] - u[1] * v[0],
                    ];
                    let out: f64 = (0..3).map(|k| n[k] * p[a][k]).sum();
                    faces.push(if out > 0.0 { [a, b, c] } else { [a, c, b] });
                }
            }
        }
    }
    assert_eq!(faces.len(), 20, "icosahedron faces");
    (p.into_iter().flatten().collect(), faces)
}

/// The edges of a triangle list.
pub fn edges(faces: &[[usize; 3]]) -> Vec<(usize, usize)> {
    let mut e: Vec<(usize, usize)> = faces
        .iter()
        .flat_map(|f| [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    e.sort_unstable();
    e.dedup();
    e
}

/// Σ_e k (|e| − L)² in 3D: invariant under rigid motions (six exact zero modes).
pub struct SpringNetwork {
    pub dim: usize,
    pub edges: Vec<(usize, usize)>,
    pub rest: f64,
}

impl SmoothFunction for SpringNetwork {
    fn dim(&self) -> usize {
        self.dim
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for &(a, b) in &self.edges {
            let idx = [3 * a, 3 * a + 1, 3 * a + 2, 3 * b, 3 * b + 1, 3 * b + 2];
            for r in 0..6 {
                for c in 0..=r {
                    p.push((idx[r], idx[c]));
                }
            }
        }
        p
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok({
            self.edges
                .iter()
                .map(|&(a, b)| {
                    let l = (0..3)
                        .map(|c| (x[3 * b + c] - x[3 * a + c]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    (l - self.rest).powi(2)
                })
                .sum()
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.fill(0.0);
        for &(a, b) in &self.edges {
            let d: Vec<f64> = (0..3).map(|c| x[3 * b + c] - x[3 * a + c]).collect();
            let l = d.iter().map(|v| v * v).sum::<f64>().sqrt();
            let f = 2.0 * (l - self.rest) / l;
            for c in 0..3 {
                g[3 * b + c] += f * d[c];
                g[3 * a + c] -= f * d[c];
            }
        }
        Ok(())
    }
    fn hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        let mut k = 0;
        for &(a, b) in &self.edges {
            let d: Vec<f64> = (0..3).map(|c| x[3 * b + c] - x[3 * a + c]).collect();
            let l = d.iter().map(|v| v * v).sum::<f64>().sqrt();
            // ∂²/∂d² of (l − L)² = 2 [ (d dᵀ)/l² + (l − L)/l (I − d dᵀ/l²) ]
            let mut blk = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    let dd = d[i] * d[j] / (l * l);
                    let id = if i == j { 1.0 } else { 0.0 };
                    blk[i][j] = 2.0 * (dd + (l - self.rest) / l * (id - dd));
                }
            }
            for r in 0..6 {
                for c in 0..=r {
                    let s = if (r < 3) == (c < 3) { 1.0 } else { -1.0 };
                    h[k] = s * blk[r % 3][c % 3];
                    k += 1;
                }
            }
        }
        Ok(())
    }
}

/// Enclosed volume of a closed oriented triangle mesh, V = (1/6) Σ p0 · (p1 × p2).
pub struct EnclosedVolume {
    pub dim: usize,
    pub faces: Vec<[usize; 3]>,
}

impl SmoothFunction for EnclosedVolume {
    fn dim(&self) -> usize {
        self.dim
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for f in &self.faces {
            for a in 0..3 {
                for b in 0..3 {
                    if a == b {
                        continue;
                    }
                    for i in 0..3 {
                        for j in 0..3 {
                            if i != j && 3 * f[a] + i > 3 * f[b] + j {
                                p.push((3 * f[a] + i, 3 * f[b] + j));
                            }
                        }
                    }
                }
            }
        }
        p
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok({
            self.faces
                .iter()
                .map(|f| {
                    let p = |k: usize| [x[3 * f[k]], x[3 * f[k] + 1], x[3 * f[k] + 2]];
                    let (a, b, c) = (p(0), p(1), p(2));
                    a[0] * (b[1] * c[2] - b[2] * c[1])
                        + a[1] * (b[2] * c[0] - b[0] * c[2])
                        + a[2] * (b[0] * c[1] - b[1] * c[0])
                })
                .sum::<f64>()
                / 6.0
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.fill(0.0);
        for f in &self.faces {
            for k in 0..3 {
                let (u, v) = (f[(k + 1) % 3], f[(k + 2) % 3]);
                let p = |i: usize| [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
                let (b, c) = (p(u), p(v));
                let cr = [
                    b[1] * c[2] - b[2] * c[1],
                    b[2] * c[0] - b[0] * c[2],
                    b[0] * c[1] - b[1] * c[0],
                ];
                for i in 0..3 {
                    g[3 * f[k] + i] += cr[i] / 6.0;
                }
            }
        }
        Ok(())
    }
    fn hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        // ∂²V/∂a_i ∂b_j = (1/6) ε_ijk c_k for the face (a, b, c) in cyclic order.
        let eps = |i: usize, j: usize, k: usize| -> f64 {
            match (i, j, k) {
                (0, 1, 2) | (1, 2, 0) | (2, 0, 1) => 1.0,
                (0, 2, 1) | (2, 1, 0) | (1, 0, 2) => -1.0,
                _ => 0.0,
            }
        };
        let mut n = 0;
        for f in &self.faces {
            for a in 0..3 {
                for b in 0..3 {
                    if a == b {
                        continue;
                    }
                    // the third vertex and the orientation sign of (a, b, c)
                    let c = 3 - a - b;
                    let sign = if (b + 3 - a) % 3 == 1 { 1.0 } else { -1.0 };
                    for i in 0..3 {
                        for j in 0..3 {
                            if i != j && 3 * f[a] + i > 3 * f[b] + j {
                                let k = 3 - i - j;
                                h[n] = sign * eps(i, j, k) * x[3 * f[c] + k] / 6.0;
                                n += 1;
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// x² − y² + y⁴ + z²: a saddle at the origin, minima at y = ±1/√2 with value −¼.
pub struct SaddleFunction;

impl SmoothFunction for SaddleFunction {
    fn dim(&self) -> usize {
        3
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1), (2, 2)]
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok(x[0] * x[0] - x[1] * x[1] + x[1].powi(4) + x[2] * x[2])
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g[0] = 2.0 * x[0];
        g[1] = -2.0 * x[1] + 4.0 * x[1].powi(3);
        g[2] = 2.0 * x[2];
        Ok(())
    }
    fn hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        h[0] = 2.0;
        h[1] = -2.0 + 12.0 * x[1] * x[1];
        h[2] = 2.0;
        Ok(())
    }
}

/// Checks a function's gradient and Hessian against central differences.
pub fn check_derivatives(f: &dyn SmoothFunction, x: &[f64], tol: f64) {
    let n = f.dim();
    let h = 1e-6;
    let mut g = vec![0.0; n];
    f.gradient(x, &mut g).unwrap();
    let pattern = f.hessian_pattern();
    let mut vals = vec![0.0; pattern.len()];
    f.hessian_values(x, &mut vals).unwrap();
    let mut dense = vec![vec![0.0; n]; n];
    for (&(i, j), v) in pattern.iter().zip(&vals) {
        dense[i][j] += v;
        if i != j {
            dense[j][i] += v;
        }
    }
    for i in 0..n {
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[i] += h;
        xm[i] -= h;
        let fd = (f.value(&xp).unwrap() - f.value(&xm).unwrap()) / (2.0 * h);
        assert!(
            (fd - g[i]).abs() < tol * (1.0 + g[i].abs()),
            "gradient {i}: fd {fd} vs {}",
            g[i]
        );
        let mut gp = vec![0.0; n];
        let mut gm = vec![0.0; n];
        f.gradient(&xp, &mut gp).unwrap();
        f.gradient(&xm, &mut gm).unwrap();
        for j in 0..n {
            let fd = (gp[j] - gm[j]) / (2.0 * h);
            assert!(
                (fd - dense[j][i]).abs() < tol * (1.0 + fd.abs()),
                "Hessian ({j},{i}): fd {fd} vs {}",
                dense[j][i]
            );
        }
    }
}

/// A nonconvex energy with a convexified Hessian: Σ (x_i² − 1)² / 4 + ½ c Σ (x_i − x_{i+1})², whose
/// exact Hessian (3x_i² − 1 on the diagonal) is indefinite for |x_i| < 1/√3 and whose convexified
/// one clamps that part at 0 (double wells coupled by springs).
pub struct CoupledWells {
    pub n: usize,
    pub c: f64,
}

impl CoupledWells {
    fn fill(&self, x: &[f64], h: &mut [f64], convexified: bool) {
        // pattern: diagonal i at 2i, off-diagonal (i + 1, i) at 2i + 1
        for i in 0..self.n {
            let well = 3.0 * x[i] * x[i] - 1.0;
            let springs = if i == 0 || i + 1 == self.n { 1.0 } else { 2.0 };
            h[2 * i] = if convexified { well.max(0.0) } else { well } + self.c * springs;
            if i + 1 < self.n {
                h[2 * i + 1] = -self.c;
            }
        }
    }
}

impl SmoothFunction for CoupledWells {
    fn dim(&self) -> usize {
        self.n
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for i in 0..self.n {
            p.push((i, i));
            if i + 1 < self.n {
                p.push((i + 1, i));
            }
        }
        p
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok({
            let wells: f64 = x.iter().map(|v| 0.25 * (v * v - 1.0).powi(2)).sum();
            let springs: f64 = x
                .windows(2)
                .map(|w| 0.5 * self.c * (w[0] - w[1]).powi(2))
                .sum();
            wells + springs
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        for i in 0..self.n {
            g[i] = x[i] * (x[i] * x[i] - 1.0);
            if i > 0 {
                g[i] += self.c * (x[i] - x[i - 1]);
            }
            if i + 1 < self.n {
                g[i] += self.c * (x[i] - x[i + 1]);
            }
        }
        Ok(())
    }
    fn hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        self.fill(x, h, false);
        Ok(())
    }
    fn convexified_hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        self.fill(x, h, true);
        Ok(())
    }
}
