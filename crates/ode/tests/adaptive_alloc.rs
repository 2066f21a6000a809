//! No heap allocation per step in the adaptive explicit loop: a counting
//! global allocator (this file is its own test binary) sees the same number
//! of allocations for a solve of a few dozen steps and one of thousands,
//! so every allocation is set-up (buffers, the solution), none per step.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use ode::adaptive::{EmbeddedRk, Event, Tolerances};
use ode::problems::{Kepler, Problem};
use ode::solve::{Output, SolveOptions, solve_adaptive};

struct Counting;
static ALLOCS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    // Only this thread's allocations count: the test harness's own threads
    // allocate at times of their choosing.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// Allocations of one solve (stepper built beforehand), and its step count.
fn allocs_of(m: &mut EmbeddedRk, tol: f64, opts: &SolveOptions<'_>) -> (u64, u64) {
    let p = Kepler::new(0.5);
    let y0 = p.y0();
    let tol = Tolerances::new(tol, tol, 4).unwrap();
    COUNTING.with(|c| c.set(true));
    let before = ALLOCS.load(Ordering::Relaxed);
    let s = solve_adaptive(m, &p, 0.0, 20.0, &y0, &tol, opts);
    let after = ALLOCS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(false));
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
