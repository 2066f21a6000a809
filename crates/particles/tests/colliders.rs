//! Collider geometry and moving colliders (slides "Example: Plane", "Example:
//! Box", "Example: Sphere", "If one object is infinitely heavy...").

use particles::{
    Collider, Gravity, Material, ParticleSystem, Particles, Path, Shape, Side, Simulation,
};
use proptest::prelude::*;

fn box_planes() -> Shape {
    let mut planes = Vec::new();
    for k in 0..3 {
        // Same face order as the box (low face, then high face, per axis):
        // at a corner the responses are applied face by face.
        let mut n = [0.0; 3];
        n[k] = -1.0;
        planes.push(([-1.0; 3], n));
        n[k] = 1.0;
        planes.push(([1.0; 3], n));
    }
    Shape::Polyhedron { planes }
}

proptest! {
    /// A polyhedron made of the box's six planes responds exactly like the box,
    /// both as an obstacle and as a container.
    #[test]
    fn polyhedron_of_six_planes_is_the_box(
        q in prop::array::uniform3(-1.5f64..1.5),
        v in prop::array::uniform3(-2.0f64..2.0),
        r in 0.0f64..0.3,
        inside in any::<bool>(),
    ) {
        let side = if inside { Side::Inside } else { Side::Outside };
        let m = Material { restitution: 0.6, static_friction: 0.4, kinetic_friction: 0.2 };
        let b = Collider::new(Shape::Box { min: [-1.0; 3], max: [1.0; 3] }, side, m);
        let p = Collider::new(box_planes(), side, m);
        let (mut xb, mut vb) = (q, v);
        let (mut xp, mut vp) = (q, v);
        let db = b.resolve(0.0, r, &mut xb, &mut vb);
        let dp = p.resolve(0.0, r, &mut xp, &mut vp);
        prop_assert!((db - dp).abs() < 1e-14);
        for d in 0..3 {
            prop_assert!((xb[d] - xp[d]).abs() < 1e-14 && (vb[d] - vp[d]).abs() < 1e-14);
        }
        // After the response the particle is on the allowed side.
        prop_assert!(b.depth(0.0, r, xb) < 1e-12);
    }
}

#[test]
fn sphere_container_keeps_particles_inside() {
    let c = Collider::new(
        Shape::Sphere {
            center: [0.0; 3],
            radius: 1.0,
        },
        Side::Inside,
        Material::default(),
    );
    let (mut x, mut v) = ([0.0, 1.2, 0.0], [0.0, 1.0, 0.0]);
    let d = c.resolve(0.0, 0.1, &mut x, &mut v);
    assert!((d - 0.3).abs() < 1e-15);
    assert!((x[1] - 0.9).abs() < 1e-15);
    assert_eq!(v, [0.0, -1.0, 0.0]);
}

#[test]
fn moving_floor_launches_a_resting_particle_by_the_infinite_mass_formula() {
    // Floor rising at u_b = 1 m/s hits a particle at rest (u_a = 0), c_R = 0.5:
    // v_a = u_b − c_R(u_a − u_b) = 1.5 m/s.
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0, 0.05, 0.0], [0.0; 3]);
    let floor = Collider::new(
        Shape::Plane {
            point: [0.0; 3],
            normal: [0.0, 1.0, 0.0],
        },
        Side::Outside,
        Material {
            restitution: 0.5,
            static_friction: 0.0,
            kinetic_friction: 0.0,
        },
    )
    .moving(Path::Line {
        start: [0.0; 3],
        velocity: [0.0, 1.0, 0.0],
    });
    let sys = ParticleSystem::new(p, ()).with_collider(floor);
    let mut sim = Simulation::new(sys, "symplectic_euler", 1e-3).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    assert_eq!(sim.v()[1], 1.5);
    // Launched off the floor at 1.5 m/s, it stays ahead of it.
    assert!(sim.x()[1] > sim.t());
}

#[test]
fn moving_wall_friction_uses_relative_velocity() {
    // A conveyor: floor moving along x at 2 m/s under gravity; friction drags a
    // particle at rest up to the belt speed and then static friction holds it.
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
    let belt = Collider::new(
        Shape::Plane {
            point: [0.0; 3],
            normal: [0.0, 1.0, 0.0],
        },
        Side::Outside,
        Material {
            restitution: 0.0,
            static_friction: 0.6,
            kinetic_friction: 0.5,
        },
    )
    .moving(Path::Line {
        start: [0.0; 3],
        velocity: [2.0, 0.0, 0.0],
    });
    let sys = ParticleSystem::new(p, (Gravity::new([0.0, -9.81, 0.0]),)).with_collider(belt);
    let dt = 1e-3;
    let mut sim = Simulation::new(sys, "symplectic_euler", dt).unwrap();
    // Kinetic friction accelerates it at μ_k g: belt speed after 2/(0.5 g) s.
    let t_catch = 2.0 / (0.5 * 9.81);
    sim.run(0.5 * t_catch, 1000, |_, _, _| {}).unwrap();
    assert!((sim.v()[0] - 1.0).abs() < 0.01, "half way: {}", sim.v()[0]);
    sim.run(2.0 * t_catch, 1000, |_, _, _| {}).unwrap();
    assert_eq!(sim.v()[0], 2.0, "moving with the belt");
}
