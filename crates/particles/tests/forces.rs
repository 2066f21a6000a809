//! Forces against their formulas (slides "Magnetism", "Spring Force") and
//! their Jacobian products against finite differences.

use ode::mechanical::MechanicalSystem;
use particles::{
    Drag, Field, Force, Magnets, Pairwise, ParticleSystem, Particles, Simulation, Spring, Springs,
    Wind,
};
use proptest::prelude::*;

#[test]
fn magnet_force_matches_formula_in_size_and_sign() {
    let mu = 1.3;
    let r = 1.5;
    for (q1, q2) in [(2.0, -3.0), (2.0, 3.0), (-1.0, -0.5)] {
        let mut p = Particles::new();
        let a = p.push_dynamic(1.0, [0.2, 0.1, -0.3], [0.0; 3]);
        let b = p.push_dynamic(1.0, [0.2, 0.1 + r, -0.3], [0.0; 3]);
        p.set_charge(a, q1);
        p.set_charge(b, q2);
        let m = Magnets::new(&p, mu, 1e-4);
        let mut f = [0.0; 6];
        m.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
        let size = mu * q1 * q2 / (4.0 * std::f64::consts::PI * r * r);
        // b is at +y from a: like poles (q1 q2 > 0) push a towards −y.
        assert!(
            (f[1] + size).abs() < 1e-8 * size.abs(),
            "{q1} {q2}: {f:?} vs {size}"
        );
        assert_eq!(f[1] < 0.0, q1 * q2 > 0.0);
        for d in 0..3 {
            assert_eq!(f[d], -f[3 + d], "Newton's third law");
        }
        assert_eq!((f[0], f[2]), (0.0, 0.0));
    }
}

/// Two masses (1 and 2) on an undamped spring, stretched and moving.
fn spring_pair() -> ParticleSystem<(Springs,)> {
    let mut p = Particles::new();
    p.push_dynamic(1.0, [0.0; 3], [0.0, 0.3, 0.0]);
    p.push_dynamic(2.0, [1.2, 0.0, 0.0], [0.0; 3]);
    let springs = Springs(vec![Spring {
        a: 0,
        b: 1,
        k: 100.0,
        kd: 0.0,
        rest: 1.0,
    }]);
    ParticleSystem::new(p, (springs,))
}

#[test]
fn undamped_spring_pair_energy_stays_bounded_under_symplectic_euler() {
    let mut sim = Simulation::new(spring_pair(), "symplectic_euler", 0.01).unwrap();
    let e0 = sim.invariants().total;
    let mut dev = Vec::with_capacity(10_000);
    for _ in 0..10_000 {
        sim.step().unwrap();
        dev.push((sim.invariants().total - e0).abs() / e0);
    }
    let early = dev[..1000].iter().cloned().fold(0.0, f64::max);
    let late = dev[9000..].iter().cloned().fold(0.0, f64::max);
    // ω = √(k(1/m₁ + 1/m₂)) ≈ 12.2, ωΔt ≈ 0.12: the modified energy of the
    // symplectic scheme differs from E by O(ωΔt), and does not drift.
    assert!(late < 0.15, "energy error {late}");
    assert!(
        late < 1.5 * early,
        "energy drifts: early {early}, late {late}"
    );
    // Forward Euler on the same system gains energy without bound.
    let mut fe = Simulation::new(spring_pair(), "forward_euler", 0.01).unwrap();
    for _ in 0..2000 {
        fe.step().unwrap();
    }
    assert!(fe.invariants().total > 2.0 * e0, "forward Euler grows");
}

type All = (Springs, Magnets, Drag, Wind, Pairwise);

fn system(x: &[f64]) -> ParticleSystem<All> {
    let mut p = Particles::new();
    for i in 0..4 {
        let j = p.push_dynamic(
            1.0 + i as f64,
            [x[3 * i], x[3 * i + 1], x[3 * i + 2]],
            [0.0; 3],
        );
        p.set_charge(j, if i % 2 == 0 { 1.0 } else { -0.7 });
    }
    let vortex = Field::Vortex {
        center: [0.1, 0.2, 0.0],
        axis: [0.0, 0.0, 1.0],
        strength: 2.0,
        core: 0.3,
    };
    let springs = Springs(vec![
        Spring {
            a: 0,
            b: 1,
            k: 10.0,
            kd: 0.7,
            rest: 0.5,
        },
        Spring {
            a: 1,
            b: 2,
            k: 5.0,
            kd: 0.2,
            rest: 1.0,
        },
        Spring {
            a: 3,
            b: 0,
            k: 2.0,
            kd: 1.0,
            rest: 0.2,
        },
    ]);
    let magnets = Magnets::new(&p, 2.0, 0.1);
    let flock = Pairwise::new(1.0, 0.3, 0.5, 1.0, 10.0);
    ParticleSystem::new(
        p,
        (
            springs,
            magnets,
            Drag {
                k: 0.4,
                air: vec![vortex.clone()],
            },
            Wind {
                fields: vec![vortex],
            },
            flock,
        ),
    )
}

proptest! {
    #[test]
    fn jacobian_products_match_finite_differences(
        x in prop::collection::vec(-1.0f64..1.0, 12),
        v in prop::collection::vec(-1.0f64..1.0, 12),
        d in prop::collection::vec(-1.0f64..1.0, 12),
    ) {
        // Keep particles apart so every force is smooth here.
        let x: Vec<f64> = x.iter().enumerate().map(|(k, c)| c + 2.0 * (k / 3) as f64).collect();
        let sys = system(&x);
        let h = 1e-6;
        let f = |xx: &[f64], vv: &[f64]| {
            let mut out = vec![0.0; 12];
            sys.force(0.3, xx, vv, &mut out);
            out
        };
        let shift = |a: &[f64], s: f64| a.iter().zip(&d).map(|(a, d)| a + s * d).collect::<Vec<_>>();
        let mut jx = vec![0.0; 12];
        let mut jv = vec![0.0; 12];
        prop_assert!(sys.force_dx(0.3, &x, &v, &d, &mut jx));
        prop_assert!(sys.force_dv(0.3, &x, &v, &d, &mut jv));
        let (fp, fm) = (f(&shift(&x, h), &v), f(&shift(&x, -h), &v));
        let (gp, gm) = (f(&x, &shift(&v, h)), f(&x, &shift(&v, -h)));
        for k in 0..12 {
            let fdx = (fp[k] - fm[k]) / (2.0 * h);
            let fdv = (gp[k] - gm[k]) / (2.0 * h);
            prop_assert!((fdx - jx[k]).abs() < 1e-5 * (1.0 + fdx.abs()), "dx[{k}]: {fdx} vs {}", jx[k]);
            prop_assert!((fdv - jv[k]).abs() < 1e-5 * (1.0 + fdv.abs()), "dv[{k}]: {fdv} vs {}", jv[k]);
        }
        // The diagonal of ∂F/∂v, probed with unit vectors.
        let mut diag = vec![0.0; 12];
        prop_assert!(sys.force_dv_diagonal(0.3, &x, &v, &mut diag));
        for k in 0..12 {
            let mut e = vec![0.0; 12];
            e[k] = 1.0;
            let mut col = vec![0.0; 12];
            sys.force_dv(0.3, &x, &v, &e, &mut col);
            prop_assert!((col[k] - diag[k]).abs() < 1e-12);
        }
    }
}

#[test]
fn blow_up_is_an_error_naming_the_particle_not_a_nan() {
    for id in ["forward_euler", "central_difference"] {
        let mut p = Particles::new();
        p.push_kinematic(particles::Path::Static { at: [0.0; 3] });
        p.push_dynamic(1.0, [1.5, 0.0, 0.0], [0.0; 3]);
        let springs = Springs(vec![Spring {
            a: 0,
            b: 1,
            k: 1e4,
            kd: 0.0,
            rest: 1.0,
        }]);
        // ωΔt = 100·0.1 = 10, far beyond either scheme's limit (2).
        let mut sim = Simulation::new(ParticleSystem::new(p, (springs,)), id, 0.1).unwrap();
        let err = (0..10_000)
            .find_map(|_| sim.step().err())
            .expect("must blow up");
        match err {
            particles::ParticleError::NonFinite { particle, .. } => assert_eq!(particle, 1, "{id}"),
            e => panic!("{id}: {e}"),
        }
    }
}

#[test]
fn flock_repels_at_short_range_and_attracts_at_long_range() {
    let flock = Pairwise::new(2.0, 0.2, 1.0, 1.0, 5.0);
    // −U′(r) = C_r/ℓ_r e^{−r/ℓ_r} − C_a/ℓ_a e^{−r/ℓ_a} changes sign at
    // r* = ln((C_r ℓ_a)/(C_a ℓ_r)) / (1/ℓ_r − 1/ℓ_a).
    let r_star = ((2.0 * 1.0) / (1.0 * 0.2f64)).ln() / (1.0 / 0.2 - 1.0);
    for (r, repel) in [(0.5 * r_star, true), (2.0 * r_star, false)] {
        let mut p = Particles::new();
        p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
        p.push_dynamic(1.0, [r, 0.0, 0.0], [0.0; 3]);
        let mut f = [0.0; 6];
        flock.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
        let expect = 2.0 / 0.2 * (-r / 0.2f64).exp() - (-r).exp();
        assert!((-f[0] - expect).abs() < 1e-14, "{} vs {expect}", -f[0]);
        assert_eq!(f[0] < 0.0, repel, "r = {r}");
    }
}
