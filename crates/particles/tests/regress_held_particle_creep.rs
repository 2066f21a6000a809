//! Regression: a particle held by static friction crept down the slope.
//!
//! Story: on a slope of tan θ = 0.3 with μ_s = 0.5 a particle released at
//! rest moved 2.8 cm in 10 s with `symplectic_euler` and 1.4 cm with
//! `central_difference` and `rk4` (0 with `lecture_newmark`, whose
//! half-step hook stops the velocity before x moves). The schemes move x
//! during the step (by gΔt² or ½gΔt² along the slope) before the
//! end-of-step collision hook; static friction then zeroed the velocity,
//! but the position projection only undid the normal part of that
//! displacement, so every step left g sin θ Δt² (or half of it) of
//! tangential travel: 0.0282 m = g sin θ Δt T for T = 10 s.
//!
//! Fix (in the collider response): when static friction holds a resting
//! contact, the tangential displacement of the step is undone as well, so
//! the particle stays where it was at the start of the step relative to
//! the collider.

use particles::{Collider, Gravity, Material, ParticleSystem, Particles, Shape, Side, Simulation};

#[test]
fn a_held_particle_does_not_move() {
    let theta = f64::atan(0.3);
    let n = [-theta.sin(), theta.cos(), 0.0];
    for id in [
        "symplectic_euler",
        "central_difference",
        "rk4",
        "lecture_newmark",
        "forward_euler",
        "average_acceleration",
    ] {
        for c_r in [0.0, 0.5] {
            let mut p = Particles::new();
            p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
            let sys = ParticleSystem::new(p, (Gravity::new([0.0, -9.81, 0.0]),)).with_collider(
                Collider::new(
                    Shape::Plane {
                        point: [0.0; 3],
                        normal: n,
                    },
                    Side::Outside,
                    Material {
                        restitution: c_r,
                        static_friction: 0.5,
                        kinetic_friction: 0.3,
                    },
                ),
            );
            let mut sim = Simulation::new(sys, id, 1e-3).unwrap();
            sim.run(10.0, 1000, |_, _, _| {}).unwrap();
            let x = sim.x();
            let d = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
            // Only rounding may remain: 10⁴ steps of a few ulps.
            assert!(d < 1e-12, "{id}, c_R = {c_r}: crept {d} m in 10 s");
            assert!(
                sim.v().iter().all(|c| *c == 0.0),
                "{id}, c_R = {c_r}: v = {:?}",
                sim.v()
            );
        }
    }
}
