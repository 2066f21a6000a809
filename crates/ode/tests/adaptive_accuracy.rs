//! Adaptive explicit pairs: tolerance proportionality, dense-output order,
//! FSAL evaluation counts, and one error per bad option.

use ode::adaptive::{AdaptiveStepper, EmbeddedRk, Tolerances};
use ode::fit::loglog_slope as slope;
use ode::problems::{HarmonicOscillator, Kepler, Problem};
use ode::solve::{Ivp, Output, Scheme, SolveOptions, solve_adaptive};
use ode::{Catalog, Counted, OdeError, OdeSystem};

fn max_abs_err(p: &dyn Problem, t: f64, y: &[f64]) -> f64 {
    let mut ex = vec![0.0; p.dim()];
    assert!(p.exact(t, &mut ex));
    y.iter()
        .zip(&ex)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

const TOLS: [f64; 8] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];

/// Global error at t1 over rtol = atol = 1e-3 … 1e-10 on Kepler (e = 0.5,
/// one orbit, exact solution from Kepler's equation).
fn errors(id: &str) -> Vec<f64> {
    let cat = Catalog::standard();
    let p = Kepler::new(0.5);
    let t1 = 2.0 * std::f64::consts::PI;
    TOLS.iter()
        .map(|&tol| {
            let opts = SolveOptions {
                output: Output::Final,
                ..Default::default()
            };
            let s = cat
                .solve(
                    &Ivp::new(&p, (0.0, t1), &p.y0()),
                    id,
                    Scheme::adaptive(tol, tol),
                    &opts,
                )
                .unwrap();
            max_abs_err(&p, t1, &s.y_end)
        })
        .collect()
}

/// Tolerance proportionality. Each pair controls the error of its
/// embedded order-q solution per step, ‖e‖ ∝ Δtᵏ (k = q + 1, DOP853: 8), and
/// advances the order-p solution, so the global error behaves like
/// tol^(p/k) = tol¹ for all three pairs. Claims tested: the fitted slope
/// over the 8 tolerances is 1 ± 0.15, and the error stays within
/// 500 × tol (the local tolerance accumulates over the orbit's steps; the
/// largest ratio measured was ≈ 235 for dopri5) everywhere on 1e-3…1e-10.
#[test]
fn tolerance_proportionality_on_kepler() {
    for id in ["bs3", "dopri5", "dop853"] {
        let e = errors(id);
        let k = slope(&TOLS, &e);
        assert!((k - 1.0).abs() < 0.15, "{id}: slope {k}");
        for (err, tol) in e.iter().zip(&TOLS) {
            assert!(*err < 500.0 * tol, "{id}: error {err:e} at tol {tol:e}");
        }
    }
}

/// Higher order pays at tight tolerances: at rtol 1e-10 dop853 needs fewer
/// RHS evaluations than dopri5, which needs fewer than bs3.
#[test]
fn higher_order_is_cheaper_at_tight_tolerance() {
    let cat = Catalog::standard();
    let p = Kepler::new(0.5);
    let evals = |id| {
        let s = cat
            .solve(
                &Ivp::new(&p, (0.0, std::f64::consts::TAU), &p.y0()),
                id,
                Scheme::adaptive(1e-10, 1e-10),
                &SolveOptions::default(),
            )
            .unwrap();
        s.stats.work.rhs_evals
    };
    let (a, b, c) = (evals("bs3"), evals("dopri5"), evals("dop853"));
    assert!(c < b && b < a, "bs3 {a}, dopri5 {b}, dop853 {c}");
}

/// Dense output order: one step of size h from the exact y(0) of the
/// harmonic oscillator, interpolated at θ = 0.4, has error O(h^(p*+1)) for
/// a continuous extension of order p*. Slope fitted over 5 step sizes.
#[test]
fn dense_output_reaches_its_order() {
    let p = HarmonicOscillator::new(1.0);
    let tol = Tolerances::new(1e-6, 1e-6, 2).unwrap();
    let cases: [(EmbeddedRk, [f64; 5]); 3] = [
        (EmbeddedRk::bs3(2), [0.4, 0.2, 0.1, 0.05, 0.025]),
        (EmbeddedRk::dopri5(2), [0.8, 0.4, 0.2, 0.1, 0.05]),
        (EmbeddedRk::dop853(2), [1.6, 1.2, 0.8, 0.6, 0.4]),
    ];
    for (mut m, hs) in cases {
        let order = AdaptiveStepper::<HarmonicOscillator>::dense_order(&m);
        let mut errs = Vec::new();
        for &h in &hs {
            AdaptiveStepper::<HarmonicOscillator>::reset(&mut m);
            let mut y1 = [0.0; 2];
            m.attempt(&p, 0.0, h, &p.y0(), &mut y1, &tol).unwrap();
            AdaptiveStepper::<HarmonicOscillator>::accept(&mut m);
            m.prepare_dense(&p);
            let mut out = [0.0; 2];
            AdaptiveStepper::<HarmonicOscillator>::dense(&m, 0.4, &mut out);
            errs.push(max_abs_err(&p, 0.4 * h, &out));
        }
        let k = slope(&hs, &errs);
        let want = (order + 1) as f64;
        assert!(
            (k - want).abs() < 0.4,
            "{}: dense slope {k}, want {want}",
            ode::Method::id(&m)
        );
    }
}

/// FSAL, counted by a wrapper around the system: an adaptive solve costs
/// 1 (f(t₀)) + 1 (initial step) + (s − 1) per attempted step, where s − 1 is
/// 3, 6, 12 for bs3, dopri5, dop853: the last stage of an accepted step is
/// the next step's first, and a rejected step keeps its first stage. Without
/// FSAL it would be s per step.
#[test]
fn fsal_saves_one_evaluation_per_step() {
    let p = Kepler::new(0.5);
    for (id, per_step) in [("bs3", 3u64), ("dopri5", 6), ("dop853", 12)] {
        let counted = Counted::new(Kepler::new(0.5));
        let mut m = match id {
            "bs3" => EmbeddedRk::bs3(4),
            "dopri5" => EmbeddedRk::dopri5(4),
            _ => EmbeddedRk::dop853(4),
        };
        let tol = Tolerances::new(1e-7, 1e-7, 4).unwrap();
        let s = solve_adaptive(
            &mut m,
            &Ivp::new(&counted, (0.0, 6.0), &p.y0()),
            &tol,
            &SolveOptions::default(),
        )
        .unwrap();
        let steps = s.stats.accepted + s.stats.rejected;
        assert_eq!(
            counted.rhs_evals(),
            s.stats.work.rhs_evals,
            "{id}: reported = counted"
        );
        assert_eq!(counted.rhs_evals(), 2 + per_step * steps, "{id}");
        assert!(counted.rhs_evals() < 2 + (per_step + 1) * steps);
    }
}

/// y' = y², y(0) = 1 blows up at t = 1: the step size collapses there.
struct Blowup;
impl OdeSystem for Blowup {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[0] * y[0];
    }
}

#[test]
fn each_bad_option_returns_its_error() {
    let cat = Catalog::standard();
    let p = Kepler::new(0.5);
    let y0 = p.y0();
    let run = |scheme: &Scheme, opts: &SolveOptions<'_>| {
        cat.solve(
            &Ivp::new(&p, (0.0, 1.0), &y0),
            "dopri5",
            scheme.clone(),
            opts,
        )
        .map_err(|e| e.error)
    };
    let d = SolveOptions::default();
    let opt_name = |r: Result<_, OdeError>| match r {
        Err(OdeError::InvalidOption { name, .. }) => name,
        other => panic!("expected InvalidOption, got {other:?}"),
    };
    assert_eq!(opt_name(run(&Scheme::adaptive(0.0, 1e-9), &d)), "rtol");
    assert_eq!(opt_name(run(&Scheme::adaptive(-1e-6, 1e-9), &d)), "rtol");
    assert_eq!(opt_name(run(&Scheme::adaptive(f64::NAN, 1e-9), &d)), "rtol");
    assert_eq!(
        opt_name(run(&Scheme::adaptive(f64::INFINITY, 1e-9), &d)),
        "rtol"
    );
    assert_eq!(opt_name(run(&Scheme::adaptive(1e-6, -1e-9), &d)), "atol");
    assert_eq!(
        opt_name(run(&Scheme::adaptive(1e-6, f64::INFINITY), &d)),
        "atol"
    );
    assert_eq!(
        opt_name(run(
            &Scheme::adaptive(1e-6, vec![1e-9, 1e-9, -1.0, 1e-9]),
            &d
        )),
        "atol"
    );
    assert!(matches!(
        run(&Scheme::adaptive(vec![1e-6; 3], 1e-9), &d),
        Err(OdeError::DimensionMismatch { what: "rtol", .. })
    ));
    let ok = Scheme::adaptive(1e-6, 1e-9);
    let with = |f: fn(&mut SolveOptions<'static>)| {
        let mut o = SolveOptions::default();
        f(&mut o);
        o
    };
    assert_eq!(opt_name(run(&ok, &with(|o| o.h0 = Some(0.0)))), "h0");
    assert_eq!(opt_name(run(&ok, &with(|o| o.h0 = Some(f64::NAN)))), "h0");
    assert_eq!(opt_name(run(&ok, &with(|o| o.h_max = Some(-1.0)))), "h_max");
    assert_eq!(opt_name(run(&ok, &with(|o| o.max_steps = 0))), "max_steps");
    assert_eq!(
        opt_name(run(
            &ok,
            &with(|o| o.output = Output::Times(vec![0.5, 0.2]))
        )),
        "output times"
    );
    assert_eq!(
        opt_name(run(&ok, &with(|o| o.output = Output::Times(vec![2.0])))),
        "output times"
    );
    assert_eq!(
        opt_name(run(&ok, &with(|o| o.event_samples = 0))),
        "event_samples"
    );
    assert_eq!(
        opt_name(run(&ok, &with(|o| o.event_tol = 0.0))),
        "event_tol"
    );
    assert_eq!(
        opt_name(run(
            &ok,
            &with(|o| o.controller = Some(ode::adaptive::ControllerConfig {
                safety: 1.5,
                ..Default::default()
            }))
        )),
        "safety"
    );
    assert!(matches!(
        cat.solve(&Ivp::new(&p, (1.0, 0.0), &y0), "dopri5", ok.clone(), &d)
            .map_err(|e| e.error),
        Err(OdeError::InvalidInterval { .. })
    ));
    assert!(matches!(
        cat.solve(
            &Ivp::new(&p, (0.0, 1.0), &y0[..3]),
            "dopri5",
            ok.clone(),
            &d
        )
        .map_err(|e| e.error),
        Err(OdeError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        cat.solve(
            &Ivp::new(&p, (0.0, 1.0), &[f64::NAN, 0.0, 0.0, 1.0]),
            "dopri5",
            ok.clone(),
            &d
        )
        .map_err(|e| e.error),
        Err(OdeError::NonFinite { .. })
    ));
    assert!(matches!(
        cat.solve(&Ivp::new(&p, (0.0, 1.0), &y0), "rk4", ok.clone(), &d)
            .map_err(|e| e.error),
        Err(OdeError::Unsupported { .. })
    ));
    assert!(matches!(
        cat.solve(&Ivp::new(&p, (0.0, 1.0), &y0), "nope", ok.clone(), &d)
            .map_err(|e| e.error),
        Err(OdeError::UnknownMethod { .. })
    ));
    assert!(matches!(
        cat.solve(
            &Ivp::new(&p, (0.0, 1.0), &y0),
            "rk4",
            Scheme::fixed(0.0),
            &d
        )
        .map_err(|e| e.error),
        Err(OdeError::InvalidStep { .. })
    ));
    // The step budget.
    let tight = Scheme::adaptive(1e-10, 1e-10);
    assert!(matches!(
        cat.solve(
            &Ivp::new(&p, (0.0, 1.0), &y0),
            "dopri5",
            tight.clone(),
            &with(|o| o.max_steps = 5)
        )
        .map_err(|e| e.error),
        Err(OdeError::TooManySteps { max_steps: 5, .. })
    ));
    // Step-size collapse at a blow-up, reported with where it happened.
    match cat
        .solve(
            &Ivp::new(&Blowup, (0.0, 2.0), &[1.0]),
            "dopri5",
            ok.clone(),
            &d,
        )
        .map_err(|e| e.error)
    {
        Err(OdeError::StepSizeUnderflow { t, dt }) => {
            assert!((t - 1.0).abs() < 1e-3 && dt < 1e-13, "t = {t}, dt = {dt:e}");
        }
        other => panic!("expected StepSizeUnderflow, got {other:?}"),
    }
}

/// The same ids run fixed-step through the same entry point: the global
/// error at t1 on Kepler (e = 0.1: nonlinear, exact solution, smooth enough
/// that 8th order is asymptotic before round-off) falls like Δtᵖ with p
/// the main weights' order, fitted by least squares over 5 step sizes
/// (claim: within ±0.3 of 3, 5, 8 and 2).
#[test]
fn fixed_step_orders_of_the_adaptive_ids() {
    let cat = Catalog::standard();
    let p = Kepler::new(0.1);
    let t1 = 2.0 * std::f64::consts::PI;
    let cases: [(&str, f64, [f64; 5]); 4] = [
        ("bs3", 3.0, [100.0, 141.0, 200.0, 283.0, 400.0]),
        ("dopri5", 5.0, [100.0, 141.0, 200.0, 283.0, 400.0]),
        ("dop853", 8.0, [24.0, 28.0, 34.0, 40.0, 48.0]),
        ("trbdf2", 2.0, [100.0, 141.0, 200.0, 283.0, 400.0]),
    ];
    for (id, order, ns) in cases {
        let dts: Vec<f64> = ns.iter().map(|n| t1 / n).collect();
        let errs: Vec<f64> = dts
            .iter()
            .map(|&dt| {
                let opts = SolveOptions {
                    output: Output::Final,
                    ..Default::default()
                };
                let s = cat
                    .solve(
                        &Ivp::new(&p, (0.0, t1), &p.y0()),
                        id,
                        Scheme::fixed(dt),
                        &opts,
                    )
                    .unwrap();
                max_abs_err(&p, t1, &s.y_end)
            })
            .collect();
        let k = slope(&dts, &errs);
        assert!(
            (k - order).abs() < 0.3,
            "{id}: fixed-step order {k} (errors {errs:?})"
        );
    }
}

/// Tolerance proportionality of the adaptive stiff method. `trbdf2`
/// controls a local error estimate of order 3 (‖e‖ ∝ Δt³) and advances a
/// second-order solution, so with plain error-per-step control Δt ∝
/// tol^(1/3) and the global error ∝ Δt² ∝ tol^(2/3). Below
/// `TRBDF2_PROPORTIONAL_BELOW` (10⁻⁷) it tightens its local test by
/// (10⁻⁷/tol)^(1/2), which makes Δt ∝ tol^(1/2) and the global error ∝ tol.
/// Claims tested on the harmonic oscillator x'' = −x over [0, 10] (exact
/// solution), rtol = atol = 1e-3 … 1e-10: the fitted slope is 2/3 ± 0.1 over
/// 1e-3 … 1e-7 and 1 ± 0.1 over 1e-7 … 1e-10, and the error stays below
/// 20·tol^(2/3) above 1e-7 and below the proportional continuation of that
/// bound, 20·(1e-7)^(2/3)·tol/1e-7, under it (a stated bound; the constant
/// measured was ≈ 1).
#[test]
fn trbdf2_error_follows_tolerance_to_the_two_thirds_then_proportionally() {
    let r = ode::adaptive::TRBDF2_PROPORTIONAL_BELOW;
    let cat = Catalog::standard();
    let p = HarmonicOscillator::new(1.0);
    let t1 = 10.0;
    let e: Vec<f64> = TOLS
        .iter()
        .map(|&tol| {
            let opts = SolveOptions {
                output: Output::Final,
                ..Default::default()
            };
            let s = cat
                .solve(
                    &Ivp::new(&p, (0.0, t1), &p.y0()),
                    "trbdf2",
                    Scheme::adaptive(tol, tol),
                    &opts,
                )
                .unwrap();
            max_abs_err(&p, t1, &s.y_end)
        })
        .collect();
    let split = TOLS.iter().position(|&t| t == r).expect("1e-7 in TOLS");
    let plain = slope(&TOLS[..=split], &e[..=split]);
    assert!(
        (plain - 2.0 / 3.0).abs() < 0.1,
        "trbdf2: slope {plain} above 1e-7 ({e:?})"
    );
    let proportional = slope(&TOLS[split..], &e[split..]);
    assert!(
        (proportional - 1.0).abs() < 0.1,
        "trbdf2: slope {proportional} below 1e-7 ({e:?})"
    );
    for (err, tol) in e.iter().zip(&TOLS) {
        let bound = if *tol >= r {
            20.0 * tol.powf(2.0 / 3.0)
        } else {
            20.0 * r.powf(2.0 / 3.0) * tol / r
        };
        assert!(*err < bound, "trbdf2: error {err:e} at tol {tol:e}");
    }
}

/// Dense output of `trbdf2`: the cubic Hermite interpolant through
/// (y₀, f₀) and (y₁, f₁) is exact to O(h⁴) and y₁ carries the O(h³) local
/// error, so between steps the error is O(h^(p*+1)) with p* = 2, the
/// stated dense order. One step from the exact y(0), read at θ = 0.4,
/// slope over 5 step sizes.
#[test]
fn trbdf2_dense_output_reaches_its_order() {
    use ode::adaptive::TrBdf2;
    let p = HarmonicOscillator::new(1.0);
    let tol = Tolerances::new(1e-6, 1e-6, 2).unwrap();
    let hs = [0.4, 0.2, 0.1, 0.05, 0.025];
    let mut m = TrBdf2::new(2);
    let order = AdaptiveStepper::<HarmonicOscillator>::dense_order(&m);
    let mut errs = Vec::new();
    for &h in &hs {
        AdaptiveStepper::<HarmonicOscillator>::reset(&mut m);
        let mut y1 = [0.0; 2];
        m.attempt(&p, 0.0, h, &p.y0(), &mut y1, &tol).unwrap();
        AdaptiveStepper::<HarmonicOscillator>::accept(&mut m);
        let mut out = [0.0; 2];
        AdaptiveStepper::<HarmonicOscillator>::dense(&m, 0.4, &mut out);
        errs.push(max_abs_err(&p, 0.4 * h, &out));
    }
    let k = slope(&hs, &errs);
    let want = (order + 1) as f64;
    assert!(
        (k - want).abs() < 0.2,
        "trbdf2 dense slope {k}, want {want}"
    );
}
