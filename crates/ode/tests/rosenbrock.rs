//! The Rosenbrock family (`rodas5p`, `rodas4`; ROS3P as a validated but
//! unregistered tableau): fitted orders, R(z) against an independent
//! evaluation and against stepping, A/L flags, the stiff test set against
//! the references of `stiff_refs` (SciPy's Radau at rtol 10⁻¹³,
//! cross-checked with LSODA), the finite-difference Jacobian against the
//! analytic one, dense output, events, sparse and CG linear algebra, and
//! the measurements behind choosing `rodas4` over `ros3p`.

mod stiff_refs;

use ode::adaptive::{AdaptiveStepper, Direction, Event, Tolerances};
use ode::fit::loglog_slope;
use ode::linear::CgParams;
use ode::nonlinear::LinearChoice;
use ode::problems::{
    Brusselator1d, Heat1d, Hires, Kepler, Oregonator, Problem, RiccatiManufactured, Robertson,
    VanDerPol, WithoutJacobian,
};
use ode::rosenbrock::{Rosenbrock, RosenbrockTableau, rodas4, rodas5p, ros3p};
use ode::{Catalog, Complex64, Method, OdeError, OdeSystem, Stepper, Tableau};
use ode::{Ivp, Output, Scheme, SolveOptions, solve_adaptive};
use stiff_refs::tol_error;

fn final_opts() -> SolveOptions<'static> {
    SolveOptions {
        output: Output::Final,
        max_steps: 1_000_000,
        ..Default::default()
    }
}

/// Max-norm error at t₁ of `steps` fixed steps of `m` on `p` (exact
/// solution known), relative to max(1, ‖y(t₁)‖).
fn fixed_error(m: &mut Rosenbrock, p: &dyn Problem, steps: usize) -> f64 {
    let (t0, t1) = (p.t0(), p.t1());
    let dt = (t1 - t0) / steps as f64;
    let mut y = p.y0();
    Stepper::<dyn OdeSystem>::reset(m);
    for k in 0..steps {
        let t = t0 + k as f64 * dt;
        Stepper::<dyn OdeSystem>::step(m, p, t, dt, &mut y).unwrap();
    }
    let mut exact = vec![0.0; p.dim()];
    assert!(p.exact(t1, &mut exact));
    let scale = exact.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    y.iter()
        .zip(&exact)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

/// Least-squares order over six step sizes N = n0·√2^k, all errors inside
/// [1e-13, 1e-4] (asserted, so the fit is in the asymptotic range).
fn fitted_order(m: &mut Rosenbrock, p: &dyn Problem, n0: usize) -> f64 {
    let ns: Vec<usize> = (0..6)
        .map(|k| (n0 as f64 * 2f64.sqrt().powi(k)).round() as usize)
        .collect();
    let dts: Vec<f64> = ns.iter().map(|&n| (p.t1() - p.t0()) / n as f64).collect();
    let errs: Vec<f64> = ns.iter().map(|&n| fixed_error(m, p, n)).collect();
    for e in &errs {
        assert!(
            *e < 1e-4 && *e > 1e-13,
            "{} on {}: {errs:?}",
            m.id(),
            p.name()
        );
    }
    loglog_slope(&dts, &errs)
}

/// Orders 5 and 4 ± 0.1 by least squares over six step sizes, on a
/// non-autonomous problem (the f_t term matters: without it the order
/// would be 1; with a forward-difference f_t Rodas4 read 3.7) and, for
/// Rodas5P, on Kepler's orbit, with the analytic Jacobian and with the
/// central-difference one. (Rodas4 on Kepler shows 5.1 over these step
/// sizes: seven of its nine order-5 residuals are only ≈ 10⁻³, and Kepler
/// barely excites them. On linear problems the errors fall faster than
/// the order too; R(z) is tested there instead.)
#[test]
fn fitted_orders_are_five_and_four() {
    let ric = RiccatiManufactured;
    let kep = Kepler::new(0.5);
    #[allow(clippy::type_complexity)]
    let cases: [(fn(usize) -> Rosenbrock, f64, &dyn Problem, usize); 3] = [
        (Rosenbrock::rodas5p, 5.0, &ric, 64),
        (Rosenbrock::rodas5p, 5.0, &kep, 1600),
        (Rosenbrock::rodas4, 4.0, &ric, 128),
    ];
    for (build, want, p, n0) in cases {
        let mut m = build(p.dim());
        let order = fitted_order(&mut m, p, n0);
        assert!(
            (order - want).abs() <= 0.1,
            "{} on {}: {order}",
            m.id(),
            p.name()
        );
        let fd = WithoutJacobian(RiccatiManufactured);
        if p.name() == "riccati_manufactured" {
            let order = fitted_order(&mut m, &fd, n0);
            assert!(
                (order - want).abs() <= 0.1,
                "{} by differences: {order}",
                m.id()
            );
        }
    }
}

/// R(z) of a tableau three ways: the implementation form (what a step
/// computes), the Runge–Kutta R(z) = 1 + z bᵀ(I − zB)⁻¹𝟙 of B = α + Γ and
/// b through [`Tableau`], and one actual step of y' = λy.
#[test]
fn stability_function_three_ways_and_the_flags() {
    struct Lambda(f64);
    impl OdeSystem for Lambda {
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
    for tab in [rodas5p(), rodas4(), ros3p()] {
        let s = tab.stages();
        let b: Vec<Vec<f64>> = (0..s)
            .map(|i| {
                (0..s)
                    .map(|j| tab.alpha()[i * s + j] + tab.gamma_matrix()[i * s + j])
                    .collect()
            })
            .collect();
        let c: Vec<f64> = b.iter().map(|r| r.iter().sum()).collect();
        let rk = Tableau::new("b", 1, b, tab.b().to_vec(), c).unwrap();
        let mut m = Rosenbrock::new(tab.clone(), 1);
        for &(re, im) in &[(-1.0, 0.0), (-0.3, 2.0), (-20.0, 5.0), (0.4, -1.0)] {
            let z = Complex64::new(re, im);
            let r = m.stability(z).unwrap();
            let r_rk = rk.stability(z).unwrap();
            assert!(
                (r - r_rk).norm() < 1e-12 * (1.0 + r.norm()),
                "{} z {z}",
                tab.id()
            );
            if im == 0.0 {
                let mut y = [1.0];
                Stepper::<dyn OdeSystem>::step(&mut m, &Lambda(re), 0.0, 1.0, &mut y).unwrap();
                assert!(
                    (y[0] - r.re).abs() < 1e-13,
                    "{}: step {} R {}",
                    tab.id(),
                    y[0],
                    r
                );
            }
        }
        // A-stability on the imaginary axis and a grid of the left
        // half-plane; L-stability at z = −10⁸.
        let props = tab.stability_properties();
        let mut sup: f64 = 0.0;
        for k in 0..400 {
            let y = 10f64.powf(-3.0 + 9.0 * k as f64 / 400.0);
            for x in [0.0, -1e-3 * y, -0.1 * y, -y, -10.0 * y] {
                sup = sup.max(m.stability(Complex64::new(x, y)).unwrap().norm());
            }
        }
        assert_eq!(sup <= 1.0 + 1e-12, props.a_stable, "{} sup {sup}", tab.id());
        let inf = m.stability(Complex64::new(-1e8, 0.0)).unwrap().norm();
        assert_eq!(inf < 1e-6, props.l_stable, "{} |R(−1e8)| = {inf}", tab.id());
        if tab.id() == "ros3p" {
            assert!((inf - (3f64.sqrt() - 1.0)).abs() < 1e-7, "{inf}");
        }
    }
}

/// The ids, orders and R(z) reach the catalog.
#[test]
fn catalog_entries() {
    let cat = Catalog::standard();
    for (id, order) in [("rodas5p", 5), ("rodas4", 4)] {
        let m = cat.build(id, 3).unwrap();
        assert_eq!((m.id(), m.order(), m.is_implicit()), (id, order, true));
        assert!(cat.is_adaptive(id));
        assert!(m.stability_properties().unwrap().l_stable);
    }
    assert!(cat.build("ros3p", 1).is_err(), "ros3p is not registered");
}

struct Case {
    name: &'static str,
    sys: Box<dyn OdeSystem>,
    y0: Vec<f64>,
    t1: f64,
    reference: &'static [f64],
    /// atol = factor·rtol.
    atol_factor: f64,
}

/// HIRES, Robertson to 10¹¹ and Van der Pol μ = 1000 (atol = 10⁻⁴·rtol on
/// the first two, whose small components need it; rtol on Van der Pol and
/// the Oregonator), with or without the analytic Jacobian.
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

/// The criterion for `rodas5p`: at rtol 10⁻⁴ … 10⁻⁸ every run of
/// the stiff set is `Ok` and within 10·tol of the independent reference
/// (weighted max norm |y − y_ref| / (atol + rtol|y_ref|)), with and
/// without the analytic Jacobian, through `ode::solve`; `rodas4` the same
/// at 10⁻⁴ … 10⁻⁷. Step counts with central differences equal the
/// analytic ones within 1 %.
#[test]
fn stiff_set_within_ten_tol() {
    let cat = Catalog::standard();
    for (id, tols) in [
        ("rodas5p", &[1e-4, 1e-5, 1e-6, 1e-7, 1e-8][..]),
        ("rodas4", &[1e-4, 1e-6, 1e-7][..]),
    ] {
        let analytic = stiff_set(false);
        let fd = stiff_set(true);
        for (a, f) in analytic.iter().zip(&fd) {
            for &rtol in tols {
                let atol = a.atol_factor * rtol;
                let run = |c: &Case| {
                    cat.solve(
                        &Ivp::new(c.sys.as_ref(), (0.0, c.t1), &c.y0),
                        id,
                        Scheme::adaptive(rtol, atol),
                        &final_opts(),
                    )
                    .unwrap_or_else(|e| panic!("{id} on {} at {rtol:e}: {e}", c.name))
                };
                let (sa, sf) = (run(a), run(f));
                for (s, how) in [(&sa, "analytic"), (&sf, "differences")] {
                    let e = tol_error(&s.y_end, a.reference, rtol, atol);
                    assert!(e <= 10.0, "{id} on {} at {rtol:e} ({how}): {e} tol", a.name);
                }
                let (na, nf) = (sa.stats.accepted as f64, sf.stats.accepted as f64);
                assert!(
                    (nf - na).abs() <= 0.01 * na + 1.0,
                    "{id} on {} at {rtol:e}: {na} analytic vs {nf} steps by differences",
                    a.name
                );
            }
        }
    }
}

/// Why the difference Jacobian is central: on Robertson to 10¹¹ at rtol
/// 10⁻⁸ the √ε error of forward differences multiplies Rodas5P's steps
/// (it runs as a W-method of order 2 with a perturbed J), while central
/// differences match the analytic count within 1 % (above).
#[test]
fn forward_differences_would_cost_steps() {
    use ode::nonlinear::{FdScheme, NewtonParams};
    let p = WithoutJacobian(Robertson);
    let tol = Tolerances::new(1e-8, 1e-12, 3).unwrap();
    let steps = |fd: FdScheme| {
        let params = NewtonParams {
            fd,
            ..NewtonParams::default()
        };
        let mut m = Rosenbrock::with_params(rodas5p(), 3, params).unwrap();
        let s = solve_adaptive(
            &mut m,
            &Ivp::new(&p, (0.0, 1e11), &p.y0()),
            &tol,
            &final_opts(),
        )
        .unwrap();
        s.stats.accepted as f64
    };
    let (fwd, central) = (steps(FdScheme::Forward), steps(FdScheme::Central));
    assert!(
        fwd > 3.0 * central,
        "forward {fwd} vs central {central} steps"
    );
    assert_eq!(rodas5p().w_order(), 2);
}

/// Dense output: Rodas5P's own interpolant has local error O(h⁵) (order
/// 4) at θ = ½ and Rodas4's O(h⁴) (order 3), measured as least-squares
/// slopes over six step sizes from exact data on a non-stiff problem.
#[test]
fn dense_output_orders() {
    let p = RiccatiManufactured;
    for (tab, want) in [(rodas5p(), 5.0), (rodas4(), 4.0)] {
        let mut m = Rosenbrock::new(tab.clone(), 1);
        let tol = Tolerances::new(1e-3, 1e-3, 1).unwrap();
        let mut hs = Vec::new();
        let mut errs = Vec::new();
        for k in 0..6 {
            let h = 0.2 / 2f64.powi(k);
            let (t0, mut y0) = (0.4, [0.0]);
            assert!(p.exact(t0, &mut y0));
            let mut y1 = [0.0];
            AdaptiveStepper::<dyn OdeSystem>::reset(&mut m);
            AdaptiveStepper::<dyn OdeSystem>::attempt(&mut m, &p, t0, h, &y0, &mut y1, &tol)
                .unwrap();
            AdaptiveStepper::<dyn OdeSystem>::accept(&mut m);
            AdaptiveStepper::<dyn OdeSystem>::prepare_dense(&mut m, &p);
            let mut mid = [0.0];
            AdaptiveStepper::<dyn OdeSystem>::dense(&m, 0.5, &mut mid);
            let mut exact = [0.0];
            assert!(p.exact(t0 + 0.5 * h, &mut exact));
            hs.push(h);
            errs.push((mid[0] - exact[0]).abs());
            // The ends reproduce the step.
            let mut end = [0.0];
            AdaptiveStepper::<dyn OdeSystem>::dense(&m, 1.0, &mut end);
            assert!((end[0] - y1[0]).abs() < 1e-15);
        }
        let slope = loglog_slope(&hs, &errs);
        assert!((slope - want).abs() < 0.3, "{}: {slope} {errs:?}", tab.id());
        assert_eq!(
            AdaptiveStepper::<dyn OdeSystem>::dense_order(&m) as f64,
            want - 1.0
        );
    }
}

/// Events on the dense output: y' = −y from 1 crosses ½ at ln 2.
#[test]
fn events_are_located_on_the_dense_output() {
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
    for id in ["rodas5p", "rodas4"] {
        let opts = SolveOptions {
            events: vec![
                Event::new(|_t, y: &[f64]| y[0] - 0.5)
                    .direction(Direction::Falling)
                    .terminal(),
            ],
            ..Default::default()
        };
        let s = cat
            .solve(
                &Ivp::new(&Decay, (0.0, 5.0), &[1.0]),
                id,
                Scheme::adaptive(1e-8, 1e-10),
                &opts,
            )
            .unwrap();
        assert_eq!(s.events.len(), 1, "{id}");
        assert!(
            (s.events[0].t - 2f64.ln()).abs() < 1e-7,
            "{id}: {}",
            s.events[0].t
        );
        assert!((s.t_end - 2f64.ln()).abs() < 1e-7);
    }
}

/// Sparse LU and CG give the dense answer: the Brusselator (sparse LU, its
/// pattern) and the heat equation (CG: W = I − hγJ is SPD for the
/// Laplacian).
#[test]
fn sparse_and_cg_match_dense() {
    let b = Brusselator1d::new(20);
    let h = Heat1d::new(30);
    let cg = LinearChoice::Cg(CgParams {
        rel_tol: 1e-13,
        ..CgParams::default()
    });
    let cases: [(&dyn Problem, LinearChoice, f64); 2] =
        [(&b, LinearChoice::SparseLu, 2.0), (&h, cg, 0.05)];
    for (p, linear, t1) in cases {
        let tol = Tolerances::new(1e-6, 1e-8, p.dim()).unwrap();
        let mut dense = Rosenbrock::rodas5p(p.dim());
        let mut other = Rosenbrock::with_linear(rodas5p(), p.dim(), linear).unwrap();
        let a = solve_adaptive(
            &mut dense,
            &Ivp::new(p, (0.0, t1), &p.y0()),
            &tol,
            &final_opts(),
        )
        .unwrap();
        let o = solve_adaptive(
            &mut other,
            &Ivp::new(p, (0.0, t1), &p.y0()),
            &tol,
            &final_opts(),
        )
        .unwrap();
        assert_ne!(other.linear_solver_name(), "dense_lu");
        let d = a
            .y_end
            .iter()
            .zip(&o.y_end)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            d < 1e-9,
            "{} with {}: {d}",
            p.name(),
            other.linear_solver_name()
        );
        assert_eq!(a.stats.accepted, o.stats.accepted);
    }
}

/// Bad input and breakdowns: a non-finite f at the start is
/// `NonFinite` naming t and the component; a fixed step onto the pole of
/// R(z) (hγλ = 1 exactly, W = 0) is a singular-matrix error, not a NaN
/// state.
#[test]
fn errors_name_their_cause() {
    struct Bad;
    impl OdeSystem for Bad {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, _y: &[f64], d: &mut [f64]) {
            d[0] = 0.0;
            d[1] = f64::NAN;
        }
    }
    let cat = Catalog::standard();
    let e = cat
        .solve(
            &Ivp::new(&Bad, (0.0, 1.0), &[1.0, 1.0]),
            "rodas5p",
            Scheme::adaptive(1e-6, 1e-6),
            &final_opts(),
        )
        .unwrap_err();
    assert!(
        matches!(e.error, OdeError::NonFinite { index: 1, .. }),
        "{e}"
    );
    struct Growth;
    impl OdeSystem for Growth {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[0];
        }
        fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
            j[0] = 1.0;
            true
        }
    }
    // Rodas4's γ = ¼: at Δt = 4, W = 1 − Δtγ·1 is exactly 0.
    let mut m = Rosenbrock::rodas4(1);
    let dt = 1.0 / m.tableau().gamma();
    let mut y = [1.0];
    let e = Stepper::<dyn OdeSystem>::step(&mut m, &Growth, 0.0, dt, &mut y).unwrap_err();
    assert!(matches!(e, OdeError::Linear { .. }), "{e}");
    assert_eq!(y, [1.0], "the state is untouched by a failed step");
    // A shape error in a user's tableau is reported, not a panic.
    let bad = RosenbrockTableau::from_classical(
        "short",
        1,
        1,
        vec![vec![0.0]],
        vec![vec![1.0]],
        vec![1.0, 0.0],
        vec![1.0],
        rodas4().stability_properties(),
    );
    assert!(matches!(bad, Err(OdeError::InvalidTableau { .. })));
}

/// The measurements behind `rodas4` rather than `ros3p` (module docs of
/// `ode::rosenbrock`): on the Oregonator at rtol 10⁻⁶ ROS3P returns `Ok`
/// more than 10³ times the tolerance off the reference while Rodas4 is
/// within 10·tol; on the Brusselator at rtol 10⁻⁴ ROS3P takes more than
/// 1.5 times Rodas4's steps.
#[test]
fn why_rodas4_and_not_ros3p() {
    let p = Oregonator;
    let tol = Tolerances::new(1e-6, 1e-6, 3).unwrap();
    let run = |tab: RosenbrockTableau| {
        let mut m = Rosenbrock::new(tab, 3);
        solve_adaptive(
            &mut m,
            &Ivp::new(&p, (0.0, 360.0), &p.y0()),
            &tol,
            &final_opts(),
        )
        .unwrap()
    };
    let e3 = tol_error(&run(ros3p()).y_end, &stiff_refs::OREGONATOR, 1e-6, 1e-6);
    let e4 = tol_error(&run(rodas4()).y_end, &stiff_refs::OREGONATOR, 1e-6, 1e-6);
    assert!(e3 > 1e3, "ros3p: {e3} tol");
    assert!(e4 < 10.0, "rodas4: {e4} tol");
    let b = Brusselator1d::new(32);
    let tol = Tolerances::new(1e-4, 1e-4, 64).unwrap();
    let steps = |tab: RosenbrockTableau| {
        let mut m = Rosenbrock::new(tab, 64);
        let s = solve_adaptive(
            &mut m,
            &Ivp::new(&b, (0.0, 10.0), &b.y0()),
            &tol,
            &final_opts(),
        )
        .unwrap();
        assert!(tol_error(&s.y_end, &stiff_refs::BRUSSELATOR_32, 1e-4, 1e-4) < 10.0);
        s.stats.accepted as f64
    };
    let (n3, n4) = (steps(ros3p()), steps(rodas4()));
    assert!(n3 > 1.5 * n4, "ros3p {n3} vs rodas4 {n4} steps");
}

/// The linear order: Rodas5P's R(z) matches eᶻ to O(z⁷), one order more
/// than its order 5 needs, so on linear constant-coefficient problems its
/// global error falls like Δt⁶ (the convergence study's harmonic
/// oscillator fits 5.9); Rodas4's R(z) − eᶻ = O(z⁵), linear order 4.
/// Local slopes of |R(iy) − e^{iy}| over y = 0.2, 0.1, 0.05 (below that
/// rounding).
#[test]
fn linear_order_of_the_stability_functions() {
    for (tab, want) in [(rodas5p(), 7.0), (rodas4(), 5.0)] {
        let e: Vec<f64> = [0.2, 0.1, 0.05]
            .iter()
            .map(|&y| {
                let z = Complex64::new(0.0, y);
                (tab.stability(z).unwrap() - z.exp()).norm()
            })
            .collect();
        for w in e.windows(2) {
            let slope = (w[0] / w[1]).log2();
            assert!((slope - want).abs() < 0.15, "{}: {slope} {e:?}", tab.id());
        }
    }
}
