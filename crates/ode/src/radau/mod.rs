//! Radau IIA: fully implicit collocation, the reference stiff method of
//! Hairer & Wanner (*Solving ODEs II*, §IV.5, §IV.8) and the usual winner
//! at tight tolerances.
//!
//! | id | order | stages | stage order | R(z) | A-stable | L-stable | dense |
//! |---|---|---|---|---|---|---|---|
//! | `radau5` | 5 | 3 | 3 | (2,3) Padé | yes | yes | collocation polynomial, order 3 |
//!
//! The transformed simplified Newton iteration runs on the one implicit
//! core: the real system through [`crate::nonlinear::Newton::factor`] and
//! `solve_w`, the complex one through
//! [`crate::nonlinear::Newton::factor_shifted`] and `solve_shifted`, the
//! convergence test is the core's [`crate::nonlinear::RateTest`], and J's
//! reuse follows the core's policy (`begin_step`, `note_rejected`,
//! `note_rate`).

mod constants;
mod radau5;

pub use radau5::{RADAU5_KEEP_JACOBIAN_RATE, Radau5};

/// The catalog entry `radau5`, fixed-step and adaptive (dense LU).
pub fn catalog_entries() -> Vec<crate::Entry> {
    vec![crate::Entry::adaptive("radau5", |n| Ok(Radau5::new(n))).expect("radau5 builds")]
}
