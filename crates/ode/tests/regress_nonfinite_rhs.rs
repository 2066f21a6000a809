//! Regression: an RHS that returns NaN or ∞ was reported as step-size
//! underflow by every adaptive method (`step size underflow at t = 0.4999…:
//! Δt = 1e-15`; with ∞ in component 3 only: `Δt = 0e0`, no component). A
//! non-finite derivative cannot be stepped past; the solve must end with
//! `OdeError::NonFinite` naming the time and the component, as the
//! fixed-step driver does for a non-finite state.
//!
//! The fix is in the adaptive driver, so it holds for every adaptive
//! method, explicit and implicit: when an attempt comes out non-finite the
//! driver checks f at the step's start (a state the solve reached) and then
//! watches f through `Guarded` until a step is accepted; if the step
//! shrinks to nothing, the first non-finite derivative it saw is the error.

use ode::{Catalog, Ivp, OdeError, OdeSystem, Output, Scheme, SolveOptions, Status};

/// y' = −y (4 components) for t ≤ ½; past t = ½ component `bad` of f is
/// `value`.
struct Poisoned {
    bad: usize,
    value: f64,
}

impl OdeSystem for Poisoned {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        for (di, yi) in d.iter_mut().zip(y) {
            *di = -yi;
        }
        if t > 0.5 {
            d[self.bad] = self.value;
        }
    }
}

fn opts() -> SolveOptions<'static> {
    SolveOptions {
        output: Output::Final,
        ..Default::default()
    }
}

#[test]
fn every_adaptive_method_reports_where_f_stops_being_finite() {
    let cat = Catalog::standard();
    let adaptive: Vec<&str> = cat.adaptive_entries().map(|e| e.id.as_str()).collect();
    assert!(adaptive.len() >= 5, "{adaptive:?}");
    let y0 = [1.0, 2.0, 3.0, 4.0];
    for id in adaptive {
        for (bad, value) in [(0, f64::NAN), (3, f64::INFINITY), (2, f64::NEG_INFINITY)] {
            let sys = Poisoned { bad, value };
            let r = cat.solve(
                &Ivp::new(&sys, (0.0, 1.0), &y0),
                id,
                Scheme::adaptive(1e-6, 1e-9),
                &opts(),
            );
            let err = r.expect_err(id);
            match err.error {
                OdeError::NonFinite { t, index, value: v } => {
                    // A time where f is not finite, next to where it stops
                    // being finite (the explicit pairs shrink the step to
                    // nothing there; trbdf2's stage solver stops on it).
                    assert!(t > 0.5 && t < 0.501, "{id}: at t = {t}");
                    assert_eq!(index, bad, "{id}");
                    assert!(!v.is_finite(), "{id}");
                }
                other => panic!("{id} ({bad}, {value}): expected NonFinite, got {other}"),
            }
            // The partial solution reached the boundary with finite states.
            let s = &err.solution;
            assert_eq!(s.status, Status::Failed);
            assert!(s.t_end > 0.49 && s.t_end <= 0.5, "{id}: {}", s.t_end);
            assert!(s.y_end.iter().all(|v| v.is_finite()));
            assert!((s.y_end[1] - 2.0 * (-s.t_end).exp()).abs() < 1e-4, "{id}");
        }
    }
}

/// f not finite at the initial state: no step can start; reported at t₀.
#[test]
fn a_non_finite_initial_derivative_is_reported_at_t0() {
    let cat = Catalog::standard();
    let sys = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = y[0].ln(); // ln 0 = −∞
        d[1] = 1.0;
    });
    for id in ["dopri5", "dop853", "trbdf2", "esdirk"] {
        let err = cat
            .solve(
                &Ivp::new(&sys, (0.0, 1.0), &[0.0, 1.0]),
                id,
                Scheme::adaptive(1e-6, 1e-9),
                &opts(),
            )
            .expect_err(id);
        assert_eq!(
            err.error,
            OdeError::NonFinite {
                t: 0.0,
                index: 0,
                value: f64::NEG_INFINITY
            },
            "{id}"
        );
    }
}

/// A derivative that is finite along the solution but overflows for a too
/// large trial step is not an error: the step shrinks and the solve
/// completes. y' = −50 y³ from y = 10: an explicit step of Δt ≳ 10⁻³
/// overshoots to a huge |y| whose cube overflows.
#[test]
fn an_avoidable_overflow_only_rejects_the_step() {
    let sys = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = -50.0 * y[0].powi(3)
    });
    for id in ["bs3", "dopri5", "dop853"] {
        let sol = Catalog::standard()
            .solve(
                &Ivp::new(&sys, (0.0, 1.0), &[10.0]),
                id,
                Scheme::adaptive(1e-8, 1e-10),
                &SolveOptions {
                    output: Output::Final,
                    h0: Some(0.5),
                    ..Default::default()
                },
            )
            .unwrap_or_else(|e| panic!("{id}: {e}"));
        // y = 1/sqrt(100 t + 1/y0²).
        let exact = 1.0 / (100.0f64 + 0.01).sqrt();
        assert!(
            (sol.y_end[0] - exact).abs() < 1e-6,
            "{id}: {}",
            sol.y_end[0]
        );
        assert!(
            sol.stats.rejected > 0,
            "{id}: the first step must have failed"
        );
    }
}

/// The fixed-step driver's behaviour, which the adaptive one now matches.
#[test]
fn fixed_steps_report_the_non_finite_state() {
    let sys = Poisoned {
        bad: 3,
        value: f64::NAN,
    };
    let err = Catalog::standard()
        .solve(
            &Ivp::new(&sys, (0.0, 1.0), &[1.0; 4]),
            "rk4",
            Scheme::fixed(0.01),
            &opts(),
        )
        .unwrap_err();
    assert!(
        matches!(err.error, OdeError::NonFinite { index: 3, t, .. } if (t - 0.51).abs() < 1e-12),
        "{}",
        err.error
    );
    assert!((err.solution.t_end - 0.5).abs() < 1e-12);
    assert!(err.solution.y_end.iter().all(|v| v.is_finite()));
}
