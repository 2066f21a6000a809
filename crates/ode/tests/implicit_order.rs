//! Convergence orders of the implicit methods, fitted by least squares over
//! six step sizes, on y' = −y and on two nonlinear problems with exact
//! solutions (logistic growth with an analytic Jacobian; the non-autonomous
//! y' = y² cos t with a finite-difference Jacobian). Expected orders are the
//! methods' theoretical ones (lecture slides "Backward Euler": 1st order;
//! "Trapezoidal Rule": 2nd order; Alexander 1977 for the SDIRKs).

mod implicit_common;

use implicit_common::{CosSquare, Logistic, Scalar, fitted_order};
use ode::{Catalog, OdeSystem, integrate_fixed};

const DTS: [f64; 6] = [0.1, 0.05, 0.025, 0.0125, 0.00625, 0.003125];
const EXPECTED: [(&str, f64); 5] = [
    ("backward_euler", 1.0),
    ("trapezoidal", 2.0),
    ("implicit_midpoint", 2.0),
    ("sdirk2", 2.0),
    ("sdirk3", 3.0),
];

fn errors(id: &str, sys: &(dyn OdeSystem + 'static), y0: f64, t1: f64, exact: f64) -> Vec<f64> {
    let cat = Catalog::standard();
    DTS.iter()
        .map(|&dt| {
            let mut s = cat.build(id, 1).unwrap();
            let mut y = [y0];
            integrate_fixed(s.as_mut(), sys, 0.0, t1, dt, &mut y, |_, _| {}).unwrap();
            (y[0] - exact).abs()
        })
        .collect()
}

fn check(name: &str, sys: &(dyn OdeSystem + 'static), y0: f64, t1: f64, exact: f64) {
    for (id, p) in EXPECTED {
        let errs = errors(id, sys, y0, t1, exact);
        let q = fitted_order(&DTS, &errs);
        eprintln!("{id} on {name}: fitted order {q:.3} {errs:?}");
        assert!(
            (q - p).abs() <= 0.1,
            "{id} on {name}: fitted order {q:.3}, expected {p} (errors {errs:?})"
        );
    }
}

#[test]
fn orders_on_linear_decay() {
    // Not declared linear: exercises the Newton path with an analytic J.
    let sys = Scalar {
        lambda: -1.0,
        linear: false,
        jac: true,
    };
    check("y' = -y", &sys, 1.0, 1.0, (-1.0f64).exp());
}

#[test]
fn orders_on_linear_decay_fast_path() {
    // Declared linear, no analytic J: one solve per stage with an FD J.
    let sys = Scalar {
        lambda: -1.0,
        linear: true,
        jac: false,
    };
    check("y' = -y (linear path)", &sys, 1.0, 1.0, (-1.0f64).exp());
}

#[test]
fn orders_on_logistic_growth() {
    check("logistic", &Logistic, 0.1, 2.0, Logistic::exact(0.1, 2.0));
}

#[test]
fn orders_on_a_non_autonomous_problem_with_fd_jacobian() {
    check(
        "y' = y² cos t",
        &CosSquare,
        0.5,
        2.0,
        CosSquare::exact(0.5, 2.0),
    );
}

/// Orders on the catalog problems with exact solutions that are smooth
/// enough for ≥ 5 step sizes (the manufactured non-autonomous Riccati, where
/// wrong stage times would cost order, and the complex linear mode).
#[test]
fn orders_on_catalog_problems_with_exact_solutions() {
    use ode::problems;
    // |λ| = |−½ + 4i| ≈ 4: start at Δt|λ| ≈ 0.05 to be in the asymptotic range.
    for (name, scale) in [("riccati_manufactured", 1.0), ("linear_complex", 0.125)] {
        let dts: Vec<f64> = DTS.iter().map(|d| d * scale).collect();
        let p = problems::by_name(name).unwrap();
        let sys: &(dyn OdeSystem + 'static) = p.as_ref();
        let n = sys.dim();
        let t1 = p.t1();
        let mut exact = vec![0.0; n];
        assert!(p.exact(t1, &mut exact));
        for (id, order) in EXPECTED {
            let errs: Vec<f64> = dts
                .iter()
                .map(|&dt| {
                    let mut s = Catalog::standard().build(id, n).unwrap();
                    let mut y = p.y0();
                    integrate_fixed(s.as_mut(), sys, p.t0(), t1, dt, &mut y, |_, _| {}).unwrap();
                    y.iter()
                        .zip(&exact)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                })
                .collect();
            let q = fitted_order(&dts, &errs);
            eprintln!("{id} on {name}: fitted order {q:.3} {errs:?}");
            assert!(
                (q - order).abs() <= 0.1,
                "{id} on {name}: order {q:.3} ({errs:?})"
            );
        }
    }
}
