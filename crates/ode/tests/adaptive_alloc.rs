//! No heap allocation per step in the adaptive explicit loop: a counting
//! global allocator (this file is its own test binary) sees the same number
//! of allocations for a solve of a few dozen steps and one of thousands,
//! so every allocation is set-up (buffers, the solution), none per step.

mod counting_alloc;

use counting_alloc::allocs;
use ode::adaptive::{EmbeddedRk, Event, Tolerances};
use ode::problems::{Kepler, Problem};
use ode::solve::{Ivp, Output, SolveOptions, solve_adaptive};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

/// Allocations of one solve (stepper built beforehand), and its step count.
fn allocs_of(m: &mut EmbeddedRk, tol: f64, opts: &SolveOptions<'_>) -> (u64, u64) {
    let p = Kepler::new(0.5);
    let y0 = p.y0();
    let tol = Tolerances::new(tol, tol, 4).unwrap();
    let before = allocs();
    let s = solve_adaptive(m, &Ivp::new(&p, (0.0, 20.0), &y0), &tol, opts);
    let after = allocs();
    let s = s.unwrap();
    (after - before, s.stats.accepted + s.stats.rejected)
}

#[test]
fn adaptive_explicit_loop_does_not_allocate_per_step() {
    let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
    // A non-terminal event that never fires exercises the scanner each step.
    let never = |_t: f64, y: &[f64]| y[0] + 10.0;
    for make in [EmbeddedRk::bs3, EmbeddedRk::dopri5, EmbeddedRk::dop853] {
        let mut m = make(4);
        for output in [Output::Final, Output::Times(times.clone())] {
            let opts = SolveOptions {
                output,
                events: vec![Event::new(never)],
                ..Default::default()
            };
            let (loose, n_loose) = allocs_of(&mut m, 1e-3, &opts);
            let (tight, n_tight) = allocs_of(&mut m, 1e-10, &opts);
            assert!(n_tight > 4 * n_loose, "{n_tight} vs {n_loose} steps");
            assert_eq!(loose, tight, "allocations grew with the step count");
        }
    }
}

/// Allocations of one whole solve through the documented entry point, for
/// a plain solve (final state only, no events): the stepper's workspace
/// (one block), the driver's state block (which becomes `y_end`) and the
/// output's time and state vectors — four, whatever the number of steps,
/// the dimension or the pair (the coefficients are shared, the method id
/// is borrowed from the catalog).
#[test]
fn a_plain_solve_allocates_four_times() {
    use ode::{Ivp, Scheme, SolveOptions, solve};
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    let p = Kepler::new(0.5);
    let y0 = p.y0();
    // The catalog is built on first use (once per process).
    let _ = solve(
        &Ivp::new(&p, (0.0, 1.0), &y0),
        "dopri5",
        Scheme::adaptive(1e-6, 1e-6),
        &opts,
    );
    for id in ["bs3", "dopri5", "dop853"] {
        for (t1, tol) in [(1.0, 1e-3), (20.0, 1e-10)] {
            let problem = Ivp::new(&p, (0.0, t1), &y0);
            let before = allocs();
            let s = solve(&problem, id, Scheme::adaptive(tol, tol), &opts);
            let n = allocs() - before;
            let s = s.unwrap();
            assert_eq!(
                n, 4,
                "{id} t1 = {t1}: {n} allocations for {} steps",
                s.stats.accepted
            );
        }
    }
    // Fixed steps: the two state buffers and the output's time vector (the
    // final state is written into the spare state buffer).
    let before = allocs();
    let s = solve(
        &Ivp::new(&p, (0.0, 1.0), &y0),
        "rk4",
        Scheme::fixed(1e-3),
        &opts,
    )
    .unwrap();
    let n = allocs() - before;
    assert_eq!(s.stats.accepted, 1000);
    // ExplicitRk: stages and one stage argument; the driver: two states
    // and the output times (the final state reuses the spare state).
    assert_eq!(n, 5, "rk4: {n} allocations");
    assert_eq!(s.y, s.y_end);
    assert_eq!(s.t, vec![1.0]);
    // Forward Euler on a large state: one fused pass per step, nothing
    // stored, so the stepper holds no buffer and only the driver's three
    // remain.
    let heat = ode::problems::Heat1d::with_coefficient(200, 1.0);
    let y0 = heat.y0();
    let before = allocs();
    let s = solve(
        &Ivp::new(&heat, (0.0, 0.1), &y0),
        "forward_euler",
        Scheme::fixed(1e-3),
        &opts,
    )
    .unwrap();
    let n = allocs() - before;
    assert_eq!(s.stats.accepted, 100);
    assert_eq!(n, 3, "forward_euler: {n} allocations");
    assert_eq!(s.y, s.y_end);
}
