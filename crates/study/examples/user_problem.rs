//! Your own problem through the convergence and work-precision studies,
//! beside the built-in ones: figures, JSON and report sections as for
//! them.
//!
//! - `gauss`: y' = −2ty, y(0) = 1 on [0, 2], exact y = e^(−t²), so it
//!   enters the convergence study (orders fitted against the closed form)
//!   and work-precision (errors against the closed form).
//! - `pendulum`: θ'' = −sin θ from θ = 1 rad at rest on [0, 10], no closed
//!   form: work-precision only, against `ode_solvers`' DOP853 at 10⁻¹²
//!   cross-checked by this crate's highest-order adaptive method.
//!
//! Run with `cargo run --release -p study --example user_problem -- /tmp/mine`
//! (default output directory: the system's temp dir), then open
//! `README.md` there.

use ode::problems::Custom;
use study::{Config, Study};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).map_or_else(
        || std::env::temp_dir().join("odelab-user-problem"),
        Into::into,
    );
    let mut cfg = Config::new(out.clone());
    cfg.quick = true;
    cfg.log = true;
    cfg.catalog.retain(|e| {
        ["forward_euler", "rk4", "dopri5", "dop853", "radau5"].contains(&e.id.as_str())
    });

    let gauss = Custom::new(
        "gauss",
        ode::from_fn(1, |t, y: &[f64], d: &mut [f64]| d[0] = -2.0 * t * y[0]),
        (0.0, 2.0),
        vec![1.0],
    )
    .with_exact(|t, out| out[0] = (-t * t).exp());
    let pendulum = Custom::new(
        "pendulum",
        ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -y[0].sin();
        }),
        (0.0, 10.0),
        vec![1.0, 0.0],
    );
    cfg.problems.add(gauss)?;
    cfg.problems.add(pendulum)?;
    // Only the user's problems (drop this line to run them beside all).
    cfg.problems.retain(|e| e.user);

    let summary = study::run(&[Study::Convergence, Study::WorkPrecision], &cfg)?;
    println!(
        "{} files, {:.1} MB in {} (see README.md there)",
        summary.files,
        summary.bytes as f64 / 1e6,
        out.display()
    );
    let cv = study::convergence::analyze_problems(
        &cfg.catalog,
        &cfg.problems,
        &study::convergence::Options::new(true),
    )?;
    for r in &cv.runs {
        println!(
            "{:<14} {:<8} fitted order {:>5} (p = {})",
            r.method,
            r.problem,
            r.fitted_order.map_or("—".into(), |q| format!("{q:.2}")),
            r.expected_order
        );
    }
    Ok(())
}
