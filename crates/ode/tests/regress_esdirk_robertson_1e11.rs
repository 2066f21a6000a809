//! Regression: `esdirk` failed on Robertson to t = 10¹¹ (issue 11,
//! findings 2 and 3).
//!
//! With the analytic Jacobian at rtol 10⁻² and 10⁻³ (atol = 10⁻⁴·rtol) it
//! ended in `StepSizeUnderflow` near t ≈ 10⁸ and 6·10⁶ with Δt ~ 10⁻⁷…10⁻⁹,
//! although a stiffly accurate L-stable method can take steps of the size of
//! t there. Without a Jacobian it failed the same way at rtol 10⁻² … 10⁻⁶
//! and took ~160 000 steps at tighter tolerances (analytic: 300–3500): the
//! finite-difference increment max(|yⱼ|, 1)·√ε perturbed y₂ ≈ 10⁻¹³ by
//! 1.5·10⁻⁸ and made ∂f₃/∂y₂ ≈ 0.45 instead of ≈ 6·10⁻⁶.
//!
//! Both must now end `Ok`, within the bar (no `Ok` with an error
//! above 10³·tol), and the finite-difference run must take about as many
//! steps as the analytic one.

mod stiff_refs;

use ode::problems::{Robertson, WithoutJacobian};
use ode::{Ivp, OdeSystem, Output, Scheme, Solution, SolveOptions, solve};
use stiff_refs::{ROBERTSON_1E11, tol_error};

fn run(sys: &'static dyn OdeSystem, rtol: f64) -> Solution {
    let opts = SolveOptions {
        output: Output::Final,
        max_steps: 200_000,
        ..Default::default()
    };
    let scheme = Scheme::adaptive(rtol, 1e-4 * rtol);
    solve(
        &Ivp::new(sys, (0.0, 1e11), &[1.0, 0.0, 0.0]),
        "esdirk",
        scheme,
        &opts,
    )
    .unwrap_or_else(|e| panic!("rtol {rtol:e}: {e}"))
}

#[test]
fn esdirk_reaches_1e11_with_and_without_jacobian() {
    static ANALYTIC: Robertson = Robertson;
    static FD: WithoutJacobian<Robertson> = WithoutJacobian(Robertson);
    for rtol in [1e-2, 1e-3, 1e-4, 1e-6, 1e-8] {
        let a = run(&ANALYTIC, rtol);
        let f = run(&FD, rtol);
        for (what, s) in [("analytic", &a), ("finite differences", &f)] {
            let e = tol_error(&s.y_end, &ROBERTSON_1E11, rtol, 1e-4 * rtol);
            assert!(
                e <= 1e3,
                "rtol {rtol:e}, {what}: error {e:.3e} tol units, y = {:?}",
                s.y_end
            );
        }
        let (na, nf) = (a.stats.accepted as f64, f.stats.accepted as f64);
        assert!(
            nf <= 1.5 * na + 10.0,
            "rtol {rtol:e}: {nf} steps with differences vs {na} analytic"
        );
    }
}
