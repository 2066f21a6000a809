//! Memory per particle, counted by allocation (a byte-counting global
//! allocator; this file is its own test binary): the `room` scene holds at
//! most 160 bytes per particle while it runs, features a scene does not use
//! cost it no per-particle memory, and a uniform cloth stores nothing per
//! spring.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use particles::Scene;

struct Bytes;

thread_local! {
    static LIVE: Cell<i64> = const { Cell::new(0) };
}

fn add(n: i64) {
    let _ = LIVE.try_with(|c| c.set(c.get() + n));
}

unsafe impl GlobalAlloc for Bytes {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        add(l.size() as i64);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        add(-(l.size() as i64));
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        add(n as i64 - l.size() as i64);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Bytes = Bytes;

fn live() -> i64 {
    LIVE.with(|c| c.get())
}

fn spec(name: &str) -> particles::SceneSpec {
    let path = format!("{}/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::load(path).unwrap().spec
}

/// Live bytes per particle of a scene's simulation after a few steps,
/// counting everything allocated from the spec on (the spec itself is
/// allocated before).
fn bytes_per_particle(spec: particles::SceneSpec, keep_scene: bool) -> f64 {
    let before = live();
    let scene = Scene::from_spec(spec).unwrap();
    let n = scene.system.particles().len();
    let (mut sim, kept) = if keep_scene {
        (scene.simulation().unwrap(), Some(scene))
    } else {
        (scene.into_simulation().unwrap(), None)
    };
    for _ in 0..3 {
        sim.step().unwrap();
    }
    let b = (live() - before) as f64 / n as f64;
    drop((sim, kept));
    b
}

fn room(counts: [usize; 3]) -> particles::SceneSpec {
    let mut s = spec("room");
    s.lattices[0].counts = counts;
    // The room grows with the lattice, at the same density.
    let side = counts[0] as f64 * s.lattices[0].spacing[0];
    if let particles::Shape::Box { max, .. } = &mut s.colliders[0].shape {
        *max = [side, 2.0 * side, side];
    }
    if let particles::Shape::Box { min, .. } = &mut s.colliders[0].shape {
        *min = [-0.2; 3];
    }
    s.lattices[0].origin = [0.0; 3];
    s
}

#[test]
fn room_holds_at_most_160_bytes_per_particle() {
    // 10⁵ balls: the state x, v (48 B), the contact grid (bucket, key and
    // order per particle, 16 B, plus a power-of-two table of about two
    // buckets per particle) and nothing else per particle: the mass and
    // radius of the lattice are one run each, the fused step has no
    // workspace, and the initial state becomes the run's state.
    let b = bytes_per_particle(room([50, 50, 40]), false);
    eprintln!("room: {b:.1} B per particle");
    assert!(b <= 160.0, "{b} B per particle");
    // Keeping the scene (to run it again) adds its own initial state, and
    // still fits.
    let kept = bytes_per_particle(room([50, 50, 40]), true);
    eprintln!("room, scene kept: {kept:.1} B per particle");
    assert!(kept <= 160.0, "{kept} B per particle with the scene kept");
    assert!(kept <= b + 48.0 + 1.0, "{kept} vs {b}");
    // Without ball contacts only the state is left.
    let mut s = room([50, 50, 40]);
    s.ball_contacts = None;
    let bare = bytes_per_particle(s, false);
    eprintln!("room without contacts: {bare:.1} B per particle");
    assert!(bare <= 49.0, "{bare} B per particle without contacts");
}

#[test]
fn unused_attributes_cost_nothing_per_particle() {
    // A lattice without radius, charge or kind: x, v only (48 B).
    let mut s = room([40, 40, 40]);
    s.ball_contacts = None;
    s.lattices[0].radius = None;
    s.lattices[0].kind = None;
    let b = bytes_per_particle(s, false);
    assert!(b <= 49.0, "{b}");
    let scene = Scene::from_spec(room([10, 10, 10])).unwrap();
    let p = scene.system.particles();
    assert!(p.charge().is_none() && p.kind().is_none() && p.birth().is_none());
    assert_eq!(p.inv_mass().runs(), 1);
    assert_eq!(p.radius().unwrap().runs(), 1);
}

#[test]
fn a_uniform_cloth_stores_nothing_per_spring() {
    // Two cloths of 40² and 80² particles (about 4·1600 and 4·6400
    // springs): the same bytes per particle, so no spring costs anything.
    let per = |n: usize| {
        let mut s = spec("cloth");
        s.cloths[0].nu = n;
        s.cloths[0].nw = n;
        s.cloths[0].pinned = vec![[0, 0], [n - 1, 0]];
        s.colliders.clear();
        let before = live();
        let scene = Scene::from_spec(s).unwrap();
        let b = (live() - before) as f64 / (n * n) as f64;
        drop(scene);
        b
    };
    let (a, b) = (per(40), per(80));
    eprintln!("cloth: {a:.1} and {b:.1} B per particle");
    assert!((a - b).abs() < 2.0, "{a} vs {b} B per particle");
    // The initial state (48 B) and little else; a spring list would add
    // 4 springs × 40 B per particle.
    assert!(b < 60.0, "{b}");
}
