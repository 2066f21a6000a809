//! First-order systems y' = f(t, y) (lecture slide "Ordinary Differential Equations").
//!
//! A system writes its right-hand side in place into a caller-owned slice, so a
//! stepper can evaluate it without allocating. The Jacobian J = ∂f/∂y is
//! optional: a system that knows it analytically says so by returning `true`
//! from [`OdeSystem::jacobian`]; implicit methods otherwise fall back to finite
//! differences.

use std::cell::Cell;

/// A first-order system y' = f(t, y) over `f64` slices.
///
/// # Example
/// ```
/// use ode::OdeSystem;
/// /// y' = -y
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], dydt: &mut [f64]) { dydt[0] = -y[0]; }
/// }
/// let mut d = [0.0];
/// Decay.rhs(0.0, &[2.0], &mut d);
/// assert_eq!(d[0], -2.0);
/// ```
pub trait OdeSystem {
    /// Number of components of y.
    fn dim(&self) -> usize;

    /// Write f(t, y) into `dydt` (both slices have length [`dim`](Self::dim)).
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]);

    /// Write the dense Jacobian ∂f/∂y at (t, y) into `jac`, column-major
    /// (`jac[i + j * n] = ∂f_i/∂y_j`), and return `true`; or return `false`
    /// (the default) if the system has no analytic Jacobian.
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let _ = (t, y, jac);
        false
    }

    /// Write the Jacobian-vector product J(t, y)·v into `out` and return
    /// `true`, or return `false` (the default) if not provided.
    fn jvp(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        let _ = (t, y, v, out);
        false
    }

    /// The sparsity pattern of the Jacobian as (row, column) pairs, if the
    /// system can assemble a sparse Jacobian. Called once, at solver setup.
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    /// Write the Jacobian's values in the order of
    /// [`jacobian_pattern`](Self::jacobian_pattern) and return `true`, or
    /// return `false` (the default).
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], values: &mut [f64]) -> bool {
        let _ = (t, y, values);
        false
    }

    /// `true` if f(t, y) = A·y + b(t) with A constant: implicit methods then do
    /// one linear solve per stage and no Newton iterations.
    fn is_linear(&self) -> bool {
        false
    }
}

impl<S: OdeSystem + ?Sized> OdeSystem for &S {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        (**self).rhs(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        (**self).jacobian(t, y, jac)
    }
    fn jvp(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        (**self).jvp(t, y, v, out)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        (**self).jacobian_pattern()
    }
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], values: &mut [f64]) -> bool {
        (**self).jacobian_sparse_values(t, y, values)
    }
    fn is_linear(&self) -> bool {
        (**self).is_linear()
    }
}

/// Wraps a system and counts its right-hand-side and Jacobian evaluations, so
/// studies get evaluation counts without each system counting by hand.
///
/// ```
/// use ode::{Counted, OdeSystem};
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
/// }
/// let c = Counted::new(Decay);
/// let mut d = [0.0];
/// c.rhs(0.0, &[1.0], &mut d);
/// c.rhs(0.0, &[1.0], &mut d);
/// assert_eq!(c.rhs_evals(), 2);
/// ```
#[derive(Debug, Default)]
pub struct Counted<S> {
    inner: S,
    rhs: Cell<u64>,
    jac: Cell<u64>,
}

impl<S> Counted<S> {
    /// Wrap `inner` with zeroed counters.
    pub fn new(inner: S) -> Self {
        Counted {
            inner,
            rhs: Cell::new(0),
            jac: Cell::new(0),
        }
    }
    /// Right-hand-side evaluations so far.
    pub fn rhs_evals(&self) -> u64 {
        self.rhs.get()
    }
    /// Analytic Jacobian evaluations (dense or sparse) so far.
    pub fn jac_evals(&self) -> u64 {
        self.jac.get()
    }
    /// Zero both counters.
    pub fn reset(&self) {
        self.rhs.set(0);
        self.jac.set(0);
    }
    /// The wrapped system.
    pub fn inner(&self) -> &S {
        &self.inner
    }
}

impl<S: OdeSystem> OdeSystem for Counted<S> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.rhs.set(self.rhs.get() + 1);
        self.inner.rhs(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let ok = self.inner.jacobian(t, y, jac);
        if ok {
            self.jac.set(self.jac.get() + 1);
        }
        ok
    }
    fn jvp(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.inner.jvp(t, y, v, out)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.inner.jacobian_pattern()
    }
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], values: &mut [f64]) -> bool {
        let ok = self.inner.jacobian_sparse_values(t, y, values);
        if ok {
            self.jac.set(self.jac.get() + 1);
        }
        ok
    }
    fn is_linear(&self) -> bool {
        self.inner.is_linear()
    }
}
