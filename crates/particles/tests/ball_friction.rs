//! Ball–ball contacts with friction: the lecture's static-then-kinetic rule
//! on the relative velocity, shared in inverse-mass proportion (slides
//! "Collision Response (Formulas)" and "Friction").

use particles::{
    Gravity, Material, ParticleSystem, Particles, Path, Simulation, collide::respond_contact,
};
use proptest::prelude::*;

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The lecture's formulas written out for a pair: V = v_a − v_b, N from b
/// to a, |j_n|/μ = (1 + c_R)|V·N| with μ the reduced mass,
/// V' = max(0, 1 − μ_f|j_n|/(μ|V_T|)) V_T − c_R V_N (μ_s first, μ_k if
/// that did not clamp), Δv_a = m_b/(m_a + m_b)(V' − V), Δv_b = −m_a/(m_a + m_b)(V' − V).
fn lecture_pair(ma: f64, mb: f64, va: V3, vb: V3, n: V3, m: &Material) -> (V3, V3) {
    let v: V3 = [0, 1, 2].map(|d| va[d] - vb[d]);
    let vn = dot(v, n);
    if vn >= 0.0 {
        return (va, vb);
    }
    let v_n = n.map(|c| c * vn);
    let v_t: V3 = [0, 1, 2].map(|d| v[d] - v_n[d]);
    let vt = dot(v_t, v_t).sqrt();
    let jn = (1.0 + m.restitution) * -vn;
    let f = if vt == 0.0 || 1.0 - m.static_friction * jn / vt <= 0.0 {
        0.0
    } else {
        (1.0 - m.kinetic_friction * jn / vt).max(0.0)
    };
    let vp: V3 = [0, 1, 2].map(|d| f * v_t[d] - m.restitution * v_n[d]);
    let dv: V3 = [0, 1, 2].map(|d| vp[d] - v[d]);
    (
        [0, 1, 2].map(|d| va[d] + mb / (ma + mb) * dv[d]),
        [0, 1, 2].map(|d| vb[d] - ma / (ma + mb) * dv[d]),
    )
}

fn pair(
    ma: f64,
    mb: f64,
    va: V3,
    vb: V3,
    dir: V3,
    m: Material,
) -> (ParticleSystem<()>, [f64; 6], [f64; 6], V3) {
    let l = dot(dir, dir).sqrt();
    let n = dir.map(|c| c / l);
    let mut p = Particles::new();
    let a = p.push_dynamic(ma, n.map(|c| 0.45 * c), va);
    let b = p.push_dynamic(mb, n.map(|c| -0.45 * c), vb);
    p.set_radius(a, 0.5);
    p.set_radius(b, 0.5);
    let sys = ParticleSystem::new(p, ()).with_ball_material(m);
    let mut x = [0.0; 6];
    let mut v = [0.0; 6];
    x.copy_from_slice(sys.particles().x0());
    v.copy_from_slice(sys.particles().v0());
    (sys, x, v, n)
}

proptest! {
    #[test]
    fn pair_friction_follows_the_lecture_rule_conserves_momentum_and_books_its_losses(
        ma in 0.1f64..10.0, mb in 0.1f64..10.0,
        va in prop::array::uniform3(-5.0f64..5.0), vb in prop::array::uniform3(-5.0f64..5.0),
        dir in prop::array::uniform3(-1.0f64..1.0), c_r in 0.0f64..=1.0,
        mu_k in 0.0f64..1.0, extra in 0.0f64..0.5,
    ) {
        prop_assume!(dot(dir, dir) > 1e-2);
        let m = Material { restitution: c_r, static_friction: mu_k + extra, kinetic_friction: mu_k };
        let (sys, mut x, mut v, n) = pair(ma, mb, va, vb, dir, m);
        sys.collide(0.0, &mut x, &mut v);
        let (ea, eb) = lecture_pair(ma, mb, va, vb, n, &m);
        let scale = 1.0 + dot(va, va).sqrt() + dot(vb, vb).sqrt();
        for d in 0..3 {
            prop_assert!((v[d] - ea[d]).abs() < 1e-12 * scale, "a: {v:?} vs {ea:?}");
            prop_assert!((v[3 + d] - eb[d]).abs() < 1e-12 * scale, "b: {v:?} vs {eb:?}");
            let before = ma * va[d] + mb * vb[d];
            let after = ma * v[d] + mb * v[3 + d];
            prop_assert!((after - before).abs() < 1e-12 * scale * (ma + mb));
        }
        let k = |a: &[f64]| 0.5 * ma * dot([a[0], a[1], a[2]], [a[0], a[1], a[2]])
            + 0.5 * mb * dot([a[3], a[4], a[5]], [a[3], a[4], a[5]]);
        let mut v0 = [0.0; 6];
        v0[..3].copy_from_slice(&va);
        v0[3..].copy_from_slice(&vb);
        let e = sys.ball_contacts().unwrap().stats().energy;
        let lost = k(&v0) - k(&v);
        prop_assert!(lost >= -1e-12 * k(&v0));
        prop_assert!((lost - e.collisions - e.friction).abs() < 1e-10 * (1.0 + k(&v0)),
            "lost {lost}, booked {} + {}", e.collisions, e.friction);
        prop_assert_eq!(e.kinematic_work, 0.0);
    }
}

/// A ball of radius 0.1 resting on a static kinematic ball of radius 0.5 at
/// polar angle θ from its top, under gravity; distance moved in `t`.
fn on_ball(tan: f64, c_r: f64, id: &str, t: f64) -> f64 {
    let th = tan.atan();
    let mut p = Particles::new();
    let k = p.push_kinematic(Path::Static { at: [0.0; 3] });
    let at = [0.6 * th.sin(), 0.6 * th.cos(), 0.0];
    let b = p.push_dynamic(1.0, at, [0.0; 3]);
    p.set_radius(k, 0.5);
    p.set_radius(b, 0.1);
    let sys =
        ParticleSystem::new(p, (Gravity::new([0.0, -9.81, 0.0]),)).with_ball_material(Material {
            restitution: c_r,
            static_friction: 0.5,
            kinetic_friction: 0.3,
        });
    let mut sim = Simulation::new(sys, id, 1e-3).unwrap();
    sim.run(t, 1000, |_, _, _| {}).unwrap();
    let x = &sim.x()[3..];
    ((x[0] - at[0]).powi(2) + (x[1] - at[1]).powi(2) + x[2].powi(2)).sqrt()
}

#[test]
fn a_ball_sticks_on_a_ball_up_to_tan_theta_mu_s_at_every_restitution() {
    for id in ["symplectic_euler", "rk4", "lecture_newmark"] {
        for c_r in [0.0, 0.5, 0.8] {
            let (mut lo, mut hi) = (0.1, 1.0);
            for _ in 0..20 {
                let m = 0.5 * (lo + hi);
                if on_ball(m, c_r, id, 0.5) < 1e-6 {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            assert!(
                (lo - 0.5).abs() < 1e-3,
                "{id}, c_R = {c_r}: holds up to {lo}"
            );
            let held = on_ball(0.45, c_r, id, 2.0);
            assert!(held < 1e-9, "{id}, c_R = {c_r}: crept {held} m");
        }
    }
}

#[test]
fn resting_pairs_do_not_bounce() {
    // The response itself: an approach within the resting speed keeps no
    // normal velocity whatever c_R is.
    let m = Material {
        restitution: 0.9,
        static_friction: 0.0,
        kinetic_friction: 0.0,
    };
    let r = respond_contact([0.0, -0.01, 0.0], [0.0, 1.0, 0.0], &m, 0.02);
    assert!(r.resting);
    assert_eq!(r.v, [0.0; 3]);
}
