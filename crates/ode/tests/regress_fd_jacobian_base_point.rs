//! Regression: `trbdf2` without a user Jacobian returned `Ok` with a wrong
//! state (issue 11, finding 1).
//!
//! Robertson on [0, 10¹¹] with `Scheme::adaptive(1e-2, 1e-6)` and no
//! analytic Jacobian came back after ~167 steps with
//! y ≈ (−4.8·10⁷, −4·10⁻⁶, 4.8·10⁷), where the equations conserve
//! y₁ + y₂ + y₃ = 1 and the true y₃ is ≈ 1; Van der Pol μ = 1000 at
//! rtol 10⁻³ came back with y₁ of the wrong sign. Cause: the finite-difference
//! quotient used as its base point a stored stage derivative — after an
//! accepted step that is (z − ψ)/(dΔt), which differs from f(t₀, y₀) by the
//! Newton error amplified by 1/(dΔt) — not a freshly evaluated f at the
//! point it linearizes about. Fix: the one finite-difference Jacobian of the
//! shared stage solver always differences against f evaluated at the
//! linearization point itself.
//!
//! The references are SciPy's Radau at rtol 1e-13, cross-checked with LSODA
//! (see `stiff_refs`).

mod stiff_refs;

use ode::problems::{Robertson, VanDerPol, WithoutJacobian};
use ode::{Ivp, Output, Scheme, SolveOptions, solve};
use stiff_refs::{ROBERTSON_1E11, VDP_1000_T2000, tol_error};

fn final_state(
    id: &str,
    sys: &'static dyn ode::OdeSystem,
    t1: f64,
    y0: &[f64],
    rtol: f64,
    atol: f64,
) -> Vec<f64> {
    let opts = SolveOptions {
        output: Output::Final,
        max_steps: 200_000,
        ..Default::default()
    };
    let s = solve(
        &Ivp::new(sys, (0.0, t1), y0),
        id,
        Scheme::adaptive(rtol, atol),
        &opts,
    )
    .unwrap_or_else(|e| panic!("{id}: {e}"));
    s.y_end
}

#[test]
fn trbdf2_without_jacobian_solves_robertson_to_1e11() {
    static SYS: WithoutJacobian<Robertson> = WithoutJacobian(Robertson);
    let (rtol, atol) = (1e-2, 1e-6);
    let y = final_state("trbdf2", &SYS, 1e11, &[1.0, 0.0, 0.0], rtol, atol);
    let mass = y.iter().sum::<f64>();
    assert!((mass - 1.0).abs() < 1e-6, "mass {mass}, y = {y:?}");
    // The bar for any run: no Ok with an error above 10³·tol.
    let e = tol_error(&y, &ROBERTSON_1E11, rtol, atol);
    assert!(e <= 1e3, "error {e:.3e} tol units, y = {y:?}");
}

#[test]
fn trbdf2_without_jacobian_keeps_van_der_pol_on_its_branch() {
    let sys: &'static _ = Box::leak(Box::new(WithoutJacobian(VanDerPol::new(1000.0))));
    let (rtol, atol) = (1e-3, 1e-6);
    let y = final_state("trbdf2", sys, 2000.0, &[2.0, 0.0], rtol, atol);
    assert!(
        y[0] > 0.0,
        "y₁ = {} has the wrong sign (reference {})",
        y[0],
        VDP_1000_T2000[0]
    );
    let e = tol_error(&y, &VDP_1000_T2000, rtol, atol);
    assert!(e <= 1e3, "error {e:.3e} tol units, y = {y:?}");
}
