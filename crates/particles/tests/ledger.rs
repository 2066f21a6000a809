//! The energy ledger against closed forms: what collisions, friction, drag,
//! dampers, wind and moving bodies exchange, and the budget
//! E(t) + dissipated − fed in = E(0) + residual with residual → 0 as Δt → 0.

use ode::fit::loglog_slope as slope;
use particles::{
    Collider, Drag, Field, Gravity, Material, ParticleSystem, Particles, Path, Scene, Shape, Side,
    Simulation, Spring, Springs, Wind,
};

const G: f64 = 9.81;

fn floor(c_r: f64) -> Collider {
    Collider::new(
        Shape::Plane {
            point: [0.0; 3],
            normal: [0.0, 1.0, 0.0],
        },
        Side::Outside,
        Material {
            restitution: c_r,
            static_friction: 0.0,
            kinetic_friction: 0.0,
        },
    )
}

/// Collision losses booked at each of the first `n` bounces of a ball
/// dropped from h₀.
fn bounce_losses(e: f64, h0: f64, dt: f64, n: usize) -> Vec<f64> {
    let mut p = Particles::new();
    p.push_dynamic(2.0, [0.0, h0, 0.0], [0.0; 3]);
    let sys = ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]),)).with_collider(floor(e));
    let mut sim = Simulation::new(sys, "central_difference", dt).unwrap();
    let mut out = Vec::new();
    let mut before = 0.0;
    while out.len() < n && sim.t() < 10.0 {
        sim.step().unwrap();
        let now = sim.ledger().collisions;
        if now > before {
            out.push(now - before);
            before = now;
        }
    }
    out
}

#[test]
fn a_bounce_loses_one_minus_c_r_squared_of_the_normal_kinetic_energy() {
    // Impact k at speed √(2gh₀) eᵏ: loss ½m(1 − e²)·2gh₀e^{2k} = m g h₀ (1 − e²) e^{2k}.
    let (e, h0, m) = (0.6, 1.0, 2.0);
    let dts = [2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4];
    let mut errs = Vec::new();
    for &dt in &dts {
        let l = bounce_losses(e, h0, dt, 3);
        assert_eq!(l.len(), 3);
        let mut err: f64 = 0.0;
        for (k, lk) in l.iter().enumerate() {
            let exact = m * G * h0 * (1.0 - e * e) * e.powi(2 * k as i32);
            err = err.max((lk - exact).abs() / exact);
        }
        errs.push(err);
        // Consecutive impacts: the speed falls by e, the loss by e².
        for k in 1..3 {
            assert!((l[k] / l[k - 1] - e * e).abs() < 20.0 * dt, "{l:?}");
        }
    }
    assert!(errs[4] < 2e-3, "{errs:?}");
    assert!(slope(&dts, &errs) > 0.8, "{errs:?}");
}

fn drag_run(id: &str, dt: f64) -> (f64, f64, f64) {
    let (m, k, v0, t) = (2.0, 0.7, 3.0, 2.0);
    let mut p = Particles::new();
    p.push_dynamic(m, [0.0; 3], [v0, 0.0, 0.0]);
    let sys = ParticleSystem::new(p, (Drag { k, air: vec![] },));
    let mut sim = Simulation::new(sys, id, dt).unwrap();
    let r = sim.run(t, 100, |_, _, _| {}).unwrap();
    let exact = 0.5 * m * v0 * v0 * (1.0 - (-2.0 * k * t / m).exp());
    let last = r.samples.last().unwrap();
    (last.ledger.drag, exact, r.energy.residual)
}

#[test]
fn drag_dissipates_the_kinetic_energy_linear_drag_takes_away() {
    // m v' = −k v: v = v₀e^{−kt/m}, so the dissipated ∫k v² dt is
    // ½ m v₀² (1 − e^{−2kt/m}); the budget residual vanishes at the
    // scheme's order (trapezoidal quadrature is second order).
    let dts = [0.04, 0.02, 0.01, 0.005, 0.0025];
    for (id, order) in [
        ("symplectic_euler", 1.0),
        ("rk4", 2.0),
        ("lecture_newmark", 1.0),
    ] {
        let (mut e_drag, mut e_res) = (Vec::new(), Vec::new());
        for &dt in &dts {
            let (d, exact, res) = drag_run(id, dt);
            e_drag.push((d - exact).abs() / exact);
            e_res.push(res.abs() / exact);
        }
        assert!(e_drag[4] < 0.01, "{id}: {e_drag:?}");
        let (sd, sr) = (slope(&dts, &e_drag), slope(&dts, &e_res));
        assert!(sd > 0.9 * order, "{id}: drag error slope {sd}, {e_drag:?}");
        assert!(sr > 0.9 * order, "{id}: residual slope {sr}, {e_res:?}");
    }
}

#[test]
fn a_moving_floor_does_the_work_the_ball_gains_plus_what_it_loses_in_the_floor_frame() {
    // Floor rising at w = 1 m/s hits a unit mass at rest, c_R = 0.5:
    // v = u_b − c_R(u_a − u_b) = 1.5, so ΔK = 1.125; in the floor's frame
    // V = −1 → 0.5 loses ½(1 − 0.25) = 0.375; the floor did w·(V' − V) = 1.5.
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0, 0.05, 0.0], [0.0; 3]);
    let c = floor(0.5).moving(Path::Line {
        start: [0.0; 3],
        velocity: [0.0, 1.0, 0.0],
    });
    let sys = ParticleSystem::new(p, ()).with_collider(c);
    let mut sim = Simulation::new(sys, "symplectic_euler", 1e-3).unwrap();
    let r = sim.run(0.2, 10, |_, _, _| {}).unwrap();
    let l = r.energy.ledger;
    assert!((l.kinematic_work - 1.5).abs() < 1e-12, "{l:?}");
    assert!((l.collisions - 0.375).abs() < 1e-12, "{l:?}");
    assert!(r.energy.residual.abs() < 1e-12, "{:?}", r.energy);
}

#[test]
fn wind_feeds_in_the_work_of_its_force() {
    // A constant force F from rest: K(t) = F²t²/(2m) is all fed in.
    let (m, f, t) = (0.5, [0.3, -0.2, 0.1], 1.5);
    let mut p = Particles::new();
    p.push_dynamic(m, [0.0; 3], [0.0; 3]);
    let sys = ParticleSystem::new(
        p,
        (Wind {
            fields: vec![Field::Uniform { value: f }],
        },),
    );
    for id in ["symplectic_euler", "rk4"] {
        let mut sim = Simulation::new(sys.clone(), id, 1e-3).unwrap();
        let r = sim.run(t, 100, |_, _, _| {}).unwrap();
        let ff: f64 = f.iter().map(|c| c * c).sum();
        let exact = ff * t * t / (2.0 * m);
        let w = r.energy.ledger.external_work;
        assert!((w - exact).abs() < 1e-3 * exact, "{id}: {w} vs {exact}");
        assert!(r.energy.relative_residual < 1e-3, "{id}: {:?}", r.energy);
    }
}

#[test]
fn a_damped_spring_loses_to_its_damper_what_the_oscillator_loses() {
    let mut p = Particles::new();
    p.push_kinematic(Path::Static { at: [0.0; 3] });
    p.push_dynamic(1.0, [1.3, 0.0, 0.0], [0.0; 3]);
    let s = Springs(vec![Spring {
        a: 0,
        b: 1,
        k: 40.0,
        kd: 0.8,
        rest: 1.0,
    }]);
    let dts = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4];
    for (id, order) in [
        ("rk4", 2.0),
        ("average_acceleration", 2.0),
        ("symplectic_euler", 1.0),
    ] {
        let mut res = Vec::new();
        for &dt in &dts {
            let sys = ParticleSystem::new(p.clone(), (s.clone(),));
            let mut sim = Simulation::new(sys, id, dt).unwrap();
            let r = sim.run(3.0, 50, |_, _, _| {}).unwrap();
            // Most of the initial ½k·0.3² = 1.8 J went to the damper.
            assert!(r.energy.ledger.damping > 1.0, "{id}: {:?}", r.energy);
            res.push(r.energy.max_abs_residual);
        }
        let sl = slope(&dts, &res);
        assert!(sl > 0.9 * order, "{id}: residual slope {sl}, {res:?}");
    }
}

#[test]
fn a_kinematic_particle_pulling_a_spring_feeds_in_its_work() {
    // The anchor moves at constant speed along x and drags the particle
    // behind it through a damped spring: the anchor's work −F·u must equal
    // the change of E plus the damper's loss, to rk4's order.
    let mut p = Particles::new();
    p.push_kinematic(Path::Line {
        start: [0.0; 3],
        velocity: [0.5, 0.0, 0.0],
    });
    p.push_dynamic(1.0, [1.0, 0.0, 0.0], [0.0; 3]);
    let s = Springs(vec![Spring {
        a: 0,
        b: 1,
        k: 20.0,
        kd: 0.5,
        rest: 1.0,
    }]);
    let mut res = Vec::new();
    let dts = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4];
    for &dt in &dts {
        let sys = ParticleSystem::new(p.clone(), (s.clone(),));
        let mut sim = Simulation::new(sys, "rk4", dt).unwrap();
        let r = sim.run(4.0, 50, |_, _, _| {}).unwrap();
        assert!(r.energy.ledger.kinematic_work > 0.1, "{:?}", r.energy);
        res.push(r.energy.max_abs_residual / r.energy.scale);
    }
    assert!(res[4] < 1e-5, "{res:?}");
    assert!(slope(&dts, &res) > 1.8, "{res:?}");
}

#[test]
fn the_room_budget_closes_as_dt_shrinks() {
    // Gravity, drag, restitution and friction at the walls, ball–ball
    // collisions: every loss is booked, so what remains is the integrator's
    // and the projection's error, O(Δt) for symplectic Euler.
    let path = format!("{}/scenes/room.json", env!("CARGO_MANIFEST_DIR"));
    let base = Scene::load(path).unwrap().spec;
    let dts = [4e-3, 2e-3, 1e-3, 5e-4];
    let mut rel = Vec::new();
    for &dt in &dts {
        let mut spec = base.clone();
        spec.dt = dt;
        spec.t_end = 0.6;
        spec.lattices[0].counts = [5, 5, 4];
        let mut sim = Scene::from_spec(spec).unwrap().into_simulation().unwrap();
        let r = sim.run(0.6, 20, |_, _, _| {}).unwrap();
        let l = r.energy.ledger;
        assert!(
            l.collisions > 0.0 && l.friction > 0.0 && l.drag > 0.0,
            "{l:?}"
        );
        rel.push(r.energy.relative_residual);
    }
    assert!(rel[3] < 0.02, "{rel:?}");
    assert!(slope(&dts, &rel) > 0.7, "{rel:?}");
}

/// Particles an emitter gives birth to at t₀ are part of E(0): the budget
/// starts at zero residual with nothing booked as emitted, and the
/// residual after that is the integrator's error only, so it shrinks in
/// proportion to Δt (symplectic Euler under gravity: the ledger's only
/// entries are the births, each carrying exactly the energy it adds).
#[test]
fn births_at_the_start_are_in_e0_and_later_births_are_booked_exactly() {
    let run = |dt: f64| {
        let json = format!(
            r#"{{ "name": "e", "integrator": "symplectic_euler", "dt": {dt}, "t_end": 0.5,
                 "emitters": [ {{ "position": [0.0, 1.0, 0.0], "direction": [0.0, 1.0, 0.0],
                   "spread": 0.3, "speed": 3.0, "rate": 200.0, "lifetime": 10.0,
                   "mass": 0.01, "radius": 0.01, "seed": 3 }} ],
                 "forces": {{ "gravity": [0.0, -9.81, 0.0] }} }}"#
        );
        let sc = Scene::from_json(&json).unwrap();
        let mut sim = sc.simulation().unwrap();
        let i0 = sim.invariants();
        assert!(i0.total > 0.0, "no particle born at t0");
        assert_eq!(i0.ledger.emitted, 0.0);
        assert_eq!(i0.residual, 0.0);
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        while sim.t() < 0.5 - 1e-12 {
            sim.step().unwrap();
            let i = sim.invariants();
            worst = worst.max(i.residual.abs());
            scale = scale.max(i.total.abs() + i.ledger.emitted.abs());
        }
        worst / scale
    };
    let (a, b) = (run(2e-3), run(5e-4));
    assert!(a < 1e-2, "residual {a} of the scale at dt = 2e-3");
    assert!(b < 0.4 * a, "residual {a} -> {b}: not O(dt)");
}
