//! Regression: `Simulation::step` returned `Ok` with a non-finite state.
//!
//! Story: a particle of radius 10³⁰⁸ in a box room came out of `rk4` steps
//! at x = −∞ with `Ok`: the first-order driver's finiteness check ran
//! inside the stepper, before the collision response, and the response
//! (pushing a ball larger than the room from wall to wall) overflowed.
//! Positions or gravity of 10³⁰⁸ overflowed the same way a few steps
//! later.
//!
//! Fix: every driver checks the state after the collision response, and a
//! non-finite state is `ParticleError::NonFinite` naming the particle and
//! the time.

use particles::{
    Collider, Gravity, Material, ParticleError, ParticleSystem, Particles, Shape, Side, Simulation,
};

fn room(x: [f64; 3], radius: f64, g: f64) -> ParticleSystem<(Gravity,)> {
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0, 0.5, 0.0], [0.0; 3]);
    p.push_dynamic(1.0, x, [0.0; 3]);
    p.set_radius(1, radius);
    ParticleSystem::new(p, (Gravity::new([0.0, -g, 0.0]),)).with_collider(Collider::new(
        Shape::Box {
            min: [-1.0; 3],
            max: [1.0; 3],
        },
        Side::Inside,
        Material::default(),
    ))
}

#[test]
fn a_non_finite_state_is_an_error_naming_particle_and_time() {
    for id in [
        "rk4",
        "symplectic_euler",
        "forward_euler",
        "lecture_newmark",
    ] {
        // (position, radius, gravity, must the run fail): a ball larger
        // than the room overflows; a particle placed at 10³⁰⁸ is projected
        // back into the room, and under gravity of 10³⁰⁸ it comes to lie on
        // the floor, both finite (except under forward Euler, whose energy
        // gain per bounce makes the elastic walls overflow: then an error).
        for (x, r, g, fails) in [
            ([0.0, 0.0, 0.0], 1e308, 9.81, true),
            ([1e308, 0.0, 0.0], 0.0, 9.81, false),
            ([0.0, 0.0, 0.0], 0.0, 1e308, false),
        ] {
            let mut sim = Simulation::new(room(x, r, g), id, 1e-3).unwrap();
            let mut err = None;
            for _ in 0..10_000 {
                match sim.step() {
                    Ok(_) => {
                        assert!(
                            sim.x().iter().chain(sim.v()).all(|c| c.is_finite()),
                            "{id}, x = {x:?}, r = {r}, g = {g}: Ok with {:?} {:?}",
                            sim.x(),
                            sim.v()
                        );
                    }
                    Err(e) => {
                        err = Some(e);
                        break;
                    }
                }
            }
            if !fails && err.is_none() {
                continue;
            }
            match err {
                // Gravity of 10³⁰⁸ moves particle 0 too; every other case
                // must blame particle 1.
                Some(ParticleError::NonFinite { particle, t, .. }) => {
                    assert!(particle == 1 || g > 1e300, "{id}: blamed {particle}");
                    assert!(t > 0.0 && t <= 10.0, "{id}: t = {t}");
                }
                other => panic!("{id}, x = {x:?}, r = {r}, g = {g}: {other:?}"),
            }
        }
    }
}

#[test]
fn free_fall_under_huge_gravity_ends_in_an_error_not_a_nan() {
    // v grows by 10³⁰⁸·10⁻³ per step and overflows after about 1800 steps.
    for id in [
        "rk4",
        "symplectic_euler",
        "forward_euler",
        "lecture_newmark",
    ] {
        let mut p = Particles::new();
        p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
        let sys = ParticleSystem::new(p, (Gravity::new([0.0, -1e308, 0.0]),));
        let mut sim = Simulation::new(sys, id, 1e-3).unwrap();
        let err = (0..10_000).find_map(|_| match sim.step() {
            Ok(_) => {
                assert!(sim.x().iter().chain(sim.v()).all(|c| c.is_finite()), "{id}");
                None
            }
            Err(e) => Some(e),
        });
        match err {
            Some(ParticleError::NonFinite {
                particle: 0,
                quantity,
                ..
            }) => {
                assert!(quantity == "velocity" || quantity == "position", "{id}")
            }
            other => panic!("{id}: {other:?}"),
        }
    }
}
