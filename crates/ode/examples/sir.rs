//! The SIR epidemic model with daily output, from closures.
//!
//! S' = −βSI, I' = βSI − γI, R' = γI with β = 0.3, γ = 0.1 (R₀ = 3), one
//! infected in a hundred at t = 0. The check printed at the end is the
//! final-size relation ln(S₀/S∞) = R₀ (S₀ + I₀ − S∞) (Kermack–McKendrick,
//! from d(ln S)/dR = −R₀), which the solution must satisfy once the
//! epidemic has burnt out.
//!
//! Run with `cargo run --release -p ode --example sir`.

use ode::{Ivp, Output, Scheme, SolveOptions};

fn main() -> Result<(), ode::SolveError> {
    let (beta, gamma) = (0.3, 0.1);
    let sir = ode::from_fn(3, |_t, y: &[f64], d: &mut [f64]| {
        let infection = beta * y[0] * y[1];
        d[0] = -infection;
        d[1] = infection - gamma * y[1];
        d[2] = gamma * y[1];
    });
    let days: Vec<f64> = (0..=300).map(f64::from).collect();
    let opts = SolveOptions {
        output: Output::Times(days),
        ..Default::default()
    };
    let y0 = [0.99, 0.01, 0.0];
    let sol = ode::solve(
        &Ivp::new(&sir, (0.0, 300.0), &y0),
        "dopri5",
        Scheme::adaptive(1e-9, 1e-12),
        &opts,
    )?;

    let infected = sol.component(1);
    let (peak_day, peak) =
        infected.iter().enumerate().fold(
            (0, 0.0),
            |best, (d, &i)| if i > best.1 { (d, i) } else { best },
        );
    println!("day  susceptible  infected  recovered");
    for d in (0..=300).step_by(30) {
        let y = sol.state(d);
        println!("{d:>3}  {:>11.5}  {:>8.5}  {:>9.5}", y[0], y[1], y[2]);
    }
    println!("peak: {:.1} % infected on day {peak_day}", 100.0 * peak);
    let (s0, s_inf) = (y0[0], sol.y_end[0]);
    let r0 = beta / gamma;
    println!(
        "final size: ln(S0/S_inf) = {:.8}, R0 (S0 + I0 - S_inf) = {:.8}",
        (s0 / s_inf).ln(),
        r0 * (s0 + y0[1] - s_inf)
    );
    println!(
        "{} steps, {} right-hand-side evaluations",
        sol.stats.accepted, sol.stats.work.rhs_evals
    );
    Ok(())
}
