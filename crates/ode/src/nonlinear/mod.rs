//! Nonlinear solvers for implicit stage equations (lecture slide "Backward
//! Euler": "Newton iteration.... linearize, solve, linearize, solve, etc.";
//! "Some applications ... only use one linearize and solve cycle"; "Sometimes
//! f is already linear in y").
//!
//! The one implicit core of the crate. Every implicit family writes its stage
//! equations as D (z − ψ) = c·g(z) ([`StageFunction`]; [`OdeStage`] for
//! z = ψ + c f(τ, z)) and hands them to [`Newton`]: one Newton iteration with
//! one rate-based convergence test, one Jacobian and factorization reuse
//! policy, one set of counters, over the linear solvers of
//! [`crate::linear`] (dense LU, sparse LU or CG, chosen by [`LinearChoice`]),
//! with J analytic when the function provides it and from the one
//! finite-difference Jacobian otherwise (dense, or coloured sparse, with
//! per-component increments around a freshly evaluated base point;
//! [`fd_jacobian`] is its public face for systems).
//!
//! Families on it: [`crate::implicit::Dirk`] (backward Euler, trapezoidal,
//! implicit midpoint, SDIRK, `esdirk`), [`crate::adaptive::TrBdf2`], the
//! BDF/NDF corrector, and the implicit second-order schemes of
//! [`crate::mechanical`].

mod jacobian;
mod newton;
mod params;
mod rate;
mod stage;

pub use jacobian::{FdScheme, fd_jacobian, fd_jacobian_central, fd_time_derivative};
pub use newton::{Convergence, LinearChoice, Newton, NewtonInfo, NewtonMode, NewtonParams};
pub use rate::{RateTest, Verdict};
pub use stage::{Linearity, OdeStage, StageFunction};
