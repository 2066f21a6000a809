//! No heap allocation per step for the adaptive stiff method `trbdf2`
//! (project rule: steppers own preallocated workspaces), counted by a
//! counting global allocator in this test binary of its own: fixed-size
//! `step` calls after a warm-up allocate nothing, and an adaptive solve of
//! thousands of steps allocates exactly as much as one of a few dozen (all
//! set-up, none per step), also with the sparse-LU and CG stores for W
//! once their one-time set-up is done. The other adaptive pairs are covered by
//! `adaptive_alloc.rs`, the DIRK family by `implicit_alloc.rs`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ode::adaptive::{AdaptiveStepper, Guarded, Tolerances, TrBdf2};
use ode::problems::{Problem, Robertson, VanDerPol};
use ode::solve::{Ivp, Output, SolveOptions, solve_adaptive};
use ode::{OdeSystem, Stepper};

struct Counting;

thread_local! {
    // Per thread: the test harness allocates on its own threads.
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

#[test]
fn fixed_steps_of_trbdf2_do_not_allocate() {
    // The counter does count.
    let before = allocs();
    drop(std::hint::black_box(vec![0u8; 16]));
    assert_eq!(allocs() - before, 1);

    let vdp = VanDerPol::new(1000.0);
    let rob = Robertson;
    // Robertson starts past its initial layer, from the published state at
    // t = 0.4 (SUNDIALS cvRoberts_dns), so the count measures steady steps;
    // the start from y₀ = (1, 0, 0) itself is covered by
    // regress_trbdf2_stale_jacobian.rs.
    let systems: [(&dyn OdeSystem, Vec<f64>, f64, f64); 2] = [
        (&vdp, vdp.y0(), 0.0, 1e-3),
        (&rob, vec![9.8517e-01, 3.3864e-05, 1.4794e-02], 0.4, 1e-2),
    ];
    for (sys, y0, t0, dt) in systems {
        let mut s = TrBdf2::new(sys.dim());
        let mut y = y0.clone();
        // Warm-up: the first step evaluates and factors the Jacobian.
        Stepper::<dyn OdeSystem>::step(&mut s, sys, t0, dt, &mut y).unwrap();
        let before = allocs();
        let mut newton = 0;
        for k in 1..21 {
            let t = t0 + k as f64 * dt;
            let st = Stepper::<dyn OdeSystem>::step(&mut s, sys, t, dt, &mut y).unwrap();
            newton += st.newton_iters;
        }
        let n = allocs() - before;
        assert_eq!(
            n,
            0,
            "trbdf2 on dim {}: {n} allocations in 20 steps",
            sys.dim()
        );
        // Newton did run: the steps were implicit, not trivial.
        assert!(newton >= 20, "{newton} Newton iterations");
        assert!(y.iter().all(|v| v.is_finite()));
    }
}

/// Allocations and attempted steps of one Robertson solve over [0, 40] at
/// `rtol` (atol = 10⁻³ rtol), the stepper built beforehand.
fn robertson_allocs<A: for<'s> AdaptiveStepper<Guarded<'s, Robertson>>>(
    mut m: A,
    rtol: f64,
) -> (u64, u64) {
    let p = Robertson;
    let y0 = p.y0();
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    let tol = Tolerances::new(rtol, 1e-3 * rtol, 3).unwrap();
    let before = allocs();
    let s = solve_adaptive(&mut m, &Ivp::new(&p, (0.0, 40.0), &y0), &tol, &opts).unwrap();
    let n = allocs() - before;
    (n, s.stats.accepted + s.stats.rejected)
}

#[test]
fn adaptive_trbdf2_allocations_do_not_grow_with_the_step_count() {
    let (loose, n_loose) = robertson_allocs(TrBdf2::new(3), 1e-3);
    let (tight, n_tight) = robertson_allocs(TrBdf2::new(3), 1e-8);
    // A second-order method: ~10^(5/3) ≈ 46 times more steps at 10⁵ times
    // the accuracy; ask for at least 4 times.
    assert!(n_tight > 4 * n_loose, "{n_tight} vs {n_loose} steps");
    assert_eq!(loose, tight, "allocations grew with the step count");
}

#[test]
fn sparse_and_cg_trbdf2_steps_do_not_allocate() {
    use ode::linear::CgParams;
    use ode::nonlinear::LinearChoice;
    use ode::problems::{Brusselator1d, Heat1d};
    let bruss = Brusselator1d::new(30);
    let heat = Heat1d::new(60);
    let cg = LinearChoice::Cg(CgParams::default());
    // (problem, store, Δt, whether J is re-evaluated and W refactored within
    // the counted steps: the nonlinear Brusselator's rate test does so).
    let cases: [(&dyn Problem, LinearChoice, f64, bool); 3] = [
        (&bruss, LinearChoice::SparseLu, 0.05, true),
        (&heat, LinearChoice::SparseLu, 1e-4, false),
        (&heat, cg, 1e-4, false),
    ];
    for (p, linear, dt, refactors) in cases {
        let mut s = TrBdf2::with_linear(p.dim(), linear).unwrap();
        let mut y = p.y0();
        // Warm-up: pattern set-up, symbolic analysis, first factorization.
        Stepper::<dyn OdeSystem>::step(&mut s, p, 0.0, dt, &mut y).unwrap();
        let before = allocs();
        let mut work = ode::StepStats::default();
        for k in 1..41 {
            let st = Stepper::<dyn OdeSystem>::step(&mut s, p, k as f64 * dt, dt, &mut y).unwrap();
            work += st;
        }
        let n = allocs() - before;
        assert_eq!(
            n,
            0,
            "{} with {}: {n} allocations in 40 steps ({work:?})",
            p.name(),
            s.linear_solver_name()
        );
        assert!(work.linear_solves >= 40, "{work:?}");
        if refactors {
            assert!(work.jac_evals >= 1 && work.factorizations >= 1, "{work:?}");
        }
    }
}

#[test]
fn adaptive_esdirk_allocations_do_not_grow_with_the_step_count() {
    let (loose, n_loose) = robertson_allocs(ode::implicit::Dirk::esdirk(3), 1e-3);
    let (tight, n_tight) = robertson_allocs(ode::implicit::Dirk::esdirk(3), 1e-9);
    assert!(n_tight > 4 * n_loose, "{n_tight} vs {n_loose} steps");
    assert_eq!(loose, tight, "allocations grew with the step count");
}
