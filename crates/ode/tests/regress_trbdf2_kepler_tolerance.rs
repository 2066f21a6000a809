//! Regression: `trbdf2` on Kepler kept one Jacobian for the whole solve
//! (issue 11, finding 4).
//!
//! Kepler e = 0.6 over 10 orbits took 134 752 steps at rtol 10⁻¹⁰ with one
//! Jacobian evaluation and 21 802 rejected steps (1 787 at 10⁻⁸, 8 442 at
//! 10⁻⁹). The problem is not stiff, so W = I − dΔtJ ≈ I whatever J is and
//! Newton kept contracting with the J of t = 0; but the error estimate is
//! filtered as W⁻¹e, and with a J from another part of the orbit the
//! filtered estimate no longer tracks the local error, so the controller
//! rejected and re-tried. The shared stage solver's reuse policy now
//! refreshes J after a rejected step (unless J is from that step), when
//! Newton contracts slowly, and for `trbdf2` when J is older than
//! `TRBDF2_MAX_JAC_AGE` steps.
//!
//! What is measured against theory, with the exact solution (Kepler's
//! equation) as reference:
//! - rejections are rare (≤ 1 % of the accepted steps; on the old policy
//!   7–19 % at rtol ≤ 10⁻⁸);
//! - the error follows the tolerance as the control predicts for a method
//!   of order p = 2 with an O(Δt³) local error. Plain error-per-step
//!   control gives global error ∝ tol^(p/(p+1)) = tol^(2/3): the slope of
//!   log err against log rtol over 10⁻⁶ … 10⁻⁷ must be 2/3 ± 0.15. Below
//!   `TRBDF2_PROPORTIONAL_BELOW` = 10⁻⁷ the local test is tightened by
//!   (10⁻⁷/rtol)^(1/2), which makes the global error proportional to tol:
//!   the slope over 10⁻⁷ … 10⁻¹⁰ must be 1 ± 0.1. The error must fall at
//!   every tighter tolerance. (The error over 10 orbits is large in units
//!   of tol, ~10⁶ tol at 10⁻⁶, as for every method on this problem: the
//!   phase error grows with the number of orbits. `dopri5` has
//!   err/tol ≈ 10⁴ here.)

use ode::adaptive::TRBDF2_PROPORTIONAL_BELOW;
use ode::fit::loglog_slope;
use ode::problems::{Kepler, Problem};
use ode::{Ivp, Output, Scheme, SolveOptions, solve};

#[test]
fn trbdf2_kepler_rejects_rarely_and_its_error_follows_the_tolerance() {
    static K: std::sync::LazyLock<Kepler> = std::sync::LazyLock::new(|| Kepler::new(0.6));
    let k: &'static Kepler = &K;
    let t1 = 20.0 * std::f64::consts::PI;
    let mut exact = vec![0.0; 4];
    assert!(k.exact(t1, &mut exact));
    let opts = SolveOptions {
        output: Output::Final,
        max_steps: 2_000_000,
        ..Default::default()
    };
    let tols = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
    let mut errs = Vec::new();
    for rtol in tols {
        let s = solve(
            &Ivp::new(k, (0.0, t1), &k.y0()),
            "trbdf2",
            Scheme::adaptive(rtol, rtol),
            &opts,
        )
        .unwrap_or_else(|e| panic!("rtol {rtol:e}: {e}"));
        assert!(
            s.stats.rejected * 100 <= s.stats.accepted,
            "rtol {rtol:e}: {:?}",
            s.stats
        );
        let err = s
            .y_end
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        errs.push(err);
    }
    assert!(errs.windows(2).all(|w| w[1] < w[0]), "errors {errs:?}");
    assert_eq!(TRBDF2_PROPORTIONAL_BELOW, tols[2]);
    let plain = loglog_slope(&tols[1..3], &errs[1..3]);
    assert!(
        (plain - 2.0 / 3.0).abs() <= 0.15,
        "slope {plain} over 1e-6…1e-7, errors {errs:?}"
    );
    let proportional = loglog_slope(&tols[2..], &errs[2..]);
    assert!(
        (proportional - 1.0).abs() <= 0.1,
        "slope {proportional} over 1e-7…1e-10, errors {errs:?}"
    );
}
