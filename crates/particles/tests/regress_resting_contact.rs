//! Regression: a ball at rest on the ground hopped (forward Euler) and no
//! scheme ever brought a resting ball to v = 0.
//!
//! Story: a ball of radius 0.1 m resting on a plane with c_R = 0.5 rose up
//! to 18 µm above the ground under `forward_euler` (more than gΔt² =
//! 9.8 µm), and under every scheme its velocity after each step stayed at
//! about 3·10⁻³ m/s instead of 0: every step gravity added gΔt of approach
//! speed and the response turned it into a bounce of c_R gΔt.
//!
//! Fix: resting-contact detection in the response (an approach speed no
//! larger than what the applied acceleration adds since the last response
//! does not bounce), so a resting ball ends every step with v = 0 exactly,
//! and a dropped ball whose bounces decay below that speed comes to rest.

use particles::{Collider, Gravity, Material, ParticleSystem, Particles, Shape, Side, Simulation};

const G: f64 = 9.81;
const IDS: [&str; 6] = [
    "forward_euler",
    "symplectic_euler",
    "rk4",
    "central_difference",
    "lecture_newmark",
    "ssp_rk3",
];

fn ball(y: f64, c_r: f64, id: &str, dt: f64) -> Simulation<(Gravity,)> {
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0, y, 0.0], [0.0; 3]);
    p.set_radius(0, 0.1);
    let sys = ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]),)).with_collider(Collider::new(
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
    ));
    Simulation::new(sys, id, dt).unwrap()
}

#[test]
fn a_resting_ball_stays_at_rest_with_zero_velocity() {
    for id in IDS {
        for c_r in [0.0, 0.5, 1.0] {
            let mut sim = ball(0.1, c_r, id, 1e-3);
            let mut rise: f64 = 0.0;
            for _ in 0..2000 {
                sim.step().unwrap();
                rise = rise.max(sim.x()[1] - 0.1);
                assert_eq!(sim.v(), &[0.0; 3], "{id}, c_R = {c_r} at t = {}", sim.t());
            }
            assert!(rise <= 1e-15, "{id}, c_R = {c_r}: hopped {rise} m");
        }
    }
}

#[test]
fn a_dropped_ball_comes_to_rest_after_the_closed_form_time() {
    // Dropped from h₀ above the ground with c_R = e: the bounces end at
    // t_fall (1 + 2e/(1 − e)) with t_fall = √(2h₀/g) (a geometric series of
    // flight times 2eᵏ t_fall); after that the ball lies still.
    let (h0, e) = (0.5, 0.5);
    let t_fall = (2.0 * h0 / G).sqrt();
    let t_rest = t_fall * (1.0 + 2.0 * e / (1.0 - e));
    for id in IDS {
        let dt = 1e-4;
        if id == "forward_euler" {
            continue;
        }
        let mut sim = ball(0.1 + h0, e, id, dt);
        sim.run(t_rest + 0.1, 1000, |_, _, _| {}).unwrap();
        assert_eq!(sim.v(), &[0.0; 3], "{id}: still moving at {:?}", sim.v());
        assert!(
            (sim.x()[1] - 0.1).abs() < 1e-12,
            "{id}: at y = {}",
            sim.x()[1]
        );
        // And not long before the closed-form time: it bounced until then.
        let mut sim = ball(0.1 + h0, e, id, dt);
        sim.run(0.9 * t_rest, 1000, |_, _, _| {}).unwrap();
        assert!(
            sim.x()[1] > 0.1 || sim.v()[1] != 0.0,
            "{id}: at rest too early"
        );
    }
}

#[test]
fn forward_euler_settles_into_its_own_limit_cycle_of_size_g_dt_squared() {
    // Forward Euler moves x with the velocity of the start of the step, so
    // a ball launched at u returns with u plus one to two steps of gΔt: it
    // gains up to 2gΔt per flight, the bounce keeps c_R of the approach,
    // and the hops settle at u* ≤ 2c gΔt/(1 − c), never at rest (for
    // c > 0). They stay that small: heights ≤ u*²/(2g) + u*Δt.
    let dt = 1e-4;
    for e in [0.2, 0.5, 0.8] {
        let mut sim = ball(0.6, e, "forward_euler", dt);
        sim.run(3.0, 1000, |_, _, _| {}).unwrap();
        let (mut hop, mut vmax): (f64, f64) = (0.0, 0.0);
        for _ in 0..2000 {
            sim.step().unwrap();
            hop = hop.max(sim.x()[1] - 0.1);
            vmax = vmax.max(sim.v()[1].abs());
        }
        let u = 2.0 * e * G * dt / (1.0 - e);
        assert!(hop <= u * u / (2.0 * G) + u * dt, "c_R = {e}: hop {hop}");
        assert!(vmax <= u + 2.0 * G * dt, "c_R = {e}: |v| up to {vmax}");
    }
}
