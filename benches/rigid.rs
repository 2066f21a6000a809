//! Rigid bodies: odelab's `rigid` beside rapier (`rapier3d-f64`, double
//! precision) on the same `stack` and `tumbling_boxes` scenes
//! (`crates/rigid/scenes/`): bodies, masses, shapes, materials, gravity,
//! Δt = 1/60 s, walls as static boxes for rapier.
//!
//! Printed before criterion's timings, measured in this run:
//! - **stack resting**: largest displacement of any of the five cubes over
//!   10 s (the study's check 5, no ball), for both engines;
//! - **tumbling energy**: the largest total energy over the run relative to
//!   the initial one (an engine must not create energy; ≤ 1), and the
//!   kinetic energy left after 6 s (settling; odelab's includes the
//!   half kick gΔt/2 its state holds for every body at rest);
//! - **time per step**: the median over 7 repeats of a whole run (stack
//!   10 s = 600 steps, tumbling_boxes 6 s = 360 steps) from the initial
//!   state, setup included on both sides, and the ratio odelab / rapier;
//!   criterion times the same whole runs (`rigid_run/...`).
//!
//! Setup differences, stated: rapier has one friction coefficient (it gets
//! μ_k; the stack uses μ_s = μ_k = 0.5), its default solver (4 iterations,
//! soft constraints, warm start), sleeping off (odelab has none, so both do
//! the work of every step), default combine rule (average, as odelab's
//! body–body rule). odelab runs `symplectic_splitting` with its defaults
//! (up to 60 Gauss–Seidel sweeps, stopping at tolerance 10⁻⁵, warm start,
//! 10 projection sweeps). `tumbling_boxes` runs without its air drag on
//! both sides (rapier has no twin of it), for the energy figure and the
//! timings alike: both engines step the same scene.
//!
//! Keep runs short: `cargo bench --bench rigid -- --warm-up-time 1
//! --measurement-time 2`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use rapier3d_f64::prelude::*;
use rigid::body::{BodyShape, X, quat, v3};
use rigid::scene::Scene;

fn load(name: &str) -> Scene {
    Scene::load(rigid::study::scene_path(name)).unwrap()
}

/// The stack of the study's check 5: the scene without its ball.
fn stack_only() -> Scene {
    let mut s = load("stack");
    s.spec.bodies.truncate(5);
    Scene::from_spec(s.spec).unwrap()
}

fn dv(a: [f64; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// The rapier world of an odelab scene (initial state y0).
fn rapier_world(scene: &Scene) -> (PhysicsWorld, Vec<RigidBodyHandle>) {
    let mut w = PhysicsWorld::new();
    w.gravity = dv(scene.spec.forces.gravity.unwrap_or([0.0; 3]));
    w.integration_parameters.dt = scene.spec.dt;
    let y = &scene.y0;
    let mut handles = Vec::new();
    for (i, b) in scene.system.bodies.iter().enumerate() {
        let q = quat(y, i);
        let rot = Rotation::from_xyzw(q[1], q[2], q[3], q[0]);
        let (v, om) = b.velocities(i, 0.0, y);
        let body = RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(dv(v3(y, i, X)), rot))
            .linvel(dv(v))
            .angvel(dv(om))
            .can_sleep(false)
            .build();
        let shape = match &b.shape {
            BodyShape::Box { half_extents: h } => ColliderBuilder::cuboid(h[0], h[1], h[2]),
            BodyShape::Sphere { radius } => ColliderBuilder::ball(*radius),
            BodyShape::Convex(m) => {
                let pts: Vec<Vector> = m.vertices.iter().map(|p| dv(*p)).collect();
                ColliderBuilder::convex_hull(&pts).unwrap()
            }
            BodyShape::Point { radius } => ColliderBuilder::ball(radius.max(1e-3)),
        };
        let c = shape
            .mass(b.mass)
            .restitution(b.material.restitution)
            .friction(b.material.kinetic_friction);
        let (h, _) = w.insert(body, c);
        handles.push(h);
    }
    for c in &scene.system.colliders {
        let m = &c.material;
        let wall = |centre: [f64; 3], half: [f64; 3]| {
            ColliderBuilder::cuboid(half[0], half[1], half[2])
                .translation(dv(centre))
                .restitution(m.restitution)
                .friction(m.kinetic_friction)
        };
        match (&c.shape, c.side) {
            (particles::Shape::Plane { point, normal }, _) => {
                // The scenes' floors are horizontal planes.
                assert!(normal[1] > 0.999, "bench floors are horizontal");
                w.insert_collider(
                    wall([point[0], point[1] - 1.0, point[2]], [100.0, 1.0, 100.0]),
                    None,
                );
            }
            (particles::Shape::Box { min, max }, particles::Side::Inside) => {
                let t = 1.0;
                let c0 = [
                    (min[0] + max[0]) / 2.0,
                    (min[1] + max[1]) / 2.0,
                    (min[2] + max[2]) / 2.0,
                ];
                let h = [
                    (max[0] - min[0]) / 2.0 + t,
                    (max[1] - min[1]) / 2.0 + t,
                    (max[2] - min[2]) / 2.0 + t,
                ];
                for axis in 0..3 {
                    for (s, face) in [(-1.0, min[axis]), (1.0, max[axis])] {
                        let mut centre = c0;
                        centre[axis] = face + s * t;
                        let mut half = h;
                        half[axis] = t;
                        w.insert_collider(wall(centre, half), None);
                    }
                }
            }
            _ => panic!("bench scenes use floors and rooms only"),
        }
    }
    (w, handles)
}

fn rapier_energy(w: &PhysicsWorld, hs: &[RigidBodyHandle]) -> (f64, f64) {
    let mut ke = 0.0;
    let mut pe = 0.0;
    for h in hs {
        let b = &w.bodies[*h];
        ke += b.kinetic_energy();
        pe -= b.mass() * w.gravity.dot(b.translation());
    }
    (ke, pe)
}

fn stack_drifts() -> (f64, f64) {
    let scene = stack_only();
    let start = scene.y0.clone();
    let steps = (10.0 / scene.spec.dt).round() as usize;
    let mut sim = scene.simulation().unwrap();
    let mut ours: f64 = 0.0;
    for _ in 0..steps {
        sim.step().unwrap();
        for i in 0..5 {
            ours = ours.max(rigid::math::norm(rigid::math::sub(
                v3(sim.state(), i, X),
                v3(&start, i, X),
            )));
        }
    }
    let (mut w, hs) = rapier_world(&scene);
    let mut theirs: f64 = 0.0;
    for _ in 0..steps {
        w.step();
        for (i, h) in hs.iter().enumerate() {
            let p = w.bodies[*h].translation();
            let x0 = v3(&start, i, X);
            theirs = theirs.max(
                ((p.x - x0[0]).powi(2) + (p.y - x0[1]).powi(2) + (p.z - x0[2]).powi(2)).sqrt(),
            );
        }
    }
    (ours, theirs)
}

/// Σ ½m(gΔt/2)² over the dynamic bodies: the splitting's state holds P
/// after the step's closing half kick, so a body at rest on a floor
/// carries v = gΔt/2 in it.
fn half_kick_energy(scene: &Scene) -> f64 {
    let g = scene.spec.forces.gravity.map_or(0.0, rigid::math::norm);
    scene
        .system
        .bodies
        .iter()
        .filter(|b| b.is_dynamic() && b.inv_mass > 0.0)
        .map(|b| 0.5 / b.inv_mass * (0.5 * g * scene.spec.dt).powi(2))
        .sum()
}

/// (max total energy / initial, kinetic energy at the end) for both.
fn tumbling_energy() -> ((f64, f64), (f64, f64)) {
    let scene = tumbling_no_drag();
    let mut sim = scene.simulation().unwrap();
    let steps = (scene.spec.t_end / scene.spec.dt).round() as usize;
    let e0 = sim.invariants().total;
    let mut emax = e0;
    for _ in 0..steps {
        sim.step().unwrap();
        emax = emax.max(sim.invariants().total);
    }
    let ours = (emax / e0, sim.invariants().kinetic);
    let (mut w, hs) = rapier_world(&scene);
    let (k0, p0) = rapier_energy(&w, &hs);
    let mut rmax = k0 + p0;
    for _ in 0..steps {
        w.step();
        let (k, p) = rapier_energy(&w, &hs);
        rmax = rmax.max(k + p);
    }
    let theirs = (rmax / (k0 + p0), rapier_energy(&w, &hs).0);
    (ours, theirs)
}

fn median_step_time(mut run: impl FnMut() -> usize) -> f64 {
    let mut t: Vec<f64> = (0..7)
        .map(|_| {
            let t0 = Instant::now();
            let n = run();
            t0.elapsed().as_secs_f64() / n as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn figures(_: &mut Criterion) {
    let (ours, theirs) = stack_drifts();
    eprintln!(
        "stack (5 cubes, 10 s, dt = 1/60): max displacement odelab {ours:.3e} m, rapier {theirs:.3e} m, ratio {:.2}",
        ours / theirs
    );
    let (o, r) = tumbling_energy();
    eprintln!(
        "tumbling_boxes (no drag, 6 s): max E/E0 odelab {:.6}, rapier {:.6}; kinetic energy left odelab {:.3e} J (of which up to {:.3e} J is the splitting's half kick gΔt/2 held by bodies at rest), rapier {:.3e} J",
        o.0,
        r.0,
        o.1,
        half_kick_energy(&tumbling_no_drag()),
        r.1
    );
    for name in ["stack", "tumbling_boxes"] {
        let scene = run_scene(name);
        let n = steps(&scene);
        let ours = median_step_time(|| {
            let mut sim = scene.simulation().unwrap();
            for _ in 0..n {
                sim.step().unwrap();
            }
            black_box(sim.state());
            n
        });
        let theirs = median_step_time(|| {
            let (mut w, _) = rapier_world(&scene);
            for _ in 0..n {
                w.step();
            }
            black_box(&w.bodies);
            n
        });
        eprintln!(
            "{name}: time per step odelab {:.1} us, rapier {:.1} us, ratio odelab/rapier {:.2} (median of 7 whole runs of {n} steps, setup included on both sides)",
            ours * 1e6,
            theirs * 1e6,
            ours / theirs
        );
    }
}

/// The timed scenes: the stack of check 5 over 10 s, `tumbling_boxes`
/// without drag (the scene of the energy figure).
fn run_scene(name: &str) -> Scene {
    if name == "stack" {
        let mut s = stack_only();
        s.spec.t_end = 10.0;
        s
    } else {
        tumbling_no_drag()
    }
}

/// `tumbling_boxes` without its air drag, which has no rapier twin.
fn tumbling_no_drag() -> Scene {
    let mut spec = load("tumbling_boxes").spec;
    spec.forces.drag = None;
    Scene::from_spec(spec).unwrap()
}

fn steps(scene: &Scene) -> usize {
    (scene.spec.t_end / scene.spec.dt).round() as usize
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("rigid_run");
    g.sample_size(10);
    for name in ["stack", "tumbling_boxes"] {
        let scene = run_scene(name);
        let n = steps(&scene);
        g.bench_function(BenchmarkId::new("odelab_splitting", name), |b| {
            b.iter_batched(
                || scene.simulation().unwrap(),
                |mut sim| {
                    for _ in 0..n {
                        sim.step().unwrap();
                    }
                    black_box(sim.state()[0])
                },
                BatchSize::SmallInput,
            )
        });
        g.bench_function(BenchmarkId::new("rapier", name), |b| {
            b.iter_batched(
                || rapier_world(&scene).0,
                |mut w| {
                    for _ in 0..n {
                        w.step();
                    }
                    black_box(w.bodies.len())
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = figures, bench_step
}
criterion_main!(benches);
