//! Bad input and numerical failure give an `OdeError` with context, never a
//! panic or a silent NaN.

mod newmark_support;

use ode::mechanical::systems::DampedOscillator;
use ode::mechanical::{
    LectureNewmark, MechStepper, MechanicalSystem, Newmark, NewmarkOptions, catalog,
};
use ode::{LinearError, OdeError};

#[test]
fn bad_step_and_dimensions_are_errors_for_every_scheme() {
    let osc = DampedOscillator::new(1.0, 0.1, 1.0);
    let sys: &dyn MechanicalSystem = &osc;
    for e in catalog() {
        let mut s = (e.build)(1).unwrap();
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let r = s.step(sys, 0.0, dt, &mut [1.0], &mut [0.0]);
            assert!(
                matches!(r, Err(OdeError::InvalidStep { .. })),
                "{}: {r:?}",
                e.id
            );
        }
        let r = s.step(sys, 0.0, 0.1, &mut [1.0, 2.0], &mut [0.0]);
        assert!(
            matches!(r, Err(OdeError::DimensionMismatch { what: "x", .. })),
            "{}",
            e.id
        );
        let mut big = (e.build)(2).unwrap();
        let r = big.step(sys, 0.0, 0.1, &mut [1.0, 2.0], &mut [0.0, 0.0]);
        assert!(
            matches!(
                r,
                Err(OdeError::DimensionMismatch {
                    what: "system dof",
                    ..
                })
            ),
            "{}",
            e.id
        );
    }
}

#[test]
fn blow_up_is_reported_at_its_step() {
    // Central difference far beyond Ω = 2 overflows to ∞ within a few
    // hundred steps; the step that produced it says so.
    let osc = DampedOscillator::new(1.0, 0.0, 1.0);
    let mut s = Newmark::central_difference(1);
    let (mut x, mut v) = ([1.0], [0.0]);
    let mut err = None;
    for k in 0..10_000 {
        if let Err(e) = s.step(&osc, k as f64 * 3.0, 3.0, &mut x, &mut v) {
            err = Some(e);
            break;
        }
    }
    assert!(matches!(err, Some(OdeError::NonFinite { .. })), "{err:?}");
}

#[test]
fn invalid_parameters_are_option_errors() {
    assert!(matches!(
        Newmark::new(-0.1, 0.5, 1),
        Err(OdeError::InvalidOption { name: "beta", .. })
    ));
    assert!(matches!(
        Newmark::new(0.25, f64::NAN, 1),
        Err(OdeError::InvalidOption { name: "gamma", .. })
    ));
    let bad = NewmarkOptions {
        newton_rtol: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        LectureNewmark::with_options(1, bad),
        Err(OdeError::InvalidOption { .. })
    ));
}

/// A repelling spring F = +k x (negative stiffness) makes Newmark's matrix
/// M − βΔt²K = m − βΔt²k indefinite for Δt² > m/(βk): CG proves it by a
/// negative curvature, and the step reports it with its time.
#[test]
fn indefinite_newton_matrix_is_reported_as_not_spd() {
    struct Repel;
    impl MechanicalSystem for Repel {
        fn dof(&self) -> usize {
            2
        }
        fn inv_mass(&self) -> &[f64] {
            &[1.0, 1.0]
        }
        fn force(&self, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) {
            f[0] = 100.0 * x[0];
            f[1] = 100.0 * x[1];
        }
        fn velocity_dependent(&self) -> bool {
            false
        }
        fn force_dx(&self, _t: f64, _x: &[f64], _v: &[f64], d: &[f64], out: &mut [f64]) -> bool {
            out[0] = 100.0 * d[0];
            out[1] = 100.0 * d[1];
            true
        }
        fn force_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
            Some(vec![(0, 0), (1, 1)])
        }
        fn force_dx_values(&self, _t: f64, _x: &[f64], _v: &[f64], vals: &mut [f64]) -> bool {
            vals.fill(100.0);
            true
        }
    }
    let mut s = Newmark::average_acceleration(2);
    // m − βΔt²k = 1 − 0.25·1·100 < 0.
    let r = s.step(&Repel, 2.0, 1.0, &mut [1.0, 0.5], &mut [0.0, 0.0]);
    match r {
        Err(OdeError::Linear {
            t,
            source: LinearError::NotSpd { .. },
        }) => assert_eq!(t, 3.0),
        other => panic!("{other:?}"),
    }
    // Sparse LU needs no definiteness: a = 100 x with x = x̃ + ¼a gives
    // a = 100 x̃ / (1 − 25) exactly.
    let mut s = Newmark::average_acceleration(2)
        .use_sparse_lu(&Repel)
        .unwrap();
    let (mut x, mut v) = ([1.0, 0.5], [0.0, 0.0]);
    s.step(&Repel, 2.0, 1.0, &mut x, &mut v).unwrap();
    // x̃ = x₀ + ¼·a₀ with a₀ = 100 x₀, so x₁ = x̃ + ¼a₁ = x̃(1 + 25/(−24)).
    for (x1, x0) in x.iter().zip([1.0, 0.5]) {
        let xt = x0 + 0.25 * 100.0 * x0;
        assert!(
            (x1 - xt * (1.0 - 25.0 / 24.0)).abs() < 1e-12 * xt.abs(),
            "{x1}"
        );
    }
}

#[test]
fn sparse_lu_without_a_pattern_is_unsupported() {
    let r = Newmark::average_acceleration(1).use_sparse_lu(&Cubic(1.0));
    assert!(matches!(r, Err(OdeError::Unsupported { .. })), "{r:?}");
    let osc = DampedOscillator::new(1.0, 0.0, 1.0);
    let r = LectureNewmark::new(2).use_sparse_lu(&osc);
    assert!(
        matches!(r, Err(OdeError::DimensionMismatch { .. })),
        "{r:?}"
    );
}

struct Cubic(f64);
impl MechanicalSystem for Cubic {
    fn dof(&self) -> usize {
        1
    }
    fn inv_mass(&self) -> &[f64] {
        &[1.0]
    }
    fn force(&self, _t: f64, _x: &[f64], v: &[f64], f: &mut [f64]) {
        f[0] = self.0 * v[0].powi(3);
    }
}

/// Anti-damping F = +v³: the lecture's half-step matrix M − (Δt/2)·3v² is
/// indefinite at Δt = 10, v = 3, and CG says so at its first iteration.
#[test]
fn anti_damping_half_step_is_not_spd() {
    let r = LectureNewmark::new(1).step(&Cubic(1.0), 0.0, 10.0, &mut [0.0], &mut [3.0]);
    assert!(
        matches!(
            r,
            Err(OdeError::Linear {
                t: 0.0,
                source: LinearError::NotSpd { iteration: 0, .. }
            })
        ),
        "{r:?}"
    );
}

/// Cubic damping F = −v³ is nonlinear in v: Newton needs several
/// iterations, and a cap of one is reported as non-convergence; with the
/// default cap the same step succeeds.
#[test]
fn newton_cap_is_an_error_and_default_converges() {
    let opts = NewmarkOptions {
        newton_max_iters: 1,
        ..Default::default()
    };
    let r = LectureNewmark::with_options(1, opts).unwrap().step(
        &Cubic(-1.0),
        0.0,
        0.5,
        &mut [0.0],
        &mut [3.0],
    );
    assert!(
        matches!(
            r,
            Err(OdeError::NewtonNotConverged {
                t: 0.0,
                iterations: 1,
                ..
            })
        ),
        "{r:?}"
    );
    let (mut x, mut v) = ([0.0], [3.0]);
    let st = LectureNewmark::new(1)
        .step(&Cubic(-1.0), 0.0, 0.5, &mut x, &mut v)
        .unwrap();
    assert!(st.newton_iters >= 3, "{st:?}");
    // v½ solves v½ = 3 − 0.25 v½³ (step 1).
    let vh = x[0] / 0.5;
    assert!((vh - 3.0 + 0.25 * vh.powi(3)).abs() < 1e-9, "v½ = {vh}");
}
