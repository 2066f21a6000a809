//! Nonlinear solvers for implicit stage equations (lecture slide "Backward
//! Euler": "Newton iteration.... linearize, solve, linearize, solve, etc.";
//! "Some applications ... only use one linearize and solve cycle"; "Sometimes
//! f is already linear in y").
//!
//! [`Newton`] solves z = ψ + c·f(τ, z) for one stage with the iteration
//! matrix W = I − cJ, J = ∂f/∂y analytic when the system gives it and by
//! finite differences ([`fd_jacobian`]) otherwise. The linear solves go
//! through [`crate::linear::LinearSolver`] (dense LU, sparse LU or CG,
//! chosen by [`LinearChoice`]).

mod jacobian;
mod newton;
mod params;

pub use jacobian::{FdScheme, fd_jacobian, fd_jacobian_central};
pub use newton::{LinearChoice, Newton, NewtonMode, NewtonParams};
