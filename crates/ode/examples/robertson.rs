//! Robertson's stiff chemical kinetics with an analytic Jacobian.
//!
//! y₁' = −0.04 y₁ + 10⁴ y₂y₃, y₂' = 0.04 y₁ − 10⁴ y₂y₃ − 3·10⁷ y₂²,
//! y₃' = 3·10⁷ y₂² from (1, 0, 0) (Hairer & Wanner, *Solving ODEs II*,
//! §IV.1). The rate constants span nine orders of magnitude: an explicit
//! method would need Δt ≲ 10⁻³ for a century of chemistry. The L-stable
//! `esdirk` and `trbdf2` take large steps, using the Jacobian given here
//! instead of finite differences; mass y₁ + y₂ + y₃ = 1 is conserved.
//!
//! Run with `cargo run --release -p ode --example robertson`.

use ode::{Ivp, Output, Scheme, SolveOptions};

fn main() -> Result<(), ode::SolveError> {
    let rober = ode::from_fn(3, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        d[2] = 3e7 * y[1] * y[1];
        d[1] = -d[0] - d[2];
    })
    .with_jacobian(|_t, y: &[f64], j: &mut [f64]| {
        // Column-major: j[i + 3k] = ∂fᵢ/∂yₖ.
        j[0] = -0.04;
        j[1] = 0.04;
        j[3] = 1e4 * y[2];
        j[4] = -1e4 * y[2] - 6e7 * y[1];
        j[5] = 6e7 * y[1];
        j[6] = 1e4 * y[1];
        j[7] = -1e4 * y[1];
    });
    let times: Vec<f64> = (0..=8).map(|k| 0.4 * 10f64.powi(k)).collect();
    let opts = SolveOptions {
        output: Output::Times(times),
        ..Default::default()
    };
    for id in ["esdirk", "trbdf2"] {
        let sol = ode::solve(
            &Ivp::new(&rober, (0.0, 4e7), &[1.0, 0.0, 0.0]),
            id,
            Scheme::adaptive(1e-6, 1e-10),
            &opts,
        )?;
        println!(
            "{id}: {} steps ({} rejected), {} Jacobians, {} factorizations",
            sol.stats.accepted,
            sol.stats.rejected,
            sol.stats.work.jac_evals,
            sol.stats.work.factorizations
        );
        println!("        t          y1           y2           y3      mass − 1");
        for (i, t) in sol.t.iter().enumerate() {
            let y = sol.state(i);
            println!(
                "{t:>9.1e}  {:.6e}  {:.6e}  {:.6e}  {:+.1e}",
                y[0],
                y[1],
                y[2],
                y.iter().sum::<f64>() - 1.0
            );
        }
    }
    println!(
        "reference (Hairer & Wanner) at t = 40: y1 = 7.158271e-1, y2 = 9.185535e-6, y3 = 2.841637e-1"
    );
    Ok(())
}
