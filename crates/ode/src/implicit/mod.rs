//! Implicit one-step methods (lecture slides "Backward Euler" to
//! "Trapezoidal Rule").
//!
//! One tableau-driven diagonally implicit Runge–Kutta stepper, [`Dirk`],
//! runs every method here; the named methods are constructors. Each stage
//! equation is solved by [`crate::nonlinear::Newton`] with the linear solver
//! chosen in [`ImplicitConfig`].
//!
//! | id | order | R(z) | A-stable | L-stable |
//! |---|---|---|---|---|
//! | `backward_euler` | 1 | 1/(1 − z) | yes | yes |
//! | `trapezoidal` | 2 | (1 + z/2)/(1 − z/2) | yes | no (R(∞) = −1) |
//! | `implicit_midpoint` | 2 | (1 + z/2)/(1 − z/2) | yes | no |
//! | `sdirk2` | 2 | Alexander, γ = 1 − 1/√2 | yes | yes |
//! | `sdirk3` | 3 | Alexander, γ ≈ 0.4358665215 | yes | yes |

mod dirk;
pub mod tableaus;

pub use dirk::{Dirk, ImplicitConfig};

/// The fixed-step ids this module contributes to [`crate::Catalog::standard`], in order.
pub const IDS: [&str; 5] = [
    "backward_euler",
    "trapezoidal",
    "implicit_midpoint",
    "sdirk2",
    "sdirk3",
];

/// The implicit family's catalog entries: the methods of [`IDS`] (default
/// [`ImplicitConfig`]: modified Newton with dense LU), then the adaptive
/// `esdirk`.
pub fn catalog_entries() -> Vec<crate::Entry> {
    let mut v: Vec<crate::Entry> = IDS
        .iter()
        .map(|&id| {
            crate::Entry::fixed(id, move |n| Dirk::by_id(id, n, ImplicitConfig::default()))
                .expect("built-in DIRK ids build")
        })
        .collect();
    v.push(crate::Entry::adaptive("esdirk", |n| Ok(Dirk::esdirk(n))).expect("esdirk builds"));
    v
}
