//! Sparse direct LU through faer for large sparse Jacobians: the symbolic
//! analysis (fill-reducing COLAMD ordering, elimination structure) runs once
//! for a pattern, the numeric factorization once per new matrix.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::LuError;
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

use super::{LinearOperator, LinearSolver, Scratch, SolveInfo, check_len};
use crate::LinearError;

/// Sparse LU with partial pivoting and a fill-reducing column ordering (faer).
///
/// Built for one sparsity pattern, given as (row, column) pairs in the order
/// in which [`LinearOperator::sparse_values`] writes the values (duplicates are
/// summed). [`new`](Self::new) does the symbolic analysis;
/// [`factor`](LinearSolver::factor) only the numeric factorization, into
/// storage reused from the previous one; solves run in place with
/// preallocated scratch.
///
/// ```
/// use ode::linear::{CooMatrix, LinearSolver, SparseLu};
/// // tridiag(−1, 2, −1), n = 3
/// let pattern = vec![(0, 0), (1, 1), (2, 2), (0, 1), (1, 0), (1, 2), (2, 1)];
/// let a = CooMatrix::new(3, pattern.clone(), vec![2.0, 2.0, 2.0, -1.0, -1.0, -1.0, -1.0]).unwrap();
/// let mut lu = SparseLu::new(3, &pattern).unwrap();
/// lu.factor(&a).unwrap();
/// let mut b = [1.0, 0.0, 1.0];
/// lu.solve_in_place(&a, &mut b).unwrap();
/// for x in b { assert!((x - 1.0).abs() < 1e-14); }
/// ```
#[derive(Debug)]
pub struct SparseLu {
    n: usize,
    matrix: SymbolicSparseColMat<usize>,
    /// Position in the CSC value array of each pattern entry.
    slot: Vec<usize>,
    /// Values in pattern order, as the operator writes them.
    pattern_values: Vec<f64>,
    /// Values in CSC order.
    csc_values: Vec<f64>,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    scratch: Scratch,
    factored: bool,
}

impl SparseLu {
    /// Symbolic analysis for an n×n matrix with the given (row, column)
    /// pattern; [`LinearError::Dimension`] for an index ≥ n,
    /// [`LinearError::Sparse`] if faer's analysis fails.
    pub fn new(n: usize, pattern: &[(usize, usize)]) -> Result<Self, LinearError> {
        if let Some(&(i, j)) = pattern.iter().find(|(i, j)| *i >= n || *j >= n) {
            return Err(LinearError::Dimension {
                expected: n,
                found: i.max(j) + 1,
            });
        }
        // Sort entries by (column, row) and merge duplicates into one slot.
        let mut order: Vec<usize> = (0..pattern.len()).collect();
        order.sort_unstable_by_key(|&k| (pattern[k].1, pattern[k].0));
        let mut slot = vec![0; pattern.len()];
        let mut row_idx = Vec::with_capacity(pattern.len());
        let mut col_ptr = vec![0usize; n + 1];
        let mut last: Option<(usize, usize)> = None;
        for &k in &order {
            let (i, j) = pattern[k];
            if last != Some((i, j)) {
                row_idx.push(i);
                col_ptr[j + 1] += 1;
                last = Some((i, j));
            }
            slot[k] = row_idx.len() - 1;
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        let nnz = row_idx.len();
        let matrix = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_lu(matrix.as_ref(), Default::default()).map_err(|e| {
            LinearError::Sparse {
                reason: format!("symbolic LU: {e:?}"),
            }
        })?;
        let req = symbolic
            .factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        Ok(SparseLu {
            n,
            matrix,
            slot,
            pattern_values: vec![0.0; pattern.len()],
            csc_values: vec![0.0; nnz],
            symbolic,
            numeric: NumericLu::new(),
            scratch: Scratch(MemBuffer::new(req)),
            factored: false,
        })
    }

    /// Stored non-zeros of the pattern (after merging duplicates).
    pub fn nnz(&self) -> usize {
        self.csc_values.len()
    }
}

impl LinearSolver for SparseLu {
    fn dim(&self) -> usize {
        self.n
    }
    fn name(&self) -> &'static str {
        "sparse_lu"
    }
    fn factor(&mut self, a: &dyn LinearOperator) -> Result<(), LinearError> {
        check_len(self.n, a.dim())?;
        self.factored = false;
        if !a.sparse_values(&mut self.pattern_values) {
            return Err(LinearError::Unsupported {
                solver: "sparse_lu",
                reason: "the operator does not provide sparse values",
            });
        }
        self.csc_values.fill(0.0);
        for (&s, &v) in self.slot.iter().zip(&self.pattern_values) {
            self.csc_values[s] += v;
        }
        if let Some(k) = self.csc_values.iter().position(|v| !v.is_finite()) {
            return Err(LinearError::Sparse {
                reason: format!("non-finite matrix value at stored entry {k}"),
            });
        }
        let mat = SparseColMatRef::new(self.matrix.as_ref(), &self.csc_values);
        self.symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                mat,
                Par::Seq,
                MemStack::new(&mut self.scratch.0),
                Default::default(),
            )
            .map_err(|e| match e {
                LuError::SymbolicSingular { index } => LinearError::Singular {
                    pivot: index,
                    magnitude: 0.0,
                },
                LuError::Generic(g) => LinearError::Sparse {
                    reason: format!("numeric LU: {g:?}"),
                },
            })?;
        self.factored = true;
        Ok(())
    }
    fn solve_in_place(
        &mut self,
        _a: &dyn LinearOperator,
        b: &mut [f64],
    ) -> Result<SolveInfo, LinearError> {
        check_len(self.n, b.len())?;
        if !self.factored {
            return Err(LinearError::Singular {
                pivot: 0,
                magnitude: 0.0,
            });
        }
        let n = self.n;
        LuRef::new_unchecked(&self.symbolic, &self.numeric).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(b, n, 1),
            Par::Seq,
            MemStack::new(&mut self.scratch.0),
        );
        // A tiny pivot passes the factorization but poisons the solution.
        if let Some(k) = b.iter().position(|v| !v.is_finite()) {
            return Err(LinearError::Sparse {
                reason: format!(
                    "solution component {k} is not finite: the matrix is numerically singular"
                ),
            });
        }
        Ok(SolveInfo::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::CooMatrix;

    #[test]
    fn duplicates_are_summed_and_unsymmetric_solves() {
        // A = [[3, 1], [0, 2]] with the (0,0) entry split into 1 + 2.
        let pattern = vec![(0, 0), (0, 1), (1, 1), (0, 0)];
        let a = CooMatrix::new(2, pattern.clone(), vec![1.0, 1.0, 2.0, 2.0]).unwrap();
        let mut lu = SparseLu::new(2, &pattern).unwrap();
        assert_eq!(lu.nnz(), 3);
        lu.factor(&a).unwrap();
        let mut b = [4.0, 2.0]; // x = (1, 1)
        lu.solve_in_place(&a, &mut b).unwrap();
        assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn structurally_singular_is_an_error() {
        let pattern = vec![(0, 0), (1, 0)];
        let a = CooMatrix::new(2, pattern.clone(), vec![1.0, 1.0]).unwrap();
        let mut lu = SparseLu::new(2, &pattern).unwrap();
        assert!(matches!(lu.factor(&a), Err(LinearError::Singular { .. })));
    }

    #[test]
    fn out_of_range_pattern_is_an_error() {
        assert!(matches!(
            SparseLu::new(2, &[(0, 2)]),
            Err(LinearError::Dimension { .. })
        ));
    }
}
