//! The lecture's own examples and forms (slides "Example", "Forward Euler:
//! Stability", "2nd/3rd Order (Accurate) Runge Kutta").

use ode::problems::{Kepler, Problem, RiccatiManufactured, VanDerPol};
use ode::{Complex64, ExplicitRk, Method, OdeSystem, SspRk2, SspRk3, Stepper, integrate_fixed};

struct Decay;
impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -y[0];
    }
}

#[test]
fn forward_euler_example_decays_at_half_and_oscillates_at_three() {
    // y^{n+1} = (1 + Δtλ) yⁿ with λ = −1: factors ½ and −2, exact in binary.
    let mut fe = ExplicitRk::forward_euler(1);
    let mut iterates = Vec::new();
    let mut y = [1.0];
    integrate_fixed(&mut fe, &Decay, 0.0, 10.0, 0.5, &mut y, |_, y| {
        iterates.push(y[0])
    })
    .unwrap();
    assert_eq!(iterates.len(), 21);
    for (n, v) in iterates.iter().enumerate() {
        assert_eq!(*v, 0.5f64.powi(n as i32));
    }
    let mut iterates = Vec::new();
    let mut y = [1.0];
    integrate_fixed(&mut fe, &Decay, 0.0, 30.0, 3.0, &mut y, |_, y| {
        iterates.push(y[0])
    })
    .unwrap();
    assert_eq!(iterates.len(), 11);
    for (n, v) in iterates.iter().enumerate() {
        assert_eq!(*v, (-2.0f64).powi(n as i32), "n = {n}");
    }
}

/// Runs `a` and `b` side by side for `steps` steps of `dt` on `p` and
/// returns the largest relative difference of the states.
fn max_difference(
    a: &mut dyn Stepper<dyn OdeSystem>,
    b: &mut dyn Stepper<dyn OdeSystem>,
    p: &(dyn Problem + 'static),
    dt: f64,
    steps: usize,
) -> f64 {
    let (mut ya, mut yb) = (p.y0(), p.y0());
    let mut worst = 0.0f64;
    for k in 0..steps {
        let t = p.t0() + k as f64 * dt;
        a.step(p, t, dt, &mut ya).unwrap();
        b.step(p, t, dt, &mut yb).unwrap();
        for (u, v) in ya.iter().zip(&yb) {
            worst = worst.max((u - v).abs() / (1.0 + v.abs()));
        }
    }
    worst
}

#[test]
fn lecture_ssp_forms_agree_with_their_tableaus_to_round_off() {
    // The averaging form and the Butcher form differ only in the order of
    // floating-point operations: differences stay at a few ulps over 200
    // steps of a non-autonomous problem, a 2-D nonlinear one and Kepler.
    let problems: [(Box<dyn Problem>, f64); 3] = [
        (Box::new(RiccatiManufactured), 0.015),
        (Box::new(VanDerPol::new(1.0)), 0.05),
        (Box::new(Kepler::new(0.5)), 0.02),
    ];
    for (p, dt) in &problems {
        let n = p.dim();
        let d2 = max_difference(
            &mut SspRk2::new(n),
            &mut ExplicitRk::ssp_rk2_tableau(n),
            p.as_ref(),
            *dt,
            200,
        );
        let d3 = max_difference(
            &mut SspRk3::new(n),
            &mut ExplicitRk::ssp_rk3_tableau(n),
            p.as_ref(),
            *dt,
            200,
        );
        eprintln!("{}: SSP RK2 {d2:.1e}, SSP RK3 {d3:.1e}", p.name());
        assert!(d2 < 1e-13 && d3 < 1e-13, "{}: {d2} {d3}", p.name());
    }
}

#[test]
fn lecture_ssp_forms_have_their_tableaus_stability_functions() {
    // Stepped: one step on y' = λy, λ = z, Δt = 1 (complex as 2-D real).
    let ssp2 = ExplicitRk::ssp_rk2_tableau(2);
    let ssp3 = ExplicitRk::ssp_rk3_tableau(2);
    for (re, im) in [(-1.0, 0.5), (-2.4, 0.0), (0.3, -1.7), (0.0, 1.6)] {
        let z = Complex64::new(re, im);
        let sys = ode::problems::LinearComplex::new(re, im);
        let stepped = |m: &mut dyn Stepper<dyn OdeSystem>| {
            let mut y = [1.0, 0.0];
            m.step(&sys, 0.0, 1.0, &mut y).unwrap();
            Complex64::new(y[0], y[1])
        };
        let r2 = stepped(&mut SspRk2::new(2));
        let r3 = stepped(&mut SspRk3::new(2));
        assert!((r2 - ssp2.stability(z).unwrap()).norm() < 1e-14);
        assert!((r3 - ssp3.stability(z).unwrap()).norm() < 1e-14);
        // Closed forms from the lecture's averages: ½ + ½(1+z)² and
        // ⅓ + ⅔(1+z)(¾ + ¼(1+z)²).
        let one = Complex64::new(1.0, 0.0);
        let w = one + z;
        assert!((r2 - (0.5 * one + 0.5 * w * w)).norm() < 1e-14);
        assert!((r3 - (one / 3.0 + 2.0 / 3.0 * w * (0.75 * one + 0.25 * w * w))).norm() < 1e-14);
    }
}

#[test]
fn evaluation_counts_are_the_stage_counts() {
    // s stages, s right-hand-side evaluations per step, counted by the
    // driver and confirmed by the Counted wrapper.
    let sys = ode::Counted::new(RiccatiManufactured);
    let cat = ode::Catalog::standard();
    for (id, stages) in [
        ("forward_euler", 1),
        ("ssp_rk2", 2),
        ("ssp_rk3", 3),
        ("rk4", 4),
    ] {
        let mut m = cat.build(id, 1).unwrap();
        sys.reset();
        let mut y = [1.0];
        let tot = integrate_fixed(
            m.as_mut(),
            &sys as &dyn OdeSystem,
            0.0,
            1.0,
            0.1,
            &mut y,
            |_, _| {},
        )
        .unwrap();
        assert_eq!(tot.steps, 10);
        assert_eq!(tot.rhs_evals(), 10 * stages, "{id}");
        assert_eq!(sys.rhs_evals(), 10 * stages, "{id}");
        assert!(!m.is_implicit());
    }
}
