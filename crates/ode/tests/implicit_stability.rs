//! The lecture's stability claims as measured properties (slides "Backward
//! Euler: Stability", "Backward Euler vs. Forward Euler", "Trapezoidal
//! Rule"), stepping y' = λy and comparing each measured amplification
//! y_{n+1}/y_n with the theoretical R(λΔt).

mod implicit_common;

use implicit_common::{Oscillator, Scalar};
use ode::{Catalog, Complex64};

const LAMBDA: f64 = -1e6;
const DT: f64 = 1.0;
const STEPS: usize = 8;

/// Amplification factors y_{n+1}/y_n over `STEPS` steps of y' = −10⁶y, Δt = 1.
fn ratios(id: &str, sys: &Scalar) -> (Vec<f64>, f64) {
    let mut s = Catalog::standard().build(id, 1).unwrap();
    let theory = s.stability(Complex64::new(LAMBDA * DT, 0.0)).unwrap();
    assert!(theory.im.abs() < 1e-12);
    let mut y = [1.0];
    let mut out = Vec::new();
    for n in 0..STEPS {
        let before = y[0];
        s.step(sys, n as f64 * DT, DT, &mut y).unwrap();
        out.push(y[0] / before);
    }
    (out, theory.re)
}

fn systems() -> [Scalar; 2] {
    [
        // Fast path (declared linear, finite-difference J) ...
        Scalar {
            lambda: LAMBDA,
            linear: true,
            jac: false,
        },
        // ... and the Newton path with an analytic J.
        Scalar {
            lambda: LAMBDA,
            linear: false,
            jac: true,
        },
    ]
}

#[test]
fn backward_euler_and_l_stable_methods_decay_monotonically() {
    for id in ["backward_euler", "sdirk2", "sdirk3"] {
        let s = Catalog::standard().build(id, 1).unwrap();
        assert!(s.stability_properties().unwrap().l_stable, "{id}");
        for sys in systems() {
            let (r, theory) = ratios(id, &sys);
            // L-stability: |R(−10⁶)| = O(10⁻⁶); backward Euler 1/(1 + 10⁶).
            assert!(theory.abs() < 1e-5, "{id}: R = {theory}");
            for (n, q) in r.iter().enumerate() {
                assert!(q.abs() < 1e-5, "{id} step {n}: |y| must shrink, ratio {q}");
                // The measured ratio is R(z) (relative 1e-6: limited by the
                // Newton tolerance on a state that is itself 10⁻⁶ of the last).
                assert!(
                    (q - theory).abs() <= 1e-6 * theory.abs() + 1e-15,
                    "{id} step {n}: ratio {q} vs R(z) = {theory}"
                );
            }
        }
    }
    // Backward Euler: R = 1/(1 − z) > 0, so no sign change at all.
    let (r, _) = ratios("backward_euler", &systems()[0]);
    assert!(r.iter().all(|q| *q > 0.0));
}

#[test]
fn trapezoidal_stays_bounded_but_flips_sign_every_step() {
    for sys in systems() {
        let (r, theory) = ratios("trapezoidal", &sys);
        // R(z) = (1 + z/2)/(1 − z/2) = −(5·10⁵ − 1)/(5·10⁵ + 1) ≈ −0.999996.
        let exact = -(5e5 - 1.0) / (5e5 + 1.0);
        // (The tableau's 1 + z bᵀ(I − zA)⁻¹𝟙 loses ~|z|ε to cancellation.)
        assert!((theory - exact).abs() < 1e-9, "{theory} vs {exact}");
        for (n, q) in r.iter().enumerate() {
            assert!(*q < 0.0, "step {n}: sign must flip, ratio {q}");
            assert!(
                q.abs() <= 1.0 && q.abs() > 0.9999,
                "step {n}: |R| = {}",
                q.abs()
            );
            assert!((q - exact).abs() < 1e-6, "step {n}: ratio {q} vs {exact}");
        }
    }
}

#[test]
fn backward_euler_damps_an_oscillation_far_more_than_the_exact_solution() {
    // λ = −0.1 + 10i, Δt = 1 (Δt|λ| ≈ 10): exact |e^{λΔt}| = e^{−0.1} ≈ 0.905
    // per step; backward Euler |1/(1 − λΔt)| = 1/|1.1 − 10i| ≈ 0.0994.
    let sys = Oscillator { re: -0.1, im: 10.0 };
    let steps: i32 = 5;
    let cat = Catalog::standard();
    let amplitude = |id: &str| {
        let mut s = cat.build(id, 2).unwrap();
        let mut y = [1.0, 0.0];
        for n in 0..steps {
            s.step(&sys, n as f64, 1.0, &mut y).unwrap();
        }
        y[0].hypot(y[1])
    };
    let exact = (-0.1 * steps as f64).exp();
    let be = amplitude("backward_euler");
    let be_theory = Complex64::new(1.1, -10.0).inv().norm().powi(steps);
    assert!(
        (be - be_theory).abs() < 1e-10 * be_theory,
        "{be} vs {be_theory}"
    );
    assert!(be < 1e-3 * exact, "BE amplitude {be} vs exact {exact}");
    // The trapezoidal rule keeps |R(iω − 0.1)| close to the exact damping.
    let tr = amplitude("trapezoidal");
    let z = Complex64::new(-0.1, 10.0);
    let tr_theory = ((1.0 + z / 2.0) / (1.0 - z / 2.0)).norm().powi(steps);
    assert!((tr - tr_theory).abs() < 1e-10);
    assert!(tr > 0.5 * exact, "trapezoidal {tr} vs exact {exact}");
}

#[test]
fn stability_properties_match_r_on_the_imaginary_axis_and_at_infinity() {
    let cat = Catalog::standard();
    for id in ode::implicit::IDS {
        let s = cat.build(id, 1).unwrap();
        let p = s.stability_properties().unwrap();
        assert!(s.is_implicit());
        // A-stability is claimed by all five: |R(iy)| ≤ 1 on the imaginary
        // axis (max principle: R has no poles in the left half-plane, which the
        // SDIRK diagonal γ > 0 guarantees) and on a left-half-plane sample.
        assert!(p.a_stable, "{id}");
        for k in 0..200 {
            let y = 10f64.powf(-3.0 + 6.0 * k as f64 / 199.0);
            for z in [
                Complex64::new(0.0, y),
                Complex64::new(-y, y),
                Complex64::new(-y, 0.0),
            ] {
                let r = s.stability(z).unwrap().norm();
                assert!(r <= 1.0 + 1e-12, "{id}: |R({z})| = {r}");
            }
        }
        let far = s.stability(Complex64::new(-1e5, 0.0)).unwrap().norm();
        if p.l_stable {
            assert!(far < 1e-4, "{id}: |R(-1e5)| = {far}");
        } else {
            assert!(far > 0.99, "{id}: |R(-1e5)| = {far}");
        }
    }
}
