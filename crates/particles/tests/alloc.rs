//! No heap allocation inside a step once the buffers have been sized
//! (counting global allocator; this file is its own test binary).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use particles::Scene;

struct Counting;

thread_local! {
    // Per thread: the test harness's own threads allocate at times of their
    // choosing and must not be counted against the step.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

fn count() -> usize {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steps_do_not_allocate_after_warm_up() {
    let c0 = count();
    drop(std::hint::black_box(vec![1u8; 64]));
    assert!(count() > c0, "the counter sees this thread's allocations");
    for (name, ids) in [
        ("room", &["symplectic_euler", "rk4"][..]),
        ("cloth", &["lecture_newmark", "central_difference"][..]),
        ("paddle", &["symplectic_euler"][..]),
        ("leaves", &["ssp_rk3"][..]),
    ] {
        let path = format!("{}/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
        let mut scene = Scene::load(path).unwrap();
        for id in ids {
            scene.spec.integrator = id.to_string();
            let mut sim = scene.simulation().unwrap();
            for _ in 0..3 {
                sim.step().unwrap();
            }
            let before = count();
            for _ in 0..20 {
                sim.step().unwrap();
            }
            let n = count() - before;
            assert_eq!(n, 0, "{name} with {id}: {n} allocations in 20 steps");
        }
    }
}
