//! The symmetric sparsity pattern of the Hessian of the Lagrangian, built once per
//! topology, and the scatter maps from each function's own entry list into it.

/// Marks an entry that touches a fixed coordinate and is dropped.
pub(crate) const DROPPED: usize = usize::MAX;

/// Lower triangle (row ≥ column) of a symmetric matrix in compressed sparse columns,
/// rows sorted within each column, every diagonal entry present.
#[derive(Debug, Clone)]
pub struct SymmetricPattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    diag: Vec<usize>,
}

impl SymmetricPattern {
    /// Builds the pattern of an `n × n` symmetric matrix from lower- or upper-triangle
    /// entries (each pair is folded onto the lower triangle); the diagonal is always added.
    ///
    /// ```
    /// use minimize::SymmetricPattern;
    /// let p = SymmetricPattern::new(3, [(0, 1), (1, 0), (2, 0)].into_iter());
    /// assert_eq!(p.nnz(), 5); // three diagonal entries, (1,0) and (2,0)
    /// assert_eq!(p.slot(0, 1), p.slot(1, 0));
    /// ```
    pub fn new(n: usize, entries: impl Iterator<Item = (usize, usize)>) -> Self {
        let mut pairs: Vec<(usize, usize)> = entries
            .map(|(i, j)| if i >= j { (j, i) } else { (i, j) })
            .chain((0..n).map(|i| (i, i)))
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let mut col_ptr = vec![0usize; n + 1];
        for &(c, _) in &pairs {
            col_ptr[c + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let row_idx: Vec<usize> = pairs.iter().map(|&(_, r)| r).collect();
        // The diagonal is the first entry of each column (rows sorted, r >= c).
        let diag = (0..n).map(|c| col_ptr[c]).collect();
        Self {
            n,
            col_ptr,
            row_idx,
            diag,
        }
    }

    /// Matrix order.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored (lower-triangle) entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Column pointers.
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// Storage slot of the diagonal entry `(i, i)`.
    pub fn diag_slot(&self, i: usize) -> usize {
        self.diag[i]
    }

    /// Storage slot of entry `(i, j)` or `(j, i)`, if present.
    pub fn slot(&self, i: usize, j: usize) -> Option<usize> {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        let start = self.col_ptr[c];
        let rows = &self.row_idx[start..self.col_ptr[c + 1]];
        rows.binary_search(&r).ok().map(|k| start + k)
    }

    /// y = A x for the symmetric matrix with these `values`.
    pub fn sym_matvec(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for c in 0..self.n {
            let xc = x[c];
            let mut acc = 0.0;
            let range = self.col_ptr[c]..self.col_ptr[c + 1];
            for (&r, &v) in self.row_idx[range.clone()].iter().zip(&values[range]) {
                y[r] += v * xc;
                if r != c {
                    acc += v * x[r];
                }
            }
            y[c] += acc;
        }
    }
}
