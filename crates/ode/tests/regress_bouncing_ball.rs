//! Regression: the documented bouncing ball fell through the floor.
//!
//! The `Event` example (a ball dropped from 1 m, g = 9.81, restitution
//! 0.9, reset v ← −0.9 v at each falling zero of the height) was solved with
//! `dopri5` at rtol 10⁻⁹ and default options. It bounced once (t = 0.451524)
//! and then fell through: `Completed` at t = 10 with y = −409 after 6 steps.
//! The flight is an exact quadratic, so the error estimate is ~0 and the
//! step grew to ~2 s; after the bounce the height starts a hair below zero
//! (the event is reported on the far side of the crossing), so a whole
//! flight inside one step went from negative to negative without a sign
//! change at any of the 8 samples. With h_max = 0.1 it worked until the
//! accumulation point (~8.58 s) and then fell through again, still
//! `Completed`.
//!
//! The fix is in the mechanism: after a reset the step size is chosen anew
//! as at t₀ (the next step is sized to the flight), the scanner brackets
//! extrema of g between samples from the sign of its slope along the dense
//! output, and resets that come closer than the event location can resolve
//! end the solve with `Status::Zeno`.
//!
//! Closed form: t₁ = √(2h₀/g), impact speed V = √(2gh₀); after bounce k the
//! speed is eᵏV and the flight lasts 2eᵏV/g, so tₖ₊₁ = tₖ + 2eᵏV/g and the
//! bounces accumulate at t* = t₁ + 2eV/(g(1 − e)).

use ode::{Direction, Event, Ivp, Output, Scheme, SolveOptions, Status};

const G: f64 = 9.81;
const E: f64 = 0.9;

fn bounce_times(k: usize) -> Vec<f64> {
    let v = (2.0 * G).sqrt();
    let mut t = vec![(2.0 / G).sqrt()];
    for j in 1..k {
        let last = t[j - 1];
        t.push(last + 2.0 * E.powi(j as i32) * v / G);
    }
    t
}

fn accumulation_time() -> f64 {
    let v = (2.0 * G).sqrt();
    (2.0 / G).sqrt() + 2.0 * E * v / (G * (1.0 - E))
}

fn run(id: &str, scheme: Scheme) -> ode::Solution {
    let ball = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = y[1];
        d[1] = -G;
    });
    let bounce = Event::new(|_t, y: &[f64]| y[0])
        .direction(Direction::Falling)
        .reset(|_t, y: &mut [f64]| y[1] *= -E);
    let opts = SolveOptions {
        events: vec![bounce],
        output: Output::Steps,
        ..Default::default()
    };
    ode::solve(
        &Ivp::new(&ball, (0.0, 10.0), &[1.0, 0.0]),
        id,
        scheme,
        &opts,
    )
    .unwrap_or_else(|e| panic!("{id}: {e}"))
}

/// The case (dopri5, rtol 10⁻⁹, default options) and the other
/// explicit methods, adaptive and fixed-step: the first 20 bounces match
/// the closed form to 10⁻⁸ s, the solve ends at the accumulation point
/// with `Status::Zeno`, and the ball is never below the floor by more than
/// the integration tolerance at any step.
#[test]
fn first_twenty_bounces_match_the_closed_form_and_the_ball_stays_above_the_floor() {
    let exact = bounce_times(20);
    for (id, scheme) in [
        ("dopri5", Scheme::adaptive(1e-9, 1e-9)),
        ("dop853", Scheme::adaptive(1e-9, 1e-9)),
        ("bs3", Scheme::adaptive(1e-9, 1e-9)),
        ("rk4", Scheme::fixed(0.01)),
    ] {
        let sol = run(id, scheme);
        assert!(sol.events.len() >= 20, "{id}: {} bounces", sol.events.len());
        for (k, (e, t)) in sol.events.iter().zip(&exact).enumerate() {
            assert!(
                (e.t - t).abs() < 1e-8,
                "{id}: bounce {} at {} vs closed form {t}",
                k + 1,
                e.t
            );
        }
        assert_eq!(sol.status, Status::Zeno { event: 0 }, "{id}");
        let t_star = accumulation_time();
        assert!(
            (sol.t_end - t_star).abs() < 1e-6,
            "{id}: stopped at {} (accumulation at {t_star})",
            sol.t_end
        );
        let lowest = sol.y.chunks(2).map(|s| s[0]).fold(f64::INFINITY, f64::min);
        assert!(
            lowest > -1e-8,
            "{id}: the ball reached {lowest} below the floor"
        );
        // Bounce times strictly increase (no event found twice).
        assert!(sol.events.windows(2).all(|w| w[1].t > w[0].t), "{id}");
    }
}
