//! The shipped scenes run and do what their descriptions say; resting,
//! moving-collider and coupling behaviour measured against what physics
//! requires.

use rigid::body::{X, quat, v3};
use rigid::math::{mv, norm, rotation};
use rigid::scene::Scene;
use rigid::study::{SCENES, scene_path};

fn load(name: &str) -> Scene {
    Scene::load(scene_path(name)).unwrap()
}

#[test]
fn every_scene_runs_and_stays_finite_and_inside_its_room() {
    for name in SCENES {
        let s = load(name);
        let mut sim = s.simulation().unwrap();
        let t_end = s.spec.t_end.min(3.0);
        let report = sim.run(t_end, 10, |_, _| {}).unwrap();
        assert!(report.steps > 0, "{name}");
        for inv in &report.samples {
            assert!(inv.total.is_finite(), "{name}");
            // Penetration is bounded by what a step can bring (≤ 5 cm at
            // the scenes' speeds and steps) and is projected away.
            assert!(inv.penetration < 0.06, "{name}: {}", inv.penetration);
        }
        if name == "tumbling_boxes" {
            for i in 0..s.system.bodies.len() {
                let x = v3(sim.state(), i, X);
                assert!(
                    x[0].abs() < 2.0 && x[1] > 0.0 && x[1] < 3.0 && x[2].abs() < 1.5,
                    "{name}: body {i} at {x:?}"
                );
            }
        }
    }
}

#[test]
fn the_die_comes_to_rest_on_a_face() {
    let s = load("dice");
    let mut sim = s.simulation().unwrap();
    sim.run(s.spec.t_end, 100, |_, _| {}).unwrap();
    let (x, q, v, w) = sim.body_state(0);
    let r = rotation(q);
    // One body axis is vertical, and the centre is half an edge up.
    let up = (0..3).map(|k| r[1][k].abs()).fold(0.0, f64::max);
    assert!(up > 1.0 - 1e-6, "tilted: {up}");
    assert!((x[1] - 0.05).abs() < 2e-4, "height {}", x[1]);
    // At rest: the velocity left is the half kick g Δt/2 of the splitting.
    assert!(
        norm(v) <= 9.81 * s.spec.dt / 2.0 + 1e-9 && norm(w) < 1e-9,
        "v {v:?} w {w:?}"
    );
}

#[test]
fn the_t_handle_flips_and_keeps_its_energy_and_angular_momentum() {
    let s = load("t_handle");
    let mut sim = s.simulation().unwrap();
    let e0 = sim.invariants();
    // The spin axis is the handle, the principal axis of the middle moment.
    let b = &s.system.bodies[0];
    let mid = (0..3)
        .find(|&k| b.moments[k] > 0.005 && b.moments[k] < 0.013)
        .unwrap();
    let spin = |sim: &rigid::Simulation<_>| {
        let (_, q, _, w) = sim.body_state(0);
        rigid::math::mtv(&rotation(q), w)[mid]
    };
    let s0 = spin(&sim);
    let mut flipped = false;
    sim.run(s.spec.t_end, 1000, |_, _| {}).unwrap();
    let mut sim2 = s.simulation().unwrap();
    for _ in 0..(s.spec.t_end / s.spec.dt) as usize {
        sim2.step().unwrap();
        flipped |= spin(&sim2) * s0 < -0.9 * s0 * s0;
    }
    assert!(flipped, "never spun the other way round");
    let e1 = sim.invariants();
    assert!(((e1.kinetic - e0.kinetic) / e0.kinetic).abs() < 1e-6);
    for k in 0..3 {
        assert!((e1.angular_momentum[k] - e0.angular_momentum[k]).abs() < 1e-14);
    }
}

#[test]
fn a_box_at_rest_stays_put_and_a_moving_floor_carries_it() {
    let json = |path: &str| {
        format!(
            r#"{{ "name": "rest", "integrator": "symplectic_splitting", "dt": 0.01, "t_end": 5,
                 "bodies": [ {{ "shape": {{ "box": {{ "half_extents": [0.5, 0.25, 0.5] }} }}, "mass": 2,
                               "position": [0, 0.25, 0] }} ],
                 "forces": {{ "gravity": [0, -9.81, 0] }},
                 "colliders": [ {{ "shape": {{ "plane": {{ "point": [0, 0, 0], "normal": [0, 1, 0] }} }},
                                  "restitution": 0.5, "static_friction": 0.6, "kinetic_friction": 0.4 {path} }} ] }}"#
        )
    };
    let s = Scene::from_json(&json("")).unwrap();
    let mut sim = s.simulation().unwrap();
    let mut worst: f64 = 0.0;
    sim.run(5.0, 100, |_, y| {
        worst = worst.max(norm(rigid::math::sub(v3(y, 0, X), [0.0, 0.25, 0.0])))
    })
    .unwrap();
    // Restitution 0.5 and gravity, yet no bounce: resting contact.
    assert!(worst < 1e-4, "moved {worst} m");
    // A floor sliding at 1 m/s: static friction drags the box along with
    // it (a plane moves along itself; its velocity is the contact's).
    let s = Scene::from_json(&json(
        r#", "path": { "line": { "start": [0, 0, 0], "velocity": [1, 0, 0] } }"#,
    ))
    .unwrap();
    let mut sim = s.simulation().unwrap();
    sim.run(2.0, 100, |_, _| {}).unwrap();
    let (_, _, v, w) = sim.body_state(0);
    assert!(
        (v[0] - 1.0).abs() < 1e-6 && norm(w) < 1e-6,
        "v {v:?} w {w:?}"
    );
}

#[test]
fn a_spring_ties_a_body_point_to_a_particle_with_equal_and_opposite_forces() {
    // No gravity, no colliders: a box and a particle joined by a spring
    // from a box corner. Total momentum and angular momentum are conserved
    // (internal forces), and the splitting keeps the energy bounded.
    let s = Scene::from_json(
        r#"{ "name": "tie", "integrator": "symplectic_splitting", "dt": 0.001, "t_end": 10,
             "bodies": [ { "shape": { "box": { "half_extents": [0.2, 0.1, 0.3] } }, "mass": 2, "position": [0, 0, 0],
                           "velocity": [0.1, 0, 0], "angular_velocity": [0, 0.5, 0.2] } ],
             "particles": [ { "position": [1.5, 0.3, 0], "mass": 0.5, "velocity": [0, 0.4, 0] } ],
             "forces": { "springs": [ { "a": 0, "point_a": [0.2, 0.1, 0.3], "b": 1, "k": 20, "rest": 1.0 } ] } }"#,
    )
    .unwrap();
    let mut sim = s.simulation().unwrap();
    let i0 = sim.invariants();
    let report = sim.run(10.0, 100, |_, _| {}).unwrap();
    for inv in &report.samples {
        for k in 0..3 {
            assert!((inv.momentum[k] - i0.momentum[k]).abs() < 1e-12);
            assert!((inv.angular_momentum[k] - i0.angular_momentum[k]).abs() < 1e-10);
        }
        assert!(
            ((inv.total - i0.total) / i0.total).abs() < 1e-3,
            "{} vs {}",
            inv.total,
            i0.total
        );
    }
    // The spring really pulled: the particle's path bent.
    let p = v3(sim.state(), 1, X);
    assert!((p[1] - (0.3 + 0.4 * 10.0)).abs() > 0.1);
    let _ = (
        quat(sim.state(), 0),
        mv(&rotation([1.0, 0.0, 0.0, 0.0]), [0.0; 3]),
    );
}

#[test]
fn a_kinematic_paddle_pushes_and_a_kick_at_a_point_spins() {
    // A kinematic box on a line path, frictionless floor: it pushes a
    // dynamic box ahead of it at its own speed (infinite mass) and is not
    // slowed down itself.
    let s = Scene::from_json(
        r#"{ "name": "push", "integrator": "symplectic_splitting", "dt": 0.005, "t_end": 2,
             "bodies": [
               { "shape": { "box": { "half_extents": [0.2, 0.2, 0.2] } },
                 "path": { "line": { "start": [-1.0, 0.2, 0], "velocity": [0.5, 0, 0] } },
                 "restitution": 0, "static_friction": 0 },
               { "shape": { "box": { "half_extents": [0.2, 0.2, 0.2] } }, "mass": 1, "position": [0, 0.2, 0],
                 "restitution": 0, "static_friction": 0, "kinetic_friction": 0 } ],
             "forces": { "gravity": [0, -9.81, 0] },
             "colliders": [ { "shape": { "plane": { "point": [0, 0, 0], "normal": [0, 1, 0] } }, "restitution": 0 } ] }"#,
    )
    .unwrap();
    let mut sim = s.simulation().unwrap();
    sim.run(2.0, 100, |_, _| {}).unwrap();
    let (xk, _, vk, _) = sim.body_state(0);
    let (xd, _, vd, _) = sim.body_state(1);
    assert!(
        (xk[0] - 0.0).abs() < 1e-12 && (vk[0] - 0.5).abs() < 1e-12,
        "the path rules: {xk:?}"
    );
    assert!(
        (vd[0] - 0.5).abs() < 1e-3 && vd[2].abs() < 1e-6,
        "pushed at the paddle's speed: {vd:?}"
    );
    assert!(
        (xd[0] - xk[0] - 0.4).abs() < 2e-3,
        "in contact, not inside: {}",
        xd[0] - xk[0]
    );

    // A 10 N push for 0.1 s at a corner of a free box (no gravity): linear
    // impulse F·T (to one step's share) and angular impulse ≈ r × F·T (the
    // corner turns by ~0.1 rad meanwhile, so to a few per cent).
    let s = Scene::from_json(
        r#"{ "name": "kick", "integrator": "symplectic_splitting", "dt": 0.001, "t_end": 0.5,
             "bodies": [ { "shape": { "box": { "half_extents": [0.5, 0.25, 0.1] } }, "mass": 2, "position": [0, 0, 0] } ],
             "forces": { "point_forces": [ { "body": 0, "point": [0.5, 0.25, 0.1], "force": [0, 0, 10], "start": 0, "end": 0.1 } ] } }"#,
    )
    .unwrap();
    let mut sim = s.simulation().unwrap();
    sim.run(0.5, 100, |_, _| {}).unwrap();
    let inv = sim.invariants();
    assert!(
        (inv.momentum[2] - 1.0).abs() <= 10.0 * 0.001,
        "{:?}",
        inv.momentum
    );
    // r × F T = (0.5, 0.25, 0.1) × (0, 0, 1) = (0.25, −0.5, 0) about the
    // centre; the centre moved only along z, so L about the origin adds
    // x × P = (0, 0, z) × (0, 0, P_z) = 0.
    let l = inv.angular_momentum;
    assert!(
        (l[0] - 0.25).abs() < 0.03 && (l[1] + 0.5).abs() < 0.03,
        "{l:?}"
    );
}

/// Warm starting recognises a contact in the next step whatever ids the
/// narrow phase gives its points: while the freshly built five-cube stack
/// settles (its first 2 s) and after, nearly every contact point (face–face
/// clipping between the cubes, corners on the floor) starts from last
/// step's impulses, and once settled the warm-started sweeps converge to
/// the tolerance far below the cap. (Keyed by parry's feature ids, 6.5 %
/// of the settling steps' points were missed, measured: 0.935 warm; by
/// place 0.995: the clipped points of coincident faces swap ids between
/// the two cubes' vertices.)
#[test]
fn stack_contacts_are_warm_started_and_converge_quickly() {
    let mut spec = load("stack").spec;
    spec.bodies.truncate(5);
    let s = Scene::from_spec(spec).unwrap();
    let mut sim = s.simulation().unwrap();
    let cap = sim.contact_params().iterations;
    let (mut settling, mut settling_warm) = (0, 0);
    let (mut steps, mut converged, mut sweeps) = (0, 0, 0);
    for k in 0..600 {
        sim.step().unwrap();
        let st = sim.contact_stats();
        assert!(st.contacts >= 20, "step {k}: {} contacts", st.contacts);
        if k == 0 {
            continue;
        }
        if k < 120 {
            settling += st.contacts;
            settling_warm += st.warm;
        } else {
            steps += 1;
            assert!(
                st.warm >= 20,
                "step {k}: {} of {} warm",
                st.warm,
                st.contacts
            );
            converged += usize::from(st.sweeps < cap);
            sweeps += st.sweeps;
        }
    }
    let share = settling_warm as f64 / settling as f64;
    assert!(
        share > 0.98,
        "{share} of the settling contacts warm-started"
    );
    assert!(
        converged as f64 >= 0.95 * steps as f64,
        "{converged} of {steps} steps converged below the cap"
    );
    let mean = sweeps as f64 / steps as f64;
    assert!(mean < 0.25 * cap as f64, "{mean} sweeps a step on average");
}
