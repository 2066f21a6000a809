//! Newton's failure modes are reported, not hidden.
//!
//! The crafted problem y' = y − arctan(y − 3), backward Euler from y₀ = 0
//! with Δt = 1, has the stage residual G(z) = z − 0 − (z − arctan(z − 3)) =
//! arctan(z − 3): Newton on arctan diverges from any start with
//! |z − 3| > 1.3917 (the classic counterexample: the tangent at a far point
//! overshoots the root further each time), and the predictor z⁰ = y₀ = 0 is
//! at distance 3.

use ode::implicit::{Dirk, ImplicitConfig};
use ode::nonlinear::{Newton, NewtonMode, NewtonParams};
use ode::{OdeError, OdeSystem, StepStats, Stepper};

struct ArctanTrap;

impl OdeSystem for ArctanTrap {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[0] - (y[0] - 3.0).atan();
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = 1.0 - 1.0 / (1.0 + (y[0] - 3.0).powi(2));
        true
    }
}

#[test]
fn newton_reports_divergence_with_iterations_and_residual() {
    for mode in [NewtonMode::Modified, NewtonMode::Full] {
        let cfg = ImplicitConfig {
            newton: NewtonParams {
                mode,
                ..NewtonParams::default()
            },
        };
        let mut be = Dirk::backward_euler_with(1, cfg).unwrap();
        let mut y = [0.0];
        match be.step(&ArctanTrap, 0.0, 1.0, &mut y) {
            Err(OdeError::NewtonDiverged {
                t,
                iterations,
                residual,
            }) => {
                assert_eq!(t, 0.0);
                assert!((2..12).contains(&iterations), "{mode:?}: {iterations}");
                // The residual is |arctan(z − 3)| at a far iterate: close to π/2.
                assert!(residual > 1.0 && residual < std::f64::consts::FRAC_PI_2);
            }
            other => panic!("{mode:?}: expected NewtonDiverged, got {other:?}"),
        }
        // A failed step leaves the state untouched.
        assert_eq!(y, [0.0]);
    }
}

#[test]
fn newton_converges_on_the_same_equation_from_inside_the_basin() {
    // Same stage equation (ψ = 0, c = 1, root z = 3), predictor 3.2: inside
    // the basin |z − 3| < 1.39, so the divergence above is the start, not
    // the solver.
    let mut nw = Newton::new(1, NewtonParams::default()).unwrap();
    let mut st = StepStats::default();
    let mut z = [3.2];
    nw.solve(&ArctanTrap, 0.0, 0.0, 1.0, &[0.0], &mut z, &mut st)
        .unwrap();
    assert!((z[0] - 3.0).abs() < 1e-9, "{}", z[0]);
}

#[test]
fn iteration_cap_is_reported_as_not_converged() {
    // y' = −y³ with a Jacobian, one iteration allowed: the first Newton step
    // from z⁰ = ψ cannot meet a 1e-10 increment tolerance.
    struct Cubic;
    impl OdeSystem for Cubic {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -y[0].powi(3);
        }
    }
    let p = NewtonParams {
        max_iters: 1,
        ..NewtonParams::default()
    };
    let mut nw = Newton::new(1, p).unwrap();
    let mut st = StepStats::default();
    let mut z = [1.0];
    match nw.solve(&Cubic, 0.0, 0.0, 0.5, &[1.0], &mut z, &mut st) {
        Err(OdeError::NewtonNotConverged {
            iterations,
            residual,
            ..
        }) => {
            assert_eq!(iterations, 1);
            // Residual of the predictor: |ψ + c f(ψ) − ψ| = 0.5.
            assert!((residual - 0.5).abs() < 1e-14, "{residual}");
        }
        other => panic!("expected NewtonNotConverged, got {other:?}"),
    }
}
