//! A problem from parts: any system, a span, y₀ and, if known, the exact
//! solution, so that a user's problem needs no trait impl to enter the
//! studies.

use super::Problem;
use crate::OdeSystem;

/// The exact solution y(t) written into `out`.
type Exact = Box<dyn Fn(f64, &mut [f64]) + Send + Sync>;

/// A [`Problem`] assembled from a system (a struct or [`crate::from_fn`]
/// closures), a name, a span and y₀, with an optional exact solution and
/// stiffness flag. Every [`OdeSystem`] method (Jacobians, sparsity, the
/// fused update) is the system's own.
///
/// ```
/// use ode::problems::{Custom, Problem};
/// let gauss = Custom::new(
///     "gauss",
///     ode::from_fn(1, |t, y: &[f64], d: &mut [f64]| d[0] = -2.0 * t * y[0]),
///     (0.0, 2.0),
///     vec![1.0],
/// )
/// .with_exact(|t, out| out[0] = (-t * t).exp());
/// let mut y = [0.0];
/// assert!(gauss.exact(1.0, &mut y));
/// assert_eq!(y[0], (-1.0f64).exp());
/// ```
pub struct Custom<S> {
    name: String,
    system: S,
    span: (f64, f64),
    y0: Vec<f64>,
    exact: Option<Exact>,
    stiff: bool,
}

impl<S: OdeSystem> Custom<S> {
    /// `system` on `span` = (t₀, t₁) from `y0`, named `name` (reports and
    /// file names key on it).
    pub fn new(name: impl Into<String>, system: S, span: (f64, f64), y0: Vec<f64>) -> Self {
        Custom {
            name: name.into(),
            system,
            span,
            y0,
            exact: None,
            stiff: false,
        }
    }

    /// The exact solution y(t) (written into its second argument).
    pub fn with_exact(mut self, f: impl Fn(f64, &mut [f64]) + Send + Sync + 'static) -> Self {
        self.exact = Some(Box::new(f));
        self
    }

    /// Mark the problem stiff (studies file it in their stiff set).
    pub fn stiff(mut self, stiff: bool) -> Self {
        self.stiff = stiff;
        self
    }
}

impl<S: OdeSystem> OdeSystem for Custom<S> {
    #[inline]
    fn dim(&self) -> usize {
        self.system.dim()
    }
    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.system.rhs(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        self.system.jacobian(t, y, jac)
    }
    fn jvp(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.system.jvp(t, y, v, out)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.system.jacobian_pattern()
    }
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], values: &mut [f64]) -> bool {
        self.system.jacobian_sparse_values(t, y, values)
    }
    fn is_linear(&self) -> bool {
        self.system.is_linear()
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
        self.system.rhs_axpy(t, x, base, a, out, dydt)
    }
}

impl<S: OdeSystem + Send + Sync> Problem for Custom<S> {
    fn name(&self) -> &str {
        &self.name
    }
    fn y0(&self) -> Vec<f64> {
        self.y0.clone()
    }
    fn t0(&self) -> f64 {
        self.span.0
    }
    fn t1(&self) -> f64 {
        self.span.1
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        match &self.exact {
            Some(f) => {
                f(t, out);
                true
            }
            None => false,
        }
    }
    fn is_stiff(&self) -> bool {
        self.stiff
    }
}
