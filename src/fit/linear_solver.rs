//! The sparse Cholesky solve of the normal equations (faer's supernodal LL^T): the symbolic
//! factorisation (AMD ordering, elimination tree, supernodes) is done once per pattern, the
//! numeric one every iteration into reused buffers.

use super::error::FitError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// A symbolic factorisation with the buffers of its numeric factor.
pub struct SparseCholesky {
    n: usize,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    buffer: MemBuffer,
    factored: bool,
}

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseCholesky")
            .field("n", &self.n)
            .field("factor_len", &self.factor.len())
            .finish()
    }
}

impl SparseCholesky {
    /// Analyses the lower-triangle CSC pattern of an `n x n` symmetric matrix.
    pub fn new(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Result<Self, FitError> {
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| FitError::LinearSolve(format!("symbolic factorisation: {e:?}")))?;
        let req = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let buffer = MemBuffer::try_new(req)
            .map_err(|_| FitError::LinearSolve("out of memory for the factorisation".into()))?;
        Ok(Self {
            n,
            factor: vec![0.0; symbolic.len_val()],
            symbolic,
            buffer,
            factored: false,
        })
    }

    /// Number of non-zeros of the factor L.
    pub fn factor_len(&self) -> usize {
        self.factor.len()
    }

    /// Factors the matrix with the analysed pattern and these values; `Err` when it is not
    /// numerically positive definite.
    pub fn factor(
        &mut self,
        col_ptr: &[usize],
        row_idx: &[usize],
        values: &[f64],
    ) -> Result<(), FitError> {
        self.factored = false;
        let pattern = SymbolicSparseColMatRef::new_checked(self.n, self.n, col_ptr, None, row_idx);
        let matrix = SparseColMatRef::new(pattern, values);
        self.symbolic
            .factorize_numeric_llt(
                &mut self.factor,
                matrix,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.buffer),
                Default::default(),
            )
            .map_err(|e| FitError::LinearSolve(format!("{e:?}")))?;
        self.factored = true;
        Ok(())
    }

    /// Solves `A x = rhs` in place with the last factorisation.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        assert!(self.factored, "factor first");
        let llt = LltRef::new(&self.symbolic, &self.factor);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, self.n, 1),
            Par::Seq,
            MemStack::new(&mut self.buffer),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_spd_system_and_rejects_an_indefinite_one() {
        // [4 1 0; 1 3 1; 0 1 2] lower CSC.
        let col_ptr = [0, 2, 4, 5];
        let row_idx = [0, 1, 1, 2, 2];
        let values = [4.0, 1.0, 3.0, 1.0, 2.0];
        let mut chol = SparseCholesky::new(3, &col_ptr, &row_idx).unwrap();
        chol.factor(&col_ptr, &row_idx, &values).unwrap();
        let mut x = [1.0, 2.0, 3.0];
        chol.solve(&mut x);
        let a = [[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]];
        for r in 0..3 {
            let ax: f64 = (0..3).map(|c| a[r][c] * x[c]).sum();
            assert!((ax - [1.0, 2.0, 3.0][r]).abs() < 1e-12);
        }
        let bad = [1.0, 2.0, 1.0, 1.0, 2.0];
        assert!(chol.factor(&col_ptr, &row_idx, &bad).is_err());
    }
}
