//! The adaptive order-4 L-stable `esdirk` (Kennedy & Carpenter's
//! ESDIRK4(3)6L[2]SA): tolerance proportionality on Kepler, Robertson over
//! [0, 10⁵] against the published reference, Van der Pol μ = 1000 over one
//! period, the fixed-step order, and the error for a DIRK without an
//! embedded estimate.

use ode::adaptive::{AdaptiveStepper, Tolerances};
use ode::fit::loglog_slope;
use ode::implicit::Dirk;
use ode::problems::{Kepler, LinearScalar, Problem, Robertson, VanDerPol};
use ode::solve::{Ivp, Output, Scheme, SolveOptions};
use ode::{Catalog, OdeError, Stepper};

fn final_opts() -> SolveOptions<'static> {
    SolveOptions {
        output: Output::Final,
        ..Default::default()
    }
}

/// Global error at t₁ over rtol = atol = 10⁻³ … 10⁻¹⁰ on Kepler (e = 0.5,
/// one orbit, exact solution): with local extrapolation the error of an
/// order-4 method controlled by an order-3 estimate falls like tol^(4/4),
/// and stays within a stated factor of the tolerance.
#[test]
fn tolerance_proportionality_on_kepler() {
    let cat = Catalog::standard();
    let p = Kepler::new(0.5);
    let t1 = 2.0 * std::f64::consts::PI;
    let mut exact = vec![0.0; 4];
    assert!(p.exact(t1, &mut exact));
    let tols: Vec<f64> = (3..=10).map(|k| 10f64.powi(-k)).collect();
    let errs: Vec<f64> = tols
        .iter()
        .map(|&tol| {
            let s = cat
                .solve(
                    &Ivp::new(&p, (0.0, t1), &p.y0()),
                    "esdirk",
                    Scheme::adaptive(tol, tol),
                    &final_opts(),
                )
                .unwrap();
            s.y_end
                .iter()
                .zip(&exact)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        })
        .collect();
    let slope = loglog_slope(&tols, &errs);
    assert!((slope - 1.0).abs() < 0.15, "slope {slope}, errors {errs:?}");
    for (t, e) in tols.iter().zip(&errs) {
        assert!(*e < 500.0 * t, "error {e:e} at tol {t:e}");
    }
}

/// Robertson at rtol 1e-6, atol 1e-10 (as `trbdf2` in adaptive_stiff.rs):
/// bounded steps, y₁ + y₂ + y₃ = 1 to 1e-10, and the state at t = 40
/// within 1e-6 relative + 10·atol absolute of Hairer & Wanner's reference
/// (*Solving ODEs II*, §IV.10: 0.7158270687, 9.185534765e-6,
/// 0.2841637457): y₁ and y₃ to 1e-6 relative, two digits more than
/// `trbdf2`'s 1e-4 at the same tolerance; the small y₂ to the atol scale.
#[test]
fn robertson_to_1e5() {
    let cat = Catalog::standard();
    let p = Robertson;
    let opts = SolveOptions {
        output: Output::Times(vec![40.0, 1e3, 1e5]),
        ..Default::default()
    };
    let s = cat
        .solve(
            &Ivp::new(&p, (0.0, 1e5), &p.y0()),
            "esdirk",
            Scheme::adaptive(1e-6, 1e-10),
            &opts,
        )
        .unwrap();
    assert!(s.stats.accepted < 500, "{:?}", s.stats);
    for i in 0..s.len() {
        let y = s.state(i);
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-10, "{y:?}");
    }
    let want = [0.7158270687, 9.185534765e-6, 0.2841637457];
    for (got, want) in s.state(0).iter().zip(want) {
        assert!((got - want).abs() < 1e-6 * want + 1e-9, "{got} vs {want}");
    }
    // J and W reused: far fewer Jacobians than steps.
    assert!(
        s.stats.work.jac_evals < s.stats.accepted / 4,
        "{:?}",
        s.stats
    );
}

/// Van der Pol μ = 1000 from (2, 0) over one period T ≈ 1614.4 (see
/// adaptive_stiff.rs): a bounded number of steps at rtol 1e-6, and back
/// near the start (y₁ ≈ 2, the relaxation cycle's maximum).
#[test]
fn van_der_pol_stiff_one_period() {
    let cat = Catalog::standard();
    let p = VanDerPol::new(1000.0);
    let s = cat
        .solve(
            &Ivp::new(&p, (0.0, 1614.4), &p.y0()),
            "esdirk",
            Scheme::adaptive(1e-6, 1e-6),
            &final_opts(),
        )
        .unwrap();
    assert!(s.stats.accepted < 2000, "{:?}", s.stats);
    assert!(s.stats.rejected < s.stats.accepted, "{:?}", s.stats);
    assert!((s.y_end[0] - 2.0).abs() < 0.01, "{:?}", s.y_end);
}

/// Fixed steps with the order-4 weights on y' = −y: the fitted order is 4.
#[test]
fn fixed_step_order_is_four() {
    let p = LinearScalar::new(-1.0);
    let mut hs = Vec::new();
    let mut errs = Vec::new();
    for k in 0..4 {
        let steps = 8 << k;
        let h = 1.0 / steps as f64;
        let mut m = Dirk::esdirk(1);
        let mut y = [1.0];
        for i in 0..steps {
            Stepper::step(&mut m, &p, i as f64 * h, h, &mut y).unwrap();
        }
        hs.push(h);
        errs.push((y[0] - (-1.0f64).exp()).abs());
    }
    let slope = loglog_slope(&hs, &errs);
    assert!((slope - 4.0).abs() < 0.15, "order {slope}, errors {errs:?}");
}

#[test]
fn a_dirk_without_an_embedded_estimate_cannot_adapt() {
    let mut m = Dirk::sdirk2(1);
    let tol = Tolerances::new(1e-6, 1e-9, 1).unwrap();
    let mut y1 = [0.0];
    let r = AdaptiveStepper::attempt(
        &mut m,
        &LinearScalar::new(-1.0),
        0.0,
        0.1,
        &[1.0],
        &mut y1,
        &tol,
    );
    assert!(matches!(r, Err(OdeError::Unsupported { .. })), "{r:?}");
}
