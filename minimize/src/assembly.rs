//! The once-per-topology part of a solve (free-coordinate map, Hessian pattern,
//! scatter maps) and the per-iteration refills of gradients and Hessian values in
//! the reduced (free) coordinates.

use crate::error::MinimizeError;
use crate::pattern::{SymmetricPattern, DROPPED};
use crate::problem::Problem;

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
    pub(crate) fn energy_gradient(&mut self, problem: &Problem, x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        let mut scratch = std::mem::take(&mut self.scratch_gradient);
        for t in problem.terms() {
            if t.weight == 0.0 {
                continue;
            }
            t.function.gradient(x, &mut scratch);
            self.gather(&scratch, g, t.weight, true);
        }
        self.scratch_gradient = scratch;
    }

    /// Constraint residuals c\_k − target\_k into `r`.
    pub(crate) fn constraint_residuals(&self, problem: &Problem, x: &[f64], r: &mut [f64]) {
        for (c, r) in problem.constraints().iter().zip(r.iter_mut()) {
            *r = c.function.value(x) - c.target;
        }
    }

    /// Reduced constraint gradients, one row per constraint.
    pub(crate) fn constraint_gradients(
        &mut self,
        problem: &Problem,
        x: &[f64],
        rows: &mut [Vec<f64>],
    ) {
        let mut scratch = std::mem::take(&mut self.scratch_gradient);
        for (c, row) in problem.constraints().iter().zip(rows.iter_mut()) {
            c.function.gradient(x, &mut scratch);
            self.gather(&scratch, row, 1.0, false);
        }
        self.scratch_gradient = scratch;
    }

    /// Hessian of the Lagrangian ∇²E + Σ\_k ν\_k ∇²c\_k into `values` (pattern order).
    pub(crate) fn lagrangian_hessian(
        &mut self,
        problem: &Problem,
        x: &[f64],
        nu: &[f64],
        values: &mut [f64],
    ) {
        let mut frames = self.frames.take();
        let target: &mut [f64] = match frames.as_mut() {
            Some(fm) => &mut fm.full_values,
            None => values,
        };
        target.fill(0.0);
        let weighted = problem
            .terms()
            .iter()
            .map(|t| (t.weight, &t.function))
            .zip(&self.term_maps)
            .chain(
                problem
                    .constraints()
                    .iter()
                    .zip(nu)
                    .map(|(c, &n)| (n, &c.function))
                    .zip(&self.constraint_maps),
            );
        for ((w, f), map) in weighted {
            if w == 0.0 || map.is_empty() {
                continue;
            }
            let h = &mut self.scratch_hessian[..map.len()];
            f.hessian_values(x, h);
            for (&slot, &v) in map.iter().zip(h.iter()) {
                if slot != DROPPED {
                    target[slot] += w * v;
                }
            }
        }
        if let Some(fm) = frames.as_mut() {
            fm.transform(values);
        }
        self.frames = frames;
    }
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
