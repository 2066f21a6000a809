//! Linear solvers behind one trait: dense LU, sparse direct, conjugate gradients.
//!
//! Implicit steppers solve W δ = r with the Newton iteration matrix
//! W = I − hγJ (lecture slide "Backward Euler": "linearize, solve"); the
//! implicit Newmark scheme solves an SPD system in the velocities (slide
//! "Implicit Solve": "we can use fast solvers such as conjugate gradients").
//! Both go through [`LinearSolver`]: [`LinearSolver::factor`] once per
//! matrix (an LU factorization, or the Jacobi preconditioner for CG), then
//! any number of [`LinearSolver::solve_in_place`] calls. Every solver sizes
//! its storage in its constructor; factor and solve do not allocate (the
//! sparse numeric refactorization may grow faer's internal storage on its
//! first call).
//!
//! Radau IIA's transformed Newton iteration also solves complex-shifted
//! systems (σI − J)x = b, σ ∈ ℂ: [`ComplexDenseLu`] factors them densely
//! (the sparse path uses [`SparseLu`] on the equivalent real 2n×2n form).
//!
//! The matrix reaches the solver as a [`LinearOperator`]: matrix-free
//! products y = A·x for CG, and, where the operator can provide them, its
//! dense entries or sparse values for the direct solvers.

mod cg;
mod complex;
mod dense;
mod small;
mod sparse;

pub use cg::{Cg, CgInfo, CgParams, conjugate_gradient};
pub use complex::ComplexDenseLu;
pub use dense::DenseLu;
pub use sparse::SparseLu;

use crate::LinearError;

/// A square linear operator x ↦ A·x on `f64` slices.
///
/// Only [`apply`](Self::apply) is required (that is all matrix-free CG
/// needs). Direct solvers additionally need the entries, through
/// [`dense`](Self::dense) or [`sparse_values`](Self::sparse_values); Jacobi
/// preconditioning uses [`diagonal`](Self::diagonal).
///
/// ```
/// use ode::linear::LinearOperator;
/// /// The 1-D Laplacian stencil tridiag(−1, 2, −1).
/// struct Lap(usize);
/// impl LinearOperator for Lap {
///     fn dim(&self) -> usize { self.0 }
///     fn apply(&self, x: &[f64], y: &mut [f64]) {
///         for i in 0..self.0 {
///             let l = if i > 0 { x[i - 1] } else { 0.0 };
///             let r = if i + 1 < self.0 { x[i + 1] } else { 0.0 };
///             y[i] = 2.0 * x[i] - l - r;
///         }
///     }
///     fn diagonal(&self, d: &mut [f64]) -> bool { d.fill(2.0); true }
/// }
/// let mut y = [0.0; 3];
/// Lap(3).apply(&[1.0, 1.0, 1.0], &mut y);
/// assert_eq!(y, [1.0, 0.0, 1.0]);
/// ```
pub trait LinearOperator {
    /// Size n of the n×n operator.
    fn dim(&self) -> usize;
    /// y = A·x (both of length n; `y` is overwritten).
    fn apply(&self, x: &[f64], y: &mut [f64]);
    /// Write diag(A) into `d` and return `true`, or return `false` (the
    /// default) if the diagonal is not available (Jacobi then uses M = I).
    fn diagonal(&self, d: &mut [f64]) -> bool {
        let _ = d;
        false
    }
    /// Write A column-major into `a` (length n², `a[i + j n] = Aᵢⱼ`) and
    /// return `true`, or return `false` (the default).
    fn dense(&self, a: &mut [f64]) -> bool {
        let _ = a;
        false
    }
    /// Write the values of A in the order of the sparsity pattern the sparse
    /// solver was built with and return `true`, or return `false` (the default).
    fn sparse_values(&self, values: &mut [f64]) -> bool {
        let _ = values;
        false
    }
}

/// What one solve cost.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolveInfo {
    /// Iterations of an iterative solver (0 for direct solvers).
    pub iterations: usize,
    /// Final relative residual ‖b − A x‖/‖b‖ of an iterative solver
    /// (0 for direct solvers, which do not compute it).
    pub residual: f64,
}

/// A solver for A x = b with a preallocated workspace.
///
/// Object safe, so steppers can hold a `Box<dyn LinearSolver>` chosen at run
/// time. The operator is passed again to each solve because matrix-free
/// solvers (CG) apply it there; direct solvers ignore it and use their
/// factorization.
pub trait LinearSolver {
    /// Size n of the systems this solver was built for.
    fn dim(&self) -> usize;
    /// Short name for reports ("dense_lu", "sparse_lu", "cg").
    fn name(&self) -> &'static str;
    /// Prepare for solves with `a`: factor it (direct solvers) or set up the
    /// preconditioner (CG). Errors: [`LinearError::Dimension`] on a size
    /// mismatch, [`LinearError::Singular`] for a zero pivot,
    /// [`LinearError::Unsupported`] / [`LinearError::Preconditioner`] when `a`
    /// cannot give what the solver needs (entries, a positive diagonal).
    fn factor(&mut self, a: &dyn LinearOperator) -> Result<(), LinearError>;
    /// Overwrite `b` with the solution x of A x = b, A the operator of the
    /// last [`factor`](Self::factor) (for CG: `a` itself, applied matrix-free).
    fn solve_in_place(
        &mut self,
        a: &dyn LinearOperator,
        b: &mut [f64],
    ) -> Result<SolveInfo, LinearError>;
    /// `true` if the solver needs [`LinearOperator::apply`] only (CG), so a
    /// caller need not assemble entries.
    fn is_matrix_free(&self) -> bool {
        false
    }
}

/// A dense column-major n×n matrix as a [`LinearOperator`].
///
/// ```
/// use ode::linear::{DenseMatrix, DenseLu, LinearSolver};
/// let a = DenseMatrix::new(2, vec![4.0, 1.0, 1.0, 3.0]).unwrap();
/// let mut lu = DenseLu::new(2);
/// lu.factor(&a).unwrap();
/// let mut b = [1.0, 2.0];
/// lu.solve_in_place(&a, &mut b).unwrap();
/// // 4x + y = 1, x + 3y = 2  ⇒  x = 1/11, y = 7/11
/// assert!((b[0] - 1.0 / 11.0).abs() < 1e-15 && (b[1] - 7.0 / 11.0).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DenseMatrix {
    n: usize,
    a: Vec<f64>,
}

impl DenseMatrix {
    /// Wrap column-major entries (`a.len()` must be n²).
    pub fn new(n: usize, a: Vec<f64>) -> Result<Self, LinearError> {
        if a.len() != n * n {
            return Err(LinearError::Dimension {
                expected: n * n,
                found: a.len(),
            });
        }
        Ok(DenseMatrix { n, a })
    }
    /// The column-major entries.
    pub fn as_slice(&self) -> &[f64] {
        &self.a
    }
    /// The column-major entries, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.a
    }
}

impl LinearOperator for DenseMatrix {
    fn dim(&self) -> usize {
        self.n
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        dense_matvec(self.n, &self.a, x, y);
    }
    fn diagonal(&self, d: &mut [f64]) -> bool {
        for (i, di) in d.iter_mut().enumerate().take(self.n) {
            *di = self.a[i + i * self.n];
        }
        true
    }
    fn dense(&self, a: &mut [f64]) -> bool {
        a.copy_from_slice(&self.a);
        true
    }
}

/// A sparse matrix in coordinate form, entries in a fixed pattern order, as
/// a [`LinearOperator`]. Duplicate (row, column) pairs are summed.
///
/// ```
/// use ode::linear::{CooMatrix, LinearOperator};
/// let a = CooMatrix::new(2, vec![(0, 0), (1, 1), (0, 1)], vec![2.0, 3.0, 1.0]).unwrap();
/// let mut y = [0.0; 2];
/// a.apply(&[1.0, 1.0], &mut y);
/// assert_eq!(y, [3.0, 3.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CooMatrix {
    n: usize,
    pattern: Vec<(usize, usize)>,
    values: Vec<f64>,
}

impl CooMatrix {
    /// Build from a pattern and matching values; every index must be < n.
    pub fn new(
        n: usize,
        pattern: Vec<(usize, usize)>,
        values: Vec<f64>,
    ) -> Result<Self, LinearError> {
        if pattern.len() != values.len() {
            return Err(LinearError::Dimension {
                expected: pattern.len(),
                found: values.len(),
            });
        }
        if let Some(&(i, j)) = pattern.iter().find(|(i, j)| *i >= n || *j >= n) {
            return Err(LinearError::Dimension {
                expected: n,
                found: i.max(j) + 1,
            });
        }
        Ok(CooMatrix { n, pattern, values })
    }
    /// The (row, column) pattern.
    pub fn pattern(&self) -> &[(usize, usize)] {
        &self.pattern
    }
    /// The values, in pattern order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// The values, mutable.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }
}

impl LinearOperator for CooMatrix {
    fn dim(&self) -> usize {
        self.n
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        coo_matvec(&self.pattern, &self.values, x, y);
    }
    fn diagonal(&self, d: &mut [f64]) -> bool {
        d.fill(0.0);
        for (&(i, j), v) in self.pattern.iter().zip(&self.values) {
            if i == j {
                d[i] += v;
            }
        }
        true
    }
    fn dense(&self, a: &mut [f64]) -> bool {
        a.fill(0.0);
        for (&(i, j), v) in self.pattern.iter().zip(&self.values) {
            a[i + j * self.n] += v;
        }
        true
    }
    fn sparse_values(&self, values: &mut [f64]) -> bool {
        values.copy_from_slice(&self.values);
        true
    }
}

/// y = A x for a column-major dense n×n A.
pub(crate) fn dense_matvec(n: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    // Column sweeps: contiguous reads of A, which is column-major.
    for (j, &xj) in x.iter().enumerate().take(n) {
        if xj != 0.0 {
            let col = &a[j * n..(j + 1) * n];
            for (yi, aij) in y.iter_mut().zip(col) {
                *yi += aij * xj;
            }
        }
    }
}

/// y = A x for A in coordinate form.
pub(crate) fn coo_matvec(pattern: &[(usize, usize)], values: &[f64], x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (&(i, j), v) in pattern.iter().zip(values) {
        y[i] += v * x[j];
    }
}

pub(crate) fn check_len(expected: usize, found: usize) -> Result<(), LinearError> {
    if expected == found {
        Ok(())
    } else {
        Err(LinearError::Dimension { expected, found })
    }
}

/// faer scratch memory, allocated once per solver (faer's `MemBuffer` is not
/// `Debug`, so it is wrapped to keep the solvers `Debug`).
pub(crate) struct Scratch(pub(crate) faer::dyn_stack::MemBuffer);

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}
