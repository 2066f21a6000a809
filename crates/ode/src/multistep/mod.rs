//! Linear multistep methods: variable-step, variable-order BDF and NDF, and
//! the linear stability analysis of multistep formulas.
//!
//! [`Bdf`] runs `bdf` (backward differentiation formulas, orders 1–5) and
//! `ndf` (Klopfenstein–Shampine numerical differentiation formulas, orders
//! 1–5, the formulas of MATLAB's `ode15s`) in one code: the two differ only
//! in the constants κ_k of the corrector (module [`bdf`]). Their stage
//! equation is solved by the crate's one Newton
//! ([`crate::nonlinear::Newton`]).
//!
//! A multistep method has no single amplification factor R(z): on
//! y' = λy its step is a recurrence over k + 1 values, stable when every
//! root of the characteristic polynomial ρ(ζ) − z σ(ζ) lies in the unit
//! disk. [`lmm`] gives the formulas' ρ and σ, the boundary locus
//! z(θ) = ρ(e^{iθ})/σ(e^{iθ}), the A(α) angle measured from it, the left
//! end of the stable real interval, and zero-stability (BDF1–6 are
//! zero-stable, BDF7 is not).

pub mod bdf;
pub mod lmm;

pub use bdf::{Bdf, MAX_ORDER};
pub use lmm::{Lmm, LmmAnalysis, LmmKind};

/// The catalog entries of `bdf` and `ndf`: fixed-step (order 5, started by
/// `esdirk`) and adaptive (orders 1–5, step and order chosen by the
/// method); both marked multistep (no single R(z); studies use
/// [`crate::Method::linear_multistep`]).
pub fn catalog_entries() -> Vec<crate::Entry> {
    vec![
        crate::Entry::adaptive("bdf", |n| Ok(Bdf::bdf(n)))
            .expect("bdf builds")
            .multistep(),
        crate::Entry::adaptive("ndf", |n| Ok(Bdf::ndf(n)))
            .expect("ndf builds")
            .multistep(),
    ]
}
