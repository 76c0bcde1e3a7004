//! Shared helpers for the integration tests: small meshes and finite-difference checks.
#![allow(dead_code)]

use elastic::{flatten, Functional, HessianPattern};
use mesh::{Region, Surface};
use nalgebra::Vector3;

/// SplitMix64: a tiny deterministic generator for perturbations.
pub struct Rng(pub u64);
impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [-1, 1].
    pub fn sym(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
}

/// Positions plus a random perturbation of amplitude `amp` per coordinate.
pub fn perturbed(x: &[f64], amp: f64, seed: u64) -> Vec<f64> {
    let mut r = Rng(seed);
    x.iter().map(|v| v + amp * r.sym()).collect()
}

/// A random direction of unit max-norm.
pub fn direction(n: usize, seed: u64) -> Vec<f64> {
    let mut r = Rng(seed ^ 0xDEAD_BEEF);
    (0..n).map(|_| r.sym()).collect()
}

/// An icosphere whose facets with centroid `z > z0` are solid, with the solid's flat reference the
/// orthographic projection onto the plane `z = z0` (as in SI step 1, "orthographic projection").
pub fn capped_sphere(subdivisions: u32, z0: f64) -> (Surface, Vec<Vector3<f64>>) {
    let s = mesh::icosphere(subdivisions).unwrap();
    let p = s.positions().to_vec();
    let regions: Vec<Region> = s
        .triangles()
        .iter()
        .map(|t| {
            let z = t.iter().map(|&v| p[v as usize].z).sum::<f64>() / 3.0;
            if z > z0 {
                Region::Solid
            } else {
                Region::Fluid
            }
        })
        .collect();
    let s = Surface::new(p.clone(), s.triangles().to_vec(), regions).unwrap();
    let reference = p.iter().map(|q| Vector3::new(q.x, q.y, z0)).collect();
    (s, reference)
}

/// The [`elastic::Model`] of [`capped_sphere`]`(subdivisions, z0)` with `parameters`, and the
/// mesh's positions as a flat coordinate vector.
pub fn capped_model(
    subdivisions: u32,
    z0: f64,
    parameters: &elastic::Parameters,
) -> (Surface, elastic::Model, Vec<f64>) {
    let (s, reference) = capped_sphere(subdivisions, z0);
    let m = elastic::Model::new(&s, &reference, parameters).unwrap();
    let x = flatten(s.positions());
    (s, m, x)
}

pub fn flat(s: &Surface) -> Vec<f64> {
    flatten(s.positions())
}

/// Max over components of |g_fd − g| / max|g|, with central differences of step `h`.
pub fn gradient_error(f: &dyn Functional, x: &[f64], h: f64) -> f64 {
    let mut g = vec![0.0; x.len()];
    f.value_gradient(x, &mut g).unwrap();
    let scale = g.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let mut xp = x.to_vec();
    let mut worst = 0.0f64;
    for i in 0..x.len() {
        xp[i] = x[i] + h;
        let ep = f.value(&xp).unwrap();
        xp[i] = x[i] - h;
        let em = f.value(&xp).unwrap();
        xp[i] = x[i];
        let fd = (ep - em) / (2.0 * h);
        worst = worst.max((fd - g[i]).abs() / scale);
    }
    worst
}

/// |H v − (g(x + h v) − g(x − h v))/2h| / |H v| (max norms), Hessian assembled through the pattern.
pub fn hessian_vector_error(f: &dyn Functional, x: &[f64], v: &[f64], h: f64) -> f64 {
    let n = f.n_vertices();
    let pattern = HessianPattern::new(n, &[f]).unwrap();
    let mut values = pattern.zeros();
    f.add_hessian(x, &mut pattern.sink(0, 1.0, &mut values).unwrap())
        .unwrap();
    let mut hv = vec![0.0; x.len()];
    pattern.symmetric_matvec(&values, v, &mut hv);
    let xp: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + h * b).collect();
    let xm: Vec<f64> = x.iter().zip(v).map(|(a, b)| a - h * b).collect();
    let mut gp = vec![0.0; x.len()];
    let mut gm = vec![0.0; x.len()];
    f.value_gradient(&xp, &mut gp).unwrap();
    f.value_gradient(&xm, &mut gm).unwrap();
    let scale = hv.iter().fold(0.0f64, |m, a| m.max(a.abs())).max(1e-300);
    hv.iter()
        .zip(gp.iter().zip(&gm))
        .map(|(a, (p, m))| ((p - m) / (2.0 * h) - a).abs() / scale)
        .fold(0.0, f64::max)
}
