//! Regression: static friction gave way below tan θ = μ_s whenever the
//! restitution c_R was above zero.
//!
//! Story: a unit mass at rest on a plane tilted to tan θ = 0.98 μ_s
//! (μ_s = 0.5, μ_k = 0.3, c_R = 0.5, gravity, `symplectic_euler`,
//! Δt = 10⁻³) slid 0.84 m in 1 s instead of holding, and the tilt at which
//! sticking stopped came out 0.39–0.47 instead of μ_s for c_R = 0.25…0.8,
//! for every integrator. In resting contact each step bounced a little
//! (the normal speed gΔt cos θ that gravity added was reversed to
//! c_R gΔt cos θ), so the next step's approach speed, and with it the
//! friction impulse μ|j_n| the lecture's formula allows, was
//! (1 − c_R²) too small. The crate's own slope test used c_R = 0 and
//! missed it.
//!
//! Fix (in the response mechanism, `particles::collide`): a normal approach
//! speed no larger than what the applied acceleration adds since the last
//! response (gravity·N times the time since the previous hook) is a resting
//! contact, and a resting contact does not bounce. Then |j_n|/m is exactly
//! the gΔt cos θ gravity pressed in with, static friction holds iff
//! gΔt sin θ ≤ μ_s gΔt cos θ, i.e. tan θ ≤ μ_s, and kinetic friction
//! decelerates by μ_k g cos θ, at every c_R and for every integrator.

use particles::{Collider, Gravity, Material, ParticleSystem, Particles, Shape, Side, Simulation};

const G: f64 = 9.81;
const IDS: [&str; 5] = [
    "symplectic_euler",
    "lecture_newmark",
    "central_difference",
    "rk4",
    "forward_euler",
];

/// A unit mass released at rest on a plane through the origin tilted to
/// tan θ = `tan`, or on a level floor with tangential speed `v0`; returns
/// (distance travelled, final speed) after `t` seconds.
fn run(tan: f64, v0: f64, c_r: f64, mu: (f64, f64), id: &str, t: f64) -> (f64, f64) {
    let theta = tan.atan();
    let n = [-theta.sin(), theta.cos(), 0.0];
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0; 3], [v0 * n[1], -v0 * n[0], 0.0]);
    let sys = ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]),)).with_collider(Collider::new(
        Shape::Plane {
            point: [0.0; 3],
            normal: n,
        },
        Side::Outside,
        Material {
            restitution: c_r,
            static_friction: mu.0,
            kinetic_friction: mu.1,
        },
    ));
    let mut sim = Simulation::new(sys, id, 1e-3).unwrap();
    sim.run(t, 1000, |_, _, _| {}).unwrap();
    let (x, v) = (sim.x(), sim.v());
    (
        (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt(),
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
    )
}

#[test]
fn sticking_tilt_is_mu_s_at_every_restitution_and_integrator() {
    let mu = (0.5, 0.3);
    for id in IDS {
        for c_r in [0.0, 0.25, 0.5, 0.8] {
            // Bisection on tan θ for the first tilt at which the particle
            // moves (more than 1 µm in 1 s).
            let (mut lo, mut hi) = (0.1, 1.0);
            for _ in 0..24 {
                let m = 0.5 * (lo + hi);
                if run(m, 0.0, c_r, mu, id, 1.0).0 < 1e-6 {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            assert!(
                (lo - mu.0).abs() < 1e-4,
                "{id}, c_R = {c_r}: sticking stops at tan θ = {lo}, not μ_s = {}",
                mu.0
            );
            let (held, _) = run(0.98 * mu.0, 0.0, c_r, mu, id, 1.0);
            assert!(held < 1e-9, "{id}, c_R = {c_r}: slid {held} m at 0.98 μ_s");
        }
    }
}

#[test]
fn sliding_follows_the_kinetic_closed_forms_at_every_restitution() {
    let mu = (0.5, 0.3);
    for id in IDS {
        for c_r in [0.0, 0.25, 0.5, 0.8] {
            // Down a slope steeper than μ_s: s = ½ g (sin θ − μ_k cos θ) t².
            let tan: f64 = 0.8;
            let th = tan.atan();
            let (d, _) = run(tan, 0.0, c_r, mu, id, 1.0);
            let exact = 0.5 * G * (th.sin() - mu.1 * th.cos());
            assert!(
                (d - exact).abs() < 0.01 * exact,
                "{id}, c_R = {c_r}: slid {d} m, closed form {exact}"
            );
            // On a level floor from v₀: stops after v₀²/(2 μ_k g), exactly at rest.
            let v0 = 2.0;
            let (d, v) = run(0.0, v0, c_r, (0.3, 0.3), id, 1.5);
            let exact = v0 * v0 / (2.0 * 0.3 * G);
            assert_eq!(v, 0.0, "{id}, c_R = {c_r}: still moving at {v}");
            assert!(
                (d - exact).abs() < 2.0 * v0 * 1e-3,
                "{id}, c_R = {c_r}: stopped after {d} m, closed form {exact}"
            );
        }
    }
}
