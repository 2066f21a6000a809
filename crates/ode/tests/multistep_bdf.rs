//! `bdf` and `ndf`: order at fixed steps, error against tolerance, variable
//! order in action, dense output, events, zero allocations per step.

mod counting_alloc;
mod stiff_refs;

use counting_alloc::allocations_in;
use ode::adaptive::{AdaptiveStepper, Direction, Event, Tolerances};
use ode::fit::loglog_slope;
use ode::multistep::Bdf;
use ode::problems::{DampedOscillator, Problem, RiccatiManufactured, Robertson};
use ode::{Catalog, Ivp, OdeSystem, Output, Scheme, SolveOptions, Stepper, solve};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

/// Fixed-step error at t₁ on a problem with an exact solution.
fn fixed_error(id: &str, p: &'static dyn Problem, steps: usize) -> f64 {
    let t1 = p.t1();
    let dt = (t1 - p.t0()) / steps as f64;
    let mut s = Catalog::standard().build(id, p.dim()).unwrap();
    let mut y = p.y0();
    for k in 0..steps {
        s.step(p as &dyn OdeSystem, p.t0() + k as f64 * dt, dt, &mut y)
            .unwrap();
    }
    let mut e = vec![0.0; p.dim()];
    assert!(p.exact(t1, &mut e));
    y.iter()
        .zip(&e)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// Order 5 at fixed steps (the start-up by `esdirk` does not limit it):
/// least-squares slope over 6 step sizes on a non-autonomous nonlinear
/// problem and on a damped oscillator.
#[test]
fn fixed_step_order_is_five() {
    let probs: [&'static dyn Problem; 2] = [
        &RiccatiManufactured,
        Box::leak(Box::new(DampedOscillator::new(2.0, 0.1))),
    ];
    for id in ["bdf", "ndf"] {
        for p in &probs {
            let steps = [100usize, 141, 200, 283, 400, 566];
            let dts: Vec<f64> = steps
                .iter()
                .map(|&s| (p.t1() - p.t0()) / s as f64)
                .collect();
            let errs: Vec<f64> = steps.iter().map(|&s| fixed_error(id, *p, s)).collect();
            let q = loglog_slope(&dts, &errs);
            assert!(
                (q - 5.0).abs() <= 0.15,
                "{id} on {}: order {q:.3} ({errs:?})",
                p.name()
            );
        }
    }
}

/// Adaptive on a smooth non-stiff problem with an exact solution: the
/// error follows the tolerance (within 10·tol at every rtol) and the order
/// climbs to 5.
#[test]
fn adaptive_error_follows_the_tolerance_and_order_climbs() {
    let p = RiccatiManufactured;
    let mut e = [0.0];
    assert!(p.exact(p.t1(), &mut e));
    for id in ["bdf", "ndf"] {
        let mut steps = Vec::new();
        for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let opts = SolveOptions {
                output: Output::Final,
                ..Default::default()
            };
            let s = solve(
                &Ivp::new(&p, (0.0, p.t1()), &p.y0()),
                id,
                Scheme::adaptive(rtol, rtol),
                &opts,
            )
            .unwrap();
            let err = (s.y_end[0] - e[0]).abs() / (rtol * (1.0 + e[0].abs()));
            assert!(
                err <= 10.0,
                "{id} rtol {rtol:e}: error {err:.2} tol, {:?}",
                s.stats
            );
            steps.push(s.stats.accepted as f64);
        }
        // A method of order up to 5: steps grow like tol^(−1/5) or slower
        // than tol^(−1/2) (order 1 would need 10^(6/2) = 1000× the steps).
        let growth = steps[3] / steps[0];
        assert!(growth < 30.0, "{id}: steps {steps:?}");
    }
    // Order selection in action: a smooth solve ends at order ≥ 4.
    let mut m = Bdf::bdf(1);
    let tol = Tolerances::new(1e-9, 1e-9, 1).unwrap();
    let mut f = [0.0];
    let mut y = p.y0();
    p.rhs(0.0, &y, &mut f);
    let (mut t, mut h, mut y1) = (0.0f64, 1e-4f64, vec![0.0]);
    let mut max_order = 0;
    while t < p.t1() {
        let dt = h.min(p.t1() - t);
        let a =
            AdaptiveStepper::<RiccatiManufactured>::attempt(&mut m, &p, t, dt, &y, &mut y1, &tol)
                .unwrap();
        if a.err <= 1.0 {
            AdaptiveStepper::<RiccatiManufactured>::accept(&mut m);
            t += dt;
            y.copy_from_slice(&y1);
            max_order = max_order.max(m.current_order());
        }
        h = AdaptiveStepper::<RiccatiManufactured>::proposed_step(&m).unwrap();
    }
    assert!(max_order >= 4, "highest order used {max_order}");
}

/// Dense output between steps: at 200 output times the interpolant of the
/// stored differences is within a few tol of the exact solution.
#[test]
fn dense_output_at_requested_times() {
    let p = RiccatiManufactured;
    let times: Vec<f64> = (0..=200).map(|i| 3.0 * i as f64 / 200.0).collect();
    for id in ["bdf", "ndf"] {
        let rtol = 1e-8;
        let opts = SolveOptions {
            output: Output::Times(times.clone()),
            ..Default::default()
        };
        let s = solve(
            &Ivp::new(&p, (0.0, 3.0), &p.y0()),
            id,
            Scheme::adaptive(rtol, rtol),
            &opts,
        )
        .unwrap();
        assert!(
            s.stats.accepted < 150,
            "output times cost no steps: {:?}",
            s.stats
        );
        let mut e = [0.0];
        for (i, &t) in s.t.iter().enumerate() {
            p.exact(t, &mut e);
            let err = (s.state(i)[0] - e[0]).abs() / (rtol * (1.0 + e[0].abs()));
            assert!(err <= 20.0, "{id} at t = {t}: {err:.2} tol");
        }
    }
}

/// Robertson to 10⁵ with atol = 10⁻⁴·rtol against the SciPy Radau
/// reference: within 10·tol, few Jacobians, y₁ + y₂ + y₃ = 1.
#[test]
fn robertson_to_1e5() {
    for id in ["bdf", "ndf"] {
        for rtol in [1e-4, 1e-7] {
            let atol = 1e-4 * rtol;
            let opts = SolveOptions {
                output: Output::Final,
                ..Default::default()
            };
            let s = solve(
                &Ivp::new(&Robertson, (0.0, 1e5), &[1.0, 0.0, 0.0]),
                id,
                Scheme::adaptive(rtol, atol),
                &opts,
            )
            .unwrap();
            let e = stiff_refs::tol_error(&s.y_end, &stiff_refs::ROBERTSON_1E5, rtol, atol);
            assert!(e <= 10.0, "{id} rtol {rtol:e}: {e:.2} tol");
            assert!((s.y_end.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(
                s.stats.work.jac_evals * 10 < s.stats.accepted,
                "{:?}",
                s.stats
            );
        }
    }
}

/// Events through `ode::solve`: a falling body x'' = −g hits the floor at
/// the closed-form time √(2h₀/g).
#[test]
fn events_are_located_on_the_dense_output() {
    struct Fall;
    impl OdeSystem for Fall {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[1];
            d[1] = -9.81;
        }
    }
    for id in ["bdf", "ndf"] {
        let opts = SolveOptions {
            output: Output::Final,
            events: vec![
                Event::new(|_t, y: &[f64]| y[0])
                    .direction(Direction::Falling)
                    .terminal(),
            ],
            ..Default::default()
        };
        let s = solve(
            &Ivp::new(&Fall, (0.0, 5.0), &[10.0, 0.0]),
            id,
            Scheme::adaptive(1e-8, 1e-10),
            &opts,
        )
        .unwrap();
        let want = (2.0f64 * 10.0 / 9.81).sqrt();
        assert_eq!(s.events.len(), 1);
        assert!(
            (s.events[0].t - want).abs() < 1e-6,
            "{id}: {} vs {want}",
            s.events[0].t
        );
    }
}

/// No allocation per step after warm-up, through order changes, step
/// changes, rejections and refactorizations (Robertson, whose transient
/// exercises all of them).
#[test]
fn steps_do_not_allocate() {
    for ndf in [false, true] {
        let mut m = if ndf { Bdf::ndf(3) } else { Bdf::bdf(3) };
        let tol = Tolerances::new(1e-6, 1e-10, 3).unwrap();
        let mut y = vec![1.0, 0.0, 0.0];
        let mut y1 = vec![0.0; 3];
        let (mut t, mut h) = (0.0f64, 1e-6f64);
        let drive = |steps: usize,
                     t: &mut f64,
                     h: &mut f64,
                     y: &mut Vec<f64>,
                     y1: &mut Vec<f64>,
                     m: &mut Bdf| {
            let (mut orders, mut factors) = ([false; 6], 0u64);
            for _ in 0..steps {
                let dt = h.min(1e5 - *t);
                let a = AdaptiveStepper::<Robertson>::attempt(m, &Robertson, *t, dt, y, y1, &tol)
                    .unwrap();
                factors += a.stats.factorizations;
                if a.err <= 1.0 {
                    AdaptiveStepper::<Robertson>::accept(m);
                    *t += dt;
                    std::mem::swap(y, y1);
                    orders[m.current_order()] = true;
                }
                *h = AdaptiveStepper::<Robertson>::proposed_step(m).unwrap();
            }
            (orders, factors)
        };
        drive(5, &mut t, &mut h, &mut y, &mut y1, &mut m);
        let mut seen = ([false; 6], 0);
        let a = allocations_in(|| {
            seen = drive(300, &mut t, &mut h, &mut y, &mut y1, &mut m);
        });
        assert_eq!(a, 0, "ndf {ndf}: {a} allocations");
        let used = seen.0.iter().filter(|&&u| u).count();
        assert!(used >= 3, "orders used {:?}", seen.0);
        assert!(seen.1 >= 2, "refactorizations {}", seen.1);
    }
}

/// Fixed steps also allocate nothing after the start-up.
#[test]
fn fixed_steps_do_not_allocate() {
    let p = DampedOscillator::new(2.0, 0.1);
    let mut m = Bdf::bdf(2);
    let mut y = p.y0();
    for k in 0..8 {
        Stepper::<DampedOscillator>::step(&mut m, &p, k as f64 * 0.01, 0.01, &mut y).unwrap();
    }
    let a = allocations_in(|| {
        for k in 8..100 {
            Stepper::<DampedOscillator>::step(&mut m, &p, k as f64 * 0.01, 0.01, &mut y).unwrap();
        }
    });
    assert_eq!(a, 0);
}
