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

use crate::catalog::{Catalog, Family};

/// The ids this module registers in [`Catalog::standard`], in order.
pub const IDS: [&str; 5] = [
    "backward_euler",
    "trapezoidal",
    "implicit_midpoint",
    "sdirk2",
    "sdirk3",
];

/// Add the implicit methods to the catalog (default [`ImplicitConfig`]:
/// modified Newton with dense LU).
pub(crate) fn register(catalog: &mut Catalog) {
    for id in IDS {
        catalog.register(id, Family::Implicit, move |n| {
            Ok(Box::new(Dirk::by_id(id, n, ImplicitConfig::default())?))
        });
    }
}
