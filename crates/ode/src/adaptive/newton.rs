//! A minimal dense LU and Newton settings for `trbdf2`.
//!
//! Note: the project's shared Newton and linear solvers live in
//! `crate::nonlinear` and `crate::linear` (the `implicit` work); they had not
//! landed when this adaptive method was written, so `trbdf2` carries this
//! small allocation-free LU with partial pivoting. It is deliberately
//! private in spirit (one matrix W = I − γΔtJ, factored once and reused for
//! every Newton iteration, both stages and the error filter).

use crate::LinearError;

/// Settings of the simplified Newton iteration of an implicit stage.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NewtonConfig {
    /// Iteration cap per stage (default 8).
    pub max_iters: usize,
    /// Converged when η‖Δz‖ ≤ `kappa` in the weighted norm of the error
    /// control, η = θ/(1 − θ) with θ the contraction rate (default 0.03,
    /// Hairer & Wanner's recommendation for RADAU5, *Solving ODEs II* §IV.8).
    pub kappa: f64,
    /// Recompute J for the next step when the observed θ exceeds this
    /// (default 0.3).
    pub refresh_rate: f64,
}

impl Default for NewtonConfig {
    fn default() -> Self {
        NewtonConfig {
            max_iters: 8,
            kappa: 0.03,
            refresh_rate: 0.3,
        }
    }
}

/// Dense LU factorization with partial pivoting, PA = LU, of an n×n matrix
/// stored column-major, in preallocated storage.
///
/// ```
/// use ode::adaptive::DenseLu;
/// let mut lu = DenseLu::new(2);
/// // A = [[0, 1], [2, 0]] (column-major: col 0 = (0, 2), col 1 = (1, 0)).
/// lu.matrix_mut().copy_from_slice(&[0.0, 2.0, 1.0, 0.0]);
/// lu.factor().unwrap();
/// let mut b = [3.0, 4.0];
/// lu.solve_in_place(&mut b);
/// assert_eq!(b, [2.0, 3.0]);
/// ```
#[derive(Debug, Clone)]
pub struct DenseLu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl DenseLu {
    /// Storage for an n×n matrix.
    pub fn new(n: usize) -> Self {
        DenseLu {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// The matrix to factor (column-major, `a[i + j n]`); overwritten by
    /// [`factor`](Self::factor).
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factor in place. [`LinearError::Singular`] for a zero or non-finite pivot.
    pub fn factor(&mut self) -> Result<(), LinearError> {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            let mut p = k;
            let mut best = a[k + k * n].abs();
            for i in k + 1..n {
                let v = a[i + k * n].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return Err(LinearError::Singular {
                    pivot: k,
                    magnitude: best,
                });
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k + j * n, p + j * n);
                }
            }
            let d = a[k + k * n];
            for i in k + 1..n {
                a[i + k * n] /= d;
            }
            for j in k + 1..n {
                let akj = a[k + j * n];
                if akj != 0.0 {
                    for i in k + 1..n {
                        a[i + j * n] -= a[i + k * n] * akj;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solve A x = b in place with the factors.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for j in 0..n {
            let bj = b[j];
            if bj != 0.0 {
                for i in j + 1..n {
                    b[i] -= a[i + j * n] * bj;
                }
            }
        }
        for j in (0..n).rev() {
            b[j] /= a[j + j * n];
            let bj = b[j];
            for i in 0..j {
                b[i] -= a[i + j * n] * bj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        // A = [[1e-20, 1, 0], [1, 1, 0], [0, 2, 3]] needs the row swap.
        let mut lu = DenseLu::new(3);
        let rows = [[1e-20, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 2.0, 3.0]];
        for i in 0..3 {
            for j in 0..3 {
                lu.matrix_mut()[i + 3 * j] = rows[i][j];
            }
        }
        lu.factor().unwrap();
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| rows[i][j] * x[j]).sum();
        }
        lu.solve_in_place(&mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn singular_is_an_error() {
        let mut lu = DenseLu::new(2);
        lu.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert!(matches!(lu.factor(), Err(LinearError::Singular { .. })));
    }
}
