//! A bouncing ball: an event with a reset, and the accumulation of bounces.
//!
//! Dropped from 1 m under g = 9.81 m/s², the ball hits the floor when its
//! height y falls through zero; the reset is the lecture's point–plane
//! response v' = −c_R v with c_R = 0.9 (slide "Collision Response"). The
//! bounce times have the closed form tₖ₊₁ = tₖ + 2 c_Rᵏ V/g (V = √(2g)),
//! and they accumulate at t* = t₁ (1 + 2c_R/(1 − c_R)) ≈ 8.578 s: infinitely
//! many bounces in finite time (Zeno). The solve stops there with
//! `Status::Zeno` rather than step past what it cannot resolve.
//!
//! Run with `cargo run --release -p ode --example bouncing_ball`.

use ode::{Direction, Event, Ivp, Output, Scheme, SolveOptions, Status};

fn main() -> Result<(), ode::SolveError> {
    let (g, c_r) = (9.81, 0.9);
    let ball = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = y[1];
        d[1] = -g;
    });
    let bounce = Event::new(|_t, y: &[f64]| y[0])
        .direction(Direction::Falling)
        .reset(|_t, y: &mut [f64]| y[1] *= -c_r);
    let opts = SolveOptions {
        events: vec![bounce],
        output: Output::Final,
        dense: true,
        ..Default::default()
    };
    let sol = ode::solve(
        &Ivp::new(&ball, (0.0, 10.0), &[1.0, 0.0]),
        "dopri5",
        Scheme::adaptive(1e-9, 1e-9),
        &opts,
    )?;

    let v = (2.0 * g).sqrt();
    let mut exact = (2.0 / g).sqrt();
    println!("bounce       t (solve)      t (closed form)   difference");
    for (k, e) in sol.events.iter().enumerate().take(20) {
        println!(
            "{:>6}  {:>14.10}  {:>17.10}   {:+.1e}",
            k + 1,
            e.t,
            exact,
            e.t - exact
        );
        exact += 2.0 * c_r.powi(k as i32 + 1) * v / g;
    }
    let t_star = (2.0 / g).sqrt() * (1.0 + 2.0 * c_r / (1.0 - c_r));
    println!("... {} bounces in all", sol.events.len());
    match sol.status {
        Status::Zeno { .. } => println!(
            "stopped where the bounces accumulate: t = {:.9} (closed form {t_star:.9}), height {:.1e}",
            sol.t_end, sol.y_end[0]
        ),
        other => println!("ended with {other:?} at t = {}", sol.t_end),
    }
    // The dense output between bounces: the apex of the first flight.
    let t_apex = (2.0 / g).sqrt() * (1.0 + c_r);
    println!(
        "height at the first apex (t = {t_apex:.4}): {:.9} (closed form {:.9})",
        sol.at(t_apex).unwrap()[0],
        c_r * c_r
    );
    Ok(())
}
