//! The stiff test set, run as a user would (issue 11): `bdf`, `ndf`,
//! `esdirk` and `trbdf2` on HIRES, Robertson to 10¹¹, Van der Pol
//! μ = 1000, the Oregonator and the 1-D Brusselator (N = 32), with and
//! without a user Jacobian, at rtol 10⁻⁴, 10⁻⁶, 10⁻⁸, 10⁻¹⁰ (atol = 10⁻⁴·rtol
//! on Robertson and HIRES, atol = rtol on the others).
//!
//! References: SciPy's Radau (Hairer & Wanner's RADAU5 algorithm, another
//! implementation than ours) at rtol 10⁻¹³, cross-checked against SciPy's
//! LSODA (ODEPACK) to ≤ 3·10⁻¹¹ relative, and against the published values
//! of Hairer & Wanner and the IVP test set where they exist (see
//! `stiff_refs`).
//!
//! The error of a run is measured in the tolerance's own units,
//! maxᵢ |yᵢ − rᵢ| / (atol + rtol·|rᵢ|) at the final time. What must hold:
//! - every run returns `Ok` (no method fails with a typed error);
//! - no run returns `Ok` with an error above 10³ (tol units);
//! - for `bdf`, `ndf` and `esdirk`, at least 80 % of the runs end within
//!   10·tol;
//! - finite-difference and analytic Jacobians take the same number of
//!   accepted steps within 10 % (the finite-difference Jacobian is accurate
//!   enough that the method cannot tell).

mod stiff_refs;

use ode::problems::{
    Brusselator1d, Hires, Oregonator, Problem, Robertson, VanDerPol, WithoutJacobian,
};
use ode::{Ivp, OdeSystem, Output, Scheme, SolveOptions, solve};
use stiff_refs::*;

struct Case {
    name: &'static str,
    analytic: &'static dyn OdeSystem,
    fd: &'static dyn OdeSystem,
    y0: Vec<f64>,
    t1: f64,
    reference: &'static [f64],
    atol_factor: f64,
}

fn cases() -> Vec<Case> {
    fn leak<T: 'static>(v: T) -> &'static T {
        Box::leak(Box::new(v))
    }
    vec![
        Case {
            name: "hires",
            analytic: leak(Hires),
            fd: leak(WithoutJacobian(Hires)),
            y0: Hires.y0(),
            t1: 321.8122,
            reference: &HIRES,
            atol_factor: 1e-4,
        },
        Case {
            name: "robertson_1e11",
            analytic: leak(Robertson),
            fd: leak(WithoutJacobian(Robertson)),
            y0: vec![1.0, 0.0, 0.0],
            t1: 1e11,
            reference: &ROBERTSON_1E11,
            atol_factor: 1e-4,
        },
        Case {
            name: "van_der_pol_1000",
            analytic: leak(VanDerPol::new(1000.0)),
            fd: leak(WithoutJacobian(VanDerPol::new(1000.0))),
            y0: vec![2.0, 0.0],
            t1: 2000.0,
            reference: &VDP_1000_T2000,
            atol_factor: 1.0,
        },
        Case {
            name: "oregonator",
            analytic: leak(Oregonator),
            fd: leak(WithoutJacobian(Oregonator)),
            y0: Oregonator.y0(),
            t1: 360.0,
            reference: &OREGONATOR,
            atol_factor: 1.0,
        },
        Case {
            name: "brusselator_1d",
            analytic: leak(Brusselator1d::new(32)),
            fd: leak(WithoutJacobian(Brusselator1d::new(32))),
            y0: Brusselator1d::new(32).y0(),
            t1: 10.0,
            reference: &BRUSSELATOR_32,
            atol_factor: 1.0,
        },
    ]
}

const TOLS: [f64; 4] = [1e-4, 1e-6, 1e-8, 1e-10];

/// Runs `id` over the whole set; returns (errors in tol units, problems).
fn sweep(id: &str) -> Vec<f64> {
    let mut errs = Vec::new();
    let mut problems = Vec::new();
    for c in cases() {
        for rtol in TOLS {
            let atol = c.atol_factor * rtol;
            let opts = SolveOptions {
                output: Output::Final,
                max_steps: 1_000_000,
                ..Default::default()
            };
            let mut steps = [0u64; 2];
            for (k, sys) in [c.analytic, c.fd].into_iter().enumerate() {
                let what = if k == 0 { "analytic J" } else { "differences" };
                match solve(
                    &Ivp::new(sys, (0.0, c.t1), &c.y0),
                    id,
                    Scheme::adaptive(rtol, atol),
                    &opts,
                ) {
                    Ok(s) => {
                        let e = tol_error(&s.y_end, c.reference, rtol, atol);
                        if e > 1e3 {
                            problems.push(format!(
                                "{} rtol {rtol:e} ({what}): Ok with error {e:.3e} tol",
                                c.name
                            ));
                        }
                        errs.push(e);
                        steps[k] = s.stats.accepted;
                    }
                    Err(e) => problems.push(format!("{} rtol {rtol:e} ({what}): {e}", c.name)),
                }
            }
            let (a, f) = (steps[0] as f64, steps[1] as f64);
            if a > 0.0 && f > 0.0 && (f / a - 1.0).abs() > 0.1 {
                problems.push(format!(
                    "{} rtol {rtol:e}: {f} steps with differences vs {a} analytic",
                    c.name
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{id}:\n{}", problems.join("\n"));
    errs
}

fn within_ten(errs: &[f64]) -> f64 {
    errs.iter().filter(|&&e| e <= 10.0).count() as f64 / errs.len() as f64
}

#[test]
fn bdf_on_the_stiff_test_set() {
    let e = sweep("bdf");
    assert!(
        within_ten(&e) >= 0.8,
        "bdf: {:.0} % within 10·tol: {e:?}",
        100.0 * within_ten(&e)
    );
}

#[test]
fn ndf_on_the_stiff_test_set() {
    let e = sweep("ndf");
    assert!(
        within_ten(&e) >= 0.8,
        "ndf: {:.0} % within 10·tol: {e:?}",
        100.0 * within_ten(&e)
    );
}

#[test]
fn esdirk_on_the_stiff_test_set() {
    let e = sweep("esdirk");
    assert!(
        within_ten(&e) >= 0.8,
        "esdirk: {:.0} % within 10·tol: {e:?}",
        100.0 * within_ten(&e)
    );
}

#[test]
fn trbdf2_on_the_stiff_test_set() {
    sweep("trbdf2");
}
