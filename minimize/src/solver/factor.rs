//! Sparse Cholesky factorisation of a shifted symmetric matrix H + δ·M, with the
//! symbolic analysis (AMD ordering, elimination tree, supernodes) done once per
//! pattern and the numeric factorisation redone in place for every shift.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side, Spec};

use crate::solver::pattern::SymmetricPattern;

/// A reusable LLᵀ factorisation on a fixed [`SymmetricPattern`].
pub struct ShiftedCholesky {
    pattern: SymmetricPattern,
    symbolic_matrix: SymbolicSparseColMat<usize>,
    symbolic: SymbolicCholesky<usize>,
    shifted: Vec<f64>,
    l_values: Vec<f64>,
    buffer: MemBuffer,
    par: Par,
    valid: bool,
    shift: f64,
}

impl std::fmt::Debug for ShiftedCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShiftedCholesky")
            .field("n", &self.pattern.n())
            .field("nnz", &self.pattern.nnz())
            .field("factor_nnz", &self.l_values.len())
            .field("shift", &self.shift)
            .finish()
    }
}

impl ShiftedCholesky {
    /// Symbolic analysis of `pattern` (done once per topology).
    pub fn new(pattern: SymmetricPattern, par: Par) -> Result<Self, String> {
        let n = pattern.n();
        let symbolic_matrix = SymbolicSparseColMat::new_checked(
            n,
            n,
            pattern.col_ptr().to_vec(),
            None,
            pattern.row_idx().to_vec(),
        );
        let symbolic = factorize_symbolic_cholesky(
            symbolic_matrix.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| format!("{e:?}"))?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Spec::default()),
            symbolic.solve_in_place_scratch::<f64>(1, par),
        ]);
        let buffer = MemBuffer::try_new(req).map_err(|e| format!("{e:?}"))?;
        let l_values = vec![0.0; symbolic.len_val()];
        let shifted = vec![0.0; pattern.nnz()];
        Ok(Self {
            pattern,
            symbolic_matrix,
            symbolic,
            shifted,
            l_values,
            buffer,
            par,
            valid: false,
            shift: 0.0,
        })
    }

    /// Number of nonzeros of the Cholesky factor (memory measure).
    pub fn factor_nnz(&self) -> usize {
        self.l_values.len()
    }

    /// The shift of the current factorisation.
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// Factorises `H + shift·diag(metric)`; `Err` if it is not numerically positive definite.
    pub fn factor(&mut self, values: &[f64], metric: &[f64], shift: f64) -> Result<(), String> {
        self.valid = false;
        self.shift = shift;
        self.shifted.copy_from_slice(values);
        if shift != 0.0 {
            for (i, m) in metric.iter().enumerate() {
                self.shifted[self.pattern.diag_slot(i)] += shift * m;
            }
        }
        let a = SparseColMatRef::new(self.symbolic_matrix.as_ref(), &self.shifted);
        let stack = MemStack::new(&mut self.buffer);
        self.symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                a,
                Side::Lower,
                LltRegularization::default(),
                self.par,
                stack,
                Spec::default(),
            )
            .map_err(|e| format!("{e:?}"))?;
        if self.l_values.iter().any(|v| !v.is_finite()) {
            return Err("non-finite Cholesky factor".into());
        }
        self.valid = true;
        Ok(())
    }

    /// Overwrites `rhs` with (H + δM)⁻¹ rhs. Panics if no factorisation succeeded.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        assert!(self.valid, "solve before a successful factorisation");
        let n = rhs.len();
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, 1);
        llt.solve_in_place_with_conj(Conj::No, mat, self.par, MemStack::new(&mut self.buffer));
    }
}
