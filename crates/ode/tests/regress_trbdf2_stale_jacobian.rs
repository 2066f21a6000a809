//! Regression: fixed-step `trbdf2` on Robertson from y₀ = (1, 0, 0).
//!
//! An audit found that fixed-step `trbdf2` failed with
//! `OdeError::NewtonNotConverged` on Robertson from its initial state at
//! Δt = 1e-2 and 1e-3, where `backward_euler` and the SDIRKs succeed. The
//! stage solves use a simplified Newton with one Jacobian per step, and that
//! Jacobian was always evaluated at (t₀, y₀). At y₀ = (1, 0, 0) it lacks
//! the stiff entries −10⁴y₃ − 6·10⁷y₂ (y₂ = y₃ = 0 there), so W = I − dΔtJ
//! is nearly the identity and the iteration diverges on the fast component
//! once y₂ becomes O(10⁻⁵). The "retry with a fresh Jacobian" evaluated J at
//! the same (t₀, y₀), so the retry failed the same way. The fix evaluates J
//! at the state where the failing stage is being solved (its last finite
//! Newton iterate, else its predictor) and retries; a genuine failure is
//! still reported with its iteration count and residual.
//!
//! The same runs showed W refactored in most fixed steps (2 336 of 3 600 at
//! Δt = 1e-2 over [4, 40]): the driver's Δt = tₖ₊₁ − tₖ differs in its last
//! bits from step to step and W was refactored on any change of dΔt. The
//! factorization count is now bounded by the Jacobian count.
//!
//! The values at t = 0.4, 4 and 40 are the published output of SUNDIALS'
//! `cvRoberts_dns` example (rtol 1e-4, so about four significant digits),
//! with the same relative tolerance, 2e-3, that `implicit_stiff.rs` uses for
//! the 2nd-order SDIRK at Δt = 0.01; y₁ + y₂ + y₃ = 1 is linear and kept by
//! every Runge–Kutta method up to the Newton tolerance.

use ode::problems::Robertson;
use ode::{Catalog, OdeError, OdeSystem, Stepper, integrate_fixed};

/// SUNDIALS `cvRoberts_dns` published output: (t, y) pairs.
const REFERENCE: [(f64, [f64; 3]); 3] = [
    (0.4, [9.8517e-01, 3.3864e-05, 1.4794e-02]),
    (4.0, [9.0553e-01, 2.2406e-05, 9.4452e-02]),
    (40.0, [7.1579e-01, 9.1838e-06, 2.8420e-01]),
];

fn check_robertson(dt: f64) {
    let sys = Robertson;
    let mut s = Catalog::standard().build("trbdf2", 3).unwrap();
    let mut y = [1.0, 0.0, 0.0];
    let mut t0 = 0.0;
    for (t, reference) in REFERENCE {
        let tot = integrate_fixed(s.as_mut(), &sys, t0, t, dt, &mut y, |_, _| {})
            .unwrap_or_else(|e| panic!("trbdf2 dt = {dt}: {e}"));
        println!("dt = {dt}, to t = {t}: {tot:?}");
        // At a constant Δt, W = I − dΔtJ changes only with J: the grid's
        // rounding of tₖ₊₁ − tₖ must not force a factorization per step.
        assert!(
            tot.stats.factorizations <= tot.stats.jac_evals + 1,
            "dt = {dt}: {:?}",
            tot.stats
        );
        t0 = t;
        for k in 0..3 {
            let rel = (y[k] - reference[k]).abs() / reference[k];
            assert!(
                rel < 2e-3,
                "dt = {dt}, t = {t}: y{} = {:e} vs {:e}",
                k + 1,
                y[k],
                reference[k]
            );
        }
        assert!(
            (y.iter().sum::<f64>() - 1.0).abs() < 1e-8,
            "dt = {dt}, t = {t}: mass {:e}",
            y.iter().sum::<f64>() - 1.0
        );
    }
}

#[test]
fn fixed_step_trbdf2_solves_robertson_from_y0_at_dt_1e_2() {
    check_robertson(1e-2);
}

#[test]
fn fixed_step_trbdf2_solves_robertson_from_y0_at_dt_1e_3() {
    check_robertson(1e-3);
}

/// A genuine failure is still an error, not a silently accepted step: for
/// y' = y², y(0) = 1, Δt = 10 the first stage equation
/// z − dΔt z² = 1 + dΔt (dΔt ≈ 2.93) has no real root (its discriminant
/// 1 − 4dΔt(1 + dΔt) < 0), so no Jacobian refresh can make Newton
/// converge. The error carries the iterations spent and the step leaves y
/// untouched.
#[test]
fn unsolvable_stage_is_still_reported() {
    struct Square;
    impl OdeSystem for Square {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[0] * y[0];
        }
        fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
            j[0] = 2.0 * y[0];
            true
        }
    }
    let mut s = ode::adaptive::TrBdf2::new(1);
    let mut y = [1.0];
    match Stepper::<Square>::step(&mut s, &Square, 0.0, 10.0, &mut y) {
        Err(OdeError::NewtonNotConverged { t, iterations, .. }) => {
            assert_eq!(t, 0.0);
            assert!(iterations >= 2, "{iterations} iterations");
        }
        other => panic!("expected NewtonNotConverged, got {other:?}"),
    }
    assert_eq!(y, [1.0]);
}
