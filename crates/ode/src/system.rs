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

    /// Write `base + a·f(t, x)` into `out` and, if `dydt` is given, f(t, x)
    /// into `dydt`, and return `true` if every entry of `out` is finite:
    /// the stage update of an explicit method (forward Euler's
    /// yₙ₊₁ = yₙ + Δt f(tₙ, yₙ); RK4's Yᵢ₊₁ = yₙ + Δt aᵢ₊₁,ᵢ kᵢ) in the
    /// pass that evaluates f, with the finiteness check a stepper needs
    /// (a non-finite state is an error naming t and the component) made
    /// while the values are still in cache instead of in a pass of its own.
    ///
    /// The default calls [`rhs`](Self::rhs) and then the axpy, two passes
    /// over memory, and tests `out` block by block in the axpy pass. A
    /// system whose f is a cheap stencil over a large state overrides it to
    /// do both in one loop, which on a memory-bound state saves a third of
    /// the traffic of a step. An override must give the default's bits:
    /// compute each fᵢ exactly as `rhs` does, then `base[i] + a * fᵢ`, and
    /// return whether all of `out` is finite (see `Heat1d` in
    /// [`crate::problems`]); a wrong `true` would let forward Euler return
    /// a non-finite state as `Ok`.
    ///
    /// ```
    /// use ode::OdeSystem;
    /// struct Decay;
    /// impl OdeSystem for Decay {
    ///     fn dim(&self) -> usize { 1 }
    ///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
    /// }
    /// let (mut out, mut f) = ([0.0], [0.0]);
    /// assert!(Decay.rhs_axpy(0.0, &[2.0], &[1.0], 0.5, &mut out, Some(&mut f)));
    /// assert_eq!((out[0], f[0]), (1.0 + 0.5 * -2.0, -2.0));
    /// // MAX + (−1)·(−MAX) overflows to ∞.
    /// assert!(!Decay.rhs_axpy(0.0, &[f64::MAX], &[f64::MAX], -1.0, &mut out, None));
    /// ```
    #[inline]
    fn rhs_axpy(
        &self,
        t: f64,
        x: &[f64],
        base: &[f64],
        a: f64,
        out: &mut [f64],
        dydt: Option<&mut [f64]>,
    ) -> bool {
        two_pass_axpy(self, t, x, base, a, out, dydt)
    }
}

/// The default [`OdeSystem::rhs_axpy`]: f(t, x) by `rhs` (into `dydt`, or
/// into `out` itself), then out = base + a·f with `out` tested block by
/// block. Also what a wrapper runs when it must see every derivative
/// `rhs` produces (the adaptive driver's armed [`crate::adaptive::Guarded`]).
#[inline]
pub(crate) fn two_pass_axpy<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    x: &[f64],
    base: &[f64],
    a: f64,
    out: &mut [f64],
    dydt: Option<&mut [f64]>,
) -> bool {
    use crate::explicit::kernels::update_checked;
    match dydt {
        Some(d) => {
            sys.rhs(t, x, d);
            let d = &*d;
            update_checked(out, |s, blk| {
                for ((o, b), f) in blk.iter_mut().zip(&base[s..]).zip(&d[s..]) {
                    *o = b + a * f;
                }
            })
        }
        None => {
            sys.rhs(t, x, out);
            update_checked(out, |s, blk| {
                for (o, b) in blk.iter_mut().zip(&base[s..]) {
                    *o = b + a * *o;
                }
            })
        }
    }
}

impl<S: OdeSystem + ?Sized> OdeSystem for &S {
    #[inline(always)]
    fn dim(&self) -> usize {
        (**self).dim()
    }
    #[inline(always)]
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
    #[inline]
    fn rhs_axpy(
        &self,
        t: f64,
        x: &[f64],
        base: &[f64],
        a: f64,
        out: &mut [f64],
        dydt: Option<&mut [f64]>,
    ) -> bool {
        (**self).rhs_axpy(t, x, base, a, out, dydt)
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
    #[inline]
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    #[inline]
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
    fn rhs_axpy(
        &self,
        t: f64,
        x: &[f64],
        base: &[f64],
        a: f64,
        out: &mut [f64],
        dydt: Option<&mut [f64]>,
    ) -> bool {
        self.rhs.set(self.rhs.get() + 1);
        self.inner.rhs_axpy(t, x, base, a, out, dydt)
    }
}

/// A system from closures, built by [`from_fn`]: no struct and no trait
/// impl needed for a quick problem, and the closures may borrow local
/// parameters or a mesh.
#[derive(Clone, Copy)]
pub struct FnSystem<F, J = NoJacobian> {
    n: usize,
    f: F,
    jac: J,
}

impl<F, J> std::fmt::Debug for FnSystem<F, J> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnSystem").field("dim", &self.n).finish()
    }
}

/// The Jacobian slot of an [`FnSystem`] without one: implicit methods use
/// finite differences.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoJacobian;

/// y' = f(t, y) of dimension `n` from a closure `f(t, y, dydt)` that writes
/// f(t, y) into `dydt`.
///
/// ```
/// // The SIR epidemic model with β = 0.3, γ = 0.1, borrowed from the caller.
/// let (beta, gamma) = (0.3, 0.1);
/// let sir = ode::from_fn(3, |_t, y: &[f64], d: &mut [f64]| {
///     let infection = beta * y[0] * y[1];
///     d[0] = -infection;
///     d[1] = infection - gamma * y[1];
///     d[2] = gamma * y[1];
/// });
/// use ode::OdeSystem;
/// let mut d = [0.0; 3];
/// sir.rhs(0.0, &[0.99, 0.01, 0.0], &mut d);
/// assert!((d.iter().sum::<f64>()).abs() < 1e-18); // S + I + R is conserved
/// ```
pub fn from_fn<F>(n: usize, f: F) -> FnSystem<F>
where
    F: Fn(f64, &[f64], &mut [f64]),
{
    FnSystem {
        n,
        f,
        jac: NoJacobian,
    }
}

impl<F> FnSystem<F, NoJacobian> {
    /// Add an analytic Jacobian `jac(t, y, J)` writing ∂f/∂y column-major
    /// (`J[i + j * n] = ∂fᵢ/∂yⱼ`, J zeroed before each call), which implicit
    /// methods use instead of finite differences.
    ///
    /// ```
    /// use ode::OdeSystem;
    /// let k = 2.0;
    /// let sys = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -k * y[0])
    ///     .with_jacobian(|_t, _y: &[f64], j: &mut [f64]| j[0] = -k);
    /// let mut j = [0.0];
    /// assert!(sys.jacobian(0.0, &[1.0], &mut j));
    /// assert_eq!(j[0], -2.0);
    /// ```
    pub fn with_jacobian<J>(self, jac: J) -> FnSystem<F, J>
    where
        J: Fn(f64, &[f64], &mut [f64]),
    {
        FnSystem {
            n: self.n,
            f: self.f,
            jac,
        }
    }
}

impl<F> OdeSystem for FnSystem<F, NoJacobian>
where
    F: Fn(f64, &[f64], &mut [f64]),
{
    fn dim(&self) -> usize {
        self.n
    }
    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        (self.f)(t, y, dydt)
    }
}

impl<F, J> OdeSystem for FnSystem<F, J>
where
    F: Fn(f64, &[f64], &mut [f64]),
    J: Fn(f64, &[f64], &mut [f64]),
{
    fn dim(&self) -> usize {
        self.n
    }
    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        (self.f)(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        jac.fill(0.0);
        (self.jac)(t, y, jac);
        true
    }
}
