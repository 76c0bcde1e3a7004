//! Bending energy `(B/2)∫(2H)² dA` (eqs M2, M3; discretised as S6A/S6B) summed over vertex stars.
//!
//! **Normalisation.** Our energy is `B Σ_v e_v` with `e_v` from [`StarKind`]; for
//! [`StarKind::StarPerp`] this is **2B times** Surface Evolver's `star_perp_sq_mean_curvature`
//! value `Σ_v h_v² A_v/3` (which tends to `4π` on a sphere), so a sphere gives `8πB`, the
//! continuum value of `(B/2)∫(2H)² dA`. Eq S6A/S6B as printed (`B Σ h² A/3`) are therefore half of
//! ours; the factor moves every bending-versus-line-energy balance.
//!
//! **Exact Hessian.** With `e_v = e(F_v, N_v, A_v)` and the star sums linear in per-facet pieces,
//! `∇²E = B Σ_v J_vᵀ ∇²e J_v + B Σ_f ∇²φ_f`, where `J_v` is the 7-row Jacobian of `(F_v, N_v, A_v)`
//! over the star's vertices and `φ_f` is the facet adjoint ([`facet_adjoint`](crate::kernels::star::facet_adjoint)) weighted with
//! `(∂e/∂F, ∂e/∂N, ∂e/∂A)` of its three vertices. The per-facet first and second derivatives are
//! derived by hand through the bilinear area vector `u` ([`facet_hessians`]) and checked against
//! forward-mode dual numbers of the generic kernels (`facet_star_terms`, `facet_adjoint`,
//! `vertex_energy`).

use crate::error::{ElasticError, Result};
use crate::functional::{check_facets, check_len, finite, finite_block, Functional};
use crate::kernels::star::{
    facet_adjoint_gradient, vertex_energy_gradient, vertex_energy_hessian, StarKind,
};
use crate::kernels::{facet, facet_hessians, psd};
use crate::pattern::{HessianSink, Stencils};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::sync::Mutex;

/// Meshes with at least this many facets evaluate value and gradient with rayon (see
/// [`BendingEnergy::with_parallel`]).
pub const PARALLEL_MIN_FACETS: usize = 4096;

/// Largest closed star (vertex count) whose Hessian is computed on the pool (stack scratch).
const MAX_PARALLEL_STAR: usize = 16;

/// Elements per block of the parallel Hessian: computed on the pool, then scattered in order.
const HESSIAN_BLOCK: usize = 1024;

/// One facet incident on a vertex: which facet, the vertex's position in it, and the star-local
/// indices of the facet's three vertices.
#[derive(Debug, Clone, Copy)]
struct Incidence {
    facet: u32,
    role: u8,
    local: [u16; 3],
}

/// Star sums and partial derivatives of one vertex.
#[derive(Debug, Clone, Copy, Default)]
struct VertexState {
    f: Vector3<f64>,
    n: Vector3<f64>,
    a: f64,
    energy: f64,
    lambda: Vector3<f64>,
    mu: Vector3<f64>,
    alpha: f64,
}

/// One facet's contributions to the star sums of its three vertices: `F^{(r)}`, `u/6`, `A_f`.
#[derive(Debug, Clone, Copy, Default)]
struct FacetTerms {
    f: [Vector3<f64>; 3],
    n: Vector3<f64>,
    a: f64,
}

#[derive(Debug, Default)]
struct Scratch {
    vs: Vec<VertexState>,
    ft: Vec<FacetTerms>,
    fg: Vec<[Vector3<f64>; 3]>,
    jac: Vec<f64>,
    tmp: Vec<f64>,
    local: Vec<f64>,
    hbuf: Vec<f64>,
}

/// Bending energy over all vertex stars of a mesh, star_perp or cotangent discretisation.
///
/// ```
/// use elastic::{BendingEnergy, Functional, StarKind};
/// // regular octahedron: every vertex star is symmetric
/// let facets = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
/// let x = [1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0];
/// let b = BendingEnergy::new(StarKind::StarPerp, 1.0, 6, &facets).unwrap();
/// let e = b.value(&x).unwrap();
/// assert!(e > 0.0 && e.is_finite());
/// ```
#[derive(Debug)]
pub struct BendingEnergy {
    kind: StarKind,
    modulus: f64,
    n_vertices: usize,
    facets: Vec<[u32; 3]>,
    star_ptr: Vec<usize>,
    star_vertices: Vec<u32>,
    inc_ptr: Vec<usize>,
    inc: Vec<Incidence>,
    max_star: usize,
    parallel: bool,
    scratch: Mutex<Scratch>,
}

impl BendingEnergy {
    /// Bending modulus `modulus` (`B ≥ 0`) over the closed surface `facets` (all facets, outward).
    pub fn new(
        kind: StarKind,
        modulus: f64,
        n_vertices: usize,
        facets: &[[u32; 3]],
    ) -> Result<Self> {
        if !(modulus.is_finite() && modulus >= 0.0) {
            return Err(ElasticError::Parameter {
                name: "bending_modulus",
                value: modulus,
                valid: "finite and >= 0",
            });
        }
        check_facets(facets, n_vertices)?;
        let mut count = vec![0usize; n_vertices + 1];
        for f in facets {
            for &v in f {
                count[v as usize + 1] += 1;
            }
        }
        for i in 0..n_vertices {
            count[i + 1] += count[i];
        }
        let inc_ptr = count.clone();
        let mut fill = count;
        let mut raw = vec![(0u32, 0u8); inc_ptr[n_vertices]];
        for (fi, f) in facets.iter().enumerate() {
            for (r, &v) in f.iter().enumerate() {
                raw[fill[v as usize]] = (fi as u32, r as u8);
                fill[v as usize] += 1;
            }
        }
        let mut star_ptr = vec![0usize];
        let mut star_vertices = Vec::new();
        let mut inc = Vec::with_capacity(raw.len());
        let mut max_star = 1;
        for v in 0..n_vertices {
            let start = star_vertices.len();
            star_vertices.push(v as u32);
            for &(fi, _) in &raw[inc_ptr[v]..inc_ptr[v + 1]] {
                for &w in &facets[fi as usize] {
                    if !star_vertices[start..].contains(&w) {
                        star_vertices.push(w);
                    }
                }
            }
            let star = &star_vertices[start..];
            max_star = max_star.max(star.len());
            for &(fi, r) in &raw[inc_ptr[v]..inc_ptr[v + 1]] {
                let f = facets[fi as usize];
                let local = f.map(|w| star.iter().position(|&s| s == w).expect("in star") as u16);
                inc.push(Incidence {
                    facet: fi,
                    role: r,
                    local,
                });
            }
            star_ptr.push(star_vertices.len());
        }
        let n = n_vertices;
        let d = 3 * max_star;
        let scratch = Scratch {
            vs: vec![VertexState::default(); n],
            ft: vec![FacetTerms::default(); facets.len()],
            fg: vec![[Vector3::zeros(); 3]; facets.len()],
            jac: vec![0.0; 7 * d],
            tmp: vec![0.0; 7 * d],
            local: vec![0.0; d * d],
            hbuf: Vec::new(),
        };
        Ok(Self {
            kind,
            modulus,
            n_vertices,
            facets: facets.to_vec(),
            star_ptr,
            star_vertices,
            inc_ptr,
            inc,
            max_star,
            parallel: facets.len() >= PARALLEL_MIN_FACETS,
            scratch: Mutex::new(scratch),
        })
    }

    /// Run the facet and vertex sweeps of value and gradient, and the element computations of the
    /// Hessian, on rayon's thread pool (`true`) or on the calling thread (`false`). The default is
    /// parallel from [`PARALLEL_MIN_FACETS`] facets on; results are bitwise identical either way
    /// (every sum is sequential per vertex, Hessian blocks are scattered in element order). The
    /// parallel Hessian keeps a block buffer, sized on its first call.
    pub fn with_parallel(mut self, parallel: bool) -> Self {
        self.parallel = parallel;
        self
    }

    /// The discretisation.
    pub fn kind(&self) -> StarKind {
        self.kind
    }
    /// The bending modulus `B`.
    pub fn modulus(&self) -> f64 {
        self.modulus
    }
    /// The facets (all facets of the surface).
    pub fn facets(&self) -> &[[u32; 3]] {
        &self.facets
    }
    /// Vertices of the closed star of `v` (`v` first).
    pub fn star(&self, v: usize) -> &[u32] {
        &self.star_vertices[self.star_ptr[v]..self.star_ptr[v + 1]]
    }
    /// Largest number of vertices in a closed star.
    pub fn max_star(&self) -> usize {
        self.max_star
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Scratch> {
        self.scratch.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Star sums `(F, N, A)` per vertex, then `e_v` and its partials; returns `Σ e_v` (per unit B).
    fn accumulate(&self, x: &[f64], s: &mut Scratch) -> f64 {
        let facet_pass = |(t, &f): (&mut FacetTerms, &[u32; 3])| {
            let p = facet::gather(x, f);
            let p0 = Vector3::new(p[0], p[1], p[2]);
            let p1 = Vector3::new(p[3], p[4], p[5]);
            let p2 = Vector3::new(p[6], p[7], p[8]);
            let u = (p1 - p0).cross(&(p2 - p0));
            let norm = u.norm();
            let half_n = u * (0.5 / norm);
            t.f = [
                half_n.cross(&(p2 - p1)),
                half_n.cross(&(p0 - p2)),
                half_n.cross(&(p1 - p0)),
            ];
            t.n = u / 6.0;
            t.a = 0.5 * norm;
        };
        let ft = &mut s.ft;
        if self.parallel {
            ft.par_iter_mut()
                .zip(self.facets.par_iter())
                .for_each(facet_pass);
        } else {
            ft.iter_mut().zip(self.facets.iter()).for_each(facet_pass);
        }
        let ft = &s.ft;
        let vertex_pass = |(v, st): (usize, &mut VertexState)| {
            let mut w = VertexState::default();
            let incs = &self.inc[self.inc_ptr[v]..self.inc_ptr[v + 1]];
            for inc in incs {
                let t = &ft[inc.facet as usize];
                w.f += t.f[inc.role as usize];
                w.n += t.n;
                w.a += t.a;
            }
            if !incs.is_empty() {
                let (e, l, m, a) = vertex_energy_gradient(self.kind, &w.f, &w.n, w.a);
                w.energy = e;
                w.lambda = l;
                w.mu = m;
                w.alpha = a;
            }
            *st = w;
        };
        if self.parallel {
            s.vs.par_iter_mut().enumerate().for_each(vertex_pass);
        } else {
            s.vs.iter_mut().enumerate().for_each(vertex_pass);
        }
        // sequential sum: reproducible to the last bit whatever the thread count
        s.vs.iter().map(|w| w.energy).sum()
    }

    /// Energy of each vertex star, `B e_v`, into `out` (length `n_vertices`). Summing gives the
    /// energy; dividing by the vertex area `A_v/3` gives the density `(B/2)(2H)²`.
    pub fn vertex_energies(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        let mut s = self.lock();
        self.accumulate(x, &mut s);
        for (o, w) in out.iter_mut().zip(&s.vs) {
            *o = self.modulus * w.energy;
        }
        Ok(())
    }

    /// Star areas `A_v` (sum of incident facet areas) at `x`.
    pub fn star_areas(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        let mut s = self.lock();
        self.accumulate(x, &mut s);
        out.iter_mut().zip(&s.vs).for_each(|(o, w)| *o = w.a);
        Ok(())
    }

    /// Per-vertex mean curvature `h` of the discretisation: star_perp `h = ½ F·N/N·N`; cotangent
    /// `h = ½ |F|/(A/3)` signed by `F·N`.
    pub fn mean_curvatures(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        let mut s = self.lock();
        self.accumulate(x, &mut s);
        for (v, o) in out.iter_mut().enumerate() {
            let (f, n) = (s.vs[v].f, s.vs[v].n);
            *o = match self.kind {
                StarKind::StarPerp => 0.5 * f.dot(&n) / n.norm_squared(),
                StarKind::Cotangent => 1.5 * f.norm() / s.vs[v].a * f.dot(&n).signum(),
            };
        }
        Ok(())
    }
}

impl Functional for BendingEnergy {
    fn name(&self) -> &str {
        match self.kind {
            StarKind::StarPerp => "bending",
            StarKind::Cotangent => "bending_cotangent",
        }
    }
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }
    fn value(&self, x: &[f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        let mut s = self.lock();
        let e = self.accumulate(x, &mut s);
        finite(self.name(), self.modulus * e)
    }
    fn add_gradient(&self, x: &[f64], scale: f64, grad: &mut [f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        check_len("gradient", grad, self.n_vertices)?;
        let mut guard = self.lock();
        let s = &mut *guard;
        let e = finite(self.name(), self.modulus * self.accumulate(x, s))?;
        let sc = scale * self.modulus;
        let vs = &s.vs;
        let facet_pass = |(g, &f): (&mut [Vector3<f64>; 3], &[u32; 3])| {
            let [a, b, c] = f.map(|v| &vs[v as usize]);
            let lambda = [a.lambda, b.lambda, c.lambda];
            *g = facet_adjoint_gradient(
                &facet::gather(x, f),
                &lambda,
                &(a.mu + b.mu + c.mu),
                a.alpha + b.alpha + c.alpha,
            );
        };
        if self.parallel {
            s.fg.par_iter_mut()
                .zip(self.facets.par_iter())
                .for_each(facet_pass);
        } else {
            s.fg.iter_mut().zip(self.facets.iter()).for_each(facet_pass);
        }
        let fg = &s.fg;
        let gather = |(v, out): (usize, &mut [f64])| {
            let mut acc = Vector3::zeros();
            for inc in &self.inc[self.inc_ptr[v]..self.inc_ptr[v + 1]] {
                acc += fg[inc.facet as usize][inc.role as usize];
            }
            out[0] += sc * acc.x;
            out[1] += sc * acc.y;
            out[2] += sc * acc.z;
        };
        if self.parallel {
            grad.par_chunks_mut(3).enumerate().for_each(gather);
        } else {
            grad.chunks_mut(3).enumerate().for_each(gather);
        }
        Ok(e)
    }
    /// Elements: the closed star of every vertex (`n_vertices` elements), then every facet.
    fn stencils(&self, out: &mut Stencils) {
        for v in 0..self.n_vertices {
            out.push(self.star(v));
        }
        for f in &self.facets {
            out.push(f);
        }
    }
    fn add_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        self.add_star_hessians(x, sink, false)
    }
    /// The Hessian with `∇²e` of every vertex energy (7 × 7, in the star sums F, N, A) and the
    /// adjoint Hessian of every facet (9 × 9) projected onto the positive semidefinite cone
    /// ([`psd`]): `Σ_v J_vᵀ P(∇²e_v) J_v + Σ_f P(B ∇²φ_f)`, positive
    /// semidefinite. Its negative curvature, which the exact Hessian has at the finest vertices
    /// of a graded mesh far from equilibrium (the inertia-control shift of `minimize` then grows
    /// like 1/h⁴), is gone.
    ///
    /// ```
    /// use elastic::{BendingEnergy, Functional, HessianPattern, StarKind};
    /// let s = mesh::icosphere(1).unwrap();
    /// let mut x = elastic::flatten(s.positions());
    /// for (i, v) in x.iter_mut().enumerate() {
    ///     *v *= 1.0 + 0.2 * ((i as f64) * 0.7).sin(); // a bumpy sphere
    /// }
    /// let b = BendingEnergy::new(StarKind::StarPerp, 1.0, s.n_vertices(), s.triangles()).unwrap();
    /// let pattern = HessianPattern::new(s.n_vertices(), &[&b]).unwrap();
    /// let lowest = |convexified: bool| {
    ///     let mut h = pattern.zeros();
    ///     let mut sink = pattern.sink(0, 1.0, &mut h).unwrap();
    ///     if convexified {
    ///         b.add_convexified_hessian(&x, &mut sink).unwrap();
    ///     } else {
    ///         b.add_hessian(&x, &mut sink).unwrap();
    ///     }
    ///     let n = pattern.dim();
    ///     let dense = nalgebra::DMatrix::from_row_slice(n, n, &pattern.to_dense(&h));
    ///     dense.symmetric_eigenvalues().min()
    /// };
    /// assert!(lowest(false) < -1e-3); // the exact Hessian is indefinite here ...
    /// assert!(lowest(true) > -1e-9); // ... the convexified one is not
    /// ```
    fn add_convexified_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        self.add_star_hessians(x, sink, true)
    }
}

impl BendingEnergy {
    fn add_star_hessians(
        &self,
        x: &[f64],
        sink: &mut HessianSink<'_>,
        convexified: bool,
    ) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        let mut guard = self.lock();
        let s = &mut *guard;
        finite(self.name(), self.accumulate(x, s))?;
        let vs = &s.vs;
        let parallel = self.parallel && self.max_star <= MAX_PARALLEL_STAR;
        // J_vᵀ ∇²e J_v per star (J_v: 7 × 3m Jacobian of the star sums (F, N, A))
        if parallel {
            // blocks of stars computed on the pool into a buffer, then scattered in order
            let stride = 9 * self.max_star * self.max_star;
            s.hbuf.resize(HESSIAN_BLOCK * stride.max(81), 0.0);
            for start in (0..self.n_vertices).step_by(HESSIAN_BLOCK) {
                let end = (start + HESSIAN_BLOCK).min(self.n_vertices);
                let want: Vec<bool> = (start..end).map(|v| sink.wants(v)).collect();
                let buf = &mut s.hbuf[..(end - start) * stride];
                buf.par_chunks_mut(stride)
                    .enumerate()
                    .filter(|(k, _)| want[*k])
                    .for_each(|(k, local)| {
                        let mut jac = [0.0; 21 * MAX_PARALLEL_STAR];
                        let mut tmp = [0.0; 21 * MAX_PARALLEL_STAR];
                        self.star_hessian(x, vs, start + k, convexified, &mut jac, &mut tmp, local);
                    });
                for (k, local) in buf.chunks(stride).enumerate() {
                    if !want[k] {
                        continue;
                    }
                    let v = start + k;
                    let d = 3 * (self.star_ptr[v + 1] - self.star_ptr[v]);
                    finite_block(self.name(), &local[..d * d])?;
                    sink.add(v, &local[..d * d]);
                }
            }
        } else {
            for v in 0..self.n_vertices {
                if !sink.wants(v) {
                    continue;
                }
                let d = 3 * (self.star_ptr[v + 1] - self.star_ptr[v]);
                self.star_hessian(x, vs, v, convexified, &mut s.jac, &mut s.tmp, &mut s.local);
                finite_block(self.name(), &s.local[..d * d])?;
                sink.add(v, &s.local[..d * d]);
            }
        }
        // second-order part: Hessian of the facet adjoints
        let nv = self.n_vertices;
        if parallel {
            for start in (0..self.facets.len()).step_by(HESSIAN_BLOCK) {
                let end = (start + HESSIAN_BLOCK).min(self.facets.len());
                let want: Vec<bool> = (start..end).map(|f| sink.wants(nv + f)).collect();
                let buf = &mut s.hbuf[..(end - start) * 81];
                buf.par_chunks_mut(81)
                    .enumerate()
                    .filter(|(k, _)| want[*k])
                    .for_each(|(k, out)| {
                        out.copy_from_slice(
                            self.adjoint_hessian(x, vs, start + k, convexified)
                                .as_slice(),
                        );
                    });
                for (k, h) in buf.chunks(81).enumerate() {
                    if !want[k] {
                        continue;
                    }
                    finite_block(self.name(), h)?;
                    sink.add(nv + start + k, h);
                }
            }
        } else {
            for fi in 0..self.facets.len() {
                if !sink.wants(nv + fi) {
                    continue;
                }
                let h = self.adjoint_hessian(x, vs, fi, convexified);
                finite_block(self.name(), h.as_slice())?;
                sink.add(nv + fi, h.as_slice());
            }
        }
        Ok(())
    }

    /// `B J_vᵀ ∇²e J_v` of the star of `v` into `local` (column-major, upper triangle), with
    /// scratch `jac`, `tmp` of at least `7 · 3m` entries.
    #[allow(clippy::too_many_arguments)]
    fn star_hessian(
        &self,
        x: &[f64],
        vs: &[VertexState],
        v: usize,
        convexified: bool,
        jac: &mut [f64],
        tmp: &mut [f64],
        local: &mut [f64],
    ) {
        let m = self.star_ptr[v + 1] - self.star_ptr[v];
        let d = 3 * m;
        let jac = &mut jac[..7 * d];
        jac.iter_mut().for_each(|j| *j = 0.0);
        for inc in &self.inc[self.inc_ptr[v]..self.inc_ptr[v + 1]] {
            let f = self.facets[inc.facet as usize];
            let jf = facet_hessians::star_terms_jacobian(&facet::gather(x, f), inc.role as usize);
            for (a, &l) in inc.local.iter().enumerate() {
                for k in 0..3 {
                    let col = 3 * l as usize + k;
                    for r in 0..7 {
                        jac[r * d + col] += jf[(r, 3 * a + k)];
                    }
                }
            }
        }
        let mut g = vertex_energy_hessian(self.kind, &vs[v].f, &vs[v].n, vs[v].a);
        if convexified {
            g = psd::psd_projection_7(&g);
        }
        // tmp = G J (7 × d)
        let tmp = &mut tmp[..7 * d];
        for r in 0..7 {
            for c in 0..d {
                let mut acc = 0.0;
                for q in 0..7 {
                    acc += g[(r, q)] * jac[q * d + c];
                }
                tmp[r * d + c] = acc;
            }
        }
        let b = self.modulus;
        let local = &mut local[..d * d];
        for c in 0..d {
            for r in 0..=c {
                let mut acc = 0.0;
                for q in 0..7 {
                    acc += jac[q * d + r] * tmp[q * d + c];
                }
                local[c * d + r] = b * acc;
            }
        }
    }

    /// `B ∇²φ_f` of facet `fi` (projected onto the positive semidefinite cone if `convexified`).
    fn adjoint_hessian(
        &self,
        x: &[f64],
        vs: &[VertexState],
        fi: usize,
        convexified: bool,
    ) -> facet_hessians::M9 {
        let f = self.facets[fi];
        let [i, j, k] = f.map(|v| &vs[v as usize]);
        let lambda = [i.lambda, j.lambda, k.lambda];
        let h = facet_hessians::star_adjoint(
            &facet::gather(x, f),
            &lambda,
            &(i.mu + j.mu + k.mu),
            i.alpha + j.alpha + k.alpha,
        ) * self.modulus;
        if convexified {
            psd::psd_projection_9(&h)
        } else {
            h
        }
    }
}
