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
