//! Every bad input to an explicit stepper or the fixed-step driver returns
//! its error (never a panic or a silent NaN).

mod common;

use common::explicit_methods;
use ode::driver::{FixedSpan, integrate_fixed_output};
use ode::problems::{LinearScalar, RiccatiManufactured};
use ode::{OdeError, OdeSystem, integrate_fixed};

/// y₀' = 0, y₁' = y₁²: component 1 blows up at t = 1 from y₁(0) = 1.
struct BlowUp;
impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = 0.0;
        d[1] = y[1] * y[1];
    }
}

#[test]
fn bad_step_sizes_are_rejected() {
    for (label, mut m) in explicit_methods(1) {
        for dt in [0.0, -0.1, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut y = [1.0];
            let r = m.step(&RiccatiManufactured, 0.0, dt, &mut y);
            assert!(
                matches!(r, Err(OdeError::InvalidStep { dt: d }) if d.to_bits() == dt.to_bits()),
                "{label} dt = {dt}: {r:?}"
            );
            assert_eq!(y[0], 1.0, "{label}: y changed on a rejected step");
            let r = integrate_fixed(
                m.as_mut(),
                &RiccatiManufactured,
                0.0,
                1.0,
                dt,
                &mut y,
                |_, _| {},
            );
            assert!(
                matches!(r, Err(OdeError::InvalidStep { .. })),
                "{label}: {r:?}"
            );
        }
    }
}

#[test]
fn dimension_mismatches_are_rejected() {
    for (label, mut m) in explicit_methods(2) {
        // y too short for the workspace.
        let mut y1 = [1.0];
        let r = m.step(&LinearScalar::new(-1.0), 0.0, 0.1, &mut y1);
        assert!(
            matches!(
                r,
                Err(OdeError::DimensionMismatch {
                    expected: 2,
                    found: 1,
                    ..
                })
            ),
            "{label}: {r:?}"
        );
        // Right-length y, system of another dimension.
        let mut y2 = [1.0, 2.0];
        let r = m.step(&LinearScalar::new(-1.0), 0.0, 0.1, &mut y2);
        assert!(
            matches!(r, Err(OdeError::DimensionMismatch { .. })),
            "{label}: {r:?}"
        );
        // Driver: y not matching the system.
        let r = integrate_fixed(
            m.as_mut(),
            &LinearScalar::new(-1.0),
            0.0,
            1.0,
            0.1,
            &mut y2,
            |_, _| {},
        );
        assert!(
            matches!(
                r,
                Err(OdeError::DimensionMismatch {
                    what: "y",
                    expected: 1,
                    found: 2
                })
            ),
            "{label}: {r:?}"
        );
    }
}

#[test]
fn bad_intervals_are_rejected() {
    let (_, mut m) = explicit_methods(1).remove(0);
    for (t0, t1) in [
        (1.0, 0.0),
        (f64::NAN, 1.0),
        (0.0, f64::INFINITY),
        (0.0, f64::NAN),
    ] {
        let mut y = [1.0];
        let r = integrate_fixed(
            m.as_mut(),
            &RiccatiManufactured,
            t0,
            t1,
            0.1,
            &mut y,
            |_, _| {},
        );
        assert!(
            matches!(r, Err(OdeError::InvalidInterval { .. })),
            "[{t0}, {t1}]: {r:?}"
        );
    }
    // Non-finite initial state.
    let mut y = [f64::NAN];
    let r = integrate_fixed(
        m.as_mut(),
        &RiccatiManufactured,
        0.0,
        1.0,
        0.1,
        &mut y,
        |_, _| {},
    );
    assert!(
        matches!(
            r,
            Err(OdeError::NonFinite {
                t: 0.0,
                index: 0,
                ..
            })
        ),
        "{r:?}"
    );
    // Output times out of order or out of range.
    let span = FixedSpan {
        t0: 0.0,
        t1: 1.0,
        dt: 0.1,
    };
    let mut y = [1.0];
    let r = integrate_fixed_output(
        m.as_mut(),
        &RiccatiManufactured,
        span,
        &mut y,
        &[0.2, 0.1],
        |_, _, _| {},
        |_, _| {},
    );
    assert!(
        matches!(r, Err(OdeError::UnsortedOutputTimes { index: 1, .. })),
        "{r:?}"
    );
    let r = integrate_fixed_output(
        m.as_mut(),
        &RiccatiManufactured,
        span,
        &mut y,
        &[2.0],
        |_, _, _| {},
        |_, _| {},
    );
    assert!(
        matches!(r, Err(OdeError::OutputTimeOutOfRange { index: 0, .. })),
        "{r:?}"
    );
}

#[test]
fn blow_up_reports_time_and_component() {
    for (label, mut m) in explicit_methods(2) {
        let mut y = [1.0, 1.0];
        let mut last = (0.0, [0.0; 2]);
        let r = integrate_fixed(m.as_mut(), &BlowUp, 0.0, 10.0, 0.05, &mut y, |t, y| {
            last = (t, [y[0], y[1]])
        });
        match r {
            Err(OdeError::NonFinite { t, index, value }) => {
                assert_eq!(index, 1, "{label}");
                assert!(!value.is_finite());
                // Reported at the end of the first step whose result is not
                // finite: one Δt after the last state the observer saw, which
                // was itself finite.
                assert!(
                    (t - (last.0 + 0.05)).abs() < 1e-12,
                    "{label}: t = {t}, last {}",
                    last.0
                );
                assert!(last.1.iter().all(|v| v.is_finite()));
                // The exact solution 1/(1 − t) is finite before t = 1.
                assert!(t > 0.9, "{label}: blew up at {t}");
            }
            other => panic!("{label}: expected NonFinite, got {other:?}"),
        }
    }
}
