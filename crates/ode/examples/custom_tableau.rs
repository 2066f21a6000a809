//! Your own method through every study: a tableau and an embedded pair
//! registered in the catalog, then the stability, convergence and
//! work-precision studies run on them beside built-in methods.
//!
//! - `ralston3`: Ralston's third-order method (c = (0, ½, ¾),
//!   b = (2/9, 1/3, 4/9)), the minimum-error-bound 3-stage method; as
//!   every explicit 3-stage order-3 method its R(z) = 1 + z + z²/2 + z³/6,
//!   so its real stability interval is ≈ [−2.51, 0] like SSP RK3's.
//! - `heun_euler`: the Heun–Euler 2(1) pair (b = (½, ½), b̂ = (1, 0)), run
//!   adaptively with the cubic Hermite dense output every user pair gets.
//!
//! Registering is one line each; nothing in the studies names them.
//!
//! Run with `cargo run --release -p ode --example custom_tableau`.

use ode::{Catalog, Ivp, Scheme, SolveOptions, Tableau};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ralston3 = Tableau::new(
        "ralston3",
        3,
        vec![vec![0.0; 3], vec![0.5, 0.0, 0.0], vec![0.0, 0.75, 0.0]],
        vec![2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0],
        vec![0.0, 0.5, 0.75],
    )?;
    let heun_euler = Tableau::new(
        "heun_euler",
        2,
        vec![vec![0.0, 0.0], vec![1.0, 0.0]],
        vec![0.5, 0.5],
        vec![0.0, 1.0],
    )?
    .with_embedded(vec![1.0, 0.0], 1)?;

    let mut cat = Catalog::empty();
    for e in Catalog::standard().entries() {
        if ["ssp_rk3", "rk4", "bs3"].contains(&e.id.as_str()) {
            cat.add(e.clone());
        }
    }
    cat.register_tableau(ralston3)?;
    cat.register_tableau(heun_euler)?;
    for e in cat.entries() {
        let i = e.info;
        println!(
            "{:<11} order {}  adaptive {:<5}  embedded order {:?}  dense order {:?}",
            e.id, i.order, i.adaptive, i.embedded_order, i.dense_order
        );
    }

    // Solved by id like any built-in method.
    let osc = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = y[1];
        d[1] = -y[0];
    });
    let p = Ivp::new(&osc, (0.0, 10.0), &[1.0, 0.0]);
    let sol = cat.solve(
        &p,
        "heun_euler",
        Scheme::adaptive(1e-6, 1e-9),
        &SolveOptions::default(),
    )?;
    println!(
        "heun_euler adaptively on x'' = -x: error {:.1e} at t = 10 in {} steps",
        (sol.y_end[0] - 10f64.cos()).abs(),
        sol.stats.accepted
    );

    let quick = true;
    let st = study::stability::analyze(&cat, &study::stability::Options::new(quick), false)?;
    println!("\nstability (real-axis boundary from R(z), and found by stepping):");
    for m in &st.methods {
        println!(
            "{:<11} {:>8.4?} {:>8.4?}  imaginary-axis limit {:?}",
            m.id, m.real_axis_left, m.real_axis_left_stepped, m.imag_axis_limit
        );
    }
    let cv = study::convergence::analyze(&cat, &study::convergence::Options::new(quick), false)?;
    println!("\nconvergence (fitted order on the problems with exact solutions):");
    for r in cv.runs.iter().filter(|r| !r.stiff && r.asymptotic) {
        println!(
            "{:<11} {:<22} fitted {:.2} (expected {})",
            r.method,
            r.problem,
            r.fitted_order.unwrap_or(f64::NAN),
            r.expected_order
        );
    }
    let wp =
        study::work_precision::analyze(&cat, &study::work_precision::Options::new(quick), false)?;
    println!("\nwork-precision points per method:");
    for r in &wp.runs {
        let ok = r.points.iter().filter(|p| p.error.is_some()).count();
        println!(
            "{:<11} {:<16} {:<8} {ok} points",
            r.method, r.problem, r.mode
        );
    }
    Ok(())
}
