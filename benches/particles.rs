//! Benchmarks for `particles`: the `room` scene (gravity, drag, box
//! collisions; ball–ball contacts at 10⁴ and 10⁵) with `symplectic_euler`,
//! in particle-steps per second (criterion throughput in elements), beside
//!
//! - a memory-bandwidth floor measured in the same run: a step must at least
//!   read x, v (48 B) and the inverse mass (8 B) and write x, v (48 B) per
//!   particle, 104 B; the floor is that over the copy bandwidth measured by
//!   the `copy` case (bytes read + written per second), printed at the end;
//! - a hand-written fused loop (`fused`) doing the same physics (gravity,
//!   drag, walls with restitution and friction) in one pass;
//! - the broadphase alone (`broadphase/n`) for its growth with N.
//!
//! Measured on the shared 2-core machine (one run, load average ≈ 7 from
//! other sessions, so absolute numbers are pessimistic; ratios within the
//! run are the point). Particle-steps/s, and ratio to the floor
//! (copy bandwidth / 104 B):
//! - room 10 648: 23.4 M (0.08 of a cache-resident floor of 293 M); fused 73.5 M
//! - room 97 336: 21.2 M (0.20 of 106 M); fused 107 M (1.0)
//! - room 10⁶: 9.5 M (0.19 of 51 M); fused 48.7 M (0.95)
//! - with ball–ball contacts: 10 648: 0.77 M, 97 336: 0.48 M
//! - broadphase per particle: 0.70 µs (10³), 0.72 µs (10⁴), 1.28 µs (10⁵):
//!   linear work, cache misses beyond 10⁴.
//!
//! The layered step (forces into a buffer, a = M⁻¹F, update, finiteness
//! check, collision pass) makes ~8 passes over the arrays where the fused
//! loop makes one, which is the gap at 10⁵ and 10⁶.
//!
//! Keep runs short: `cargo bench --bench particles -- --warm-up-time 1
//! --measurement-time 2`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use particles::scene::SceneSpec;
use particles::{Scene, Shape};

/// The shipped `room` scene scaled to about `n` balls: its lattice becomes
/// side³ balls at spacing 2.5 radii in the lower half of a box whose size
/// grows with side, so the density is the same for every N; forces, walls
/// and materials are the scene's. Without `contacts` the ball–ball
/// collisions are switched off.
fn room(n: usize, contacts: bool) -> Scene {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/particles/scenes/room.json"
    ))
    .unwrap();
    let mut spec: SceneSpec = serde_json::from_str(&text).unwrap();
    let side = (n as f64).cbrt().round() as usize;
    let r = spec.lattices[0].radius.unwrap();
    let h = 2.5 * r;
    let l = side as f64 * h;
    spec.lattices[0].counts = [side; 3];
    spec.lattices[0].spacing = [h; 3];
    spec.lattices[0].origin = [0.5 * h; 3];
    spec.colliders[0].shape = Shape::Box {
        min: [0.0; 3],
        max: [l, 2.0 * l, l],
    };
    if !contacts {
        spec.ball_contacts = None;
    }
    Scene::from_spec(spec).unwrap()
}

/// The same step written by hand: symplectic Euler with gravity and drag,
/// then the six walls with the lecture's response (restitution, static then
/// kinetic friction) and projection, as one loop over the arrays.
fn fused(x: &mut [f64], v: &mut [f64], w: &[f64], hi: [f64; 3], dt: f64) {
    // room.json: g, drag k, wall c_R, μ_s, μ_k.
    let (g, k, cr, mus, muk) = (-9.81, 0.01, 0.7, 0.3, 0.2);
    for ((xi, vi), &wi) in x.chunks_exact_mut(3).zip(v.chunks_exact_mut(3)).zip(w) {
        for d in 0..3 {
            let a = if d == 1 { g } else { 0.0 } - k * wi * vi[d];
            vi[d] += dt * a;
            xi[d] += dt * vi[d];
        }
        for d in 0..3 {
            // Inward normal ±e_d; vn = V·N.
            let (s, sign) = if xi[d] < 0.0 {
                (xi[d], 1.0)
            } else if xi[d] > hi[d] {
                (hi[d] - xi[d], -1.0)
            } else {
                continue;
            };
            xi[d] -= sign * s;
            let vn = sign * vi[d];
            if vn < 0.0 {
                let jn = (1.0 + cr) * -vn;
                let (e, f) = ((d + 1) % 3, (d + 2) % 3);
                let vt = (vi[e] * vi[e] + vi[f] * vi[f]).sqrt();
                let factor = if vt > 0.0 && 1.0 - mus * jn / vt > 0.0 {
                    (1.0 - muk * jn / vt).max(0.0)
                } else {
                    0.0
                };
                vi[e] *= factor;
                vi[f] *= factor;
                vi[d] *= -cr;
            }
        }
    }
}

fn bench_room(c: &mut Criterion) {
    let mut group = c.benchmark_group("particles_room");
    group.sample_size(10);
    for &(n, contacts) in &[
        (10_000, false),
        (100_000, false),
        (1_000_000, false),
        (10_000, true),
        (100_000, true),
    ] {
        let name = if contacts { "room_balls" } else { "room" };
        let scene = room(n, contacts);
        let n = scene.system.particles().len();
        group.throughput(Throughput::Elements(n as u64));
        let mut sim = scene.simulation().unwrap();
        // Warm up the contact buffers outside the timing.
        sim.step().unwrap();
        group.bench_function(
            BenchmarkId::new(format!("{name}/{}", scene.spec.integrator), n),
            |b| b.iter(|| black_box(sim.step().unwrap())),
        );
        drop(sim);
        if !contacts {
            let mut x = scene.system.particles().x0().to_vec();
            let mut v = scene.system.particles().v0().to_vec();
            let w = scene.system.particles().inv_mass().to_vec();
            let Shape::Box { max, .. } = scene.system.colliders()[0].shape else {
                unreachable!()
            };
            group.bench_function(BenchmarkId::new("room/fused", n), |b| {
                b.iter(|| fused(black_box(&mut x), black_box(&mut v), &w, max, scene.spec.dt))
            });
            // Copy bandwidth on the same amount of data as the state (x and v).
            let src = vec![1.0f64; 6 * n];
            let mut dst = vec![0.0f64; 6 * n];
            group.throughput(Throughput::Bytes((2 * 8 * 6 * n) as u64));
            group.bench_function(BenchmarkId::new("copy", n), |b| {
                b.iter(|| dst.copy_from_slice(black_box(&src)))
            });
            group.throughput(Throughput::Elements(n as u64));
        }
    }
    group.finish();

    let mut bp = c.benchmark_group("particles_broadphase");
    bp.sample_size(10);
    for &n in &[1_000, 10_000, 100_000] {
        let scene = room(n, true);
        let sys = &scene.system;
        let n = sys.particles().len();
        let contacts = sys.ball_contacts().unwrap();
        let x = sys.particles().x0().to_vec();
        contacts.count_candidates(sys.particles(), &x);
        bp.throughput(Throughput::Elements(n as u64));
        bp.bench_function(BenchmarkId::new("broadphase", n), |b| {
            b.iter(|| black_box(contacts.count_candidates(sys.particles(), black_box(&x))))
        });
    }
    bp.finish();
}

/// Print the bandwidth floor per particle-step, measured now, so it can be
/// read beside criterion's numbers.
fn floor_note(_: &mut Criterion) {
    let n = 1_000_000;
    let src = vec![1.0f64; 6 * n];
    let mut dst = vec![0.0f64; 6 * n];
    let reps = 20;
    let t0 = Instant::now();
    for _ in 0..reps {
        dst.copy_from_slice(black_box(&src));
        black_box(&dst);
    }
    let secs = t0.elapsed().as_secs_f64().max(1e-9);
    let bw = (reps * 2 * 8 * 6 * n) as f64 / secs;
    let floor = bw / 104.0;
    eprintln!(
        "bandwidth floor: copy {:.2} GB/s (read + write) => at most {:.3e} particle-steps/s at 104 B per particle-step",
        bw / 1e9,
        floor
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench_room, floor_note
}
criterion_main!(benches);
