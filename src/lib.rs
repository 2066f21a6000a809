//! # odelab
//!
//! A thin facade over the three crates of the workspace: `ode` (steppers
//! and solvers; always), `particles` (F = ma particle systems; feature
//! `particles`, with `render` for its pictures) and `study` (the
//! experiments that write `reports/`; feature `study`).
#![warn(missing_docs)]

pub use ode;
#[cfg(feature = "particles")]
pub use particles;
#[cfg(feature = "study")]
pub use study;

// The README's example is compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
