//! Events on the dense output: a bouncing ball with restitution (reset and
//! continue), apex detection, terminal events, and two sign changes inside
//! one step, for adaptive and fixed-step methods alike.

use ode::solve::{Ivp, Output, Scheme, SolveOptions, Status};
use ode::{Catalog, Direction, Event, OdeSystem};

const G: f64 = 9.81;
const E: f64 = 0.9;

/// h' = v, v' = −g.
struct Ball;
impl OdeSystem for Ball {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -G;
    }
}

/// Analytic impacts from rest at height 1: t₁ = √(2/g), impact speed
/// V = √(2g); after bounce k the speed is eᵏV, the flight lasts 2eᵏV/g and
/// the apex height is e²ᵏ.
fn impacts(k: usize) -> Vec<f64> {
    let v = (2.0 * G).sqrt();
    let mut t = vec![(2.0 / G).sqrt()];
    for j in 1..k {
        let last = t[j - 1];
        t.push(last + 2.0 * E.powi(j as i32) * v / G);
    }
    t
}

fn ball_events<'a>() -> Vec<Event<'a>> {
    vec![
        Event::new(|_t, y: &[f64]| y[0])
            .direction(Direction::Falling)
            .reset(|_t, y: &mut [f64]| y[1] *= -E),
        Event::new(|_t, y: &[f64]| y[1]).direction(Direction::Falling),
    ]
}

/// The ball's motion is quadratic between bounces, so dopri5 and rk4 (and
/// their interpolants, quartic and cubic Hermite) reproduce it up to
/// round-off; the events are then located to the event tolerance 1e-12.
/// Claim: the first 6 impact times and the 5 apex heights in between match
/// the analytic values to 1e-9, for the adaptive and the fixed-step method.
#[test]
fn bouncing_ball_impacts_and_apexes() {
    let cat = Catalog::standard();
    let t_end = impacts(6)[5] + 0.1;
    for (id, scheme) in [
        ("dopri5", Scheme::adaptive(1e-8, 1e-10)),
        ("rk4", Scheme::fixed(0.05)),
        ("bs3", Scheme::adaptive(1e-6, 1e-8)),
    ] {
        let opts = SolveOptions {
            output: Output::Final,
            events: ball_events(),
            ..Default::default()
        };
        let s = cat
            .solve(
                &Ivp::new(&Ball, (0.0, t_end), &[1.0, 0.0]),
                id,
                scheme.clone(),
                &opts,
            )
            .unwrap();
        let hits: Vec<_> = s.events.iter().filter(|e| e.index == 0).collect();
        let apexes: Vec<_> = s.events.iter().filter(|e| e.index == 1).collect();
        assert_eq!(hits.len(), 6, "{id}: {:?}", s.events);
        for (h, t) in hits.iter().zip(impacts(6)) {
            assert!((h.t - t).abs() < 1e-9, "{id}: impact at {} vs {t}", h.t);
        }
        assert_eq!(apexes.len(), 5, "{id}");
        for (k, a) in apexes.iter().enumerate() {
            let want = E.powi(2 * (k as i32 + 1));
            assert!(
                (a.y[0] - want).abs() < 1e-9,
                "{id}: apex {} vs {want}",
                a.y[0]
            );
        }
        assert_eq!(s.status, Status::Completed);
    }
}

/// A terminal event stops the solve at the event, with the state there.
#[test]
fn terminal_event_stops_at_the_floor() {
    let cat = Catalog::standard();
    let opts = SolveOptions {
        events: vec![Event::new(|_t, y: &[f64]| y[0]).terminal()],
        ..Default::default()
    };
    let s = cat
        .solve(
            &Ivp::new(&Ball, (0.0, 10.0), &[1.0, 0.0]),
            "dopri5",
            Scheme::adaptive(1e-6, 1e-9),
            &opts,
        )
        .unwrap();
    assert_eq!(s.status, Status::Terminated { event: 0 });
    let t1 = (2.0 / G).sqrt();
    assert!((s.t_end - t1).abs() < 1e-10);
    assert!((s.y_end[1] + (2.0 * G).sqrt()).abs() < 1e-9);
    assert_eq!(*s.t.last().unwrap(), s.t_end);
}

/// y' = 1: a linear solution, so an embedded error estimate is 0 on it.
struct Ramp;
impl OdeSystem for Ramp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, _y: &[f64], d: &mut [f64]) {
        d[0] = 1.0;
    }
}

/// y' = 1 from 0: one step of size 1 (adaptive with h0 = 1, the estimate is
/// 0 on a linear solution; fixed with Δt = 1). g = (y − 0.4)(y − 0.6) is
/// positive at both ends of the step, so only sampling the interpolant
/// inside the step sees its two zeros; both are found, in order.
#[test]
fn two_sign_changes_inside_one_step_are_found() {
    let cat = Catalog::standard();
    for (id, scheme) in [
        ("dopri5", Scheme::adaptive(1e-6, 1e-6)),
        ("rk4", Scheme::fixed(1.0)),
    ] {
        let opts = SolveOptions {
            h0: Some(1.0),
            events: vec![Event::new(|_t, y: &[f64]| (y[0] - 0.4) * (y[0] - 0.6))],
            ..Default::default()
        };
        let s = cat
            .solve(
                &Ivp::new(&Ramp, (0.0, 1.0), &[0.0]),
                id,
                scheme.clone(),
                &opts,
            )
            .unwrap();
        assert_eq!(s.stats.accepted, 1, "{id}: one step");
        assert_eq!(s.events.len(), 2, "{id}: {:?}", s.events);
        assert!(
            (s.events[0].t - 0.4).abs() < 1e-11 && (s.events[1].t - 0.6).abs() < 1e-11,
            "{id}"
        );
    }
}

/// Output at requested times comes from the dense output: the same number of
/// steps as without output times, and the values match the exact solution.
#[test]
fn output_times_cost_no_extra_steps() {
    let cat = Catalog::standard();
    let y0 = [1.0, 0.0];
    let run = |opts: &SolveOptions<'_>| {
        let scheme = Scheme::adaptive(1e-9, 1e-12);
        cat.solve(
            &Ivp::new(&Ball, (0.0, 0.4), &y0),
            "dopri5",
            scheme.clone(),
            opts,
        )
        .unwrap()
    };
    let plain = run(&SolveOptions::default());
    let times: Vec<f64> = (0..=40).map(|k| k as f64 * 0.01).collect();
    let dense = run(&SolveOptions {
        output: Output::Times(times.clone()),
        ..Default::default()
    });
    assert_eq!(plain.stats.accepted, dense.stats.accepted);
    assert_eq!(plain.stats.work.rhs_evals, dense.stats.work.rhs_evals);
    assert_eq!(dense.t, times);
    for (i, t) in times.iter().enumerate() {
        assert!((dense.state(i)[0] - (1.0 - 0.5 * G * t * t)).abs() < 1e-12);
    }
}

/// With a single sample per step (only the step's end) the pair of zeros
/// of the previous test is still found: the slope of g changes sign across
/// the step, so its minimum is located and seen to be negative. The
/// negative control is the documented limit: g = 1 + y − 3 exp(−100 (y −
/// ½)²) rises at both ends of the step (slope > 0 at y = 0 and 1) but dips
/// below zero around y = ½ between a maximum and a minimum: with one
/// sample that pair is invisible, with the default 8 samples it is found.
#[test]
fn one_sample_per_step_finds_a_pair_by_its_slope_but_not_two_extrema() {
    let run = |samples: usize, g: fn(f64, &[f64]) -> f64| {
        let opts = SolveOptions {
            h0: Some(1.0),
            event_samples: samples,
            events: vec![Event::new(g)],
            ..Default::default()
        };
        let s = Catalog::standard()
            .solve(
                &Ivp::new(&Ramp, (0.0, 1.0), &[0.0]),
                "dopri5",
                Scheme::adaptive(1e-6, 1e-6),
                &opts,
            )
            .unwrap();
        assert_eq!(s.stats.accepted, 1);
        s.events
    };
    let pair = run(1, |_t, y| (y[0] - 0.4) * (y[0] - 0.6));
    assert_eq!(pair.len(), 2, "{pair:?}");
    assert!((pair[0].t - 0.4).abs() < 1e-11 && (pair[1].t - 0.6).abs() < 1e-11);
    let two_extrema = |_t: f64, y: &[f64]| 1.0 + y[0] - 3.0 * (-100.0 * (y[0] - 0.5).powi(2)).exp();
    assert!(run(1, two_extrema).is_empty());
    let found = run(8, two_extrema);
    assert_eq!(found.len(), 2, "{found:?}");
    for e in &found {
        assert!(two_extrema(e.t, &e.y).abs() < 1e-10, "{e:?}");
    }
}

/// A non-polynomial solution: x'' = −x from (1, 0), x = cos t, falling
/// zeros at π/2 + 2πk. With dopri5 at rtol = atol = tol the located times
/// are as accurate as the solution: within 100 tol (the global error bound
/// of the proportionality test, with margin for the interpolant), for tol
/// from 1e-5 to 1e-10.
#[test]
fn event_times_track_the_tolerance_on_cosine() {
    use ode::problems::HarmonicOscillator;
    let cat = Catalog::standard();
    let p = HarmonicOscillator::new(1.0);
    for tol in [1e-5, 1e-7, 1e-10] {
        let opts = SolveOptions {
            output: Output::Final,
            events: vec![Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling)],
            ..Default::default()
        };
        let s = cat
            .solve(
                &Ivp::new(&p, (0.0, 20.0), &[1.0, 0.0]),
                "dopri5",
                Scheme::adaptive(tol, tol),
                &opts,
            )
            .unwrap();
        assert_eq!(s.events.len(), 3);
        for (k, e) in s.events.iter().enumerate() {
            let want = std::f64::consts::FRAC_PI_2 + 2.0 * std::f64::consts::PI * k as f64;
            assert!(
                (e.t - want).abs() < 100.0 * tol,
                "tol {tol:e}: {} vs {want}",
                e.t
            );
        }
    }
}
