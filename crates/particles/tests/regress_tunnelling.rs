//! Regression: a fast particle passed through a thin obstacle.
//!
//! Story: a particle at 1000 m/s with Δt = 10⁻³ moves 1 m per step; a
//! 1 cm thick box obstacle in its way was never seen (the discrete test
//! only looks at the end of each step, which was already past the box), so
//! the particle went straight through. When the end of a step fell inside
//! the box past its middle, the nearest face was the far one and the
//! particle was pushed out of the far side.
//!
//! Fix: a swept (continuous) test of the step's segment against bounded
//! obstacles for particles that move further than their radius plus half
//! the obstacle's thinnest extent in one step; the particle is put at the
//! entry point and responds with the entry face's normal.

use particles::{Collider, Material, ParticleSystem, Particles, Path, Shape, Side, Simulation};

fn shoot(shape: Shape, radius: f64, id: &str, motion: Option<Path>) -> (f64, f64) {
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]);
    if radius > 0.0 {
        p.set_radius(0, radius);
    }
    let mut c = Collider::new(
        shape,
        Side::Outside,
        Material {
            restitution: 0.5,
            static_friction: 0.0,
            kinetic_friction: 0.0,
        },
    );
    c.motion = motion;
    let sys = ParticleSystem::new(p, ()).with_collider(c);
    let mut sim = Simulation::new(sys, id, 1e-3).unwrap();
    let mut far: f64 = f64::NEG_INFINITY;
    for _ in 0..5 {
        sim.step().unwrap();
        far = far.max(sim.x()[0]);
    }
    (far, sim.v()[0])
}

#[test]
fn a_1000_m_per_s_particle_does_not_pass_a_1_cm_obstacle() {
    let thin_box = Shape::Box {
        min: [0.5, -0.5, -0.5],
        max: [0.51, 0.5, 0.5],
    };
    let ball = Shape::Sphere {
        center: [0.7, 0.0, 0.0],
        radius: 0.005,
    };
    let slab = Shape::Polyhedron {
        planes: vec![
            ([0.5, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            ([0.51, 0.0, 0.0], [1.0, 0.0, 0.0]),
            ([0.0, 0.5, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, -0.5, 0.0], [0.0, -1.0, 0.0]),
            ([0.0, 0.0, 0.5], [0.0, 0.0, 1.0]),
            ([0.0, 0.0, -0.5], [0.0, 0.0, -1.0]),
        ],
    };
    for id in ["symplectic_euler", "rk4", "lecture_newmark"] {
        for (shape, front) in [
            (thin_box.clone(), 0.5),
            (ball.clone(), 0.695),
            (slab.clone(), 0.5),
        ] {
            for r in [0.0, 0.002] {
                let (far, v) = shoot(shape.clone(), r, id, None);
                assert!(
                    far <= front - r + 1e-12,
                    "{id}, {shape:?}, r = {r}: reached x = {far}"
                );
                // Reflected with c_R = 0.5 along the entry face's normal
                // (the sphere's normal at the hit point, −x up to rounding).
                assert!(
                    (v + 500.0).abs() < 1e-9,
                    "{id}, {shape:?}, r = {r}: v = {v}"
                );
            }
        }
        // An obstacle moving towards the particle at 10 m/s: the segment is
        // swept relative to it.
        let moving = Path::Line {
            start: [0.0; 3],
            velocity: [-10.0, 0.0, 0.0],
        };
        let (far, v) = shoot(thin_box.clone(), 0.0, id, Some(moving));
        assert!(far < 0.5, "{id}: moving box crossed, x = {far}");
        // v_a = u_b − c_R(u_a − u_b) = −10 − 0.5·1010.
        assert!((v + 515.0).abs() < 1e-9, "{id}: v = {v}");
    }
}
