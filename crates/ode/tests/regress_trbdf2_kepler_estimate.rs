//! Audit follow-up: `trbdf2` on Kepler (e = 0.5) was not monotone in the
//! tolerance (a larger final error at a tighter rtol). Suspects were the
//! error estimate and the controller. This file pins down the estimate: on
//! one step from the exact state the filtered estimate W⁻¹·Δt Σ(bᵢ − b̂ᵢ)fᵢ
//! must equal the true local error of the 2nd-order solution up to a
//! factor 1 + O(Δt) (the 3rd-order weights b̂ make the difference the
//! local error to leading order; W⁻¹ = I + O(dΔt‖J‖) on this non-stiff
//! problem), and it must scale as Δt³ (least squares over 5 step sizes).
//! It does at pericentre, in between and at apocentre, so the estimate is
//! not what makes the final error non-monotone. Measured over five orbits
//! with atol = 10⁻³·rtol: even with the stages solved to κ = 1e-6 and J
//! re-evaluated every step the final phase error is −8.3e-4 at rtol 1e-7
//! and −8.6e-4 at 3.2e-8 (it is a signed sum of local errors whose step
//! pattern is set by components crossing zero), while the largest error
//! over the orbit does decrease with rtol. With the default κ = 0.03 and a
//! kept J the stopped Newton iteration adds a drift of the opposite sign
//! (+5.9e-3 at rtol 1e-7), larger than the truncation part when atol ≪ rtol.

use ode::adaptive::{AdaptiveStepper, Tolerances, TrBdf2};
use ode::fit::loglog_slope;
use ode::problems::{Kepler, Problem};

#[test]
fn trbdf2_estimate_matches_the_true_local_error_on_kepler() {
    let p = Kepler::new(0.5);
    let tol = Tolerances::new(1e-6, 1e-6, 4).unwrap();
    let hs = [0.04, 0.02, 0.01, 0.005, 0.0025];
    // Pericentre (t = 0), half-way, apocentre (t = π).
    for t0 in [0.0, 1.0, std::f64::consts::PI] {
        let mut y0 = [0.0; 4];
        p.exact(t0, &mut y0);
        let mut est = Vec::new();
        for &h in &hs {
            let mut m = TrBdf2::new(4);
            // Solve the stages to round-off so only the estimate is tested.
            m.newton.kappa = 1e-10;
            let mut y1 = [0.0; 4];
            let a =
                AdaptiveStepper::<Kepler>::attempt(&mut m, &p, t0, h, &y0, &mut y1, &tol).unwrap();
            let mut exact = [0.0; 4];
            p.exact(t0 + h, &mut exact);
            let mut err = [0.0; 4];
            for i in 0..4 {
                err[i] = y1[i] - exact[i];
            }
            let truth = tol.norm(&err, &y0, &y1);
            let ratio = a.err / truth;
            assert!(
                (ratio - 1.0).abs() < 0.05,
                "t0 = {t0}, h = {h}: estimate {:e} vs true {truth:e}",
                a.err
            );
            est.push(a.err);
        }
        let k = loglog_slope(&hs, &est);
        assert!((k - 3.0).abs() < 0.1, "t0 = {t0}: estimate slope {k}");
    }
}
