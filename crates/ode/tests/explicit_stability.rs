//! Real-axis stability boundaries: found by stepping y' = λy and by
//! solving |R(x)| = 1 on the stability function, and compared with each
//! other (to 1e-6) and with the published values (lecture slide "Forward
//! Euler: Stability": −2 for forward Euler; Hairer–Wanner II §IV.2, Fig.
//! 2.1: ≈ −2.5127 for order-3 three-stage methods, ≈ −2.7853 for RK4).

mod common;

use common::explicit_methods;
use ode::problems::{LinearComplex, LinearScalar};
use ode::{Complex64, DynStepper};

/// Steps y' = −y from y = 1 with Δt = x for `steps` steps and reports
/// whether |y| grew.
fn grows(m: &mut DynStepper, x: f64, steps: usize) -> bool {
    let sys = LinearScalar::new(-1.0);
    let mut y = [1.0];
    for k in 0..steps {
        m.step(&sys, k as f64 * x, x, &mut y).unwrap();
        // Far outside the region the iterates would overflow: growth is clear.
        if y[0].abs() > 1e100 {
            return true;
        }
    }
    y[0].abs() > 1.0
}

/// Bisection for the boundary in [lo, hi] where `grows` flips from false
/// to true.
fn bisect(mut lo: f64, mut hi: f64, mut grows: impl FnMut(f64) -> bool) -> f64 {
    assert!(!grows(lo) && grows(hi), "no sign change in [{lo}, {hi}]");
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if grows(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Published boundaries, rounded as published, by method label.
fn published(label: &str) -> Option<f64> {
    match label {
        "forward_euler" | "ssp_rk2" | "ssp_rk2_tableau" => Some(-2.0),
        "ssp_rk3" | "ssp_rk3_tableau" => Some(-2.5127),
        "rk4" => Some(-2.7853),
        _ => None,
    }
}

/// |Σ_{k≤p} xᵏ/k!| (R of every p-stage explicit method of order p ≤ 4),
/// evaluated independently of any tableau.
fn taylor_abs(p: u32, x: f64) -> f64 {
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..=p {
        term *= x / k as f64;
        sum += term;
    }
    sum.abs()
}

#[test]
fn stepped_boundary_matches_root_of_stability_function() {
    for (label, mut m) in explicit_methods(1) {
        // Growth over 1000 steps: |R|¹⁰⁰⁰ separates |R| = 1 ± 10⁻¹⁰ from 1.
        let stepped = -bisect(1.0, 4.0, |x| grows(&mut m, x, 1000));
        let theory = bisect(1.0, 4.0, |x| {
            m.stability(Complex64::new(-x, 0.0)).unwrap().norm() > 1.0
        });
        let theory = -theory;
        eprintln!("{label:>16}: stepped {stepped:.10}, |R(x)| = 1 at {theory:.10}");
        assert!(
            (stepped - theory).abs() < 1e-6,
            "{label}: stepped {stepped} vs theory {theory}"
        );
        if let Some(p) = published(&label) {
            assert!(
                (theory - p).abs() < 1e-4,
                "{label}: {theory} vs published {p}"
            );
            let poly = -bisect(1.0, 4.0, |x| taylor_abs(m.order(), -x) > 1.0);
            assert!(
                (theory - poly).abs() < 1e-9,
                "{label}: {theory} vs polynomial root {poly}"
            );
        }
    }
}

#[test]
fn one_step_on_complex_lambda_is_the_stability_function() {
    // One step of Δt = 1 on y' = λy (as a 2-D real system) from y = 1 gives
    // y₁ = R(λ): the stepper's own arithmetic against Method::stability and
    // against the truncated exponential Σ_{k≤s} zᵏ/k!, which R is for every
    // explicit method with s = p ≤ 4 stages.
    let mut methods = explicit_methods(2);
    for (label, m) in methods.iter_mut() {
        for re in [-3.0, -1.5, -0.2, 0.0, 0.7] {
            for im in [-2.5, -1.0, 0.0, 0.5, 2.0] {
                let z = Complex64::new(re, im);
                let mut y = [1.0, 0.0];
                m.step(&LinearComplex::new(re, im), 0.0, 1.0, &mut y)
                    .unwrap();
                let stepped = Complex64::new(y[0], y[1]);
                let r = m.stability(z).unwrap();
                let tol = 1e-13 * (1.0 + r.norm());
                assert!(
                    (stepped - r).norm() < tol,
                    "{label} at {z}: {stepped} vs {r}"
                );
                let p = m.order();
                if p <= 4 {
                    let (mut term, mut poly) = (Complex64::new(1.0, 0.0), Complex64::new(1.0, 0.0));
                    for k in 1..=p {
                        term = term * z / k as f64;
                        poly += term;
                    }
                    assert!(
                        (poly - r).norm() < tol,
                        "{label} at {z}: {r} vs Taylor {poly}"
                    );
                }
            }
        }
    }
}

#[test]
fn imaginary_axis_limits() {
    // Published: forward Euler and SSP RK2 are unstable on the whole
    // imaginary axis, SSP RK3 stable for |y| ≤ √3, RK4 for |y| ≤ 2√2.
    for (label, m) in explicit_methods(1) {
        let r = |y: f64| m.stability(Complex64::new(0.0, y)).unwrap().norm();
        match label.as_str() {
            "forward_euler" | "ssp_rk2" | "ssp_rk2_tableau" => assert!(r(1e-3) > 1.0),
            "ssp_rk3" | "ssp_rk3_tableau" => {
                assert!(r(3f64.sqrt() * (1.0 - 1e-9)) <= 1.0 && r(3f64.sqrt() * (1.0 + 1e-9)) > 1.0)
            }
            "rk4" => {
                let b = 2.0 * 2f64.sqrt();
                assert!(r(b * (1.0 - 1e-9)) <= 1.0 && r(b * (1.0 + 1e-9)) > 1.0)
            }
            _ => {}
        }
    }
}
