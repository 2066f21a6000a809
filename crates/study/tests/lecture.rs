//! The lecture's claims, measured: stiff behaviour, the SSP forms, Newton
//! against one linearization, the cloth's implicit solves, and the scenes'
//! formula checks. Expected values come from the stability functions
//! (R(z) of each method in closed form), the SSP theory (the radius of
//! absolute monotonicity of each tableau) and the scenes' closed forms.

use num_complex::Complex64;
use ode::Catalog;
use study::lecture::{newton, ssp, stiff};

#[test]
fn stiff_factors_are_the_stability_functions() {
    let cat = Catalog::standard();
    let s = stiff::compare(&cat, &ode::mechanical::catalog()).unwrap();
    // Forward Euler's limit: the stiff eigenvalue −50 on the real axis,
    // |1 + Δtλ| ≤ 1 ⇔ Δt ≤ 2/50 (the slow mode allows 2ζ/ω = 0.2).
    assert!((s.dt_limit - 0.04).abs() < 1e-9, "{}", s.dt_limit);
    assert!((s.dt - 0.4).abs() < 1e-9);
    let run = |id: &str| s.runs.iter().find(|r| r.method == id).unwrap();
    let z = |f: &stiff::Factor| Complex64::new(f.z.0, f.z.1);
    // Closed forms: forward Euler 1 + z, backward Euler 1/(1 − z), the
    // trapezoidal rule (1 + z/2)/(1 − z/2).
    type R = fn(Complex64) -> Complex64;
    let closed: [(&str, R); 3] = [
        ("forward_euler", |z| 1.0 + z),
        ("backward_euler", |z| 1.0 / (1.0 - z)),
        ("trapezoidal", |z| (1.0 + z / 2.0) / (1.0 - z / 2.0)),
    ];
    for (id, r) in closed {
        for f in &run(id).factors {
            let m = f.measured.unwrap_or_else(|| panic!("{id}: no factor"));
            let want = r(z(f));
            assert!(
                (Complex64::new(m.0, m.1) - want).norm() <= 1e-9 * want.norm().max(1.0),
                "{id}: measured {m:?}, R = {want}"
            );
        }
    }
    assert!(run("forward_euler").failure.is_some());
    // Backward Euler over-damps the slow oscillation: |R| < |e^z|.
    let be = &run("backward_euler").factors[0];
    let e = Complex64::new(be.exact.0, be.exact.1).norm();
    assert!(Complex64::new(be.measured.unwrap().0, be.measured.unwrap().1).norm() < e - 0.05);
    // The trapezoidal rule rings: negative stiff factors near R(−∞) = −1.
    for f in &run("trapezoidal").factors[1..] {
        assert!(f.measured.unwrap().0 < -0.7, "{f:?}");
    }
    // The L-stable method picked from the catalog damps the stiff mode.
    let l = s
        .runs
        .iter()
        .find(|r| r.role.starts_with("L-stable, order"))
        .expect("an L-stable method of order ≥ 2");
    for f in &l.factors[1..] {
        assert!(f.measured.unwrap().0.abs() < 0.2, "{f:?}");
    }
    // The exact solution solves the system: its residual by differences.
    let h = 1e-6;
    for t in [0.3, 2.0, 7.5] {
        let (a, b) = (stiff::exact(t - h), stiff::exact(t + h));
        let y = stiff::exact(t);
        let mut d = [0.0; 4];
        ode::OdeSystem::rhs(&stiff::TwoMass, t, &y, &mut d);
        for i in 0..4 {
            assert!(((b[i] - a[i]) / (2.0 * h) - d[i]).abs() < 1e-5, "t = {t}");
        }
    }
}

#[test]
fn ssp_forms_coefficients_and_total_variation() {
    let d = ssp::demo(&Catalog::standard()).unwrap();
    // The lecture's averaging forms are the catalog's tableaus.
    assert_eq!(d.forms.len(), 2);
    for f in &d.forms {
        assert!(f.max_difference <= 1e-14, "{f:?}");
    }
    // SSP coefficients (Gottlieb & Shu 1998; Kraaijevanger 1991): forward
    // Euler, SSP RK2 and SSP RK3 have C = 1; RK4, Kutta's RK3 and the
    // Gottlieb–Shu RK2 (negative coefficients) have C = 0.
    let c = |id: &str| d.runs.iter().find(|r| r.method == id).unwrap();
    for id in ["forward_euler", "ssp_rk2", "ssp_rk3"] {
        assert!((c(id).ssp_coefficient - 1.0).abs() < 1e-6, "{id}");
        // TVD and positive at forward Euler's TVD limit.
        assert!(
            c(id).tv_increase < 1e-12 && c(id).undershoot < 1e-12,
            "{:?}",
            c(id).tv_increase
        );
    }
    for id in ["rk4", "kutta3", "gottlieb_shu_rk2"] {
        assert_eq!(c(id).ssp_coefficient, 0.0, "{id}");
    }
    // What the averaging buys: the non-SSP second-order method with the
    // same R(z) as SSP RK2 creates total variation and negative values.
    let gs = c("gottlieb_shu_rk2");
    assert!(
        gs.tv_increase > 0.1 && gs.undershoot > 0.01,
        "{:?} {:?}",
        gs.tv_increase,
        gs.undershoot
    );
}

#[test]
fn one_linearization_against_newton() {
    let n = newton::study(false).unwrap();
    for pr in &n.problems {
        let mut lin = Vec::new();
        for p in &pr.points {
            if p.mode == "linearized" {
                // Exactly one linearize-and-solve per step.
                assert_eq!(p.iters_max, Some(1), "{p:?}");
                lin.push((p.dt, p.error.unwrap()));
            }
            if p.mode == "full"
                && let Some(d) = p.diff_from_newton
            {
                assert_eq!(d, 0.0);
            }
        }
        // Backward Euler with one linearization is still first order: the
        // error halves with Δt at the finest steps (slope 1 ± 0.2).
        let k = lin.len();
        let slope = (lin[k - 2].1 / lin[k - 1].1).ln() / (lin[k - 2].0 / lin[k - 1].0).ln();
        assert!((slope - 1.0).abs() < 0.25, "{}: slope {slope}", pr.problem);
    }
}

#[test]
fn the_lecture_velocity_solve_is_spd_and_central_difference_breaks() {
    let mut cfg = study::Config::new(std::env::temp_dir());
    cfg.quick = true;
    let c = study::lecture::cloth::study(&cfg).unwrap();
    assert!(c.omega_max > 0.0 && (c.dt_cd - 2.0 / c.omega_max).abs() < 1e-15);
    for r in &c.runs {
        if r.integrator == "lecture_newmark" {
            // M − (Δt/2)∂F/∂v: symmetric, positive definite (damping is
            // negative semidefinite), so CG applies.
            assert!(!r.spd.is_empty());
            for s in &r.spd {
                assert!(s.spd && s.min_eigenvalue > 0.0, "{s:?}");
            }
            assert!(r.cg_per_solve.is_some_and(|c| c > 0.0));
        }
    }
    assert_eq!(
        c.cg_rel_tol,
        ode::mechanical::ImplicitOptions::default().cg_rel_tol
    );
}

#[test]
fn scene_checks_against_the_closed_forms() {
    let dir = study::scenes::scene_dir();
    use study::scenes::checks;
    for c in [
        checks::bouncing_ball(&dir).unwrap(),
        checks::sliding_stop().unwrap(),
        checks::two_balls().unwrap(),
        checks::monopole(&dir).unwrap(),
    ] {
        assert!(c.passed, "{}: {:#?}", c.id, c.rows);
    }
    // The incline: without restitution the closed form holds below and
    // above tan θ = μ_s; with restitution > 0 it may fail only as the known
    // particle defect says.
    let inc = checks::incline().unwrap();
    for r in &inc.rows {
        if r.label.contains("c_R = 0:") {
            assert!(r.passed, "{r:?}");
        } else if !r.passed {
            assert!(inc.known_issue.is_some(), "{r:?}");
        }
    }
}
