//! # ode: time steppers for research and teaching
//!
//! Explicit, implicit and second-order (Newmark-family) steppers for
//! y' = f(t, y) and x'' = M⁻¹F(t, x, v), built from the lecture
//! *Particles and ODEs*. Every method knows its id, its order and its
//! stability function R(z) on y' = λy; every step runs in a preallocated
//! workspace; every failure is an [`OdeError`] with context.
//!
//! The entry point is [`solve()`]: a problem ([`Ivp`]: system, span, y₀),
//! a method id from the [`Catalog`], a [`Scheme`] and [`SolveOptions`].
//!
//! ```
//! use ode::{Ivp, Scheme, SolveOptions};
//! // y'' = −y as a first-order system, from closures: no struct needed.
//! let osc = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| {
//!     d[0] = y[1];
//!     d[1] = -y[0];
//! });
//! let opts = SolveOptions { dense: true, ..Default::default() };
//! let sol = ode::solve(&Ivp::new(&osc, (0.0, 10.0), &[1.0, 0.0]), "dopri5",
//!                      Scheme::adaptive(1e-9, 1e-12), &opts).unwrap();
//! assert!((sol.y_end[0] - 10f64.cos()).abs() < 1e-7);
//! assert!((sol.at(2.5).unwrap()[0] - 2.5f64.cos()).abs() < 1e-7);
//! ```
//!
//! Underneath, every stepper can be driven directly:
//!
//! ```
//! use ode::{Catalog, OdeSystem, integrate_fixed};
//! struct Decay;
//! impl OdeSystem for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
//! }
//! let mut stepper = Catalog::standard().build("ssp_rk3", 1).unwrap();
//! let mut y = [1.0];
//! let totals = integrate_fixed(stepper.as_mut(), &Decay, 0.0, 1.0, 0.01, &mut y, |_, _| {}).unwrap();
//! assert_eq!(totals.steps, 100);
//! assert!((y[0] - (-1.0f64).exp()).abs() < 1e-6);
//! ```
#![warn(missing_docs)]

pub mod adaptive;
pub mod catalog;
pub mod driver;
pub mod entry;
pub mod error;
pub mod explicit;
pub mod fit;
pub mod implicit;
pub mod linear;
pub mod mechanical;
pub mod multistep;
pub mod nonlinear;
pub mod order_conditions;
pub mod problems;
pub mod solution;
pub mod solve;
pub mod stepper;
pub mod system;
pub mod tableau;

pub use adaptive::{AdaptiveStepper, Direction, Event, Tolerances};
pub use catalog::Catalog;
pub use driver::{FixedSpan, integrate_fixed_output};
pub use driver::{Totals, integrate_fixed};
pub use entry::{Entry, Family, FitWindow, MethodInfo};
pub use error::{LinearError, OdeError};
pub use explicit::{ExplicitRk, SspRk2, SspRk3};
pub use num_complex::Complex64;
pub use solution::{DenseOutput, Solution, SolveError, SolveStats, Status};
pub use solve::{Ivp, Output, Scheme, SolveOptions, solve, solve_adaptive, solve_fixed};
pub use stepper::{DynStepper, Method, StabilityProperties, StepStats, Stepper};
pub use system::{Counted, FnSystem, NoJacobian, OdeSystem, from_fn};
pub use tableau::Tableau;
