//! Collision response against the lecture's formulas and analytic motion
//! (slides "Collision Response (Formulas)" to "Friction").

use ode::fit::loglog_slope as slope;
use particles::{
    Collider, Gravity, Material, ParticleSystem, Particles, Path, Shape, Side, Simulation,
};
use proptest::prelude::*;

const G: f64 = 9.81;

fn ground(material: Material) -> Collider {
    Collider::new(
        Shape::Plane {
            point: [0.0; 3],
            normal: [0.0, 1.0, 0.0],
        },
        Side::Outside,
        material,
    )
}

/// Drop a point ball from h₀ = 1 onto the ground with restitution e and
/// return (apex heights after bounces 1..=3, bounce times 1..=3).
fn bounce(dt: f64, e: f64, h0: f64) -> (Vec<f64>, Vec<f64>) {
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0, h0, 0.0], [0.0; 3]);
    let sys =
        ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]),)).with_collider(ground(Material {
            restitution: e,
            ..Material::default()
        }));
    let mut sim = Simulation::new(sys, "central_difference", dt).unwrap();
    let (mut apex, mut times) = (Vec::new(), Vec::new());
    let mut top = f64::NEG_INFINITY;
    let mut prev_v = 0.0;
    while times.len() < 4 && sim.t() < 10.0 {
        sim.step().unwrap();
        let (y, vy) = (sim.x()[1], sim.v()[1]);
        if prev_v < 0.0 && vy > 0.0 {
            // Bounce: the collision hook reversed the velocity this step.
            times.push(sim.t());
            if times.len() > 1 {
                apex.push(top);
            }
            top = f64::NEG_INFINITY;
        }
        top = top.max(y);
        prev_v = vy;
    }
    (apex, times[..3].to_vec())
}

#[test]
fn bouncing_ball_apex_heights_and_bounce_times_converge_to_analytic() {
    let e: f64 = 0.8;
    let dts = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4];
    let (mut eh, mut et) = (Vec::new(), Vec::new());
    for &dt in &dts {
        // Where the ground crossing falls inside a step decides the error of
        // one drop; averaging over drop heights averages over that phase.
        let (mut sum_h, mut sum_t) = (0.0, 0.0);
        let heights: Vec<f64> = (0..8).map(|j| 1.0 + 0.0173 * j as f64).collect();
        for &h0 in &heights {
            let t_fall = (2.0 * h0 / G).sqrt();
            // Analytic: impact k at t₁ + Σ_{j<k} 2 eʲ t_fall, apex h_k = e^{2k} h₀.
            let exact_t: Vec<f64> = (0..3)
                .map(|k| t_fall + (1..=k).map(|j| 2.0 * e.powi(j) * t_fall).sum::<f64>())
                .collect();
            let exact_h: Vec<f64> = (1..=3).map(|k| e.powi(2 * k) * h0).collect();
            let (h, t) = bounce(dt, e, h0);
            assert_eq!(h.len(), 3);
            sum_h += h
                .iter()
                .zip(&exact_h)
                .map(|(a, b)| (a - b).abs())
                .sum::<f64>()
                / 3.0;
            sum_t += t
                .iter()
                .zip(&exact_t)
                .map(|(a, b)| (a - b).abs())
                .sum::<f64>()
                / 3.0;
        }
        eh.push(sum_h / heights.len() as f64);
        et.push(sum_t / heights.len() as f64);
    }
    // Discrete detection (contact found at the end of the step that crosses
    // the ground) is first order in Δt.
    let (sh, st) = (slope(&dts, &eh), slope(&dts, &et));
    assert!(sh > 0.8, "apex error slope {sh}, errors {eh:?}");
    assert!(st > 0.8, "bounce time error slope {st}, errors {et:?}");
    // Each impact is detected at most one step late and the lateness of
    // earlier impacts carries over, so bounce k is off by at most ~k·Δt
    // (mean over bounces 1..3 below 3Δt); apexes inherit O(Δt) impact-speed
    // errors.
    assert!(et[5] < 3.0 * 1.25e-4 && eh[5] < 1e-3, "{eh:?} {et:?}");
}

fn slide(dt: f64, v0: f64, mu: f64) -> (f64, f64) {
    let mut p = Particles::new();
    p.push_dynamic(2.0, [0.0; 3], [v0, 0.0, 0.0]);
    let sys =
        ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]),)).with_collider(ground(Material {
            restitution: 0.0,
            static_friction: mu,
            kinetic_friction: mu,
        }));
    let mut sim = Simulation::new(sys, "symplectic_euler", dt).unwrap();
    sim.run(2.0 * v0 / (mu * G), 1000, |_, _, _| {}).unwrap();
    (sim.x()[0], sim.v()[0])
}

#[test]
fn kinetic_friction_stops_after_analytic_distance() {
    let (v0, mu) = (2.0, 0.5);
    let exact = v0 * v0 / (2.0 * mu * G);
    let dts = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4];
    let mut errs = Vec::new();
    for &dt in &dts {
        let (d, v) = slide(dt, v0, mu);
        assert_eq!(v, 0.0, "the clamp stops the particle exactly");
        // The lecture's clamp removes μ g Δt of tangential speed per step, so
        // the stopping distance is a Riemann sum of v₀²/(2μg) with an error
        // of at most one step of travel, v₀Δt.
        assert!((d - exact).abs() <= v0 * dt, "dt {dt}: {d} vs {exact}");
        errs.push((d - exact).abs());
    }
    assert!(slope(&dts, &errs) > 0.8, "{errs:?}");
}

/// One unit mass at rest at the origin, under gravity, on a plane through
/// the origin inclined at θ (no restitution, friction μ_s, μ_k).
fn on_slope_system(theta: f64, mu_s: f64, mu_k: f64) -> ParticleSystem<(Gravity,)> {
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
    let n = [-theta.sin(), theta.cos(), 0.0];
    ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]),)).with_collider(Collider::new(
        Shape::Plane {
            point: [0.0; 3],
            normal: n,
        },
        Side::Outside,
        Material {
            restitution: 0.0,
            static_friction: mu_s,
            kinetic_friction: mu_k,
        },
    ))
}

/// Particle released at rest on a slope of angle θ; returns its distance
/// travelled after `t` seconds.
fn on_slope(theta: f64, mu_s: f64, mu_k: f64, dt: f64, t: f64) -> f64 {
    let sys = on_slope_system(theta, mu_s, mu_k);
    let mut sim = Simulation::new(sys, "symplectic_euler", dt).unwrap();
    sim.run(t, 1000, |_, _, _| {}).unwrap();
    let x = sim.x();
    (x[0] * x[0] + x[1] * x[1]).sqrt()
}

#[test]
fn static_friction_holds_below_tan_theta_mu_s_and_slides_above() {
    let (mu_s, mu_k, dt, t) = (0.5, 0.3, 1e-3, 1.0);
    for (tan, holds) in [(0.3, true), (0.49, true), (0.51, false), (0.8, false)] {
        let theta: f64 = f64::atan(tan);
        let d = on_slope(theta, mu_s, mu_k, dt, t);
        // Held: the only motion is the O(Δt) creep of the position update
        // before the end-of-step hook, g sinθ Δt² per step.
        let creep = G * theta.sin() * dt * t;
        let slide = 0.5 * G * (theta.sin() - mu_k * theta.cos()) * t * t;
        if holds {
            assert!(
                d <= 1.01 * creep,
                "tan θ = {tan}: moved {d} > creep {creep}"
            );
        } else {
            assert!(
                (d - slide).abs() < 0.02 * slide + creep,
                "tan θ = {tan}: {d} vs {slide}"
            );
        }
    }
}

fn two_balls(
    ma: f64,
    mb: f64,
    va: [f64; 3],
    vb: [f64; 3],
    dir: [f64; 3],
    c_r: f64,
) -> ([f64; 6], [f64; 6], f64) {
    let mut p = Particles::new();
    let l = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
    let n = [dir[0] / l, dir[1] / l, dir[2] / l];
    // Overlapping by 10 % of the contact distance 2·0.5.
    let a = p.push_dynamic(ma, [0.45 * n[0], 0.45 * n[1], 0.45 * n[2]], va);
    let b = p.push_dynamic(mb, [-0.45 * n[0], -0.45 * n[1], -0.45 * n[2]], vb);
    p.set_radius(a, 0.5);
    p.set_radius(b, 0.5);
    let sys = ParticleSystem::new(p, ()).with_ball_contacts(c_r);
    let mut x = [0.0; 6];
    let mut v = [0.0; 6];
    x.copy_from_slice(sys.particles().x0());
    v.copy_from_slice(sys.particles().v0());
    sys.collide(0.0, &mut x, &mut v);
    let approaching =
        (va[0] - vb[0]) * n[0] + (va[1] - vb[1]) * n[1] + (va[2] - vb[2]) * n[2] < 0.0;
    (x, v, if approaching { 1.0 } else { 0.0 })
}

fn ke(m: [f64; 2], v: &[f64; 6]) -> f64 {
    0.5 * m[0] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        + 0.5 * m[1] * (v[3] * v[3] + v[4] * v[4] + v[5] * v[5])
}

proptest! {
    #[test]
    fn ball_collisions_conserve_momentum_and_never_gain_energy(
        ma in 0.1f64..10.0, mb in 0.1f64..10.0,
        va in prop::array::uniform3(-5.0f64..5.0), vb in prop::array::uniform3(-5.0f64..5.0),
        dir in prop::array::uniform3(-1.0f64..1.0), c_r in 0.0f64..=1.0,
    ) {
        prop_assume!(dir.iter().map(|d| d * d).sum::<f64>() > 1e-2);
        let (_, v, _) = two_balls(ma, mb, va, vb, dir, c_r);
        let mut v0 = [0.0; 6];
        v0[..3].copy_from_slice(&va);
        v0[3..].copy_from_slice(&vb);
        let scale: f64 = (0..3).map(|d| (ma * va[d]).abs() + (mb * vb[d]).abs()).sum();
        for d in 0..3 {
            let before = ma * va[d] + mb * vb[d];
            let after = ma * v[d] + mb * v[3 + d];
            prop_assert!((after - before).abs() <= 1e-12 * scale, "momentum {before} -> {after}");
        }
        let (k0, k1) = (ke([ma, mb], &v0), ke([ma, mb], &v));
        prop_assert!(k1 <= k0 * (1.0 + 1e-12), "kinetic energy grew {k0} -> {k1}");
    }

    #[test]
    fn elastic_ball_collisions_conserve_energy(
        ma in 0.1f64..10.0, mb in 0.1f64..10.0,
        va in prop::array::uniform3(-5.0f64..5.0), vb in prop::array::uniform3(-5.0f64..5.0),
        dir in prop::array::uniform3(-1.0f64..1.0),
    ) {
        prop_assume!(dir.iter().map(|d| d * d).sum::<f64>() > 1e-2);
        let (_, v, _) = two_balls(ma, mb, va, vb, dir, 1.0);
        let mut v0 = [0.0; 6];
        v0[..3].copy_from_slice(&va);
        v0[3..].copy_from_slice(&vb);
        let (k0, k1) = (ke([ma, mb], &v0), ke([ma, mb], &v));
        prop_assert!((k1 - k0).abs() <= 1e-12 * k0.max(1e-300), "{k0} -> {k1}");
    }
}

#[test]
fn inelastic_collision_of_equal_balls_matches_lecture_formula() {
    // Head-on along x: u_a = 1, u_b = −1, c_R = 0.5, m_a = 1, m_b = 3:
    // v_a = (m_a u_a + m_b u_b − m_b c_R(u_a − u_b))/(m_a + m_b) = (1 − 3 − 3)/4.
    let (_, v, hit) = two_balls(
        1.0,
        3.0,
        [-1.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        0.5,
    );
    assert_eq!(hit, 1.0);
    // Here a sits at +x moving −x (towards b): u_a = −1, u_b = 1 along N = +x.
    let (ma, mb, ua, ub, c) = (1.0, 3.0, -1.0, 1.0, 0.5);
    let va = (ma * ua + mb * ub - mb * c * (ua - ub)) / (ma + mb);
    let vb = (ma * ua + mb * ub - ma * c * (ub - ua)) / (ma + mb);
    assert!(
        (v[0] - va).abs() < 1e-15 && (v[3] - vb).abs() < 1e-15,
        "{v:?}"
    );
}

#[test]
fn hitting_a_kinematic_particle_gives_lecture_velocity() {
    // Kinematic b moving at u_b = 1 along x, dynamic a at u_a = −2 coming
    // from +x. v_a = u_b − c_R(u_a − u_b) = 1 + 0.5·3 = 2.5.
    let mut p = Particles::new();
    let b = p.push_kinematic(Path::Line {
        start: [0.0; 3],
        velocity: [1.0, 0.0, 0.0],
    });
    let a = p.push_dynamic(1.0, [0.3, 0.0, 0.0], [-2.0, 0.0, 0.0]);
    p.set_radius(a, 0.1);
    p.set_radius(b, 0.1);
    let sys = ParticleSystem::new(p, ()).with_ball_contacts(0.5);
    let mut sim = Simulation::new(sys, "symplectic_euler", 1e-3).unwrap();
    let mut hit = None;
    for _ in 0..200 {
        sim.step().unwrap();
        // The kinematic particle stays exactly on its path.
        let t = sim.t();
        assert_eq!(sim.x()[0], t);
        assert_eq!(sim.v()[0], 1.0);
        if sim.v()[3] > 0.0 && hit.is_none() {
            hit = Some(sim.v()[3]);
        }
    }
    assert_eq!(hit, Some(2.5));
    assert_eq!(sim.v()[3], 2.5, "after the hit a moves freely");
}

#[test]
fn kinematic_particles_follow_their_path_under_forces_and_collisions() {
    let path = Path::Circle {
        center: [0.0, 0.5, 0.0],
        radius: 0.4,
        omega: 3.0,
        phase: 0.0,
        e1: [1.0, 0.0, 0.0],
        e2: [0.0, 1.0, 0.0],
    };
    for id in [
        "symplectic_euler",
        "lecture_newmark",
        "rk4",
        "central_difference",
    ] {
        let mut p = Particles::new();
        let k = p.push_kinematic(path.clone());
        p.set_radius(k, 0.2);
        for i in 0..5 {
            let j = p.push_dynamic(0.5, [-0.4 + 0.2 * i as f64, 0.8, 0.0], [0.0; 3]);
            p.set_radius(j, 0.1);
        }
        let sys = ParticleSystem::new(
            p,
            (
                Gravity::new([0.0, -G, 0.0]),
                particles::Drag {
                    k: 0.1,
                    air: vec![],
                },
            ),
        )
        .with_collider(ground(Material {
            restitution: 0.5,
            static_friction: 0.3,
            kinetic_friction: 0.2,
        }))
        .with_ball_contacts(0.7);
        let mut sim = Simulation::new(sys, id, 1e-3).unwrap();
        let mut contacts = 0;
        for _ in 0..1500 {
            sim.step().unwrap();
            contacts += sim.system().ball_contacts().unwrap().stats().impulses;
            let (x, v) = path.eval(sim.t());
            assert_eq!(&sim.x()[..3], &x, "{id} at t = {}", sim.t());
            assert_eq!(&sim.v()[..3], &v, "{id} at t = {}", sim.t());
        }
        assert!(contacts > 0, "{id}: the paddle never hit anything");
    }
}

/// A gas of balls in free space (no forces, no walls): every contact is a
/// two-body exchange, so the whole system conserves linear momentum, and
/// kinetic energy too when c_R = 1; with c_R < 1 kinetic energy never grows.
fn gas(c_r: f64) -> Vec<particles::Invariants> {
    let mut p = Particles::new();
    let mut s: u64 = 99;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for k in 0..512 {
        let x = [
            (k % 8) as f64 * 0.25,
            ((k / 8) % 8) as f64 * 0.25,
            (k / 64) as f64 * 0.25,
        ];
        let i = p.push_dynamic(0.5 + rnd() + 0.5, x, [rnd(), rnd(), rnd()]);
        p.set_radius(i, 0.1);
    }
    let sys = ParticleSystem::new(p, ()).with_ball_contacts(c_r);
    let mut sim = Simulation::new(sys, "symplectic_euler", 2e-3).unwrap();
    let mut out = vec![sim.invariants()];
    let mut impulses = 0;
    for _ in 0..500 {
        sim.step().unwrap();
        impulses += sim.system().ball_contacts().unwrap().stats().impulses;
        out.push(sim.invariants());
    }
    assert!(impulses > 100, "only {impulses} collisions");
    out
}

#[test]
fn ball_gas_conserves_momentum_and_elastic_gas_conserves_energy() {
    for c_r in [1.0, 0.5, 0.0] {
        let inv = gas(c_r);
        let (p0, k0) = (inv[0].momentum, inv[0].kinetic);
        // Σ m|v| ≤ √(Σm · 2K) (Cauchy–Schwarz), Σm < 512 · 1.5.
        let scale = (768.0 * 2.0 * k0).sqrt();
        for s in &inv {
            for d in 0..3 {
                assert!(
                    (s.momentum[d] - p0[d]).abs() < 1e-12 * scale,
                    "c_R {c_r}: {:?} vs {p0:?}",
                    s.momentum
                );
            }
        }
        if c_r == 1.0 {
            let worst = inv
                .iter()
                .map(|s| (s.kinetic - k0).abs() / k0)
                .fold(0.0, f64::max);
            assert!(worst < 1e-12, "elastic gas energy error {worst}");
        } else {
            for w in inv.windows(2) {
                assert!(
                    w[1].kinetic <= w[0].kinetic * (1.0 + 1e-14),
                    "c_R {c_r}: energy grew"
                );
            }
            assert!(inv.last().unwrap().kinetic < 0.9 * k0);
        }
    }
}

#[test]
fn lecture_newmark_half_step_hook_removes_the_creep_of_static_friction() {
    // With collisions at the lecture's step 2 the half-step velocity is
    // stopped by static friction before x moves (step 3), so a held particle
    // does not creep at all; end-of-step-only schemes creep by g sinθ Δt² per
    // step (see the slope test above).
    let theta = f64::atan(0.4);
    let sys = on_slope_system(theta, 0.5, 0.3);
    let mut sim = Simulation::new(sys, "lecture_newmark", 1e-3).unwrap();
    sim.run(1.0, 1000, |_, _, _| {}).unwrap();
    let d = (sim.x()[0].powi(2) + sim.x()[1].powi(2)).sqrt();
    assert!(d < 1e-12, "moved {d}");
    assert!(sim.v().iter().all(|c| c.abs() < 1e-12), "{:?}", sim.v());
}
