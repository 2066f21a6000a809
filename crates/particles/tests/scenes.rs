//! The shipped scenes load and run, the cloth stays out of the sphere, and
//! every invalid field gives an error naming it.

use particles::{ParticleError, Scene, run_scene};

fn scene_path(name: &str) -> String {
    format!("{}/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_shipped_scene_loads() {
    for name in [
        "bouncing_ball",
        "room",
        "cloth",
        "magnets",
        "leaves",
        "paddle",
        "flock",
        "fountain",
    ] {
        let s = Scene::load(scene_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.spec.name, name);
        assert!(s.simulation().is_ok());
    }
}

#[test]
fn cloth_never_ends_up_inside_the_sphere() {
    let s = Scene::load(scene_path("cloth")).unwrap();
    assert_eq!(s.spec.integrator, "lecture_newmark");
    let out = run_scene(&s, None).unwrap();
    let worst_after = out
        .report
        .samples
        .iter()
        .map(|x| x.residual_penetration)
        .fold(0.0, f64::max);
    let worst_before = out
        .report
        .samples
        .iter()
        .map(|x| x.penetration)
        .fold(0.0, f64::max);
    // After each step's response every particle is projected onto the
    // surface: only round-off remains.
    assert!(worst_after < 1e-12, "residual penetration {worst_after}");
    // Before the response a particle can only have moved one step into the
    // sphere: |v| Δt with |v| below the free-fall speed √(2 g h) ≈ 4 m/s.
    assert!(
        worst_before < 4.5 * s.spec.dt,
        "penetration before response {worst_before}"
    );
    // And the cloth did reach the sphere.
    assert!(worst_before > 0.0);
}

fn base() -> serde_json::Value {
    serde_json::json!({
        "name": "t",
        "integrator": "symplectic_euler",
        "dt": 0.01,
        "t_end": 0.1,
        "particles": [
            { "position": [0.0, 1.0, 0.0], "mass": 1.0, "radius": 0.1 },
            { "position": [1.0, 1.0, 0.0], "mass": 1.0 }
        ],
        "forces": { "springs": [ { "a": 0, "b": 1, "k": 1.0, "rest": 1.0 } ] },
        "colliders": [
            { "shape": { "plane": { "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0] } }, "restitution": 0.5 }
        ]
    })
}

fn with(path: &[&str], value: serde_json::Value) -> String {
    let mut v = base();
    let mut at = &mut v;
    for key in &path[..path.len() - 1] {
        at = match key.parse::<usize>() {
            Ok(i) => &mut at[i],
            Err(_) => &mut at[*key],
        };
    }
    at[path[path.len() - 1]] = value;
    v.to_string()
}

fn out_of_range(text: &str) -> (String, &'static str) {
    match Scene::from_json(text) {
        Err(ParticleError::OutOfRange { field, allowed, .. }) => (field, allowed),
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn the_base_scene_is_valid() {
    Scene::from_json(&base().to_string()).unwrap();
}

#[test]
fn unknown_field_is_rejected_with_its_json_path() {
    let text = with(&["colliders", "0", "bounciness"], serde_json::json!(0.3));
    match Scene::from_json(&text) {
        Err(ParticleError::Parse { path, message }) => {
            assert_eq!(path, "colliders[0].bounciness");
            assert!(message.contains("bounciness"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    let text = with(&["particles", "1", "colour"], serde_json::json!(2));
    match Scene::from_json(&text) {
        Err(ParticleError::Parse { path, .. }) => assert_eq!(path, "particles[1].colour"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_positive_mass_of_a_dynamic_particle() {
    for m in [0.0, -1.0] {
        let (f, a) = out_of_range(&with(&["particles", "1", "mass"], serde_json::json!(m)));
        assert_eq!(
            (f.as_str(), a),
            ("particles[1].mass", "> 0 for a dynamic particle")
        );
    }
}

#[test]
fn restitution_outside_unit_interval() {
    for c in [-0.1, 1.5] {
        let (f, a) = out_of_range(&with(
            &["colliders", "0", "restitution"],
            serde_json::json!(c),
        ));
        assert_eq!((f.as_str(), a), ("colliders[0].restitution", "in [0, 1]"));
    }
    let mut v = base();
    v["ball_contacts"] = serde_json::json!({ "restitution": 2.0 });
    let (f, _) = out_of_range(&v.to_string());
    assert_eq!(f, "ball_contacts.restitution");
}

#[test]
fn negative_friction() {
    let (f, a) = out_of_range(&with(
        &["colliders", "0", "kinetic_friction"],
        serde_json::json!(-0.2),
    ));
    assert_eq!((f.as_str(), a), ("colliders[0].kinetic_friction", ">= 0"));
    let (f, _) = out_of_range(&with(
        &["colliders", "0", "static_friction"],
        serde_json::json!(-1),
    ));
    assert_eq!(f, "colliders[0].static_friction");
}

#[test]
fn zero_normal() {
    let text = with(
        &["colliders", "0", "shape", "plane", "normal"],
        serde_json::json!([0.0, 0.0, 0.0]),
    );
    let (f, a) = out_of_range(&text);
    assert_eq!(
        (f.as_str(), a),
        ("colliders[0].shape.plane.normal", "a non-zero vector")
    );
}

#[test]
fn non_positive_dt() {
    for dt in [0.0, -0.01] {
        let (f, a) = out_of_range(&with(&["dt"], serde_json::json!(dt)));
        assert_eq!((f.as_str(), a), ("dt", "> 0 and finite"));
    }
}

#[test]
fn spring_to_a_missing_particle() {
    let text = with(&["forces", "springs", "0", "b"], serde_json::json!(7));
    match Scene::from_json(&text) {
        Err(ParticleError::MissingParticle {
            field,
            index,
            count,
        }) => {
            assert_eq!(
                (field.as_str(), index, count),
                ("forces.springs[0].b", 7, 2)
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_integrator_id() {
    let text = with(&["integrator"], serde_json::json!("leapfrog9"));
    match Scene::from_json(&text) {
        Err(ParticleError::UnknownIntegrator { id, known }) => {
            assert_eq!(id, "leapfrog9");
            assert!(
                known.contains("lecture_newmark") && known.contains("rk4"),
                "{known}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn wrong_type_reports_its_path() {
    let text = with(&["particles", "0", "position"], serde_json::json!("up"));
    match Scene::from_json(&text) {
        Err(ParticleError::Parse { path, .. }) => assert_eq!(path, "particles[0].position"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn missing_or_non_positive_mass_in_generated_particles() {
    // A dynamic particle without a mass is as invalid as one with mass 0.
    let mut v = base();
    v["particles"][1]
        .as_object_mut()
        .unwrap()
        .remove("mass")
        .unwrap();
    let (f, a) = out_of_range(&v.to_string());
    assert_eq!(
        (f.as_str(), a),
        ("particles[1].mass", "> 0 for a dynamic particle")
    );
    // Lattices and cloths generate dynamic particles from one mass.
    let mut v = base();
    v["lattices"] = serde_json::json!([{
        "origin": [0.0, 2.0, 0.0], "spacing": [0.1, 0.1, 0.1], "counts": [2, 2, 1],
        "mass": 0.0
    }]);
    let (f, a) = out_of_range(&v.to_string());
    assert_eq!(
        (f.as_str(), a),
        ("lattices[0].mass", "> 0 for a dynamic particle")
    );
    let mut v = base();
    v["cloths"] = serde_json::json!([{
        "origin": [0.0, 2.0, 0.0], "u": [0.1, 0.0, 0.0], "w": [0.0, 0.0, 0.1],
        "nu": 3, "nw": 3, "mass": -1.0, "k": 10.0
    }]);
    let (f, a) = out_of_range(&v.to_string());
    assert_eq!(
        (f.as_str(), a),
        ("cloths[0].mass", "> 0 for a dynamic particle")
    );
}

#[test]
fn zero_normal_of_a_polyhedron_face() {
    let mut v = base();
    v["colliders"][0]["shape"] = serde_json::json!({ "polyhedron": { "planes": [
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]
    ] } });
    let (f, a) = out_of_range(&v.to_string());
    assert_eq!(
        (f.as_str(), a),
        (
            "colliders[0].shape.polyhedron.planes[1][1]",
            "a non-zero vector"
        )
    );
}

#[test]
fn spring_from_a_missing_particle_and_to_itself() {
    let text = with(&["forces", "springs", "0", "a"], serde_json::json!(2));
    match Scene::from_json(&text) {
        Err(ParticleError::MissingParticle {
            field,
            index,
            count,
        }) => assert_eq!(
            (field.as_str(), index, count),
            ("forces.springs[0].a", 2, 2)
        ),
        other => panic!("{other:?}"),
    }
    let text = with(&["forces", "springs", "0", "b"], serde_json::json!(0));
    let (f, _) = out_of_range(&text);
    assert_eq!(f, "forces.springs[0].b");
}

#[test]
fn non_finite_dt_is_an_error_naming_dt() {
    // JSON has no NaN or infinity; a literal that overflows f64 is refused
    // by the parser, at the field's path.
    let text = base().to_string().replace("\"dt\":0.01", "\"dt\":1e400");
    assert!(text.contains("1e400"), "{text}");
    match Scene::from_json(&text) {
        Err(ParticleError::Parse { path, .. }) => assert_eq!(path, "dt"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_shipped_scene_runs_and_its_response_projects_particles_out() {
    // The lecture's response puts a penetrating particle back on the
    // surface ("position projected back"), so after each step's hooks no
    // particle may be inside a collider beyond round-off, in any scene.
    let mut with_contacts = Vec::new();
    for name in [
        "bouncing_ball",
        "room",
        "magnets",
        "leaves",
        "paddle",
        "flock",
        "fountain",
    ] {
        let mut s = Scene::load(scene_path(name)).unwrap();
        s.spec.t_end = s.spec.t_end.min(0.5);
        let out = run_scene(&s, None).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = &out.report;
        assert!(r.steps as f64 >= 0.99 * s.spec.t_end / s.spec.dt, "{name}");
        for x in &r.samples {
            assert!(x.total.is_finite(), "{name} at t = {}", x.t);
            assert!(
                x.residual_penetration < 1e-9,
                "{name} at t = {}: residual penetration {}",
                x.t,
                x.residual_penetration
            );
        }
        if r.samples.iter().any(|x| x.penetration > 0.0) {
            with_contacts.push(name);
        }
    }
    // Not vacuous: particles did reach colliders within the run.
    assert!(
        with_contacts.len() >= 2,
        "contacts only in {with_contacts:?}"
    );
}

#[test]
fn the_flock_cruises_and_mills() {
    // D'Orsogna et al.'s self-propelled swarm: every particle tends to the
    // cruising speed √(α/β), and from random headings the swarm starts to
    // circulate about its centre (the mill order parameter
    // Σ (r × v)_z / Σ |r||v| grows from ≈ 0 towards 1).
    let mut sim = Scene::load(scene_path("flock"))
        .unwrap()
        .into_simulation()
        .unwrap();
    let order = |x: &[f64], v: &[f64]| {
        let n = x.len() / 3;
        let c = [0, 1].map(|d| (0..n).map(|i| x[3 * i + d]).sum::<f64>() / n as f64);
        let (mut l, mut norm, mut speed) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let r = [x[3 * i] - c[0], x[3 * i + 1] - c[1]];
            let s = (v[3 * i].powi(2) + v[3 * i + 1].powi(2)).sqrt();
            l += r[0] * v[3 * i + 1] - r[1] * v[3 * i];
            norm += (r[0] * r[0] + r[1] * r[1]).sqrt() * s;
            speed += s;
        }
        (l / norm, speed / n as f64)
    };
    let (m0, _) = order(sim.x(), sim.v());
    sim.run(20.0, 500, |_, _, _| {}).unwrap();
    let (m, speed) = order(sim.x(), sim.v());
    let cruise = (1.6f64 / 0.5).sqrt();
    assert!((speed - cruise).abs() < 0.1 * cruise, "mean speed {speed}");
    assert!(
        m.abs() > 0.2 && m.abs() > 3.0 * m0.abs(),
        "mill order {m0} -> {m}"
    );
    // Planar: no force leaves the plane z = 0.
    assert!(sim.x().chunks(3).all(|p| p[2] == 0.0));
}

#[test]
fn the_fountain_keeps_rate_times_lifetime_particles_alive_and_paints_their_age() {
    let scene = Scene::load(scene_path("fountain")).unwrap();
    let e = scene.emitters[0].spec.clone();
    let pool = scene.emitters[0].pool;
    assert_eq!(pool as f64, (e.rate * e.lifetime).ceil() + 1.0);
    let mut sim = scene.into_simulation().unwrap();
    let alive = |s: &particles::Simulation<particles::ForceList>| {
        (0..pool)
            .filter(|&i| s.system().particles().inv_mass_of(i) > 0.0)
            .count()
    };
    let mut frozen: Vec<(usize, [f64; 3])> = Vec::new();
    let mut k = 0;
    while sim.t() < 3.0 {
        sim.step().unwrap();
        k += 1;
        let t = sim.t();
        let p = sim.system().particles();
        // Births at j/rate ≤ t; each lives `lifetime`.
        let born = (t * e.rate).floor() as usize + 1;
        let dead = if t >= e.lifetime {
            ((t - e.lifetime) * e.rate).floor() as usize + 1
        } else {
            0
        };
        let n = alive(&sim);
        assert!(
            n.abs_diff(born - dead) <= 1,
            "t = {t}: {n} alive, expected {}",
            born - dead
        );
        for i in 0..pool {
            if p.inv_mass_of(i) > 0.0 {
                let age = t - p.birth().unwrap().get(i);
                assert!((0.0..e.lifetime + 1e-9).contains(&age), "age {age}");
            }
        }
        // A dead particle stays where it died.
        for (i, at) in &frozen {
            if p.inv_mass_of(*i) == 0.0 {
                assert_eq!(&sim.x()[3 * i..3 * i + 3], at);
            }
        }
        if k % 50 == 0 {
            frozen = (0..pool)
                .filter(|&i| p.inv_mass_of(i) == 0.0)
                .map(|i| (i, [sim.x()[3 * i], sim.x()[3 * i + 1], sim.x()[3 * i + 2]]))
                .collect();
        }
    }
    // At steady state about rate·lifetime are alive.
    assert!(alive(&sim).abs_diff((e.rate * e.lifetime) as usize) <= 1);
    // The budget closes: births bring their energy in, deaths take it out.
    let mut sim = Scene::load(scene_path("fountain"))
        .unwrap()
        .into_simulation()
        .unwrap();
    let r = sim.run(2.0, 50, |_, _, _| {}).unwrap();
    assert!(r.energy.ledger.emitted > 1.0, "{:?}", r.energy);
    assert!(r.energy.relative_residual < 0.01, "{:?}", r.energy);
}

#[test]
fn emitted_balls_collide_with_each_other_but_not_with_unborn_ones() {
    // Balls poured into a box with ball contacts: the pool's unborn and
    // dead particles sit inert at the nozzle and in place, and no ball
    // bounces off them.
    let text = serde_json::json!({
        "name": "pour", "integrator": "symplectic_euler", "dt": 0.002, "t_end": 1.5,
        "emitters": [ { "position": [0.0, 0.8, 0.0], "direction": [0.0, -1.0, 0.0], "spread": 0.3,
                        "speed": 1.0, "rate": 60.0, "lifetime": 1.0, "mass": 0.01, "radius": 0.03 } ],
        "forces": { "gravity": [0.0, -9.81, 0.0] },
        "colliders": [ { "shape": { "box": { "min": [-0.3, 0.0, -0.3], "max": [0.3, 1.0, 0.3] } },
                         "side": "inside", "restitution": 0.3 } ],
        "ball_contacts": { "restitution": 0.5 }
    })
    .to_string();
    let scene = Scene::from_json(&text).unwrap();
    let pool = scene.emitters[0].pool;
    let mut sim = scene.into_simulation().unwrap();
    let mut impulses = 0;
    for _ in 0..750 {
        sim.step().unwrap();
        impulses += sim.system().ball_contacts().unwrap().stats().impulses;
        let p = sim.system().particles();
        for i in 0..pool {
            // Unborn ones wait exactly at the nozzle.
            if p.inv_mass_of(i) == 0.0 && p.birth().unwrap().get(i) == f64::NEG_INFINITY {
                assert_eq!(&sim.x()[3 * i..3 * i + 3], &[0.0, 0.8, 0.0]);
            }
        }
    }
    assert!(impulses > 10, "{impulses} impulses");
}
