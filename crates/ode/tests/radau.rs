//! `radau5`, Radau IIA with Hairer's RADAU5 design: the fitted order, R(z)
//! against the Padé closed form and against stepping, the A/L flags, the
//! stiff test set at rtol 10⁻¹⁰ against the references of `stiff_refs`
//! (SciPy's Radau at rtol 10⁻¹³, cross-checked with LSODA), the error
//! estimate's and dense output's orders, Jacobian and factorization reuse,
//! sparse LU against dense, events, and the errors it reports.

mod stiff_refs;

use ode::adaptive::{AdaptiveStepper, Direction, Event, Tolerances};
use ode::fit::loglog_slope;
use ode::linear::CgParams;
use ode::nonlinear::LinearChoice;
use ode::problems::{
    Brusselator1d, Hires, Kepler, Oregonator, Problem, RiccatiManufactured, Robertson, VanDerPol,
    WithoutJacobian,
};
use ode::radau::Radau5;
use ode::{Catalog, Complex64, Method, OdeError, OdeSystem, Stepper};
use ode::{Ivp, Output, Scheme, SolveOptions, solve_adaptive};
use stiff_refs::tol_error;

fn final_opts() -> SolveOptions<'static> {
    SolveOptions {
        output: Output::Final,
        max_steps: 1_000_000,
        ..Default::default()
    }
}

/// Max-norm error at t₁ of `steps` fixed steps, relative to max(1, ‖y‖).
fn fixed_error(p: &dyn Problem, steps: usize) -> f64 {
    let mut m = Radau5::new(p.dim());
    let (t0, t1) = (p.t0(), p.t1());
    let dt = (t1 - t0) / steps as f64;
    let mut y = p.y0();
    for k in 0..steps {
        Stepper::<dyn OdeSystem>::step(&mut m, p, t0 + k as f64 * dt, dt, &mut y).unwrap();
    }
    let mut exact = vec![0.0; p.dim()];
    assert!(p.exact(t1, &mut exact));
    let scale = exact.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    y.iter()
        .zip(&exact)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

/// Order 5 ± 0.1 by least squares over six step sizes N = n0·√2^k (errors
/// asserted inside [10⁻¹³, 10⁻⁴]) on the non-autonomous Riccati problem
/// and Kepler's orbit, with the analytic Jacobian and by differences (the
/// Jacobian only steers the simplified Newton: the order is the
/// collocation method's).
#[test]
fn fitted_order_is_five() {
    let ric = RiccatiManufactured;
    let ric_fd = WithoutJacobian(RiccatiManufactured);
    let kep = Kepler::new(0.5);
    let cases: [(&dyn Problem, usize); 3] = [(&ric, 24), (&ric_fd, 24), (&kep, 800)];
    for (p, n0) in cases {
        let ns: Vec<usize> = (0..6)
            .map(|k| (n0 as f64 * 2f64.sqrt().powi(k)).round() as usize)
            .collect();
        let dts: Vec<f64> = ns.iter().map(|&n| (p.t1() - p.t0()) / n as f64).collect();
        let errs: Vec<f64> = ns.iter().map(|&n| fixed_error(p, n)).collect();
        for e in &errs {
            assert!(*e < 1e-4 && *e > 1e-13, "{}: {errs:?}", p.name());
        }
        let slope = loglog_slope(&dts, &errs);
        assert!((slope - 5.0).abs() <= 0.1, "{}: {slope} {errs:?}", p.name());
    }
}

/// R(z) is the (2, 3) Padé approximant (1 + 2z/5 + z²/20)/(1 − 3z/5 +
/// 3z²/20 − z³/60); one fixed step of y' = λy reproduces it; |R| ≤ 1 on
/// the imaginary axis and in the left half-plane (A-stable), and
/// R(z) ≈ −3/z → 0 at infinity (L-stable).
#[test]
fn stability_function_is_the_pade_approximant() {
    struct Lambda(f64);
    impl OdeSystem for Lambda {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = self.0 * y[0];
        }
        fn is_linear(&self) -> bool {
            true
        }
    }
    let mut m = Radau5::new(1);
    let pade = |z: Complex64| {
        (1.0 + 0.4 * z + z * z / 20.0) / (1.0 - 0.6 * z + 0.15 * z * z - z * z * z / 60.0)
    };
    for &(re, im) in &[
        (-0.5, 0.0),
        (-3.0, 2.0),
        (-50.0, -7.0),
        (1.0, 1.0),
        (0.0, 30.0),
    ] {
        let z = Complex64::new(re, im);
        let r = m.stability(z).unwrap();
        assert!((r - pade(z)).norm() < 1e-13 * (1.0 + r.norm()), "z {z}");
    }
    for re in [-0.5, -4.0, -300.0, -1e6] {
        // A new system: the driver's reset (a kept constant J is per solve).
        Stepper::<dyn OdeSystem>::reset(&mut m);
        let mut y = [1.0];
        Stepper::<dyn OdeSystem>::step(&mut m, &Lambda(re), 0.0, 1.0, &mut y).unwrap();
        let want = pade(Complex64::new(re, 0.0)).re;
        assert!(
            (y[0] - want).abs() < 1e-11 * (1.0 + want.abs()),
            "z {re}: {} vs {want}",
            y[0]
        );
    }
    let mut sup: f64 = 0.0;
    for k in 0..400 {
        let y = 10f64.powf(-3.0 + 9.0 * k as f64 / 400.0);
        for x in [0.0, -1e-3 * y, -0.1 * y, -y, -10.0 * y] {
            sup = sup.max(m.stability(Complex64::new(x, y)).unwrap().norm());
        }
    }
    assert!(sup <= 1.0 + 1e-12, "sup |R| = {sup}");
    let inf = m.stability(Complex64::new(-1e8, 0.0)).unwrap().norm();
    assert!(inf < 1e-7, "{inf}");
    let props = m.stability_properties().unwrap();
    assert!(props.a_stable && props.l_stable);
    assert_eq!((m.id(), m.order()), ("radau5", 5));
    assert_eq!(m.tableau().order(), 5);
}

struct Case {
    name: &'static str,
    sys: Box<dyn OdeSystem>,
    y0: Vec<f64>,
    t1: f64,
    reference: &'static [f64],
    atol_factor: f64,
}

fn stiff_set(fd: bool) -> Vec<Case> {
    fn sys<P: OdeSystem + 'static>(p: P, fd: bool) -> Box<dyn OdeSystem> {
        if fd {
            Box::new(WithoutJacobian(p))
        } else {
            Box::new(p)
        }
    }
    vec![
        Case {
            name: "hires",
            sys: sys(Hires, fd),
            y0: Hires.y0(),
            t1: 321.8122,
            reference: &stiff_refs::HIRES,
            atol_factor: 1e-4,
        },
        Case {
            name: "robertson_1e11",
            sys: sys(Robertson, fd),
            y0: Robertson.y0(),
            t1: 1e11,
            reference: &stiff_refs::ROBERTSON_1E11,
            atol_factor: 1e-4,
        },
        Case {
            name: "van_der_pol_1000",
            sys: sys(VanDerPol::new(1000.0), fd),
            y0: vec![2.0, 0.0],
            t1: 2000.0,
            reference: &stiff_refs::VDP_1000_T2000,
            atol_factor: 1.0,
        },
        Case {
            name: "oregonator",
            sys: sys(Oregonator, fd),
            y0: Oregonator.y0(),
            t1: 360.0,
            reference: &stiff_refs::OREGONATOR,
            atol_factor: 1.0,
        },
    ]
}

/// The criterion: at rtol 10⁻¹⁰ (and 10⁻⁶, 10⁻⁸) every run of the
/// stiff set is `Ok` and within 10·tol of the independent reference, with
/// the analytic Jacobian and by differences, with `ode::solve`'s default
/// controller and with RADAU5's predictive one.
#[test]
fn stiff_set_within_ten_tol() {
    let cat = Catalog::standard();
    for fd in [false, true] {
        for c in stiff_set(fd) {
            for rtol in [1e-6, 1e-8, 1e-10] {
                let atol = c.atol_factor * rtol;
                for controller in [None, Some(Radau5::controller())] {
                    let opts = SolveOptions {
                        controller,
                        ..final_opts()
                    };
                    let s = cat
                        .solve(
                            &Ivp::new(c.sys.as_ref(), (0.0, c.t1), &c.y0),
                            "radau5",
                            Scheme::adaptive(rtol, atol),
                            &opts,
                        )
                        .unwrap_or_else(|e| panic!("{} at {rtol:e}: {e}", c.name));
                    let e = tol_error(&s.y_end, c.reference, rtol, atol);
                    assert!(
                        e <= 10.0,
                        "{} at {rtol:e} (fd {fd}, predictive {}): {e} tol",
                        c.name,
                        controller.is_some()
                    );
                }
            }
        }
    }
}

/// The error estimate is O(h⁴) and the collocation polynomial is an
/// order-3 dense output (local error O(h⁴) at θ = ½), measured from exact
/// data on the Riccati problem over six step sizes.
#[test]
fn estimate_and_dense_output_orders() {
    let p = RiccatiManufactured;
    let mut m = Radau5::new(1);
    let tol = Tolerances::new(1e-6, 1e-6, 1).unwrap();
    let (mut hs, mut ests, mut mids) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..6 {
        let h = 0.2 / 2f64.powi(k);
        let (t0, mut y0) = (0.4, [0.0]);
        assert!(p.exact(t0, &mut y0));
        AdaptiveStepper::<dyn OdeSystem>::reset(&mut m);
        let mut y1 = [0.0];
        let a = AdaptiveStepper::<dyn OdeSystem>::attempt(&mut m, &p, t0, h, &y0, &mut y1, &tol)
            .unwrap();
        AdaptiveStepper::<dyn OdeSystem>::accept(&mut m);
        let mut mid = [0.0];
        AdaptiveStepper::<dyn OdeSystem>::dense(&m, 0.5, &mut mid);
        let mut exact = [0.0];
        assert!(p.exact(t0 + 0.5 * h, &mut exact));
        let mut end = [0.0];
        AdaptiveStepper::<dyn OdeSystem>::dense(&m, 1.0, &mut end);
        assert!((end[0] - y1[0]).abs() < 1e-15, "u(1) = y₁");
        hs.push(h);
        ests.push(a.err);
        mids.push((mid[0] - exact[0]).abs());
    }
    let s_est = loglog_slope(&hs, &ests);
    let s_mid = loglog_slope(&hs, &mids);
    assert!(
        (s_est - 4.0).abs() < 0.2,
        "estimate slope {s_est}: {ests:?}"
    );
    assert!((s_mid - 4.0).abs() < 0.3, "dense slope {s_mid}: {mids:?}");
}

/// Jacobian and factorization reuse: on Robertson over [0, 10⁵] at rtol
/// 10⁻⁶ some steps keep J (RADAU5's rule keeps it only after a nearly
/// exact iteration, rate ≤ 10⁻³: measured 179 evaluations in 216 steps)
/// and some attempts keep both factorizations (held steps: 410
/// factorizations for 218 attempts, two per new matrix pair); the
/// analytic and difference Jacobians give the same steps within 10 %.
#[test]
fn jacobian_and_factorizations_are_reused() {
    let tol = Tolerances::new(1e-6, 1e-10, 3).unwrap();
    let run = |sys: &dyn OdeSystem| {
        let mut m = Radau5::new(3);
        solve_adaptive(
            &mut m,
            &Ivp::new(sys, (0.0, 1e5), &[1.0, 0.0, 0.0]),
            &tol,
            &final_opts(),
        )
        .unwrap()
    };
    let a = run(&Robertson);
    let f = run(&WithoutJacobian(Robertson));
    let attempts = a.stats.accepted + a.stats.rejected;
    assert!(
        10 * a.stats.work.jac_evals < 9 * a.stats.accepted,
        "{:?}",
        a.stats
    );
    // Two factorizations (real and complex) per new h or J.
    assert!(a.stats.work.factorizations < 2 * attempts, "{:?}", a.stats);
    let (na, nf) = (a.stats.accepted as f64, f.stats.accepted as f64);
    assert!((na - nf).abs() <= 0.1 * na, "{na} vs {nf} steps");
    assert!(tol_error(&a.y_end, &stiff_refs::ROBERTSON_1E5, 1e-6, 1e-10) < 10.0);
}

/// Sparse LU (the complex system as its real 2n×2n form) gives the dense
/// (complex LU) answer on the Brusselator; CG is refused with a reason.
#[test]
fn sparse_lu_matches_dense_and_cg_is_refused() {
    let p = Brusselator1d::new(20);
    let tol = Tolerances::new(1e-7, 1e-9, p.dim()).unwrap();
    let mut dense = Radau5::new(p.dim());
    let mut sparse = Radau5::with_linear(p.dim(), LinearChoice::SparseLu).unwrap();
    let a = solve_adaptive(
        &mut dense,
        &Ivp::new(&p, (0.0, 2.0), &p.y0()),
        &tol,
        &final_opts(),
    )
    .unwrap();
    let b = solve_adaptive(
        &mut sparse,
        &Ivp::new(&p, (0.0, 2.0), &p.y0()),
        &tol,
        &final_opts(),
    )
    .unwrap();
    assert_eq!(sparse.linear_solver_name(), "sparse_lu");
    let d = a
        .y_end
        .iter()
        .zip(&b.y_end)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(d < 1e-10, "{d}");
    assert_eq!(a.stats.accepted, b.stats.accepted);
    let e = Radau5::with_linear(3, LinearChoice::Cg(CgParams::default())).unwrap_err();
    assert!(matches!(e, OdeError::Unsupported { .. }), "{e}");
}

/// Events on the collocation polynomial (adaptive) and on the fixed-step
/// driver's Hermite interpolant: y' = −y crosses ½ at ln 2. On a stiff
/// solution, Van der Pol μ = 1000's first zero of y₁ (its first
/// relaxation jump, near t ≈ 807) found at rtol 10⁻⁶ agrees with the one
/// at 10⁻¹¹ to 10⁻³ relative.
#[test]
fn events_on_the_collocation_polynomial() {
    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -y[0];
        }
    }
    let cat = Catalog::standard();
    for scheme in [Scheme::adaptive(1e-8, 1e-10), Scheme::fixed(0.01)] {
        let opts = SolveOptions {
            events: vec![Event::new(|_t, y: &[f64]| y[0] - 0.5).direction(Direction::Falling)],
            ..Default::default()
        };
        let s = cat
            .solve(
                &Ivp::new(&Decay, (0.0, 3.0), &[1.0]),
                "radau5",
                scheme,
                &opts,
            )
            .unwrap();
        assert_eq!(s.events.len(), 1);
        assert!(
            (s.events[0].t - 2f64.ln()).abs() < 1e-7,
            "{}",
            s.events[0].t
        );
        assert!((s.y_end[0] - (-3f64).exp()).abs() < 1e-8);
    }
    let vdp = VanDerPol::new(1000.0);
    let first_zero = |rtol: f64| {
        let opts = SolveOptions {
            events: vec![Event::new(|_t, y: &[f64]| y[0]).terminal()],
            output: Output::Final,
            ..Default::default()
        };
        let s = cat
            .solve(
                &Ivp::new(&vdp, (0.0, 2000.0), &vdp.y0()),
                "radau5",
                Scheme::adaptive(rtol, rtol),
                &opts,
            )
            .unwrap();
        s.events[0].t
    };
    let (loose, tight) = (first_zero(1e-6), first_zero(1e-11));
    assert!(tight > 800.0 && tight < 815.0, "{tight}");
    assert!((loose - tight).abs() < 1e-3 * tight, "{loose} vs {tight}");
}

/// A non-finite f at the start is `NonFinite` naming the component; a
/// failed fixed step leaves the state as it was.
#[test]
fn errors_name_their_cause() {
    struct Bad;
    impl OdeSystem for Bad {
        fn dim(&self) -> usize {
            3
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d.copy_from_slice(y);
            d[2] = f64::INFINITY;
        }
    }
    let cat = Catalog::standard();
    // h0 given: the automatic initial step would meet the ∞ first.
    let opts = SolveOptions {
        h0: Some(1e-3),
        ..final_opts()
    };
    let e = cat
        .solve(
            &Ivp::new(&Bad, (0.0, 1.0), &[1.0, 1.0, 1.0]),
            "radau5",
            Scheme::adaptive(1e-6, 1e-6),
            &opts,
        )
        .unwrap_err();
    assert!(
        matches!(e.error, OdeError::NonFinite { index: 2, .. }),
        "{e}"
    );
    let mut m = Radau5::new(3);
    let mut y = [1.0, 1.0, 1.0];
    assert!(Stepper::<dyn OdeSystem>::step(&mut m, &Bad, 0.0, 0.1, &mut y).is_err());
    assert_eq!(y, [1.0, 1.0, 1.0]);
}
