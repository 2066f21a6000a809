//! Test problems: systems y' = f(t, y) with their initial values, default
//! spans, exact solutions where they exist, stiffness and invariants.
//!
//! Each problem is a type implementing [`OdeSystem`] (with an analytic dense
//! Jacobian, and for the Brusselator a sparse one) and [`Problem`], which
//! describes the experiment: a stable snake_case [`Problem::name`] that
//! studies and reports key on, y₀, [t₀, t₁], [`Problem::exact`] and
//! [`Problem::invariants`]. [`standard`] lists one instance of each, so a
//! study iterates problems the way it iterates the method catalog.
//!
//! | name | system | exact | stiff |
//! |---|---|---|---|
//! | `linear_real` | y' = λy, λ = −1 | yes | no |
//! | `linear_complex` | y' = λy, λ = −½ + 4i, as 2-D real | yes | no |
//! | `harmonic_oscillator` | x'' = −ω²x, ω = 1 | yes | no |
//! | `damped_oscillator` | x'' + 2ζωx' + ω²x = 0, ω = 2, ζ = 0.1 | yes | no |
//! | `riccati_manufactured` | y' = −y² + g(t), manufactured | yes | no |
//! | `heat_1d` | u_t = u_xx, 32 interior points | yes (semi-discrete) | yes |
//! | `van_der_pol` | μ = 1 | no | no |
//! | `van_der_pol_stiff` | μ = 1000 | no | yes |
//! | `lorenz` | σ = 10, ρ = 28, β = 8/3 | no | no |
//! | `kepler` | eccentricity 0.5 | yes (Kepler's equation) | no |
//! | `robertson` | k₁ = 0.04, k₂ = 3·10⁷, k₃ = 10⁴ | no | yes |
//! | `brusselator_1d` | Hairer–Wanner II, N = 32 | no | yes |
//! | `hires` | Hairer–Wanner II §IV.10, 8 reactions | no | yes |
//! | `oregonator` | Field–Noyes (Hairer–Wanner II §IV.10) | no | yes |
//!
//! The model problem y' = λy is the lecture's (slide "Well-Posed vs.
//! Ill-Posed ODEs"); the others are the standard test set of Hairer, Nørsett
//! & Wanner, *Solving ODEs I* (non-stiff) and Hairer & Wanner, *Solving
//! ODEs II* (stiff), cited per problem.
//!
//! ```
//! use ode::problems::{self, Problem};
//! for p in problems::standard() {
//!     let y0 = p.y0();
//!     assert_eq!(y0.len(), p.dim());
//!     let mut f = vec![0.0; p.dim()];
//!     p.rhs(p.t0(), &y0, &mut f);
//!     assert!(f.iter().all(|v| v.is_finite()), "{}", p.name());
//! }
//! ```

mod brusselator;
mod custom;
mod linear;
mod nonlinear;
mod stiff;

pub use brusselator::Brusselator1d;
pub use custom::Custom;
pub use linear::{DampedOscillator, HarmonicOscillator, Heat1d, LinearComplex, LinearScalar};
pub use nonlinear::{Kepler, Lorenz, RiccatiManufactured, Robertson, VanDerPol};
pub use stiff::{Hires, Oregonator};

use crate::OdeSystem;

/// A conserved quantity of a problem, evaluated at one state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Invariant {
    /// Stable snake_case name (`energy`, `angular_momentum`, `mass`).
    pub name: &'static str,
    /// Its value at the given state.
    pub value: f64,
}

/// The description of a test problem: what to integrate, over which span,
/// and what the answer is where it is known.
///
/// `Problem` extends [`OdeSystem`], so a `&dyn Problem` is also a
/// `&dyn OdeSystem` (trait upcasting) and can be handed to any stepper.
pub trait Problem: OdeSystem + Send + Sync {
    /// Stable snake_case name; studies and reports key on it.
    fn name(&self) -> &str;
    /// The initial value y(t₀) (length [`OdeSystem::dim`]).
    fn y0(&self) -> Vec<f64>;
    /// Start time t₀ (default 0).
    fn t0(&self) -> f64 {
        0.0
    }
    /// Default end time t₁ of the experiment.
    fn t1(&self) -> f64;
    /// Write the exact solution y(t) into `out` and return `true`, or return
    /// `false` (the default) if no closed form is known.
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        let _ = (t, out);
        false
    }
    /// `true` if explicit methods are limited by stability rather than
    /// accuracy on the default span (eigenvalues of the Jacobian with
    /// |λ|(t₁ − t₀) ≫ 1 far into the left half-plane).
    fn is_stiff(&self) -> bool {
        false
    }
    /// The problem's invariants evaluated at `(t, y)`; empty (the default)
    /// if it has none.
    fn invariants(&self, t: f64, y: &[f64]) -> Vec<Invariant> {
        let _ = (t, y);
        Vec::new()
    }
}

/// One instance of every problem in the catalog, with the parameters of the
/// table in the [module docs](self). Names are unique.
pub fn standard() -> Vec<Box<dyn Problem>> {
    vec![
        Box::new(LinearScalar::new(-1.0)),
        Box::new(LinearComplex::new(-0.5, 4.0)),
        Box::new(HarmonicOscillator::new(1.0)),
        Box::new(DampedOscillator::new(2.0, 0.1)),
        Box::new(RiccatiManufactured),
        Box::new(Heat1d::new(32)),
        Box::new(VanDerPol::new(1.0)),
        Box::new(VanDerPol::new(1000.0).named("van_der_pol_stiff")),
        Box::new(Lorenz::standard()),
        Box::new(Kepler::new(0.5)),
        Box::new(Robertson),
        Box::new(Brusselator1d::new(32)),
        Box::new(Hires),
        Box::new(Oregonator),
    ]
}

/// A system seen without its analytic Jacobian: `jacobian`, `jvp` and
/// `jacobian_sparse_values` report "not provided", so implicit methods fall
/// back on finite differences. The sparsity pattern is kept (it is
/// structure, not values: coloured differences still need it). This is how
/// a user without a Jacobian meets a solver, and how tests compare the
/// finite-difference path with the analytic one on the same problem.
///
/// ```
/// use ode::OdeSystem;
/// use ode::problems::{Robertson, WithoutJacobian};
/// let mut j = [0.0; 9];
/// assert!(Robertson.jacobian(0.0, &[1.0, 0.0, 0.0], &mut j));
/// assert!(!WithoutJacobian(Robertson).jacobian(0.0, &[1.0, 0.0, 0.0], &mut j));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WithoutJacobian<S>(pub S);

impl<S: OdeSystem> OdeSystem for WithoutJacobian<S> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.0.rhs(t, y, dydt)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.0.jacobian_pattern()
    }
    fn is_linear(&self) -> bool {
        self.0.is_linear()
    }
}

impl<P: Problem> Problem for WithoutJacobian<P> {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn y0(&self) -> Vec<f64> {
        self.0.y0()
    }
    fn t0(&self) -> f64 {
        self.0.t0()
    }
    fn t1(&self) -> f64 {
        self.0.t1()
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        self.0.exact(t, out)
    }
    fn is_stiff(&self) -> bool {
        self.0.is_stiff()
    }
    fn invariants(&self, t: f64, y: &[f64]) -> Vec<Invariant> {
        self.0.invariants(t, y)
    }
}

/// Look a problem of [`standard`] up by name.
///
/// ```
/// let p = ode::problems::by_name("kepler").unwrap();
/// assert_eq!(p.dim(), 4);
/// assert!(ode::problems::by_name("nope").is_none());
/// ```
pub fn by_name(name: &str) -> Option<Box<dyn Problem>> {
    standard().into_iter().find(|p| p.name() == name)
}

#[cfg(test)]
mod tests;
