//! Benchmarks of the mechanical steppers on a stiff 2-D mass–spring grid
//! (`ode::mechanical::systems::SpringGrid`: n×n particles, total mass 1,
//! structural and shear springs k = 10⁴ with dampers c = 1 along them, top
//! row pinned, gravity 9.81), n = 64 and 128.
//!
//! Group `newmark_grid`: `lecture_newmark` (implicit velocity half-steps, CG)
//! against `central_difference` (β = 0, γ = ½; with damping its aₙ₊₁ solve
//! is one CG solve too), each at 0.9 × its own largest stable Δt. That Δt is
//! found before timing by bisection on Δt for bounded energy over 100 steps
//! from rest; the bench prints it, with CG iterations per step, so the time
//! to simulate one second is (time per step) × (1/Δt).
//!
//! Group `newmark_floor`: `central_difference` on the undamped grid (its
//! explicit path, one force evaluation per step) against a hand-written
//! velocity-Verlet loop over the same force function, the floor.

use criterion::{Criterion, criterion_group, criterion_main};
use ode::mechanical::systems::SpringGrid;
use ode::mechanical::{LectureNewmark, MechStepper, MechanicalSystem, Newmark};
use ode::{OdeError, StepStats};
use std::hint::black_box;
use std::time::Duration;

const K: f64 = 1e4;
const C: f64 = 1.0;
const G: f64 = 9.81;

fn grid(n: usize, c: f64) -> SpringGrid {
    SpringGrid::new(n, 1.0, K, c, G)
}

/// `true` if `steps` steps at `dt` from rest keep the spring + kinetic
/// energy below 100× the gravitational energy scale (M g · 1 m).
fn stable(s: &mut dyn MechStepper<SpringGrid>, g: &SpringGrid, dt: f64, steps: usize) -> bool {
    let (mut x, mut v) = g.rest_state();
    s.reset();
    for k in 0..steps {
        match s.step(g, k as f64 * dt, dt, &mut x, &mut v) {
            Ok(_) => {}
            Err(OdeError::NonFinite { .. })
            | Err(OdeError::Linear { .. })
            | Err(OdeError::NewtonDiverged { .. })
            | Err(OdeError::NewtonNotConverged { .. }) => return false,
            Err(e) => panic!("{e}"),
        }
    }
    g.energy(&x, &v) < 100.0 * G
}

/// Largest stable Δt: doubling from 0.5/ω_max (ω_max the Gershgorin bound,
/// so central difference is stable there), then bisection to 3 % on Δt.
/// 100 steps per trial suffice: 3 % beyond the boundary the spectral radius
/// is ≳ 1.3 (eigenvalues leave the unit circle like √ε), a growth ≳ 10¹¹.
fn largest_stable_dt(s: &mut dyn MechStepper<SpringGrid>, g: &SpringGrid) -> f64 {
    let steps = 100;
    let mut lo = 0.5 / g.omega_max_bound();
    assert!(stable(s, g, lo, steps), "{} unstable at {lo}", s.id());
    let mut hi = 2.0 * lo;
    while stable(s, g, hi, steps) {
        lo = hi;
        hi *= 2.0;
        assert!(hi < 1.0, "{} stable up to Δt = 1", s.id());
    }
    while hi / lo > 1.03 {
        let mid = (lo * hi).sqrt();
        if stable(s, g, mid, steps) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Average work per step over `steps` steps at `dt` from rest.
fn work(s: &mut dyn MechStepper<SpringGrid>, g: &SpringGrid, dt: f64, steps: usize) -> StepStats {
    let (mut x, mut v) = g.rest_state();
    s.reset();
    let mut tot = StepStats::default();
    for k in 0..steps {
        tot += s.step(g, k as f64 * dt, dt, &mut x, &mut v).unwrap();
    }
    tot
}

/// Everything a timed case needs, built on first use so that a criterion
/// filter that skips the case also skips its stability search.
struct Case {
    stepper: Box<dyn MechStepper<SpringGrid>>,
    dt: f64,
    x: Vec<f64>,
    v: Vec<f64>,
    t: f64,
}

fn prepare(id: &str, g: &SpringGrid) -> Case {
    let dof = g.dof();
    let mut s: Box<dyn MechStepper<SpringGrid>> = match id {
        "lecture_newmark" => Box::new(LectureNewmark::new(dof)),
        _ => Box::new(Newmark::central_difference(dof)),
    };
    let n = g.side();
    let dt_max = largest_stable_dt(s.as_mut(), g);
    let dt = 0.9 * dt_max;
    let w = work(s.as_mut(), g, dt, 50);
    println!(
        "{id}/{n}: largest stable dt {dt_max:.4e} (Gershgorin 2/omega_max bound {:.4e}); \
         timed at dt {dt:.4e} = {:.0} steps per simulated second; per step: {:.1} CG iterations, \
         {:.2} linear solves, {:.1} force evaluations",
        2.0 / g.omega_max_bound(),
        1.0 / dt,
        w.cg_iters as f64 / 50.0,
        w.linear_solves as f64 / 50.0,
        w.rhs_evals as f64 / 50.0,
    );
    let (x, v) = g.rest_state();
    s.reset();
    Case {
        stepper: s,
        dt,
        x,
        v,
        t: 0.0,
    }
}

fn newmark_grid(c: &mut Criterion) {
    let mut group = c.benchmark_group("newmark_grid");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for n in [64usize, 128] {
        let g = grid(n, C);
        for id in ["lecture_newmark", "central_difference"] {
            let mut case: Option<Case> = None;
            group.bench_function(format!("{id}/{n}"), |b| {
                let c = case.get_or_insert_with(|| prepare(id, &g));
                b.iter(|| {
                    c.stepper
                        .step(black_box(&g), c.t, c.dt, &mut c.x, &mut c.v)
                        .unwrap();
                    c.t += c.dt;
                })
            });
        }
    }
    group.finish();
}

/// Hand-written velocity Verlet (kick–drift–kick) on the same force, pinned
/// row skipped: the floor for one explicit step.
struct Verlet {
    f: Vec<f64>,
}

impl Verlet {
    fn step(&mut self, g: &SpringGrid, t: f64, dt: f64, x: &mut [f64], v: &mut [f64]) {
        let w = g.inv_mass();
        for i in 0..x.len() {
            v[i] += 0.5 * dt * w[i] * self.f[i];
            x[i] += dt * v[i];
        }
        g.force(t + dt, x, v, &mut self.f);
        for i in 0..x.len() {
            v[i] += 0.5 * dt * w[i] * self.f[i];
        }
    }
}

fn newmark_floor(c: &mut Criterion) {
    let mut group = c.benchmark_group("newmark_floor");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(2));
    for n in [64usize, 128] {
        let g = grid(n, 0.0);
        let dt = 1.0 / g.omega_max_bound();
        let mut s = Newmark::central_difference(g.dof());
        let (mut x, mut v) = g.rest_state();
        let mut t = 0.0;
        group.bench_function(format!("central_difference/{n}"), |b| {
            b.iter(|| {
                MechStepper::<SpringGrid>::step(&mut s, black_box(&g), t, dt, &mut x, &mut v)
                    .unwrap();
                t += dt;
            })
        });
        let (mut x, mut v) = g.rest_state();
        let mut f = vec![0.0; g.dof()];
        g.force(0.0, &x, &v, &mut f);
        let mut h = Verlet { f };
        let mut t = 0.0;
        group.bench_function(format!("hand_verlet/{n}"), |b| {
            b.iter(|| {
                h.step(black_box(&g), t, dt, &mut x, &mut v);
                t += dt;
            })
        });
    }
    group.finish();
}

criterion_group!(benches, newmark_grid, newmark_floor);
criterion_main!(benches);
