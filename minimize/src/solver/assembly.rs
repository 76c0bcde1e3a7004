//! The once-per-topology part of a solve (free-coordinate map, Hessian pattern,
//! scatter maps) and the per-iteration refills of gradients and Hessian values in
//! the reduced (free) coordinates.

use crate::error::MinimizeError;
use crate::solver::function::FunctionError;
use crate::solver::pattern::{SymmetricPattern, DROPPED};
use crate::solver::problem::Problem;

/// Structure of a problem as seen by a workspace; a run checks it has not changed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Shape {
    dim: usize,
    terms: usize,
    constraints: usize,
    fixed: Vec<bool>,
    frames: bool,
}

impl Shape {
    pub(crate) fn of(problem: &Problem) -> Self {
        Self {
            dim: problem.dim(),
            terms: problem.terms().len(),
            constraints: problem.constraints().len(),
            fixed: problem.fixed().to_vec(),
            frames: problem.step_frames().is_some(),
        }
    }
}

pub(crate) struct Assembly {
    pub(crate) shape: Shape,
    /// Reduced index → full index.
    pub(crate) free: Vec<usize>,
    /// Full index → reduced index, or `DROPPED`.
    reduced_of: Vec<usize>,
    pub(crate) pattern: SymmetricPattern,
    term_maps: Vec<Vec<usize>>,
    constraint_maps: Vec<Vec<usize>>,
    /// Orbit weights of each term's and constraint's Hessian elements under the step
    /// frames' symmetry (`None`: all elements assembled).
    term_weights: Vec<Option<Vec<f64>>>,
    constraint_weights: Vec<Option<Vec<f64>>>,
    scratch_hessian: Vec<f64>,
    scratch_gradient: Vec<f64>,
    pub(crate) metric: Vec<f64>,
    /// Per-vertex step frames (normal-only fluid steps), if the problem has them.
    frames: Option<FrameMap>,
}

/// Step directions per vertex: the reduced step s maps to x\_v += B\_v s\_v, with B\_v the
/// first `dims[v]` columns of a 3 × 3 frame recomputed from x every iteration.
struct FrameMap {
    dims: Vec<usize>,
    offsets: Vec<usize>,
    b: Vec<[f64; 9]>,
    full_pattern: SymmetricPattern,
    full_values: Vec<f64>,
    full_metric: Vec<f64>,
    /// For each full entry between different vertices: start of its k\_u·k\_w reduced slots.
    entry_ptr: Vec<usize>,
    entry_slots: Vec<usize>,
    /// 2 where a full off-diagonal entry lands on a reduced diagonal, else 1.
    entry_factor: Vec<f64>,
    /// Lower-triangle reduced slots of each vertex's own block (k(k+1)/2 each).
    block_ptr: Vec<usize>,
    block_slots: Vec<usize>,
    blocks: Vec<[f64; 9]>,
}

impl Assembly {
    pub(crate) fn new(problem: &Problem) -> Result<Self, MinimizeError> {
        let dim = problem.dim();
        let mut free = Vec::new();
        let mut reduced_of = vec![DROPPED; dim];
        for (i, f) in problem.fixed().iter().enumerate() {
            if !f {
                reduced_of[i] = free.len();
                free.push(i);
            }
        }
        let n = free.len();
        let mut patterns = Vec::new();
        let mut max_len = 0;
        let named = problem
            .terms()
            .iter()
            .map(|t| (&t.name, &t.function))
            .chain(problem.constraints().iter().map(|c| (&c.name, &c.function)));
        for (name, f) in named {
            let p = f.hessian_pattern();
            if let Some(&(i, j)) = p.iter().find(|(i, j)| *i >= dim || *j >= dim) {
                return Err(MinimizeError::BadFunction {
                    name: name.clone(),
                    reason: format!("Hessian entry ({i}, {j}) outside dimension {dim}"),
                });
            }
            max_len = max_len.max(p.len());
            patterns.push(p);
        }
        let entries = patterns.iter().flatten().filter_map(|&(i, j)| {
            let (ri, rj) = (reduced_of[i], reduced_of[j]);
            (ri != DROPPED && rj != DROPPED).then_some((ri, rj))
        });
        let pattern = SymmetricPattern::new(n, entries);
        let mut maps: Vec<Vec<usize>> = patterns
            .iter()
            .map(|p| {
                p.iter()
                    .map(|&(i, j)| {
                        let (ri, rj) = (reduced_of[i], reduced_of[j]);
                        if ri == DROPPED || rj == DROPPED {
                            DROPPED
                        } else {
                            pattern.slot(ri, rj).expect("entry is in the union pattern")
                        }
                    })
                    .collect()
            })
            .collect();
        let constraint_maps = maps.split_off(problem.terms().len());
        let images = problem.step_frames().and_then(|f| f.symmetry_images());
        let weights_of = |f: &dyn crate::SmoothFunction| {
            images
                .as_ref()
                .and_then(|im| orbit_weights(&f.hessian_elements()?, im))
        };
        let term_weights = problem
            .terms()
            .iter()
            .map(|t| weights_of(t.function.as_ref()))
            .collect();
        let constraint_weights = problem
            .constraints()
            .iter()
            .map(|c| weights_of(c.function.as_ref()))
            .collect();
        let metric: Vec<f64> = free.iter().map(|&i| problem.metric()[i]).collect();
        let (pattern, metric, frames) = match problem.step_frames() {
            None => (pattern, metric, None),
            Some(f) => {
                let (p, fm) = FrameMap::new(f.dims(), f.owners(), pattern, metric, dim)?;
                let m = vec![0.0; p.n()];
                (p, m, Some(fm))
            }
        };
        Ok(Self {
            shape: Shape::of(problem),
            free,
            reduced_of,
            pattern,
            term_maps: maps,
            constraint_maps,
            term_weights,
            constraint_weights,
            scratch_hessian: vec![0.0; max_len],
            scratch_gradient: vec![0.0; dim],
            metric,
            frames,
        })
    }

    /// Recomputes the step frames at `x` (no-op without frames) and the reduced metric.
    pub(crate) fn update_frames(&mut self, problem: &Problem, x: &[f64]) {
        let (Some(fm), Some(sf)) = (self.frames.as_mut(), problem.step_frames()) else {
            return;
        };
        sf.frames(x, &mut fm.b);
        self.metric.fill(0.0);
        for (v, &k) in fm.dims.iter().enumerate() {
            for p in 0..k {
                let mut m = 0.0;
                for a in 0..3 {
                    m += fm.b[v][3 * p + a].powi(2) * fm.full_metric[3 * v + a];
                }
                self.metric[fm.offsets[v] + p] += m;
            }
        }
    }

    pub(crate) fn n(&self) -> usize {
        self.pattern.n()
    }

    /// Writes reduced `d` into full `x` as x += alpha·T d (T: free coordinates or frames).
    pub(crate) fn axpy_full(&self, x: &mut [f64], alpha: f64, d: &[f64]) {
        if let Some(fm) = &self.frames {
            for (v, &k) in fm.dims.iter().enumerate() {
                for p in 0..k {
                    let s = alpha * d[fm.offsets[v] + p];
                    for a in 0..3 {
                        x[3 * v + a] += fm.b[v][3 * p + a] * s;
                    }
                }
            }
            return;
        }
        for (k, &i) in self.free.iter().enumerate() {
            x[i] += alpha * d[k];
        }
    }

    /// out = Tᵀ full (full gradient → reduced).
    fn gather(&self, full: &[f64], out: &mut [f64], scale: f64, add: bool) {
        if let Some(fm) = &self.frames {
            if !add {
                out.fill(0.0);
            }
            // Members of an orbit add into their representative's coordinates.
            for (v, &k) in fm.dims.iter().enumerate() {
                for p in 0..k {
                    let mut s = 0.0;
                    for a in 0..3 {
                        s += fm.b[v][3 * p + a] * full[3 * v + a];
                    }
                    out[fm.offsets[v] + p] += scale * s;
                }
            }
            return;
        }
        for (k, &i) in self.free.iter().enumerate() {
            out[k] = if add {
                out[k] + scale * full[i]
            } else {
                scale * full[i]
            };
        }
    }

    /// Reduced → full vector with zeros in the fixed coordinates.
    pub(crate) fn to_full(&self, d: &[f64], dim: usize) -> Vec<f64> {
        let mut out = vec![0.0; dim];
        self.axpy_full(&mut out, 1.0, d);
        out
    }

    #[allow(dead_code)]
    pub(crate) fn reduced_index(&self, full: usize) -> Option<usize> {
        let r = self.reduced_of[full];
        (r != DROPPED).then_some(r)
    }

    /// Reduced gradient of the energy, ∇E, into `g` (length n).
    pub(crate) fn energy_gradient(
        &mut self,
        problem: &Problem,
        x: &[f64],
        g: &mut [f64],
    ) -> Result<(), FunctionError> {
        g.fill(0.0);
        let mut scratch = std::mem::take(&mut self.scratch_gradient);
        let mut result = Ok(());
        for t in problem.terms() {
            if t.weight == 0.0 {
                continue;
            }
            result = t.gradient(x, &mut scratch);
            if result.is_err() {
                break;
            }
            self.gather(&scratch, g, t.weight, true);
        }
        self.scratch_gradient = scratch;
        result
    }

    /// Constraint residuals c\_k − target\_k into `r`.
    pub(crate) fn constraint_residuals(
        &self,
        problem: &Problem,
        x: &[f64],
        r: &mut [f64],
    ) -> Result<(), FunctionError> {
        for (c, r) in problem.constraints().iter().zip(r.iter_mut()) {
            *r = c.value(x)? - c.target;
        }
        Ok(())
    }

    /// Reduced constraint gradients, one row per constraint.
    pub(crate) fn constraint_gradients(
        &mut self,
        problem: &Problem,
        x: &[f64],
        rows: &mut [Vec<f64>],
    ) -> Result<(), FunctionError> {
        let mut scratch = std::mem::take(&mut self.scratch_gradient);
        let mut result = Ok(());
        for (c, row) in problem.constraints().iter().zip(rows.iter_mut()) {
            result = c.gradient(x, &mut scratch);
            if result.is_err() {
                break;
            }
            self.gather(&scratch, row, 1.0, false);
        }
        self.scratch_gradient = scratch;
        result
    }

    /// Hessian of the Lagrangian Σ w ∇²E\_t + Σ\_k ν\_k ∇²c\_k into `values` (pattern order); with
    /// `convexified`, the energy terms contribute their convexified Hessians
    /// ([`crate::SmoothFunction::convexified_hessian_values`]) and the constraints their exact ones.
    pub(crate) fn lagrangian_hessian(
        &mut self,
        problem: &Problem,
        x: &[f64],
        nu: &[f64],
        convexified: bool,
        values: &mut [f64],
    ) -> Result<(), FunctionError> {
        let mut frames = self.frames.take();
        let target: &mut [f64] = match frames.as_mut() {
            Some(fm) => &mut fm.full_values,
            None => values,
        };
        target.fill(0.0);
        let weighted = problem
            .terms()
            .iter()
            .map(|t| (t.weight, &t.name, &t.function, convexified))
            .zip(self.term_maps.iter().zip(&self.term_weights))
            .chain(
                problem
                    .constraints()
                    .iter()
                    .zip(nu)
                    .map(|(c, &n)| (n, &c.name, &c.function, false))
                    .zip(self.constraint_maps.iter().zip(&self.constraint_weights)),
            );
        let mut result = Ok(());
        for ((w, name, f, convex), (map, orbit)) in weighted {
            if w == 0.0 || map.is_empty() {
                continue;
            }
            let h = &mut self.scratch_hessian[..map.len()];
            let filled = match (orbit, convex) {
                (Some(weights), false) => f.weighted_hessian_values(x, weights, h),
                (Some(weights), true) => f.weighted_convexified_hessian_values(x, weights, h),
                (None, false) => f.hessian_values(x, h),
                (None, true) => f.convexified_hessian_values(x, h),
            };
            if let Err(e) = filled {
                result = Err(FunctionError::new(name, e));
                break;
            }
            for (&slot, &v) in map.iter().zip(h.iter()) {
                if slot != DROPPED {
                    target[slot] += w * v;
                }
            }
        }
        if let Some(fm) = frames.as_mut() {
            if result.is_ok() {
                fm.transform(values);
            }
        }
        self.frames = frames;
        result
    }
}

/// One element per orbit of the symmetry `images` (`images[g][v]`: the image of vertex v
/// under group element g ≠ identity) carries the orbit's size as its weight, the others 0.
/// The representative is the orbit's lowest element index. `None` if some element's image is
/// not an element, or two elements have the same vertex set (then the orbits are not
/// determined by the vertex sets and everything is assembled).
///
/// At a symmetric x with symmetric step frames T, Tᵀ H\_{ge} T = Tᵀ H\_e T for every element
/// e and group element g, so Σ\_e w\_e Tᵀ H\_e T is the reduced Hessian Tᵀ H T.
pub(crate) fn orbit_weights(elements: &[Vec<u32>], images: &[Vec<u32>]) -> Option<Vec<f64>> {
    use std::collections::HashMap;
    let key = |mut vs: Vec<u32>| {
        vs.sort_unstable();
        vs
    };
    let mut index: HashMap<Vec<u32>, usize> = HashMap::with_capacity(elements.len());
    for (e, vs) in elements.iter().enumerate() {
        if index.insert(key(vs.clone()), e).is_some() {
            return None;
        }
    }
    let mut weights = vec![f64::NAN; elements.len()];
    let mut members = Vec::with_capacity(images.len() + 1);
    for e in 0..elements.len() {
        if !weights[e].is_nan() {
            continue;
        }
        members.clear();
        members.push(e);
        for g in images {
            let image: Vec<u32> = elements[e]
                .iter()
                .map(|&v| g.get(v as usize).copied())
                .collect::<Option<_>>()?;
            let m = *index.get(&key(image))?;
            if !members.contains(&m) {
                members.push(m);
            }
        }
        let representative = *members.iter().min().expect("e is a member");
        for &m in &members {
            if !weights[m].is_nan() {
                // An element in two different orbits: not a group action.
                return None;
            }
            weights[m] = if m == representative {
                members.len() as f64
            } else {
                0.0
            };
        }
    }
    Some(weights)
}

impl FrameMap {
    fn new(
        dims: Vec<usize>,
        owners: Option<Vec<u32>>,
        full_pattern: SymmetricPattern,
        full_metric: Vec<f64>,
        dim: usize,
    ) -> Result<(SymmetricPattern, Self), MinimizeError> {
        if dims.len() * 3 != dim || full_pattern.n() != dim {
            return Err(MinimizeError::InvalidInput {
                field: "step frames",
                value: format!("{} vertices", dims.len()),
                expected: "one per 3 coordinates, and no fixed coordinates",
            });
        }
        if let Some(k) = dims.iter().find(|k| **k > 3) {
            return Err(MinimizeError::InvalidInput {
                field: "step frame dimension",
                value: k.to_string(),
                expected: "0 to 3",
            });
        }
        let owners: Vec<usize> = match owners {
            Some(o) => o.into_iter().map(|v| v as usize).collect(),
            None => (0..dims.len()).collect(),
        };
        if owners.len() != dims.len()
            || owners
                .iter()
                .enumerate()
                .any(|(v, &r)| r >= dims.len() || owners[r] != r || dims[r] != dims[v])
        {
            return Err(MinimizeError::InvalidInput {
                field: "step frame owners",
                value: format!("{} entries", owners.len()),
                expected: "one per vertex; each a representative (owner of itself) with the same frame dimension",
            });
        }
        // Reduced coordinates exist for representatives only; the other members of an
        // orbit write into their representative's.
        let mut offsets = vec![0; dims.len()];
        let mut n = 0;
        for (v, &k) in dims.iter().enumerate() {
            if owners[v] == v {
                offsets[v] = n;
                n += k;
            }
        }
        for v in 0..dims.len() {
            offsets[v] = offsets[owners[v]];
        }
        let (cp, ri) = (full_pattern.col_ptr(), full_pattern.row_idx());
        let mut pairs = Vec::new();
        for c in 0..dim {
            for &r in &ri[cp[c]..cp[c + 1]] {
                let (u, w) = (r / 3, c / 3);
                for p in 0..dims[u] {
                    for q in 0..dims[w] {
                        pairs.push((offsets[u] + p, offsets[w] + q));
                    }
                }
            }
        }
        let pattern = SymmetricPattern::new(n, pairs.into_iter());
        let mut entry_ptr = vec![0];
        let mut entry_slots = Vec::new();
        let mut entry_factor = Vec::new();
        for c in 0..dim {
            for &r in &ri[cp[c]..cp[c + 1]] {
                let (u, w) = (r / 3, c / 3);
                if u != w {
                    for p in 0..dims[u] {
                        for q in 0..dims[w] {
                            let (i, j) = (offsets[u] + p, offsets[w] + q);
                            let slot = pattern.slot(i, j).expect("reduced pair in pattern");
                            entry_slots.push(slot);
                            // A full off-diagonal entry stands for (r, c) and (c, r);
                            // landing on a reduced diagonal (two members of one orbit)
                            // both halves add to it.
                            entry_factor.push(if i == j { 2.0 } else { 1.0 });
                        }
                    }
                }
                entry_ptr.push(entry_slots.len());
            }
        }
        let mut block_ptr = vec![0];
        let mut block_slots = Vec::new();
        for (v, &k) in dims.iter().enumerate() {
            for p in 0..k {
                for q in 0..=p {
                    block_slots.push(
                        pattern
                            .slot(offsets[v] + p, offsets[v] + q)
                            .expect("block in pattern"),
                    );
                }
            }
            block_ptr.push(block_slots.len());
        }
        let nv = dims.len();
        let mut identity = [0.0; 9];
        identity[0] = 1.0;
        identity[4] = 1.0;
        identity[8] = 1.0;
        let nnz = full_pattern.nnz();
        Ok((
            pattern,
            Self {
                dims,
                offsets,
                b: vec![identity; nv],
                full_pattern,
                full_values: vec![0.0; nnz],
                full_metric,
                entry_ptr,
                entry_slots,
                entry_factor,
                block_ptr,
                block_slots,
                blocks: vec![[0.0; 9]; nv],
            },
        ))
    }

    /// Reduced Hessian Tᵀ H T from the full values.
    fn transform(&mut self, values: &mut [f64]) {
        values.fill(0.0);
        self.blocks.iter_mut().for_each(|b| *b = [0.0; 9]);
        let (cp, ri) = (self.full_pattern.col_ptr(), self.full_pattern.row_idx());
        let mut e = 0;
        for c in 0..cp.len() - 1 {
            for &r in &ri[cp[c]..cp[c + 1]] {
                let h = self.full_values[e];
                if h == 0.0 {
                    // Most entries are zero when only one element per orbit is assembled.
                    e += 1;
                    continue;
                }
                let (u, a, w, b) = (r / 3, r % 3, c / 3, c % 3);
                if u == w {
                    let blk = &mut self.blocks[u];
                    blk[3 * a + b] += h;
                    if a != b {
                        blk[3 * b + a] += h;
                    }
                } else {
                    let range = self.entry_ptr[e]..self.entry_ptr[e + 1];
                    let slots = &self.entry_slots[range.clone()];
                    let factors = &self.entry_factor[range];
                    let (bu, bw) = (&self.b[u], &self.b[w]);
                    let kw = self.dims[w];
                    for p in 0..self.dims[u] {
                        for q in 0..kw {
                            let k = p * kw + q;
                            values[slots[k]] += factors[k] * h * bu[3 * p + a] * bw[3 * q + b];
                        }
                    }
                }
                e += 1;
            }
        }
        for (v, &k) in self.dims.iter().enumerate() {
            let (blk, bv) = (&self.blocks[v], &self.b[v]);
            let slots = &self.block_slots[self.block_ptr[v]..self.block_ptr[v + 1]];
            let mut s = 0;
            for p in 0..k {
                for q in 0..=p {
                    let mut acc = 0.0;
                    for a in 0..3 {
                        for b in 0..3 {
                            acc += bv[3 * p + a] * blk[3 * a + b] * bv[3 * q + b];
                        }
                    }
                    values[slots[s]] += acc;
                    s += 1;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_weights_count_every_element_once() {
        // A square's four corners under x -> -x (0<->1, 2<->3): the edges {0,1} and {2,3} are
        // their own images, {0,2} and {1,3} form one orbit.
        let images = vec![vec![1, 0, 3, 2]];
        let elements = vec![vec![0, 1], vec![0, 2], vec![1, 3], vec![2, 3]];
        let w = orbit_weights(&elements, &images).unwrap();
        assert_eq!(w, vec![1.0, 2.0, 0.0, 1.0]);
        // An element whose image is not an element: no weights (assemble everything).
        assert!(orbit_weights(&[vec![0, 2]], &images).is_none());
        // Two elements with the same vertex set: orbits are not determined.
        assert!(orbit_weights(&[vec![0, 1], vec![1, 0]], &images).is_none());
    }

    // A test of the assembly on the vesicle domain's symmetric problems.
    #[cfg(feature = "vesicle")]
    #[test]
    fn one_element_per_orbit_gives_the_whole_reduced_hessian() {
        use crate::vesicle::{StepMode, VesicleProblem};
        // Mirror-reduced and half-turn-reduced composite vesicles at a
        // symmetric, non-trivial state: the reduced Lagrangian Hessian assembled from one
        // element per orbit (weighted by the orbit's size) equals the one assembled from every
        // element.
        let spec = mesh::CompositeSpec::new(2.1, 0.08, 600);
        let m = mesh::composite_vesicle(&spec).unwrap();
        let mut surface = m.surface.clone();
        surface
            .set_positions(&crate::vesicle::embedding::two_cap_embedding(&m, 0.97))
            .unwrap();
        let params = elastic::Parameters {
            young_modulus: 1e5,
            ..elastic::Parameters::default()
        };
        // (mode, largest fraction of elements assembled): orbits of 4 and of 2.
        for (mode, fraction) in [
            (StepMode::NormalFluidMirrored, 0.3),
            (StepMode::NormalFluidHalfTurn, 0.55),
        ] {
            let v = VesicleProblem::with_step_mode(
                &surface,
                &m.reference_positions,
                &params,
                0.97,
                mode,
            )
            .unwrap();
            let problem = &v.problem;
            let x = v.initial_coordinates();
            let mut weighted = Assembly::new(problem).unwrap();
            // Bending, strain, solid area, fluid area and volume are all reduced.
            let reduced: Vec<f64> = weighted
                .term_weights
                .iter()
                .chain(&weighted.constraint_weights)
                .flatten()
                .map(|w| w.iter().filter(|w| **w > 0.0).count() as f64 / w.len() as f64)
                .collect();
            assert_eq!(reduced.len(), 5, "{mode:?}: weighted functions {reduced:?}");
            assert!(
                reduced.iter().all(|f| *f < fraction),
                "{mode:?}: {reduced:?}"
            );
            let mut whole = Assembly::new(problem).unwrap();
            whole.term_weights.iter_mut().for_each(|w| *w = None);
            whole.constraint_weights.iter_mut().for_each(|w| *w = None);
            let nu: Vec<f64> = (0..problem.constraints().len())
                .map(|k| 0.7 - 0.45 * k as f64)
                .collect();
            let (mut hw, mut hf) = (
                vec![0.0; weighted.pattern.nnz()],
                vec![0.0; whole.pattern.nnz()],
            );
            // A refill after another one (other multipliers) leaves nothing stale behind.
            let other: Vec<f64> = nu.iter().map(|v| -3.0 * v + 1.0).collect();
            weighted.update_frames(problem, &x);
            weighted
                .lagrangian_hessian(problem, &x, &other, false, &mut hw)
                .unwrap();
            for (a, h) in [(&mut weighted, &mut hw), (&mut whole, &mut hf)] {
                a.update_frames(problem, &x);
                a.lagrangian_hessian(problem, &x, &nu, false, h).unwrap();
            }
            let scale = hf.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = hw
                .iter()
                .zip(&hf)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                scale > 0.0 && worst <= 1e-12 * scale,
                "{mode:?}: {worst:e} of {scale:e}"
            );
        }
    }
}
