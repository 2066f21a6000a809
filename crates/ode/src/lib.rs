//! # ode: time steppers for research and teaching
//!
//! Explicit, implicit and second-order (Newmark-family) steppers for
//! y' = f(t, y) and x'' = M⁻¹F(t, x, v), built from the lecture
//! *Particles and ODEs*. Every method knows its id, its order and its
//! stability function R(z) on y' = λy; every step runs in a preallocated
//! workspace; every failure is an [`OdeError`] with context.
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
pub mod error;
pub mod explicit;
pub mod fit;
pub mod implicit;
pub mod linear;
pub mod mechanical;
pub mod nonlinear;
pub mod order_conditions;
pub mod problems;
pub mod radau;
pub mod rosenbrock;
pub mod solve;
pub mod stepper;
pub mod system;
pub mod tableau;

pub use adaptive::{AdaptiveStepper, Direction, Event, Tolerances};
pub use catalog::{Catalog, Family};
pub use driver::{FixedSpan, integrate_fixed_output};
pub use driver::{Totals, integrate_fixed};
pub use error::{LinearError, OdeError};
pub use explicit::{ExplicitRk, SspRk2, SspRk3};
pub use num_complex::Complex64;
pub use solve::{Output, Scheme, Solution, SolveOptions, SolveStats, Status, solve};
pub use stepper::{DynStepper, Method, StabilityProperties, StepStats, Stepper};
pub use system::{Counted, OdeSystem};
pub use tableau::Tableau;
