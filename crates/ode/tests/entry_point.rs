//! The documented entry point `ode::solve`: problems from closures that
//! borrow local data, the solution queried through the method's dense
//! output after the solve, failed solves that keep what they computed,
//! events at t₀ and NaN event functions, and every catalog entry's
//! metadata against the method it builds.

use std::cell::Cell;

use ode::problems::{Kepler, Problem};
use ode::{Catalog, Direction, Event, Ivp, OdeError, Output, Scheme, SolveOptions, Status};

fn kepler_exact(p: &Kepler, t: f64) -> Vec<f64> {
    let mut y = vec![0.0; 4];
    assert!(p.exact(t, &mut y));
    y
}

/// `sol.at(t)` is the method's own continuous extension: it equals the
/// values the same solve reports at output times (which the driver
/// interpolates during the solve), for every adaptive method and for the
/// fixed-step Hermite extension; at the step ends it is the step's state
/// bit for bit; and it is as accurate as the solution (Kepler, exact).
#[test]
fn dense_output_after_the_solve_is_the_methods_extension() {
    let p = Kepler::new(0.5);
    let y0 = p.y0();
    let times: Vec<f64> = (0..=97).map(|k| 6.0 * k as f64 / 97.0).collect();
    let cat = Catalog::standard();
    let cases = [
        ("bs3", Scheme::adaptive(1e-8, 1e-10)),
        ("dopri5", Scheme::adaptive(1e-9, 1e-11)),
        ("dop853", Scheme::adaptive(1e-10, 1e-12)),
        ("trbdf2", Scheme::adaptive(1e-7, 1e-9)),
        ("esdirk", Scheme::adaptive(1e-8, 1e-10)),
        ("rk4", Scheme::fixed(0.01)),
    ];
    for (id, scheme) in cases {
        let problem = Ivp::new(&p, (0.0, 6.0), &y0);
        let kept = SolveOptions {
            dense: true,
            ..Default::default()
        };
        let sol = cat.solve(&problem, id, scheme.clone(), &kept).unwrap();
        let at_times = SolveOptions {
            output: Output::Times(times.clone()),
            ..Default::default()
        };
        let reference = cat.solve(&problem, id, scheme, &at_times).unwrap();
        assert_eq!(sol.stats.accepted, reference.stats.accepted, "{id}");
        let mut worst = 0.0f64;
        for (i, &t) in times.iter().enumerate() {
            let y = sol.at(t).unwrap();
            for (a, b) in y.iter().zip(reference.state(i)) {
                worst = worst.max((a - b).abs());
            }
            let e = kepler_exact(&p, t);
            let err = y
                .iter()
                .zip(&e)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-3, "{id}: error {err:e} at t = {t}");
        }
        assert!(
            worst < 1e-13,
            "{id}: at() differs from the output times by {worst:e}"
        );
        for (i, &t) in sol.t.iter().enumerate() {
            assert_eq!(sol.at(t).unwrap(), sol.state(i), "{id}: step end {t}");
        }
        assert!(matches!(sol.at(6.5), Err(OdeError::TimeOutOfRange { .. })));
        assert!(matches!(reference.at(1.0), Err(OdeError::NoDenseOutput)));
        assert_eq!(sol.component(2).len(), sol.len());
        assert_eq!(sol.component(2)[0], y0[2]);
    }
}

/// A system from closures borrowing a local mesh and parameters (no
/// `'static` needed), with an analytic Jacobian the implicit method uses.
#[test]
fn closure_systems_borrow_local_data_and_their_jacobian_is_used() {
    // u' = −k u on a "mesh" of 3 nodes with per-node rates.
    let rates: Vec<f64> = vec![1.0, 10.0, 100.0];
    let jac_calls = Cell::new(0u32);
    let sys = ode::from_fn(3, |_t, u: &[f64], d: &mut [f64]| {
        for ((di, ui), k) in d.iter_mut().zip(u).zip(&rates) {
            *di = -k * ui;
        }
    })
    .with_jacobian(|_t, _u: &[f64], j: &mut [f64]| {
        jac_calls.set(jac_calls.get() + 1);
        for (i, k) in rates.iter().enumerate() {
            j[i + 3 * i] = -k;
        }
    });
    let y0 = [1.0, 1.0, 1.0];
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    for id in ["esdirk", "trbdf2", "dopri5"] {
        jac_calls.set(0);
        let sol = ode::solve(
            &Ivp::new(&sys, (0.0, 1.0), &y0),
            id,
            Scheme::adaptive(1e-8, 1e-10),
            &opts,
        )
        .unwrap();
        for (y, k) in sol.y_end.iter().zip(&rates) {
            assert!((y - (-k).exp()).abs() < 1e-6, "{id}: {y}");
        }
        let implicit = Catalog::global().info(id).unwrap().implicit;
        assert_eq!(
            jac_calls.get() > 0,
            implicit,
            "{id}: {} Jacobians",
            jac_calls.get()
        );
        assert_eq!(sol.stats.work.jac_evals > 0, implicit, "{id}");
    }
}

/// A failed solve keeps every step it took: with a budget of 10 steps the
/// partial solution is bit for bit the first 10 steps of the full solve.
#[test]
fn a_failed_solve_returns_the_solution_so_far() {
    let p = Kepler::new(0.6);
    let y0 = p.y0();
    let problem = Ivp::new(&p, (0.0, 6.0), &y0);
    let scheme = Scheme::adaptive(1e-9, 1e-9);
    let full = ode::solve(&problem, "dopri5", scheme.clone(), &SolveOptions::default()).unwrap();
    let budget = SolveOptions {
        max_steps: 10,
        ..Default::default()
    };
    let err = ode::solve(&problem, "dopri5", scheme, &budget).unwrap_err();
    assert!(matches!(
        err.error,
        OdeError::TooManySteps { max_steps: 10, .. }
    ));
    let part = &err.solution;
    assert_eq!(part.status, Status::Failed);
    let k = part.len();
    assert_eq!(part.stats.accepted + part.stats.rejected, 10);
    assert_eq!(k as u64, part.stats.accepted + 1);
    assert_eq!(part.t[..], full.t[..k]);
    assert_eq!(part.y[..], full.y[..4 * k]);
    assert_eq!(
        (part.t_end, &part.y_end[..]),
        (full.t[k - 1], full.state(k - 1))
    );
    // The error converts for `?` in code that returns OdeError.
    let e: OdeError = err.clone().into();
    assert_eq!(e, err.error);
    assert_eq!(err.to_string(), e.to_string());
}

/// An event whose g is zero at t₀ is not an event there: a ball thrown up
/// from the floor bounces first at 2v/g, not at 0 (for adaptive and fixed
/// steps, with a Falling and with a Both event).
#[test]
fn a_zero_of_g_at_t0_is_not_an_event() {
    let g = 9.81;
    let v = 3.0;
    let ball = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = y[1];
        d[1] = -g;
    });
    for (id, scheme) in [
        ("dopri5", Scheme::adaptive(1e-9, 1e-12)),
        ("rk4", Scheme::fixed(0.01)),
    ] {
        for dir in [Direction::Falling, Direction::Both] {
            let opts = SolveOptions {
                output: Output::Final,
                events: vec![Event::new(|_t, y: &[f64]| y[0]).direction(dir).terminal()],
                ..Default::default()
            };
            let sol = ode::solve(
                &Ivp::new(&ball, (0.0, 2.0), &[0.0, v]),
                id,
                scheme.clone(),
                &opts,
            )
            .unwrap();
            assert_eq!(sol.status, Status::Terminated { event: 0 }, "{id} {dir:?}");
            assert_eq!(sol.events.len(), 1);
            assert!(
                (sol.t_end - 2.0 * v / g).abs() < 1e-9,
                "{id} {dir:?}: {}",
                sol.t_end
            );
        }
    }
}

/// An event function returning NaN ends the solve with EventNotFinite,
/// naming the event and the time, and keeps the solution up to the step.
#[test]
fn a_nan_event_function_is_an_error() {
    let decay = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
    for (id, scheme) in [
        ("dopri5", Scheme::adaptive(1e-8, 1e-10)),
        ("rk4", Scheme::fixed(0.05)),
    ] {
        let opts = SolveOptions {
            events: vec![
                Event::new(|_t, y: &[f64]| y[0] + 1.0),
                // sqrt of a negative number once y < 0.5.
                Event::new(|_t, y: &[f64]| (y[0] - 0.5).sqrt()),
            ],
            ..Default::default()
        };
        let err = ode::solve(&Ivp::new(&decay, (0.0, 2.0), &[1.0]), id, scheme, &opts).unwrap_err();
        match err.error {
            OdeError::EventNotFinite { index, t, value } => {
                assert_eq!(index, 1);
                assert!(value.is_nan());
                // y = e^{−t} < 0.5 after ln 2.
                assert!(t > 2f64.ln(), "{id}: {t}");
                assert!(err.solution.t_end <= t, "{id}");
            }
            other => panic!("{id}: {other}"),
        }
    }
}

/// Every catalog entry's metadata is what the method it builds says about
/// itself, adaptive entries build adaptively with the stated orders, and
/// ids are unique.
#[test]
fn catalog_metadata_matches_the_methods() {
    let cat = Catalog::standard();
    let ids: Vec<&str> = cat.ids().collect();
    for (i, id) in ids.iter().enumerate() {
        assert!(!ids[..i].contains(id), "duplicate id {id}");
    }
    for e in cat.entries() {
        let m = cat.build(&e.id, 2).unwrap();
        let info = e.info;
        assert_eq!(info.family, e.family, "{}", e.id);
        assert_eq!(
            (info.order, info.implicit),
            (m.order(), m.is_implicit()),
            "{}",
            e.id
        );
        let props = m.stability_properties().unwrap();
        assert_eq!(
            (info.a_stable, info.l_stable),
            (props.a_stable, props.l_stable),
            "{}",
            e.id
        );
        assert!(info.fixed_step, "{}", e.id);
        // Multistep exactly when the method has a linear multistep formula
        // (and so no single R(z)).
        assert_eq!(info.multistep, m.linear_multistep().is_some(), "{}", e.id);
        assert_eq!(info.adaptive, e.is_adaptive());
        if info.adaptive {
            let a = cat.build_adaptive(&e.id, 2).unwrap();
            assert_eq!(info.dense_order, Some(a.dense_order()), "{}", e.id);
            let k = info.embedded_order.unwrap();
            assert!(k < info.order || e.id == "trbdf2", "{}: embedded {k}", e.id);
        } else {
            assert!(info.embedded_order.is_none() && info.dense_order.is_none());
            assert!(matches!(
                cat.build_adaptive(&e.id, 2),
                Err(OdeError::Unsupported { .. })
            ));
        }
    }
    let dop853 = cat.info("dop853").unwrap();
    assert_eq!(
        (dop853.order, dop853.embedded_order, dop853.dense_order),
        (8, Some(5), Some(7))
    );
}
