//! The adaptive stiff method `trbdf2` on Robertson and Van der Pol μ = 1000.

use ode::problems::{Problem, Robertson, VanDerPol};
use ode::solve::{Ivp, Output, Scheme, SolveOptions};
use ode::{Catalog, Counted};

/// Robertson over [0, 1e5] at rtol 1e-6: the step grows to O(10⁴) once the
/// transient is over, so the solve needs a bounded number of steps (claim:
/// < 2 000; an explicit method would need ~10⁸ for stability), and the
/// linear invariant y₁ + y₂ + y₃ = 1, preserved exactly by every
/// Runge–Kutta method and here by each Newton update (1ᵀW = 1ᵀ), holds to
/// 1e-10 at every output. At t = 40 the state matches the standard
/// reference (Hairer & Wanner, *Solving ODEs II*, §IV.10:
/// y₁ = 0.7158270687, y₂ = 9.185534765e-6, y₃ = 0.2841637457) to 1e-4
/// relative, a bound from rtol 1e-6 with the global error growth of a
/// 2nd-order method over the transient.
#[test]
fn robertson_to_1e5() {
    let cat = Catalog::standard();
    let p = Robertson;
    let mut times: Vec<f64> = (0..=10).map(|k| 10f64.powi(k - 5)).collect();
    times.insert(7, 40.0);
    let opts = SolveOptions {
        output: Output::Times(times.clone()),
        ..Default::default()
    };
    let s = cat
        .solve(
            &Ivp::new(&p, (0.0, 1e5), &p.y0()),
            "trbdf2",
            Scheme::adaptive(1e-6, 1e-10),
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
    let at40 = s.state(7);
    println!("robertson at 40: {at40:?}");
    let want = [0.7158270687, 9.185534765e-6, 0.2841637457];
    for i in 0..3 {
        assert!(
            (at40[i] - want[i]).abs() < 1e-4 * want[i],
            "y{} at t = 40: {} vs {}",
            i + 1,
            at40[i],
            want[i]
        );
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
    let s = cat
        .solve(
            &Ivp::new(&p, (0.0, period), &[2.0, 0.0]),
            "trbdf2",
            scheme.clone(),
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
    let s = cat
        .solve(
            &Ivp::new(&p, (0.0, 2.2 * period), &[2.0, 0.0]),
            "trbdf2",
            scheme.clone(),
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

/// L-stability of `trbdf2`, claimed by its docs, checked two ways: R(z)
/// from the tableau has |R(iy)| ≤ 1 on the imaginary axis and R(z) → 0 as
/// z → −∞; and one fixed step of y' = λy (λ = −10⁶, Δt = 1) and of a
/// rotation (ωΔt = 5) reproduce R(λΔt) and |R(5i)|.
#[test]
fn trbdf2_is_l_stable_by_r_and_by_stepping() {
    use ode::adaptive::TrBdf2;
    use ode::{Complex64, Method, OdeSystem, Stepper};
    let m = TrBdf2::new(1);
    assert!(m.stability_properties().unwrap().l_stable);
    for k in -400..=400 {
        let z = Complex64::new(0.0, k as f64 * 0.25);
        assert!(
            m.stability(z).unwrap().norm() <= 1.0 + 1e-12,
            "|R({z})| > 1"
        );
    }
    let far = m.stability(Complex64::new(-1e8, 0.0)).unwrap().norm();
    assert!(far < 1e-7, "|R(-1e8)| = {far}");

    struct Decay(f64);
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = self.0 * y[0];
        }
        fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
            j[0] = self.0;
            true
        }
    }
    let mut st = TrBdf2::new(1);
    let mut y = [1.0];
    st.step(&Decay(-1e6), 0.0, 1.0, &mut y).unwrap();
    let r = m.stability(Complex64::new(-1e6, 0.0)).unwrap().re;
    // Newton stops at its fixed-step tolerance, rtol 1e-10 on |y₀| = 1.
    assert!((y[0] - r).abs() < 1e-10, "stepped {} vs R = {r}", y[0]);

    struct Rotation(f64);
    impl OdeSystem for Rotation {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -self.0 * y[1];
            d[1] = self.0 * y[0];
        }
        fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
            j.copy_from_slice(&[0.0, self.0, -self.0, 0.0]);
            true
        }
        fn is_linear(&self) -> bool {
            true
        }
    }
    let mut st = TrBdf2::new(2);
    let mut y = [1.0, 0.0];
    st.step(&Rotation(5.0), 0.0, 1.0, &mut y).unwrap();
    let amp = (y[0] * y[0] + y[1] * y[1]).sqrt();
    let r = m.stability(Complex64::new(0.0, 5.0)).unwrap().norm();
    assert!(
        (amp - r).abs() < 1e-8 && amp < 1.0,
        "amplitude {amp} vs |R(5i)| = {r}"
    );
}
