//! Dense LU with partial pivoting through faer, factored into owned storage
//! and solved in place (lecture slide "Backward Euler": each Newton step
//! solves a linear system with the iteration matrix).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{MatMut, MatRef, Par};

use super::small::{self, SMALL};
use super::{LinearOperator, LinearSolver, Scratch, SolveInfo, check_len};
use crate::LinearError;

/// Dense LU, PA = LU with partial pivoting, O(n³/3) flops to factor and
/// O(n²) per solve: plain loops up to n = 12 (the `small` kernels shared
/// with [`super::ComplexDenseLu`]), faer's blocked LU above.
///
/// The matrix, the pivot permutation and faer's scratch memory are allocated
/// in [`new`](Self::new); [`factor`](LinearSolver::factor) copies the
/// operator's dense entries into the owned storage and factors there,
/// [`solve_in_place`](LinearSolver::solve_in_place) overwrites b with x. A zero
/// or non-finite pivot is [`LinearError::Singular`].
///
/// ```
/// use ode::linear::{DenseLu, DenseMatrix, LinearSolver};
/// // Needs a row swap: the (0, 0) entry is zero.
/// let a = DenseMatrix::new(2, vec![0.0, 1.0, 1.0, 0.0]).unwrap();
/// let mut lu = DenseLu::new(2);
/// lu.factor(&a).unwrap();
/// let mut b = [3.0, 4.0];
/// lu.solve_in_place(&a, &mut b).unwrap();
/// assert_eq!(b, [4.0, 3.0]);
/// ```
#[derive(Debug)]
pub struct DenseLu {
    n: usize,
    /// Column-major n×n: the matrix before `factor`, L\U after.
    lu: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    scratch: Scratch,
    factored: bool,
}

impl DenseLu {
    /// Storage for n×n factorizations.
    pub fn new(n: usize) -> Self {
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
            .or(solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq));
        DenseLu {
            n,
            lu: vec![0.0; n * n],
            perm: vec![0; n],
            perm_inv: vec![0; n],
            scratch: Scratch(MemBuffer::new(req)),
            factored: false,
        }
    }

    /// Factor the column-major n×n matrix `a` (length n²).
    pub fn factor_col_major(&mut self, a: &[f64]) -> Result<(), LinearError> {
        check_len(self.n * self.n, a.len())?;
        self.lu.copy_from_slice(a);
        self.factor_stored()
    }

    /// `true` after a successful factorization.
    pub fn is_factored(&self) -> bool {
        self.factored
    }

    fn factor_stored(&mut self) -> Result<(), LinearError> {
        self.factored = false;
        let n = self.n;
        if n <= SMALL {
            // Plain loops for small n (see `small`); `perm` holds the swaps.
            return match small::factor(&mut self.lu, n, &mut self.perm) {
                Ok(()) => {
                    self.factored = true;
                    Ok(())
                }
                Err(k) => Err(LinearError::Singular {
                    pivot: k,
                    magnitude: self.lu[k + k * n].abs(),
                }),
            };
        }
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut self.lu, n, n),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.scratch.0),
            Default::default(),
        );
        for k in 0..n {
            let u = self.lu[k + k * n];
            // faer does not stop at a zero pivot; the zero would turn every
            // solve into inf/NaN, so refuse the factorization here.
            if u == 0.0 || !u.is_finite() {
                return Err(LinearError::Singular {
                    pivot: k,
                    magnitude: u.abs(),
                });
            }
        }
        self.factored = true;
        Ok(())
    }

    /// Overwrite `b` with A⁻¹b using the current factorization.
    pub fn solve_vec(&mut self, b: &mut [f64]) -> Result<(), LinearError> {
        check_len(self.n, b.len())?;
        if !self.factored {
            return Err(LinearError::Singular {
                pivot: 0,
                magnitude: 0.0,
            });
        }
        let n = self.n;
        if n <= SMALL {
            small::solve(&self.lu, n, &self.perm, b);
            return Ok(());
        }
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        let lu = MatRef::from_column_major_slice(&self.lu, n, n);
        solve::solve_in_place(
            lu,
            lu,
            perm,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.scratch.0),
        );
        Ok(())
    }
}

impl LinearSolver for DenseLu {
    fn dim(&self) -> usize {
        self.n
    }
    fn name(&self) -> &'static str {
        "dense_lu"
    }
    fn factor(&mut self, a: &dyn LinearOperator) -> Result<(), LinearError> {
        check_len(self.n, a.dim())?;
        self.factored = false;
        if !a.dense(&mut self.lu) {
            return Err(LinearError::Unsupported {
                solver: "dense_lu",
                reason: "the operator does not provide dense entries",
            });
        }
        self.factor_stored()
    }
    fn solve_in_place(
        &mut self,
        _a: &dyn LinearOperator,
        b: &mut [f64],
    ) -> Result<SolveInfo, LinearError> {
        self.solve_vec(b)?;
        Ok(SolveInfo::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::DenseMatrix;

    #[test]
    fn solves_a_random_like_system() {
        let n = 4;
        // A fixed, well-conditioned, non-symmetric matrix.
        let a: Vec<f64> = (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                if i == j {
                    5.0 + i as f64
                } else {
                    ((i * 3 + j * 7) % 5) as f64 - 2.0
                }
            })
            .collect();
        let m = DenseMatrix::new(n, a).unwrap();
        let x_true = [1.0, 2.0, -1.0, 0.5];
        let mut b = [0.0; 4];
        m.apply(&x_true, &mut b);
        let mut lu = DenseLu::new(n);
        lu.factor(&m).unwrap();
        lu.solve_in_place(&m, &mut b).unwrap();
        for (x, t) in b.iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-13);
        }
    }

    #[test]
    fn singular_matrix_is_an_error() {
        let m = DenseMatrix::new(2, vec![1.0, 2.0, 2.0, 4.0]).unwrap();
        let mut lu = DenseLu::new(2);
        assert!(matches!(
            lu.factor(&m),
            Err(LinearError::Singular { pivot: 1, .. })
        ));
    }

    #[test]
    fn wrong_size_is_an_error() {
        let m = DenseMatrix::new(2, vec![1.0, 0.0, 0.0, 1.0]).unwrap();
        let mut lu = DenseLu::new(3);
        assert!(matches!(lu.factor(&m), Err(LinearError::Dimension { .. })));
    }
}
