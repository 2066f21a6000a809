//! Zero heap allocations inside `step` (and inside the fixed-step driver)
//! after construction, for every explicit method of the catalog, counted by
//! a counting global allocator. Its own test binary, so no other test's
//! allocations interfere; the counter is per thread as well, because the
//! test harness itself allocates on its main thread.

mod common;
mod counting_alloc;

use common::explicit_methods;
use counting_alloc::allocs;
use ode::problems::{Heat1d, Kepler, RiccatiManufactured};
use ode::{OdeSystem, integrate_fixed};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

#[test]
fn explicit_steps_do_not_allocate() {
    let heat = Heat1d::new(64);
    let systems: [&dyn OdeSystem; 3] = [&RiccatiManufactured, &Kepler::new(0.5), &heat];
    for sys in systems {
        let n = sys.dim();
        let y0: Vec<f64> = (0..n).map(|i| 0.5 + 0.01 * i as f64).collect();
        let mut methods = explicit_methods(n);
        assert!(methods.len() >= 4);
        for (label, m) in methods.iter_mut() {
            let mut y = y0.clone();
            m.step(sys, 0.0, 1e-4, &mut y).unwrap();
            let before = allocs();
            for k in 0..100 {
                m.step(sys, k as f64 * 1e-4, 1e-4, &mut y).unwrap();
            }
            let during_steps = allocs() - before;
            let before = allocs();
            let tot = integrate_fixed(m.as_mut(), sys, 0.0, 0.01, 1e-4, &mut y, |_, _| {}).unwrap();
            let during_driver = allocs() - before;
            assert_eq!(
                during_steps, 0,
                "{label}: {during_steps} allocations in 100 steps"
            );
            assert_eq!(
                during_driver, 0,
                "{label}: {during_driver} allocations in the driver"
            );
            assert_eq!(tot.steps, 100);
        }
    }
    // The counter does count: a Vec allocates once.
    let before = allocs();
    let v = std::hint::black_box(vec![1.0; 8]);
    assert_eq!(allocs() - before, 1);
    drop(v);
}
