//! Regression: a scene asking for more particles than memory allows hung or
//! aborted the process.
//!
//! Story: `lattices[0].counts` of [10⁶, 10⁶, 10⁶] (or a cloth of 10⁶ × 10⁶)
//! made the loader push particles until the allocator gave up and the
//! process died with `memory allocation of 536870912 bytes failed`, an
//! abort no caller can handle; counts whose product overflows `usize` did
//! the same after wrapping.
//!
//! Fix: the loader counts every particle the scene asks for (lattices,
//! cloths, emitter pools; saturating products) before allocating anything,
//! compares the total with the 32-bit index limit and with the memory the
//! system reports available at 192 bytes per particle, and returns
//! `ParticleError::TooManyParticles` with the field, the count and the
//! limit. The state vectors are then reserved with `try_reserve`, so an
//! allocation that still fails is the same error, not an abort.

use particles::{ParticleError, Scene};

fn scene(extra: serde_json::Value) -> String {
    let mut v = serde_json::json!({
        "name": "big", "integrator": "symplectic_euler", "dt": 0.01, "t_end": 0.1
    });
    for (k, x) in extra.as_object().unwrap() {
        v[k] = x.clone();
    }
    v.to_string()
}

fn too_many(text: &str) -> (String, u128, u128) {
    let t0 = std::time::Instant::now();
    let r = Scene::from_json(text);
    assert!(t0.elapsed().as_secs_f64() < 1.0, "took {:?}", t0.elapsed());
    match r {
        Err(ParticleError::TooManyParticles {
            field,
            count,
            limit,
            ..
        }) => (field, count, limit),
        other => panic!("{other:?}"),
    }
}

#[test]
fn impossible_particle_counts_are_typed_errors_before_allocation() {
    let lattice = |counts: serde_json::Value| {
        scene(serde_json::json!({ "lattices": [{
            "origin": [0, 0, 0], "counts": counts, "spacing": [0.1, 0.1, 0.1], "mass": 1.0 }] }))
    };
    let (f, c, l) = too_many(&lattice(serde_json::json!([
        1_000_000, 1_000_000, 1_000_000
    ])));
    assert_eq!(
        (f.as_str(), c),
        ("lattices[0].counts", 1_000_000_000_000_000_000)
    );
    assert!(l <= u32::MAX as u128, "{l}");
    // A product that overflows 64 bits saturates instead of wrapping.
    let (f, c, _) = too_many(&lattice(serde_json::json!([
        1u64 << 40,
        1u64 << 40,
        1u64 << 40
    ])));
    assert_eq!(f, "lattices[0].counts");
    assert!(c >= 1u128 << 120);
    let (f, c, _) = too_many(&scene(serde_json::json!({ "cloths": [{
        "origin": [0, 0, 0], "u": [0.1, 0, 0], "w": [0, 0, 0.1], "nu": 1_000_000, "nw": 1_000_000,
        "mass": 0.01, "k": 10.0 }] })));
    assert_eq!((f.as_str(), c), ("cloths[0].nu", 1_000_000_000_000));
    // An emitter's pool is ⌈rate·lifetime⌉ + 1 particles.
    let (f, _, _) = too_many(&scene(serde_json::json!({ "emitters": [{
        "position": [0, 0, 0], "direction": [0, 1, 0], "speed": 1.0, "rate": 1e15,
        "lifetime": 10.0, "mass": 0.001 }] })));
    assert_eq!(f, "emitters[0].rate");
    // Each block fits, together they do not.
    let limit = particles::scene::available_memory().map_or(u32::MAX as u64, |m| {
        (m / particles::scene::BYTES_PER_PARTICLE).min(u32::MAX as u64)
    });
    let c = limit / 2 + 1;
    let half = serde_json::json!({ "origin": [0, 0, 0], "counts": [c, 1, 1],
        "spacing": [0.1, 0.1, 0.1], "mass": 1.0 });
    let (f, n, _) = too_many(&scene(
        serde_json::json!({ "lattices": [half.clone(), half] }),
    ));
    assert_eq!((f.as_str(), n), ("particles", 2 * c as u128));
}

#[test]
fn the_limit_is_the_memory_when_the_memory_is_smaller() {
    // 4·10⁹ particles fit 32-bit indices but not, at 192 B each (768 GB),
    // the memory of any machine this runs on.
    let Some(mem) = particles::scene::available_memory() else {
        return;
    };
    let text = scene(serde_json::json!({ "lattices": [{
        "origin": [0, 0, 0], "counts": [2000, 2000, 1000], "spacing": [0.1, 0.1, 0.1], "mass": 1.0 }] }));
    let (_, c, l) = too_many(&text);
    assert_eq!(c, 4_000_000_000);
    assert_eq!(l, (mem / particles::scene::BYTES_PER_PARTICLE) as u128);
}
