//! Stiff problems with fixed steps: the implicit methods solve stiff Van der
//! Pol (μ = 1000) and Robertson at step sizes where forward Euler and RK4
//! blow up, and the explicit runs end with `OdeError::NonFinite`, not a
//! panic (slide "Backward Euler vs. Forward Euler": "F.E. might blow up
//! (i.e., NaNs)").

mod implicit_common;

use implicit_common::{Robertson, VanDerPol};
use ode::{Catalog, OdeError, OdeSystem, integrate_fixed};

const IMPLICIT: [&str; 5] = ode::implicit::IDS;

fn run(
    id: &str,
    sys: &(dyn OdeSystem + 'static),
    t1: f64,
    dt: f64,
    y: &mut [f64],
) -> Result<ode::Totals, OdeError> {
    let mut s = Catalog::standard().build(id, sys.dim()).unwrap();
    integrate_fixed(s.as_mut(), sys, 0.0, t1, dt, y, |_, _| {})
}

#[test]
fn van_der_pol_mu_1000_implicit_fixed_step() {
    let sys = VanDerPol { mu: 1000.0 };
    // Stiff eigenvalue ≈ μ(1 − y₁²) ≈ −3000 at y₁ = 2: forward Euler needs
    // Δt < 2/3000 ≈ 6.7e-4, RK4 Δt < 2.785/3000 ≈ 9.3e-4. Use Δt = 5e-3.
    let dt = 5e-3;
    let t1 = 0.5;
    let expect = VanDerPol::reduced_y1(t1);
    for id in IMPLICIT {
        let mut y = [2.0, 0.0];
        let tot = run(id, &sys, t1, dt, &mut y).unwrap_or_else(|e| panic!("{id}: {e}"));
        // Reduced (slow-manifold) solution, accurate to O(1/μ) plus the
        // method's O(Δtᵖ) error; y₂ on the manifold is y₁/(1 − y₁²).
        assert!(
            (y[0] - expect).abs() < 5e-3,
            "{id}: y1 = {} vs slow manifold {expect}",
            y[0]
        );
        let y2 = y[0] / (1.0 - y[0] * y[0]);
        assert!((y[1] - y2).abs() < 2e-2, "{id}: y2 = {} vs {y2}", y[1]);
        assert_eq!(tot.steps, 100);
        assert!(tot.stats.newton_iters > 0 && tot.stats.factorizations > 0);
    }
    for id in ["forward_euler", "rk4"] {
        let mut y = [2.0, 0.0];
        match run(id, &sys, 2.0, dt, &mut y) {
            Err(OdeError::NonFinite { t, .. }) => assert!(t > 0.0 && t <= 2.0),
            other => panic!("{id}: expected NonFinite, got {other:?}"),
        }
    }
}

#[test]
fn robertson_implicit_fixed_step_matches_published_values() {
    let sys = Robertson;
    // Early on the stiff eigenvalue is ≈ −10⁴ (−10⁴y₃ − 6·10⁷y₂ with
    // y₂ ≈ 3.6e-5): explicit methods need Δt ≲ 2e-4. Use Δt = 0.01 with an
    // L-stable method, comparing with SUNDIALS at t = 0.4, 4 and 40.
    let dt = 0.01;
    for id in ["backward_euler", "sdirk2", "sdirk3"] {
        let mut y = [1.0, 0.0, 0.0];
        let mut t0 = 0.0;
        for (t, reference) in Robertson::REFERENCE {
            let mut s = Catalog::standard().build(id, 3).unwrap();
            integrate_fixed(s.as_mut(), &sys, t0, t, dt, &mut y, |_, _| {})
                .unwrap_or_else(|e| panic!("{id}: {e}"));
            t0 = t;
            // Backward Euler's O(Δt) error dominates; the reference has
            // about 4 significant digits (rtol 1e-4).
            let tol = if id == "backward_euler" { 2e-2 } else { 2e-3 };
            for k in 0..3 {
                let rel = (y[k] - reference[k]).abs() / reference[k];
                assert!(
                    rel < tol,
                    "{id} t = {t}: y{} = {:e} vs {:e}",
                    k + 1,
                    y[k],
                    reference[k]
                );
            }
            // y₁ + y₂ + y₃ = 1 is linear, so every RK method keeps it up
            // to the Newton tolerance.
            assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-8, "{id}: {y:?}");
        }
    }
    // The A-stable but not L-stable methods also solve it at this Δt (they
    // do not blow up), with the O(Δt²) accuracy checked loosely on y₁, y₃.
    for id in ["trapezoidal", "implicit_midpoint"] {
        let mut y = [1.0, 0.0, 0.0];
        run(id, &sys, 40.0, dt, &mut y).unwrap_or_else(|e| panic!("{id}: {e}"));
        let reference = Robertson::REFERENCE[2].1;
        for k in [0, 2] {
            let rel = (y[k] - reference[k]).abs() / reference[k];
            assert!(
                rel < 2e-3,
                "{id}: y{} = {:e} vs {:e}",
                k + 1,
                y[k],
                reference[k]
            );
        }
    }
    for id in ["forward_euler", "rk4"] {
        let mut y = [1.0, 0.0, 0.0];
        match run(id, &sys, 40.0, dt, &mut y) {
            Err(OdeError::NonFinite { t, .. }) => assert!(t > 0.0 && t <= 40.0),
            other => panic!("{id}: expected NonFinite, got {other:?}"),
        }
    }
}
