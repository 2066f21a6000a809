//! Stability boundaries of the mechanical schemes on the undamped
//! oscillator x'' = −x, found twice: by stepping (bisection on Δt for
//! bounded growth over 20 000 steps) and from the amplification matrix
//! (bisection on its spectral radius), compared with each other to 1e-4 and
//! with theory (slides "Newmark Methods"; Ω_c = 1/√(γ/2 − β) for γ = ½):
//! central difference 2, Fox–Goodwin √6, linear acceleration 2√3, and 2 for
//! symplectic Euler (trace 2 − Ω², determinant 1) and for the lecture's
//! scheme, which is velocity Verlet without velocity-dependent forces.

mod newmark_support;

use newmark_support::build;
use ode::OdeError;
use ode::mechanical::analysis::{CriticalSearch, newmark_closed_form};
use ode::mechanical::systems::DampedOscillator;
use ode::mechanical::{DynMechStepper, MechanicalSystem, amplification, catalog, critical_omega};

const STEPS: usize = 20_000;

/// `true` if the state stays below 1e6 times its start over `STEPS` steps.
fn bounded(s: &mut DynMechStepper, omega_dt: f64) -> bool {
    let osc = DampedOscillator::new(1.0, 0.0, 1.0);
    let sys: &dyn MechanicalSystem = &osc;
    let (mut x, mut v) = ([1.0], [1.0]);
    s.reset();
    for k in 0..STEPS {
        match s.step(sys, k as f64 * omega_dt, omega_dt, &mut x, &mut v) {
            Ok(_) => {}
            Err(OdeError::NonFinite { .. }) => return false,
            Err(e) => panic!("{}: {e}", s.id()),
        }
        if x[0].abs().max(v[0].abs()) > 1e6 {
            return false;
        }
    }
    true
}

/// Stepping boundary: doubling from Ω = 0.1 to the first unbounded Ω, then
/// bisection to 1e-7. `None` if bounded up to Ω = 1000.
fn stepping_critical(id: &str) -> Option<f64> {
    let mut s = build(id, 1);
    let mut lo = 0.1;
    assert!(bounded(&mut s, lo), "{id} unbounded already at Ω = 0.1");
    let mut hi = lo;
    loop {
        hi *= 2.0;
        if hi > 1000.0 {
            return None;
        }
        if !bounded(&mut s, hi) {
            break;
        }
        lo = hi;
    }
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        if bounded(&mut s, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

#[test]
fn stepping_and_amplification_boundaries_agree_with_theory() {
    let theory = [
        ("central_difference", Some(2.0)),
        ("fox_goodwin", Some(6f64.sqrt())),
        ("linear_acceleration", Some(2.0 * 3f64.sqrt())),
        ("symplectic_euler", Some(2.0)),
        ("lecture_newmark", Some(2.0)),
        ("average_acceleration", None),
        ("newmark_dissipative", None),
    ];
    for (id, expect) in theory {
        let from_matrix =
            critical_omega(build(id, 1).as_mut(), 0.0, CriticalSearch::default()).unwrap();
        let from_steps = stepping_critical(id);
        match (expect, from_matrix, from_steps) {
            (Some(t), Some(m), Some(s)) => {
                assert!((m - t).abs() < 1e-6, "{id}: matrix Ω_c {m} vs theory {t}");
                assert!((s - m).abs() < 1e-4, "{id}: stepping Ω_c {s} vs matrix {m}");
            }
            (None, None, None) => {}
            other => panic!("{id}: theory/matrix/stepping = {other:?}"),
        }
    }
}

#[test]
fn every_scheme_with_a_boundary_agrees_between_stepping_and_matrix() {
    // Yoshida's boundary has no simple closed form here; the two
    // measurements must still agree.
    for e in catalog() {
        let m = critical_omega(
            (e.build)(1).unwrap().as_mut(),
            0.0,
            CriticalSearch::default(),
        )
        .unwrap();
        if m == Some(0.0) {
            // No stable range: growth at small Ω is checked in newmark_energy.
            assert_eq!(e.id, "constant_acceleration");
            continue;
        }
        let s = stepping_critical(e.id);
        match (m, s) {
            (Some(m), Some(s)) => assert!((s - m).abs() < 1e-4, "{}: {s} vs {m}", e.id),
            (None, None) => {}
            other => panic!("{}: matrix/stepping = {other:?}", e.id),
        }
    }
}

#[test]
fn unconditionally_stable_schemes_stay_bounded_at_omega_100() {
    for id in ["average_acceleration", "newmark_dissipative"] {
        let mut s = build(id, 1);
        assert!(bounded(&mut s, 100.0), "{id}");
        let a = amplification(s.as_mut(), 100.0, 0.0).unwrap();
        assert!(
            a.spectral_radius <= 1.0 + 1e-12,
            "{id}: ρ = {}",
            a.spectral_radius
        );
    }
}

#[test]
fn stepped_matrices_match_newmark_closed_forms() {
    for e in catalog().into_iter().filter(|e| e.beta.is_some()) {
        let mut s = (e.build)(1).unwrap();
        for zeta in [0.0, 0.05, 0.3] {
            for om in [0.01, 0.3, 1.0, 1.9, 5.0, 40.0] {
                let a = amplification(s.as_mut(), om, zeta).unwrap();
                let c = newmark_closed_form(e.beta.unwrap(), e.gamma.unwrap(), om, zeta);
                for r in 0..2 {
                    for k in 0..2 {
                        let d = (a.matrix[r][k] - c.matrix[r][k]).abs();
                        assert!(
                            d < 1e-10 * (1.0 + c.matrix[r][k].abs()),
                            "{} {om} {zeta}",
                            e.id
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn period_errors_and_damping_match_closed_forms() {
    // Undamped trapezoidal rule: λ = (1 − Ω²/4 ± iΩ)/(1 + Ω²/4), θ = 2 atan(Ω/2).
    // Central difference: cos θ = 1 − Ω²/2. Both have |λ| = 1: no damping.
    let mut aa = build("average_acceleration", 1);
    let mut cd = build("central_difference", 1);
    for om in [0.1, 0.5, 1.0, 1.5] {
        let a = amplification(aa.as_mut(), om, 0.0).unwrap();
        let t = om / (2.0 * (om / 2.0).atan()) - 1.0;
        assert!((a.relative_period_error.unwrap() - t).abs() < 1e-12);
        assert!(a.algorithmic_damping.unwrap().abs() < 1e-12);
        let c = amplification(cd.as_mut(), om, 0.0).unwrap();
        let t = om / (1.0 - om * om / 2.0).acos() - 1.0;
        assert!((c.relative_period_error.unwrap() - t).abs() < 1e-10);
        assert!(c.algorithmic_damping.unwrap().abs() < 1e-12);
    }
    // γ > ½ damps, more at larger Ω; the exact damped oscillator's ξ̄ is
    // recovered in the Δt → 0 limit.
    let mut nd = build("newmark_dissipative", 1);
    let xi: Vec<f64> = [0.1, 1.0, 3.0]
        .iter()
        .map(|&om| {
            amplification(nd.as_mut(), om, 0.0)
                .unwrap()
                .damping_ratio
                .unwrap()
        })
        .collect();
    assert!(xi[0] > 0.0 && xi[0] < xi[1] && xi[1] < xi[2], "{xi:?}");
    let mut fg = build("fox_goodwin", 1);
    let a = amplification(fg.as_mut(), 1e-3, 0.1).unwrap();
    assert!(a.algorithmic_damping.unwrap().abs() < 1e-5);
}
