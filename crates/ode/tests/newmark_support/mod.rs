//! Helpers shared by the `newmark_*` test binaries.
#![allow(dead_code)]

use ode::mechanical::{DynMechStepper, MechEntry, catalog};

/// Least-squares slope of ln(err) against ln(h).
// Not every binary that includes this module fits an order.
#[allow(unused_imports)]
pub use ode::fit::loglog_slope as slope;

/// The catalog entry `id`.
pub fn entry(id: &str) -> MechEntry {
    catalog()
        .into_iter()
        .find(|e| e.id == id)
        .unwrap_or_else(|| panic!("no scheme {id}"))
}

/// Build `id` for `dof` degrees of freedom.
pub fn build(id: &str, dof: usize) -> DynMechStepper {
    (entry(id).build)(dof).unwrap()
}
