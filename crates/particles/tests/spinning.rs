//! Rotating colliders: the surface moves at w + ω × r, and the response is
//! taken relative to it (slide "If one object is infinitely heavy...":
//! v_a = u_b − c_R(u_a − u_b) with u_b the contact point's velocity).

use particles::{
    Collider, Gravity, Material, ParticleSystem, Particles, Shape, Side, Simulation, Spin,
};

const G: f64 = 9.81;

/// A particle on a turntable (the plane y = 0 spinning about the y axis at
/// ω), started at radius r₀ moving with the table; returns (radius, angle
/// turned) after t.
fn turntable(omega: f64, r0: f64, id: &str, t: f64) -> (f64, f64) {
    let mut p = Particles::new();
    // ω ŷ × (r₀, 0, 0) = (0, 0, −ω r₀).
    p.push_dynamic(1.0, [r0, 0.0, 0.0], [0.0, 0.0, -omega * r0]);
    let table = Collider::new(
        Shape::Plane {
            point: [0.0; 3],
            normal: [0.0, 1.0, 0.0],
        },
        Side::Outside,
        Material {
            restitution: 0.5,
            static_friction: 0.5,
            kinetic_friction: 0.3,
        },
    )
    .spinning(Spin {
        pivot: [0.0; 3],
        omega: [0.0, omega, 0.0],
    });
    let sys = ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]),)).with_collider(table);
    let mut sim = Simulation::new(sys, id, 1e-3).unwrap();
    sim.run(t, 1000, |_, _, _| {}).unwrap();
    let x = sim.x();
    // Rotation about +y by φ takes (r, 0, 0) to (r cos φ, 0, −r sin φ).
    ((x[0] * x[0] + x[2] * x[2]).sqrt(), (-x[2]).atan2(x[0]))
}

#[test]
fn static_friction_carries_a_particle_round_a_turntable_while_omega_squared_r_is_below_mu_s_g() {
    // Co-rotation needs the centripetal force m ω² r from friction,
    // at most μ_s m g: held iff ω² r ≤ μ_s g.
    let r0 = 0.5;
    let omega_c = (0.5 * G / r0).sqrt();
    for id in ["symplectic_euler", "rk4", "lecture_newmark"] {
        let w = 0.95 * omega_c;
        let t = 1.0;
        let (r, phi) = turntable(w, r0, id, t);
        assert!((r - r0).abs() < 1e-9, "{id}: radius {r}");
        let expect = (w * t).rem_euclid(2.0 * std::f64::consts::PI);
        let got = phi.rem_euclid(2.0 * std::f64::consts::PI);
        assert!(
            (got - expect).abs() < 1e-6,
            "{id}: turned {got}, table {expect}"
        );
        let (r, _) = turntable(1.05 * omega_c, r0, id, t);
        assert!(r > r0 + 0.01, "{id}: stayed at {r} above the threshold");
    }
}

#[test]
fn a_spinning_paddle_hits_a_particle_at_the_speed_of_its_surface() {
    // A bar [0, 0.6] × [−0.05, 0.05] spinning about z at ω sweeps its top
    // face into a particle at rest at distance 0.5 from the axis. At the
    // contact the face's point (ℓ, 0.05) (shape frame, ℓ² + 0.05² = 0.5²)
    // moves at ω × r: ωℓ along the face normal, so a frictionless face
    // with c_R sends the particle off at (1 + c_R)ωℓ along the normal.
    let (omega, c_r) = (3.0, 0.5);
    let mut p = Particles::new();
    let start_angle: f64 = 0.3;
    p.push_dynamic(
        1.0,
        [0.5 * start_angle.cos(), 0.5 * start_angle.sin(), 0.0],
        [0.0; 3],
    );
    let bar = Collider::new(
        Shape::Box {
            min: [0.0, -0.05, -0.5],
            max: [0.6, 0.05, 0.5],
        },
        Side::Outside,
        Material {
            restitution: c_r,
            static_friction: 0.0,
            kinetic_friction: 0.0,
        },
    )
    .spinning(Spin {
        pivot: [0.0; 3],
        omega: [0.0, 0.0, omega],
    });
    let sys = ParticleSystem::new(p, ()).with_collider(bar);
    let mut sim = Simulation::new(sys, "symplectic_euler", 1e-4).unwrap();
    sim.run(0.2, 1000, |_, _, _| {}).unwrap();
    let v = sim.v();
    let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
    let l = (0.25f64 - 0.0025).sqrt();
    let expect = (1.0 + c_r) * omega * l;
    // Detection at step resolution: the face turns ωΔt late at most.
    assert!(
        (speed - expect).abs() < 1e-2 * expect,
        "{speed} vs {expect}"
    );
    // The ledger: the bar did the work, ΔK + the loss in its frame.
    let e = sim.system().contact_energy();
    let k = 0.5 * speed * speed;
    assert!(
        (e.kinematic_work - (k + e.collisions)).abs() < 1e-9 * k,
        "{e:?}"
    );
    assert!(e.collisions > 0.0 && e.friction == 0.0);
}
