//! No heap allocation inside a step once the buffers have been sized
//! (counting global allocator; this file is its own test binary): fused
//! and layered steps, contacts, static friction's start positions, cloth,
//! Barnes–Hut magnets, the flock's grid and emitters' births and deaths.

// The same counting allocator as ode's `*_alloc` test binaries.
#[path = "../../ode/tests/counting_alloc/mod.rs"]
mod counting_alloc;

use counting_alloc::allocs as count;
use particles::Scene;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

#[test]
fn steps_do_not_allocate_after_warm_up() {
    let c0 = count();
    drop(std::hint::black_box(vec![1u8; 64]));
    assert!(count() > c0, "the counter sees this thread's allocations");
    for (name, ids) in [
        ("room", &["symplectic_euler", "rk4"][..]),
        ("cloth", &["lecture_newmark", "central_difference"][..]),
        ("paddle", &["symplectic_euler", "rk4"][..]),
        ("leaves", &["ssp_rk3"][..]),
        ("magnets", &["rk4"][..]),
        ("flock", &["rk4"][..]),
        // Births and deaths every step, with the fused pass and without.
        ("fountain", &["symplectic_euler", "rk4"][..]),
    ] {
        let path = format!("{}/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
        let mut scene = Scene::load(path).unwrap();
        for id in ids {
            scene.spec.integrator = id.to_string();
            if name == "magnets" {
                // The Barnes–Hut tree too.
                scene.spec.forces["magnets"]["theta"] = 0.5.into();
            }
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
