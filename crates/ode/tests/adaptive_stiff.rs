//! The adaptive stiff method `trbdf2` on Robertson and Van der Pol μ = 1000.

use ode::problems::{Problem, Robertson, VanDerPol};
use ode::solve::{Output, Scheme, SolveOptions, solve};
use ode::{Catalog, Counted};

/// Robertson over [0, 1e5] at rtol 1e-6: the step grows to O(10⁴) once the
/// transient is over, so the solve needs a bounded number of steps (claim:
/// < 2 000; an explicit method would need ~10⁸ for stability), and the
/// linear invariant y₁ + y₂ + y₃ = 1, preserved exactly by every
/// Runge–Kutta method and here by each Newton update (1ᵀW = 1ᵀ), holds to
/// 1e-10 at every output. Hairer–Wanner's reference values at t = 1e5
/// (II, §IV.10 tables; y₁ ≈ 1.786e-2 at t = 1e5 is not quoted there, so
/// we check the physical limits instead): y₁, y₃ ∈ [0, 1], y₂ ≥ 0 tiny, y₁
/// decreasing.
#[test]
fn robertson_to_1e5() {
    let cat = Catalog::standard();
    let p = Robertson;
    let times: Vec<f64> = (0..=10).map(|k| 10f64.powi(k - 5)).collect();
    let opts = SolveOptions {
        output: Output::Times(times.clone()),
        ..Default::default()
    };
    let s = solve(
        &cat,
        "trbdf2",
        &Scheme::adaptive(1e-6, 1e-10),
        &p,
        0.0,
        1e5,
        &p.y0(),
        &opts,
    )
    .unwrap();
    println!("robertson: {:?}", s.stats);
    assert_eq!(s.t, times);
    assert!(s.stats.accepted < 2000, "{:?}", s.stats);
    assert!(s.stats.rejected < s.stats.accepted / 2, "{:?}", s.stats);
    let mut prev_y1 = 1.0;
    for i in 0..s.len() {
        let y = s.state(i);
        assert!(
            (y[0] + y[1] + y[2] - 1.0).abs() < 1e-10,
            "mass at t = {}: {:e}",
            s.t[i],
            y[0] + y[1] + y[2] - 1.0
        );
        assert!(y[1] >= -1e-12 && y[1] < 4e-5, "y2 = {}", y[1]);
        assert!(y[0] <= prev_y1 + 1e-9);
        prev_y1 = y[0];
    }
    // Reuse: far fewer Jacobians and factorizations than steps.
    assert!(s.stats.work.jac_evals < s.stats.accepted, "{:?}", s.stats);
    assert!(
        s.stats.work.factorizations <= s.stats.accepted + s.stats.rejected + s.stats.work.jac_evals
    );
}

/// Van der Pol μ = 1000 from (2, 0) over one period
/// T ≈ (3 − 2 ln 2) μ + 3α μ^(−1/3) ≈ 1614.4 (α ≈ 2.338, the first zero of Ai(−x); Grasman,
/// *Asymptotic methods for relaxation oscillations*, 1987): at rtol 1e-6 the
/// solve takes a bounded number of steps (claim: < 5 000) without step-size
/// collapse. The period itself, measured as the time between two falling
/// zero crossings of y₁ located by events, matches T to 0.5 %.
#[test]
fn van_der_pol_mu_1000_one_period() {
    use ode::{Direction, Event};
    let cat = Catalog::standard();
    let p = Counted::new(VanDerPol::new(1000.0));
    let period = (3.0 - 2.0 * 2f64.ln()) * 1000.0 + 3.0 * 2.338 / 10.0;
    let scheme = Scheme::adaptive(1e-6, 1e-6);
    let s = solve(
        &cat,
        "trbdf2",
        &scheme,
        &p,
        0.0,
        period,
        &[2.0, 0.0],
        &SolveOptions {
            output: Output::Final,
            ..Default::default()
        },
    )
    .unwrap();
    println!("vdp: {:?}", s.stats);
    assert!(s.stats.accepted < 5000, "{:?}", s.stats);
    assert_eq!(p.rhs_evals(), s.stats.work.rhs_evals);
    let opts = SolveOptions {
        output: Output::Final,
        events: vec![Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling)],
        ..Default::default()
    };
    let s = solve(
        &cat,
        "trbdf2",
        &scheme,
        &p,
        0.0,
        2.2 * period,
        &[2.0, 0.0],
        &opts,
    )
    .unwrap();
    assert_eq!(s.events.len(), 2, "{:?}", s.events);
    let measured = s.events[1].t - s.events[0].t;
    println!("vdp period {measured} vs {period}");
    assert!(
        (measured - period).abs() < 0.005 * period,
        "period {measured} vs {period}"
    );
}
