//! Work-precision numbers a researcher can cite: the trajectory error is an
//! independent recomputation away, Van der Pol μ = 1000 does not end on a
//! fold, and the references agree with a second method.

use ode::Catalog;
use study::work_precision as wp;

#[test]
fn trajectory_error_matches_an_independent_recomputation() {
    // Kepler (exact solution), RK4 with Δt = T/400: integrate to each output
    // time separately with the plain fixed-step driver and form the RMS of
    // the per-component relative errors by hand.
    let cat = Catalog::standard();
    let r = wp::reference("kepler").unwrap();
    let kepler = ode::problems::by_name("kepler").unwrap();
    let opts = wp::Options {
        work_cap: 400 * 4,
        ..wp::Options::new(true)
    };
    let run = wp::run_one(&cat, "rk4", kepler.as_ref(), &r, &opts).unwrap();
    let p = ode::problems::by_name("kepler").unwrap();
    let (t0, t1) = (p.t0(), p.t1());
    let last = run.points.last().unwrap();
    let dt = last.setting;
    let n = ((t1 - t0) / dt).round() as usize;
    let mut sum = 0.0;
    let mut count = 0;
    for (j, &t) in r.times.iter().enumerate() {
        let mut st = cat.build("rk4", 4).unwrap();
        let mut y = p.y0();
        let steps = (n * (j + 1)) / wp::OUTPUT_TIMES;
        let sys: &dyn ode::OdeSystem = p.as_ref();
        for k in 0..steps {
            st.step(sys, t0 + k as f64 * dt, dt, &mut y).unwrap();
        }
        let mut exact = vec![0.0; 4];
        p.exact(t, &mut exact);
        for i in 0..4 {
            sum += ((y[i] - exact[i]) / r.scale[i]).powi(2);
            count += 1;
        }
    }
    let l2 = (sum / count as f64).sqrt();
    let got = last.error_l2.unwrap();
    assert!(
        (got - l2).abs() <= 1e-6 * l2,
        "error_l2 {got}, recomputed {l2}"
    );
    // The final error is the last output time's per-component maximum.
    assert!(last.error_final.unwrap() <= l2 * (4.0 * wp::OUTPUT_TIMES as f64).sqrt());
}

#[test]
fn van_der_pol_stiff_ends_on_a_slow_branch() {
    // On the fold before a relaxation jump x changes by ≈ 3 within a few
    // time units; on a slow branch dx/dt = O(1/μ). y(t₁ ± 10) must stay
    // close to y(t₁).
    let p = ode::problems::by_name("van_der_pol_stiff").unwrap();
    let (t0, t1) = wp::span(p.as_ref());
    let (y, _) = wp::dop853_segment(p.as_ref(), t0, t1 - 10.0, &p.y0()).unwrap();
    let (ym, _) = (y.clone(), 0);
    let (y1, _) = wp::dop853_segment(p.as_ref(), t1 - 10.0, t1, &ym).unwrap();
    let (y2, _) = wp::dop853_segment(p.as_ref(), t1, t1 + 10.0, &y1).unwrap();
    assert!(
        (ym[0] - y1[0]).abs() < 0.05 && (y2[0] - y1[0]).abs() < 0.05,
        "{ym:?} {y1:?} {y2:?}"
    );
    assert!(y1[0].abs() > 1.2, "too close to the fold |x| = 1: {y1:?}");
}

#[test]
fn references_agree_with_their_cross_checks() {
    for (name, _) in wp::PROBLEMS {
        let r = wp::reference(name).unwrap();
        let c = r.cross_check.expect("a cross-check");
        let d = c
            .max_rel_diff
            .unwrap_or_else(|| panic!("{name}: {:?}", c.failure));
        // Lorenz is chaotic: two solutions at 1e-11/1e-12 separate at the
        // Lyapunov rate over t ∈ [0, 20]; the others agree closely.
        let bound = if name == "lorenz" { 1e-4 } else { 1e-6 };
        assert!(d < bound, "{name}: {d}");
    }
}
