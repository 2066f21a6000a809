//! A user's own embedded pair runs adaptively through the public
//! constructor and the catalog: Fehlberg's RKF45 (E. Fehlberg, NASA TR
//! R-315, 1969), which propagates its 4th-order solution and estimates its
//! error with the 5th-order one, has no FSAL stage and comes with no
//! continuous extension (it gets the cubic Hermite one, whose end
//! derivative f(tₙ₊₁, yₙ₊₁) is evaluated when needed and reused as the next
//! step's first stage).

use ode::adaptive::{EmbeddedRk, Tolerances};
use ode::problems::{HarmonicOscillator, Kepler, Problem};
use ode::{
    Catalog, Counted, Direction, Event, Ivp, Method, Output, Scheme, SolveOptions, Tableau,
    solve_adaptive,
};

fn rkf45() -> Tableau {
    let a = vec![
        vec![0.0; 6],
        vec![0.25, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![3.0 / 32.0, 9.0 / 32.0, 0.0, 0.0, 0.0, 0.0],
        vec![
            1932.0 / 2197.0,
            -7200.0 / 2197.0,
            7296.0 / 2197.0,
            0.0,
            0.0,
            0.0,
        ],
        vec![
            439.0 / 216.0,
            -8.0,
            3680.0 / 513.0,
            -845.0 / 4104.0,
            0.0,
            0.0,
        ],
        vec![
            -8.0 / 27.0,
            2.0,
            -3544.0 / 2565.0,
            1859.0 / 4104.0,
            -11.0 / 40.0,
            0.0,
        ],
    ];
    let b = vec![
        25.0 / 216.0,
        0.0,
        1408.0 / 2565.0,
        2197.0 / 4104.0,
        -0.2,
        0.0,
    ];
    let b_hat = vec![
        16.0 / 135.0,
        0.0,
        6656.0 / 12825.0,
        28561.0 / 56430.0,
        -9.0 / 50.0,
        2.0 / 55.0,
    ];
    let c = vec![0.0, 0.25, 3.0 / 8.0, 12.0 / 13.0, 1.0, 0.5];
    Tableau::new("rkf45", 4, a, b, c)
        .and_then(|t| t.with_embedded(b_hat, 5))
        .expect("Fehlberg's coefficients satisfy the order conditions")
}

fn slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let (mx, my) = (lx.iter().sum::<f64>() / 5.0, ly.iter().sum::<f64>() / 5.0);
    let num: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let den: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    num / den
}

/// Controlling the local error of the propagated order-4 solution per step
/// gives Δt ∝ tol^(1/5) and a global error ∝ tol^(4/5): the fitted slope
/// of error against tolerance over five tolerances (Kepler, e = 0.5, one
/// orbit, exact solution) is 0.8 ± 0.1.
#[test]
fn rkf45_error_follows_the_tolerance_to_the_four_fifths() {
    let mut cat = Catalog::standard();
    cat.register_tableau(rkf45()).unwrap();
    let info = cat.info("rkf45").unwrap();
    assert!(info.adaptive && info.fixed_step);
    assert_eq!(
        (info.order, info.embedded_order, info.dense_order),
        (4, Some(5), Some(3))
    );
    let p = Kepler::new(0.5);
    let t1 = 2.0 * std::f64::consts::PI;
    let mut exact = vec![0.0; 4];
    assert!(p.exact(t1, &mut exact));
    let tols = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9];
    let errs: Vec<f64> = tols
        .iter()
        .map(|&tol| {
            let opts = SolveOptions {
                output: Output::Final,
                ..Default::default()
            };
            let s = cat
                .solve(
                    &Ivp::new(&p, (0.0, t1), &p.y0()),
                    "rkf45",
                    Scheme::adaptive(tol, tol),
                    &opts,
                )
                .unwrap();
            s.y_end
                .iter()
                .zip(&exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let k = slope(&tols, &errs);
    assert!((k - 0.8).abs() < 0.1, "slope {k}, errors {errs:?}");
}

/// With events every accepted step needs the dense output, whose end
/// derivative is one evaluation; the next step reuses it as its first
/// stage, so the count is 2 (f(t₀) and the initial step) + 5 per attempt +
/// 1 per accepted step, counted at the system. The events themselves are
/// the zeros of x = cos t, located to the accuracy of the solution.
#[test]
fn rkf45_with_events_reuses_the_dense_derivative() {
    let p = HarmonicOscillator::new(1.0);
    let counted = Counted::new(&p);
    let mut m = EmbeddedRk::new(rkf45(), 2).unwrap();
    assert!(!m.is_fsal() && m.id() == "rkf45");
    let tol = Tolerances::new(1e-9, 1e-9, 2).unwrap();
    let opts = SolveOptions {
        output: Output::Final,
        events: vec![Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling)],
        ..Default::default()
    };
    let s = solve_adaptive(
        &mut m,
        &Ivp::new(&counted, (0.0, 20.0), &[1.0, 0.0]),
        &tol,
        &opts,
    )
    .unwrap();
    let attempts = s.stats.accepted + s.stats.rejected;
    assert_eq!(counted.rhs_evals(), s.stats.work.rhs_evals);
    assert_eq!(counted.rhs_evals(), 2 + 5 * attempts + s.stats.accepted);
    assert_eq!(s.events.len(), 3);
    for (k, e) in s.events.iter().enumerate() {
        let want = std::f64::consts::FRAC_PI_2 + 2.0 * std::f64::consts::PI * k as f64;
        assert!((e.t - want).abs() < 1e-6, "{} vs {want}", e.t);
    }
}
