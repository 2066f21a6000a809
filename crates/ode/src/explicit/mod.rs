//! Explicit one-step methods (lecture slides "Time discretization" to
//! "3rd Order (Accurate) Runge Kutta").
//!
//! [`ExplicitRk`] runs any validated explicit Butcher tableau; the classic
//! methods are constructors of it. [`SspRk2`] and [`SspRk3`] are the lecture's
//! own formulation, averages of forward-Euler steps, kept as separate types
//! because that is the form the lecture teaches and whose agreement with the
//! tableau form is a test.

pub(crate) mod kernels;
mod rk;
mod ssp;

pub use rk::ExplicitRk;
pub use ssp::{SspRk2, SspRk3};
