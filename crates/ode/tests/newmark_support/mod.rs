//! Helpers shared by the `newmark_*` test binaries.
#![allow(dead_code)]

use ode::mechanical::{DynMechStepper, MechEntry, catalog};

/// Least-squares slope of log(err) against log(h).
pub fn slope(h: &[f64], err: &[f64]) -> f64 {
    let n = h.len() as f64;
    let lx: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = err.iter().map(|v| v.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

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
