//! No heap allocation per step for `rodas5p`, `rodas4` and `radau5` after
//! warm-up (project rule: steppers own preallocated workspaces), counted by
//! the counting global allocator of this test binary: fixed steps after the
//! first allocate nothing, with dense LU, sparse LU (and CG for the
//! Rosenbrock methods) once their one-time set-up is done; and an adaptive
//! solve of thousands of steps allocates exactly as much as one of a few
//! dozen (all of it set-up and the result, none of it per step), with
//! events and output times on the dense output.

mod counting_alloc;

use counting_alloc::allocations_in;
use ode::adaptive::{AdaptiveStepper, Event, Guarded, Tolerances};
use ode::linear::CgParams;
use ode::nonlinear::LinearChoice;
use ode::problems::{Brusselator1d, Heat1d, Problem, Robertson, VanDerPol, WithoutJacobian};
use ode::radau::Radau5;
use ode::rosenbrock::{Rosenbrock, rodas4, rodas5p};
use ode::{Ivp, Output, SolveOptions, solve_adaptive};
use ode::{Method, OdeSystem, StepStats, Stepper};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

/// One warm-up step, then the allocations of `steps` more and their work.
fn count(
    s: &mut dyn Stepper<dyn OdeSystem>,
    sys: &(dyn OdeSystem + 'static),
    y: &mut [f64],
    t0: f64,
    dt: f64,
    steps: usize,
) -> (u64, StepStats) {
    s.step(sys, t0, dt, y).unwrap();
    let mut work = StepStats::default();
    let n = allocations_in(|| {
        for k in 1..=steps {
            work += s.step(sys, t0 + k as f64 * dt, dt, y).unwrap();
        }
    });
    (n, work)
}

#[test]
fn fixed_steps_do_not_allocate() {
    let a = allocations_in(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(a, 1, "the counter counts");
    let vdp: &'static VanDerPol = Box::leak(Box::new(VanDerPol::new(1000.0)));
    let rob: &'static WithoutJacobian<Robertson> = &WithoutJacobian(Robertson);
    let bruss: &'static Brusselator1d = Box::leak(Box::new(Brusselator1d::new(16)));
    let heat: &'static Heat1d = Box::leak(Box::new(Heat1d::new(40)));
    let cg = LinearChoice::Cg(CgParams::default());
    // (system, y₀, t₀, Δt, linear solver)
    #[allow(clippy::type_complexity)]
    let cases: [(&'static dyn Problem, Vec<f64>, f64, f64, LinearChoice); 5] = [
        (vdp, vdp.y0(), 0.0, 1e-3, LinearChoice::DenseLu),
        (
            rob,
            vec![9.8517e-01, 3.3864e-05, 1.4794e-02],
            0.4,
            1e-2,
            LinearChoice::DenseLu,
        ),
        (bruss, bruss.y0(), 0.0, 0.05, LinearChoice::SparseLu),
        (heat, heat.y0(), 0.0, 1e-4, LinearChoice::SparseLu),
        (heat, heat.y0(), 0.0, 1e-4, cg),
    ];
    for (p, y0, t0, dt, linear) in cases {
        let n = p.dim();
        let mut steppers: Vec<Box<dyn Stepper<dyn OdeSystem>>> = vec![
            Box::new(Rosenbrock::with_linear(rodas5p(), n, linear).unwrap()),
            Box::new(Rosenbrock::with_linear(rodas4(), n, linear).unwrap()),
        ];
        if !matches!(linear, LinearChoice::Cg(_)) {
            steppers.push(Box::new(Radau5::with_linear(n, linear).unwrap()));
        }
        for s in &mut steppers {
            let mut y = y0.clone();
            let (allocs, work) = count(s.as_mut(), p, &mut y, t0, dt, 20);
            assert_eq!(
                allocs,
                0,
                "{} on {} ({linear:?}): {work:?}",
                s.id(),
                p.name()
            );
            // Linear problems keep their one J (and W, at a fixed Δt).
            assert!(work.linear_solves >= 20, "{work:?}");
            assert!(work.jac_evals >= 1 || p.is_linear(), "{work:?}");
            assert!(y.iter().all(|v| v.is_finite()));
        }
    }
}

/// Allocations and attempted steps of one adaptive Robertson solve over
/// [0, 10⁵] with an event and output times.
fn robertson<A: for<'s> AdaptiveStepper<Guarded<'s, Robertson>> + Method>(
    m: &mut A,
    rtol: f64,
) -> (u64, u64) {
    let p = Robertson;
    let tol = Tolerances::new(rtol, 1e-4 * rtol, 3).unwrap();
    let before = counting_alloc::allocs();
    let opts = SolveOptions {
        output: Output::Times(vec![1.0, 10.0, 100.0, 1e3, 1e4]),
        events: vec![Event::new(|_t, y: &[f64]| y[0] - 0.5)],
        ..Default::default()
    };
    let s = solve_adaptive(m, &Ivp::new(&p, (0.0, 1e5), &p.y0()), &tol, &opts).unwrap();
    assert_eq!(s.events.len(), 1);
    let n = counting_alloc::allocs() - before;
    (n, s.stats.accepted + s.stats.rejected)
}

#[test]
fn adaptive_allocations_do_not_grow_with_the_step_count() {
    check(&mut Rosenbrock::rodas5p(3));
    check(&mut Rosenbrock::rodas4(3));
    check(&mut Radau5::new(3));
}

fn check<A: for<'s> AdaptiveStepper<Guarded<'s, Robertson>> + Method>(m: &mut A) {
    // Warm-up solve (the first complex factorization sets its solver up).
    robertson(m, 1e-4);
    let (loose, n_loose) = robertson(m, 1e-4);
    let (tight, n_tight) = robertson(m, 1e-9);
    assert!(
        n_tight > 4 * n_loose,
        "{}: {n_tight} vs {n_loose} steps",
        m.id()
    );
    assert_eq!(
        loose,
        tight,
        "{}: allocations grew with the step count",
        m.id()
    );
}
