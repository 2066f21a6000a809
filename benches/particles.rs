//! Benchmarks for `particles`, each beside its floor in the same run:
//!
//! - `particles_room`: the `room` scene scaled to N = 10⁴, 10⁵, 10⁶ balls
//!   (gravity, drag, the box's six walls with restitution, static and
//!   kinetic friction and resting contact; no ball–ball contacts) stepped
//!   by the library (`symplectic_euler`, which runs as one fused pass),
//!   by a hand-written fused loop doing the same physics (`room/hand`), and
//!   the bandwidth floor (`floor`): one in-place pass that reads and writes
//!   x and v (96 B per particle), the least any step must move. Throughput
//!   in particle-steps (criterion elements).
//! - `particles_room_balls`: the same with ball–ball contacts (the hashed
//!   grid), N = 10⁴, 10⁵.
//! - `particles_broadphase`: the grid build plus candidate count alone,
//!   N = 10³ … 10⁶ at constant density.
//! - `particles_far_field`: magnetic monopoles by Barnes–Hut (θ = 0.5)
//!   against the direct sum, and the flock's Morse force through its grid
//!   against the all-pairs loop, at 10⁴ and 10⁵.
//!
//! After the criterion groups a summary times each case again (best of
//! several repetitions) and prints the ratios the issue asks for: the
//! library's room step as a fraction of the floor's throughput (goal
//! ≥ 0.5 at 10⁶) and as a multiple of the hand loop (goal ≤ 1.3), the
//! broadphase's time per particle and its log-log slope over N, and the
//! far-field speed-ups with the force error they cost.
//!
//! Keep runs short: `cargo bench --bench particles`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use particles::scene::SceneSpec;
use particles::{Force, Magnets, Pairwise, Particles, Scene, Shape};

/// The shipped `room` scene scaled to about `n` balls: its lattice becomes
/// side³ balls at spacing 2.5 radii in the lower half of a box whose size
/// grows with side, so the density is the same for every N; forces, walls
/// and materials are the scene's. Without `contacts` the ball–ball
/// collisions are switched off.
fn room_spec(n: usize, contacts: bool) -> SceneSpec {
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
    spec
}

/// room.json's constants: g, drag k, wall c_R, μ_s, μ_k.
const G: f64 = -9.81;
const K: f64 = 0.01;
const CR: f64 = 0.7;
const MUS: f64 = 0.3;
const MUK: f64 = 0.2;

/// What the hand loop returns besides the state (so nothing is optimised
/// away): losses, Σv, Σ|v|², a non-finite flag.
#[derive(Default)]
struct HandOut {
    lost: f64,
    s1: [f64; 3],
    s2: f64,
    bad: bool,
}

/// One particle's walls with the library's response (resting contact below
/// 2Δt g_n, restitution otherwise, static then kinetic friction, the
/// sticking correction, projection); returns the energy lost.
#[inline(always)]
fn walls(
    x0: [f64; 3],
    xi: &mut [f64; 3],
    vi: &mut [f64; 3],
    m: f64,
    r: f64,
    hi: [f64; 3],
    dt: f64,
) -> f64 {
    let mut lost = 0.0;
    let mut stuck = false;
    for d in 0..3 {
        for sign in [1.0, -1.0] {
            let s = if sign > 0.0 {
                xi[d] - r
            } else {
                hi[d] - xi[d] - r
            };
            if s > 1e-12 {
                continue;
            }
            let vn = sign * vi[d];
            if vn < 0.0 {
                // Gravity presses on the floor only: a_n = −g·N.
                let an = if d == 1 { -G * sign } else { 0.0 };
                let resting = -vn <= 2.0 * dt * an.max(0.0);
                let c = if resting { 0.0 } else { CR };
                let jn = (1.0 + c) * -vn;
                let (e, f) = ((d + 1) % 3, (d + 2) % 3);
                let vt = (vi[e] * vi[e] + vi[f] * vi[f]).sqrt();
                let factor = if vt > 0.0 && 1.0 - MUS * jn / vt > 0.0 {
                    (1.0 - MUK * jn / vt).max(0.0)
                } else {
                    stuck |= resting;
                    0.0
                };
                lost +=
                    m * (0.5 * (1.0 - c * c) * vn * vn + 0.5 * (1.0 - factor * factor) * vt * vt);
                vi[e] *= factor;
                vi[f] *= factor;
                vi[d] *= -c;
            }
            if s < 0.0 {
                xi[d] += sign * -s;
            }
        }
    }
    if stuck {
        *xi = x0;
    }
    lost
}

/// The room step written by hand, compiled for AVX2 when available as the
/// library's pass is.
fn hand(x: &mut [f64], v: &mut [f64], w: f64, r: f64, hi: [f64; 3], dt: f64) -> HandOut {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            #[target_feature(enable = "avx2")]
            fn avx2(
                x: &mut [f64],
                v: &mut [f64],
                w: f64,
                r: f64,
                hi: [f64; 3],
                dt: f64,
            ) -> HandOut {
                hand_body(x, v, w, r, hi, dt)
            }
            // SAFETY: the processor supports AVX2 (checked just above).
            return unsafe { avx2(x, v, w, r, hi, dt) };
        }
    }
    hand_body(x, v, w, r, hi, dt)
}

/// The room step written by hand: symplectic Euler with gravity and drag,
/// the six walls ([`walls`]), the energy lost, the velocity moments and the
/// finiteness check, as one pass over the arrays in blocks of 8 particles
/// (straight-line update and "near a wall" test per block, the response
/// only for blocks near a wall), the way the library's fused pass does it.
#[inline(always)]
fn hand_body(x: &mut [f64], v: &mut [f64], w: f64, r: f64, hi: [f64; 3], dt: f64) -> HandOut {
    const B: usize = 24;
    let m = 1.0 / w;
    let g: [f64; B] = std::array::from_fn(|j| if j % 3 == 1 { m * G } else { 0.0 });
    let lo_p = [r; B];
    let hi_p: [f64; B] = std::array::from_fn(|j| hi[j % 3] - r);
    let mut out = HandOut::default();
    let (mut s1, mut s2, mut sx) = ([0.0; B], [0.0; B], [0.0; B]);
    for (xc, vc) in x.chunks_exact_mut(B).zip(v.chunks_exact_mut(B)) {
        let x0: [f64; B] = (&*xc).try_into().unwrap();
        let mut near = false;
        for j in 0..B {
            vc[j] += dt * (w * (g[j] - K * vc[j]));
            xc[j] += dt * vc[j];
            near |= (xc[j] - lo_p[j] <= 1e-9) | (hi_p[j] - xc[j] <= 1e-9);
        }
        if near {
            for q in 0..8 {
                let i = 3 * q;
                let mut xq = [xc[i], xc[i + 1], xc[i + 2]];
                let mut vq = [vc[i], vc[i + 1], vc[i + 2]];
                out.lost += walls(
                    [x0[i], x0[i + 1], x0[i + 2]],
                    &mut xq,
                    &mut vq,
                    m,
                    r,
                    hi,
                    dt,
                );
                xc[i..i + 3].copy_from_slice(&xq);
                vc[i..i + 3].copy_from_slice(&vq);
            }
        }
        for j in 0..B {
            s1[j] += vc[j];
            s2[j] += vc[j] * vc[j];
            sx[j] += xc[j];
        }
    }
    for j in 0..B {
        out.s1[j % 3] += s1[j];
        out.s2 += s2[j];
        out.bad |= (sx[j] + s2[j]) * 0.0 != 0.0;
    }
    out
}

/// The bandwidth floor: read x and v and write both back, in place.
fn floor(x: &mut [f64], v: &mut [f64], dt: f64) {
    for (a, b) in x.iter_mut().zip(v.iter_mut()) {
        *b *= 1.0 - 1e-9;
        *a += dt * *b;
    }
}

const ROOM_N: [usize; 3] = [10_000, 100_000, 1_000_000];

fn room_state(spec: &SceneSpec) -> (Vec<f64>, Vec<f64>, f64, f64, [f64; 3]) {
    let scene = Scene::from_spec(spec.clone()).unwrap();
    let p = scene.system.particles();
    let Shape::Box { max, .. } = scene.system.colliders()[0].shape else {
        unreachable!()
    };
    (
        p.x0().to_vec(),
        p.v0().to_vec(),
        p.inv_mass_of(0),
        p.radius_of(0),
        max,
    )
}

fn bench_room(c: &mut Criterion) {
    let mut group = c.benchmark_group("particles_room");
    group.sample_size(10);
    for &n0 in &ROOM_N {
        let spec = room_spec(n0, false);
        let mut sim = Scene::from_spec(spec.clone())
            .unwrap()
            .into_simulation()
            .unwrap();
        let n = sim.x().len() / 3;
        group.throughput(Throughput::Elements(n as u64));
        sim.step().unwrap();
        group.bench_function(BenchmarkId::new("room/symplectic_euler", n), |b| {
            b.iter(|| black_box(sim.step().unwrap()))
        });
        drop(sim);
        let (mut x, mut v, w, r, hi) = room_state(&spec);
        let dt = spec.dt;
        group.bench_function(BenchmarkId::new("room/hand", n), |b| {
            b.iter(|| black_box(hand(black_box(&mut x), black_box(&mut v), w, r, hi, dt)))
        });
        group.bench_function(BenchmarkId::new("floor", n), |b| {
            b.iter(|| floor(black_box(&mut x), black_box(&mut v), dt))
        });
    }
    group.finish();

    let mut balls = c.benchmark_group("particles_room_balls");
    balls.sample_size(10);
    for &n0 in &[10_000, 100_000] {
        let mut sim = Scene::from_spec(room_spec(n0, true))
            .unwrap()
            .into_simulation()
            .unwrap();
        let n = sim.x().len() / 3;
        balls.throughput(Throughput::Elements(n as u64));
        sim.step().unwrap();
        balls.bench_function(BenchmarkId::new("room_balls/symplectic_euler", n), |b| {
            b.iter(|| black_box(sim.step().unwrap()))
        });
    }
    balls.finish();
}

const BROAD_N: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];

fn bench_broadphase(c: &mut Criterion) {
    let mut bp = c.benchmark_group("particles_broadphase");
    bp.sample_size(10);
    for &n0 in &BROAD_N {
        let scene = Scene::from_spec(room_spec(n0, true)).unwrap();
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

/// `n` charges of both signs (or flock members) in a unit cube, uniformly
/// at random, unit masses.
fn cloud(n: usize, charged: bool) -> Particles {
    let mut p = Particles::new();
    let mut s: u64 = 12345;
    let mut u = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let side = (n as f64).cbrt() * 0.05;
    for k in 0..n {
        let i = p.push_dynamic(1.0, [side * u(), side * u(), side * u()], [0.0; 3]);
        if charged {
            p.set_charge(i, if k % 2 == 0 { 1.0 } else { -1.0 });
        }
    }
    p
}

fn force_of(f: &dyn Force, p: &Particles, out: &mut [f64]) {
    out.fill(0.0);
    f.accumulate(p, 0.0, p.x0(), p.v0(), out);
}

/// The flock's force over all pairs, the O(n²) loop the grid replaces.
fn flock_all_pairs(fl: &Pairwise, p: &Particles, out: &mut [f64]) {
    out.fill(0.0);
    let x = p.x0();
    let n = p.len();
    for i in 0..n {
        for j in i + 1..n {
            let d = [0, 1, 2].map(|k| x[3 * i + k] - x[3 * j + k]);
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if r > 0.0 && r < fl.cutoff {
                let f = fl.repulsion / fl.repulsion_length * (-r / fl.repulsion_length).exp()
                    - fl.attraction / fl.attraction_length * (-r / fl.attraction_length).exp();
                for k in 0..3 {
                    out[3 * i + k] += f / r * d[k];
                    out[3 * j + k] -= f / r * d[k];
                }
            }
        }
    }
}

fn flock() -> Pairwise {
    Pairwise::new(1.0, 0.02, 0.5, 0.05, 0.15)
}

fn bench_far_field(c: &mut Criterion) {
    let mut g = c.benchmark_group("particles_far_field");
    g.sample_size(10);
    for &n in &[10_000, 100_000] {
        let p = cloud(n, true);
        let mut out = vec![0.0; 3 * n];
        g.throughput(Throughput::Elements(n as u64));
        let bh = Magnets::new(&p, 1.0, 0.01).with_theta(0.5);
        g.bench_function(BenchmarkId::new("magnets_barnes_hut", n), |b| {
            b.iter(|| force_of(&bh, &p, black_box(&mut out)))
        });
        if n <= 10_000 {
            let direct = Magnets::new(&p, 1.0, 0.01);
            g.bench_function(BenchmarkId::new("magnets_direct", n), |b| {
                b.iter(|| force_of(&direct, &p, black_box(&mut out)))
            });
        }
        let q = cloud(n, false);
        let fl = flock();
        g.bench_function(BenchmarkId::new("flock_grid", n), |b| {
            b.iter(|| force_of(&fl, &q, black_box(&mut out)))
        });
        if n <= 10_000 {
            g.bench_function(BenchmarkId::new("flock_all_pairs", n), |b| {
                b.iter(|| flock_all_pairs(&fl, &q, black_box(&mut out)))
            });
        }
    }
    g.finish();
}

/// Best wall time of `f` over repetitions filling at least `budget`.
fn best(mut f: impl FnMut(), budget: Duration) -> f64 {
    let mut best = f64::INFINITY;
    let start = Instant::now();
    let mut reps = 0;
    while reps < 3 || start.elapsed() < budget {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
        reps += 1;
    }
    best
}

fn summary(_: &mut Criterion) {
    let budget = Duration::from_millis(1500);
    eprintln!("\n== particles: ratios measured in this run ==");
    eprintln!(
        "room (gravity, drag, box), first 20 steps from the lattice: particle-steps/s; in-place floor = one pass reading and writing x and v (96 B/particle); copy floor = copying x and v to another buffer"
    );
    // Each contender takes the same STEPS steps from the same initial
    // state (so the same particles meet the walls), again and again within
    // the budget; a step's time is the fastest seen for it. (On a shared
    // machine a run of steps is preempted and its caches refilled by other
    // processes; the fastest step is the one that was not.)
    const STEPS: usize = 20;
    for &n0 in &ROOM_N {
        let spec = room_spec(n0, false);
        let (x0, v0, w, r, hi) = room_state(&spec);
        let n = (x0.len() / 3) as f64;
        let mut lib = [f64::INFINITY; STEPS];
        let start = Instant::now();
        while lib[0].is_infinite() || start.elapsed() < budget {
            let mut sim = Scene::from_spec(spec.clone())
                .unwrap()
                .into_simulation()
                .unwrap();
            for t_k in lib.iter_mut() {
                let t = Instant::now();
                black_box(sim.step().unwrap());
                *t_k = t_k.min(t.elapsed().as_secs_f64());
            }
        }
        let (mut x, mut v) = (x0.clone(), v0.clone());
        let mut hand_t = [f64::INFINITY; STEPS];
        let start = Instant::now();
        while hand_t[0].is_infinite() || start.elapsed() < budget {
            x.copy_from_slice(&x0);
            v.copy_from_slice(&v0);
            for t_k in hand_t.iter_mut() {
                let t = Instant::now();
                black_box(hand(&mut x, &mut v, w, r, hi, spec.dt));
                *t_k = t_k.min(t.elapsed().as_secs_f64());
            }
        }
        let lib = lib.iter().sum::<f64>() / STEPS as f64;
        let hand_best = hand_t.iter().sum::<f64>() / STEPS as f64;
        let floor_t = best(
            || floor(black_box(&mut x), black_box(&mut v), spec.dt),
            budget,
        );
        // The earlier floor: copy bandwidth (x and v to another
        // buffer), a looser bound than the in-place pass.
        let src: Vec<f64> = x.iter().chain(&v).copied().collect();
        let mut dst = vec![0.0; src.len()];
        let copy_t = best(|| dst.copy_from_slice(black_box(&src)), budget);
        eprintln!(
            "  N = {n:>9}: library {:.3e}/s, hand loop {:.3e}/s, in-place floor {:.3e}/s ({:.2} GB/s), copy floor {:.3e}/s => library = {:.2} of the in-place floor ({:.2} of the copy floor), {:.2} x the hand loop's time (hand loop = {:.2} of the in-place floor)",
            n / lib,
            n / hand_best,
            n / floor_t,
            96.0 * n / floor_t / 1e9,
            n / copy_t,
            floor_t / lib,
            copy_t / lib,
            lib / hand_best,
            floor_t / hand_best
        );
    }
    eprintln!("broadphase (grid build + candidate count), constant density:");
    let (mut ns, mut ts) = (Vec::new(), Vec::new());
    for &n0 in &BROAD_N {
        let scene = Scene::from_spec(room_spec(n0, true)).unwrap();
        let sys = &scene.system;
        let n = sys.particles().len();
        let contacts = sys.ball_contacts().unwrap();
        let x = sys.particles().x0().to_vec();
        let t = best(
            || {
                black_box(contacts.count_candidates(sys.particles(), &x));
            },
            budget,
        );
        eprintln!("  N = {n:>9}: {:.1} ns per particle", t / n as f64 * 1e9);
        ns.push(n as f64);
        ts.push(t);
    }
    eprintln!(
        "  log-log slope of time vs N: {:.3} (1 = O(N))",
        ode::fit::loglog_slope(&ns, &ts)
    );
    eprintln!("far field, one force evaluation:");
    for &n in &[10_000usize, 100_000] {
        let p = cloud(n, true);
        let mut out = vec![0.0; 3 * n];
        for theta in [0.3, 0.5] {
            let bh = Magnets::new(&p, 1.0, 0.01).with_theta(theta);
            let t_bh = best(|| force_of(&bh, &p, &mut out), budget);
            if n <= 10_000 {
                let direct = Magnets::new(&p, 1.0, 0.01);
                let mut exact = vec![0.0; 3 * n];
                let t_d = best(|| force_of(&direct, &p, &mut exact), budget);
                force_of(&bh, &p, &mut out);
                let (mut num, mut den) = (0.0, 0.0);
                for i in 0..n {
                    let e: f64 = (0..3)
                        .map(|k| (out[3 * i + k] - exact[3 * i + k]).powi(2))
                        .sum();
                    let f: f64 = (0..3).map(|k| exact[3 * i + k].powi(2)).sum();
                    num += e;
                    den += f;
                }
                eprintln!(
                    "  magnets N = {n}: Barnes-Hut theta = {theta} {:.3} ms vs direct {:.1} ms ({:.1}x faster), RMS relative force error {:.2e}",
                    t_bh * 1e3,
                    t_d * 1e3,
                    t_d / t_bh,
                    (num / den).sqrt()
                );
            } else {
                eprintln!(
                    "  magnets N = {n}: Barnes-Hut theta = {theta} {:.1} ms",
                    t_bh * 1e3
                );
            }
        }
        let q = cloud(n, false);
        let fl = flock();
        let t_g = best(|| force_of(&fl, &q, &mut out), budget);
        if n <= 10_000 {
            let mut exact = vec![0.0; 3 * n];
            let t_a = best(|| flock_all_pairs(&fl, &q, &mut exact), budget);
            force_of(&fl, &q, &mut out);
            let worst = out
                .iter()
                .zip(&exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "  flock N = {n}: grid {:.3} ms vs all pairs {:.1} ms ({:.1}x), largest difference {worst:.1e} N (same pairs; cutoff truncation {:.2e} N per pair)",
                t_g * 1e3,
                t_a * 1e3,
                t_a / t_g,
                fl.truncation()
            );
        } else {
            eprintln!("  flock N = {n}: grid {:.2} ms", t_g * 1e3);
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench_room, bench_broadphase, bench_far_field, summary
}
criterion_main!(benches);
