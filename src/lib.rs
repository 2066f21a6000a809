//! # odelab
//!
//! A thin facade over the three crates of the workspace:
//! [`ode`] (steppers and solvers), [`particles`] (F = ma particle systems) and
//! [`study`] (the experiments that write `reports/`).
#![warn(missing_docs)]

pub use ode;
pub use particles;
pub use study;

// The README's example is compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
