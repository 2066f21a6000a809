//! Benchmarks for `particles`: the `room` scene (gravity, drag, box
//! collisions; ball–ball contacts at 10⁴ and 10⁵) with `symplectic_euler`,
//! in particle-steps per second (criterion throughput in elements), beside
//!
//! - a memory-bandwidth floor measured in the same run: a step must at least
//!   read x, v (48 B) and the inverse mass (8 B) and write x, v (48 B) per
//!   particle, 104 B; the floor is that over the copy bandwidth measured by
//!   the `copy` case (bytes read + written per second), printed at the end;
//! - a hand-written fused loop (`fused`) doing the same physics in one pass;
//! - the broadphase alone (`broadphase/n`) for its growth with N.
//!
//! Keep runs short: `cargo bench --bench particles -- --warm-up-time 1
//! --measurement-time 2`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use particles::{
    Collider, Drag, Gravity, Material, ParticleSystem, Particles, Shape, Side, Simulation,
};

const R: f64 = 0.01;

type Room = ParticleSystem<(Gravity, Drag)>;

/// N balls of radius R on a jittered cubic lattice (spacing 3R) filling the
/// lower half of a box sized so the density is the same for every N.
fn room(n: usize, contacts: bool) -> Room {
    let side = (n as f64).cbrt().ceil() as usize;
    let h = 3.0 * R;
    let l = side as f64 * h;
    let mut p = Particles::new();
    let mut s: u64 = 12345;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    'fill: for k in 0..side {
        for j in 0..side {
            for i in 0..side {
                if p.len() == n {
                    break 'fill;
                }
                let x = [
                    (i as f64 + 0.5) * h,
                    (j as f64 + 0.5) * h,
                    (k as f64 + 0.5) * h,
                ];
                let idx = p.push_dynamic(0.01, x, [rnd(), rnd(), rnd()]);
                if contacts {
                    p.set_radius(idx, R);
                }
            }
        }
    }
    let walls = Collider::new(
        Shape::Box {
            min: [0.0; 3],
            max: [l, 2.0 * l, l],
        },
        Side::Inside,
        Material {
            restitution: 0.7,
            static_friction: 0.3,
            kinetic_friction: 0.2,
        },
    );
    let sys = ParticleSystem::new(
        p,
        (
            Gravity::new([0.0, -9.81, 0.0]),
            Drag {
                k: 0.001,
                air: vec![],
            },
        ),
    )
    .with_collider(walls);
    if contacts {
        sys.with_ball_contacts(0.9)
    } else {
        sys
    }
}

/// The same step written by hand: symplectic Euler with gravity and drag,
/// then the six walls with restitution, as one loop over the arrays.
fn fused(x: &mut [f64], v: &mut [f64], w: &[f64], hi: [f64; 3], dt: f64) {
    let (g, k, cr) = (-9.81, 0.001, 0.7);
    for ((xi, vi), &wi) in x.chunks_exact_mut(3).zip(v.chunks_exact_mut(3)).zip(w) {
        for d in 0..3 {
            let a = if d == 1 { g } else { 0.0 } - k * wi * vi[d];
            vi[d] += dt * a;
            xi[d] += dt * vi[d];
            if xi[d] < 0.0 {
                xi[d] = 0.0;
                if vi[d] < 0.0 {
                    vi[d] = -cr * vi[d];
                }
            } else if xi[d] > hi[d] {
                xi[d] = hi[d];
                if vi[d] > 0.0 {
                    vi[d] = -cr * vi[d];
                }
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
        group.throughput(Throughput::Elements(n as u64));
        let mut sim = Simulation::new(room(n, contacts), "symplectic_euler", 1e-3).unwrap();
        // Warm up the contact buffers outside the timing.
        sim.step().unwrap();
        group.bench_function(
            BenchmarkId::new(format!("{name}/symplectic_euler"), n),
            |b| b.iter(|| black_box(sim.step().unwrap())),
        );
        if !contacts {
            let sys = room(n, false);
            let mut x = sys.particles().x0().to_vec();
            let mut v = sys.particles().v0().to_vec();
            let w = sys.particles().inv_mass().to_vec();
            let l = (n as f64).cbrt().ceil() * 3.0 * R;
            group.bench_function(BenchmarkId::new("room/fused", n), |b| {
                b.iter(|| {
                    fused(
                        black_box(&mut x),
                        black_box(&mut v),
                        &w,
                        [l, 2.0 * l, l],
                        1e-3,
                    )
                })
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
        let sys = room(n, true);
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
