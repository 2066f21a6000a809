//! `rodas5p`, `rodas4` and `radau5` through the generic entry point
//! `ode::solve` with `Scheme::fixed`: the catalog's order is the order a
//! user gets. Least-squares slope of the final error against Δt over six
//! step sizes on the non-autonomous manufactured Riccati problem (exact
//! solution known), all errors asserted inside [10⁻¹³, 10⁻⁴]; the slope
//! must be the catalog's order ± 0.1, with the analytic Jacobian and with
//! the finite-difference one.

use ode::fit::loglog_slope;
use ode::problems::{Problem, RiccatiManufactured, WithoutJacobian};
use ode::{Catalog, Ivp, Output, Scheme, SolveOptions, solve};

fn final_error(id: &str, p: &dyn Problem, steps: usize) -> f64 {
    let (t0, t1) = (p.t0(), p.t1());
    let y0 = p.y0();
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    let s = solve(
        &Ivp::new(p, (t0, t1), &y0),
        id,
        Scheme::fixed((t1 - t0) / steps as f64),
        &opts,
    )
    .unwrap_or_else(|e| panic!("{id}: {e}"));
    assert_eq!(s.stats.accepted as usize, steps, "{id}: fixed steps");
    let mut exact = vec![0.0; p.dim()];
    assert!(p.exact(t1, &mut exact));
    let scale = exact.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    s.y_end
        .iter()
        .zip(&exact)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

#[test]
fn fixed_step_orders_through_solve_match_the_catalog() {
    let cat = Catalog::standard();
    let ric = RiccatiManufactured;
    let fd = WithoutJacobian(RiccatiManufactured);
    for (id, n0) in [("rodas5p", 64usize), ("rodas4", 128), ("radau5", 24)] {
        let want = cat.info(id).expect("registered").order as f64;
        for p in [&ric as &dyn Problem, &fd] {
            let ns: Vec<usize> = (0..6)
                .map(|k| (n0 as f64 * 2f64.sqrt().powi(k)).round() as usize)
                .collect();
            let dts: Vec<f64> = ns.iter().map(|&n| (p.t1() - p.t0()) / n as f64).collect();
            let errs: Vec<f64> = ns.iter().map(|&n| final_error(id, p, n)).collect();
            for e in &errs {
                assert!(*e < 1e-4 && *e > 1e-13, "{id}: {errs:?}");
            }
            let slope = loglog_slope(&dts, &errs);
            assert!(
                (slope - want).abs() <= 0.1,
                "{id} on {}: slope {slope}, catalog order {want}: {errs:?}",
                p.name()
            );
        }
    }
}
