//! The studies' contracts and their agreement with theory.
//!
//! Expected values come from theory: forward Euler's real-axis boundary −2
//! (|1 + z| = 1), RK4's −2.785293563 (the real root of
//! 1 + x + x²/2 + x³/6 + x⁴/24 = −1, Hairer–Wanner II Table IV.2.1),
//! SSP RK3's imaginary-axis limit √3 and RK4's 2√2, and the classical order p
//! of each method.

use std::path::PathBuf;

use ode::{Catalog, Tableau};
use serde_json::Value;
use study::{Config, Study, convergence, newmark, stability};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odelab-study-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn read(path: PathBuf) -> Value {
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Kutta's third-order method (Hairer–Nørsett–Wanner I, Table II.1.1):
/// c = (0, ½, 1), a₂₁ = ½, a₃₁ = −1, a₃₂ = 2, b = (⅙, ⅔, ⅙). Like every
/// 3-stage order-3 method, R(z) = 1 + z + z²/2 + z³/6.
fn kutta3() -> Tableau {
    Tableau::new(
        "kutta3_test",
        3,
        vec![
            vec![0.0, 0.0, 0.0],
            vec![0.5, 0.0, 0.0],
            vec![-1.0, 2.0, 0.0],
        ],
        vec![1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
        vec![0.0, 0.5, 1.0],
    )
    .expect("Kutta's tableau is valid")
}

#[test]
fn quick_all_writes_every_contract_file_with_every_method() {
    let out = temp_dir("all");
    let mut cfg = Config::new(out.clone());
    cfg.quick = true;
    // A method registered in the catalog must reach every study without a
    // change in `study` (issue 7): Kutta's method rides along in the full
    // `study all` run and is looked for in every contract file below.
    cfg.catalog.register_tableau(kutta3()).unwrap();
    let summary = study::run(Study::All, &cfg).expect("study all --quick runs");
    assert!(summary.seconds > 0.0);
    assert!(out.join("README.md").is_file());
    let ids: Vec<String> = cfg.catalog.ids().map(String::from).collect();
    assert!(ids.iter().any(|i| i == "kutta3_test"));
    for id in Catalog::standard().ids() {
        assert!(ids.iter().any(|i| i == id), "{id} missing from the catalog");
    }

    let st = read(out.join("stability.json"));
    let methods = st["methods"].as_array().expect("methods array");
    for id in &ids {
        let m = methods
            .iter()
            .find(|m| m["id"] == id.as_str())
            .unwrap_or_else(|| panic!("{id} missing from stability.json"));
        for key in [
            "id",
            "order",
            "implicit",
            "real_axis_left",
            "real_axis_left_stepped",
            "imag_axis_limit",
            "a_stable",
            "l_stable",
        ] {
            assert!(m.get(key).is_some(), "{id}: key {key} missing");
        }
        assert!(out.join("stability").join(format!("{id}.png")).is_file());
        assert!(out.join("stability").join(format!("{id}.svg")).is_file());
    }

    let cv = read(out.join("convergence.json"));
    let runs = cv["runs"].as_array().expect("runs array");
    for id in &ids {
        let mine: Vec<&Value> = runs.iter().filter(|r| r["method"] == id.as_str()).collect();
        assert!(!mine.is_empty(), "{id} missing from convergence.json");
        for r in mine {
            for key in [
                "method",
                "problem",
                "dts",
                "errors",
                "fitted_order",
                "expected_order",
            ] {
                assert!(r.get(key).is_some(), "{id}: key {key} missing");
            }
            assert_eq!(
                r["dts"].as_array().map(Vec::len),
                r["errors"].as_array().map(Vec::len)
            );
        }
    }
    json_numbers_agree_with_theory(&st, &cv);

    let wp = read(out.join("work_precision.json"));
    let runs = wp["runs"].as_array().expect("runs array");
    for id in &ids {
        let mine: Vec<&Value> = runs.iter().filter(|r| r["method"] == id.as_str()).collect();
        // Every method runs the non-stiff and the stiff set: six problems.
        assert_eq!(mine.len(), 6, "{id}: {} work-precision runs", mine.len());
        for r in mine {
            for key in ["problem", "method", "points"] {
                assert!(r.get(key).is_some(), "{id}: key {key} missing");
            }
            let points = r["points"].as_array().expect("points array");
            assert!(!points.is_empty(), "{id} on {}: no points", r["problem"]);
            for p in points {
                for key in ["setting", "error", "rhs_evals", "seconds"] {
                    assert!(p.get(key).is_some(), "{id}: point key {key} missing");
                }
            }
        }
    }

    let nm = read(out.join("newmark.json"));
    let schemes = nm["schemes"].as_array().expect("schemes array");
    for e in ode::mechanical::catalog() {
        let s = schemes
            .iter()
            .find(|s| s["id"] == e.id)
            .unwrap_or_else(|| panic!("{} missing from newmark.json", e.id));
        for key in [
            "id",
            "beta",
            "gamma",
            "critical_omega_dt",
            "critical_omega_dt_stepped",
            "order_x",
            "order_v",
        ] {
            assert!(s.get(key).is_some(), "{}: key {key} missing", e.id);
        }
    }
    // Central difference (β = 0, γ = ½): Ω_c = 1/√(γ/2 − β) = 2, computed
    // and stepped, as written to the file.
    let cd = schemes
        .iter()
        .find(|s| s["id"] == "central_difference")
        .unwrap();
    for key in ["critical_omega_dt", "critical_omega_dt_stepped"] {
        let v = cd[key].as_f64().unwrap_or_else(|| panic!("{key}: {cd}"));
        assert!((v - 2.0).abs() < 1e-6, "central_difference {key} = {v}");
    }
    // Average acceleration (2β ≥ γ = ½) is unconditionally stable: null.
    let aa = schemes
        .iter()
        .find(|s| s["id"] == "average_acceleration")
        .unwrap();
    assert!(aa["critical_omega_dt"].is_null() && aa["critical_omega_dt_stepped"].is_null());
    let _ = std::fs::remove_dir_all(&out);
}

/// The numbers as written to `stability.json` and `convergence.json` (not
/// the in-memory structs): forward Euler's boundary −2 (|1 + x| = 1), RK4's
/// −2.785293563 (Hairer–Wanner II, Table IV.2.1), Kutta's order-3 method the
/// 3-stage order-3 root −2.5127453 (1 + x + x²/2 + x³/6 = −1), `null` for
/// every A-stable method, and every fitted order on a non-stiff problem in
/// its asymptotic range within ±0.1 of the method's order.
fn json_numbers_agree_with_theory(st: &Value, cv: &Value) {
    let methods = st["methods"].as_array().unwrap();
    let method = |id: &str| methods.iter().find(|m| m["id"] == id).unwrap();
    for (id, boundary) in [
        ("forward_euler", -2.0),
        ("rk4", -2.785_293_563),
        ("kutta3_test", -2.512_745_3),
    ] {
        let m = method(id);
        for key in ["real_axis_left", "real_axis_left_stepped"] {
            let v = m[key].as_f64().unwrap_or_else(|| panic!("{id} {key}: {m}"));
            assert!(
                (v - boundary).abs() < 1e-6,
                "{id} {key} = {v}, theory {boundary}"
            );
        }
    }
    let mut a_stable = 0;
    for m in methods {
        if m["a_stable"] == true {
            a_stable += 1;
            for key in [
                "real_axis_left",
                "real_axis_left_stepped",
                "imag_axis_limit",
            ] {
                assert!(m[key].is_null(), "A-stable {}: {key} = {}", m["id"], m[key]);
            }
        }
    }
    // backward Euler, trapezoidal, implicit midpoint, SDIRK2/3, TR-BDF2.
    assert!(a_stable >= 6, "only {a_stable} A-stable methods");
    let mut checked = std::collections::BTreeSet::new();
    for r in cv["runs"].as_array().unwrap() {
        if r["stiff"] == true || r["asymptotic"] != true || r["fitted_order"].is_null() {
            continue;
        }
        let (p, q) = (
            r["fitted_order"].as_f64().unwrap(),
            r["expected_order"].as_f64().unwrap(),
        );
        assert!(
            (p - q).abs() <= 0.1,
            "{} on {}: fitted {p}, expected {q}",
            r["method"],
            r["problem"]
        );
        checked.insert(r["method"].as_str().unwrap().to_string());
    }
    for id in ["forward_euler", "ssp_rk2", "ssp_rk3", "rk4", "kutta3_test"] {
        assert!(
            checked.contains(id),
            "{id}: no asymptotic order in the file"
        );
    }
}

#[test]
fn newmark_critical_omegas_and_orders_agree_with_theory() {
    let r = newmark::analyze(
        &ode::mechanical::catalog(),
        &newmark::Options::new(false),
        false,
    )
    .unwrap();
    let get = |id: &str| r.schemes.iter().find(|s| s.id == id).unwrap();
    // Central difference (β = 0, γ = ½): Ω_crit = 1/√(γ/2 − β) = 2.
    let cd = get("central_difference");
    assert!((cd.critical_omega_dt.unwrap() - 2.0).abs() < 1e-9, "{cd:?}");
    assert!(
        (cd.critical_omega_dt_stepped.unwrap() - 2.0).abs() < 1e-6,
        "{cd:?}"
    );
    // Linear acceleration (β = 1/6): √12; Fox–Goodwin (β = 1/12): √6.
    let la = get("linear_acceleration");
    assert!(
        (la.critical_omega_dt_stepped.unwrap() - 12f64.sqrt()).abs() < 1e-6,
        "{la:?}"
    );
    let fg = get("fox_goodwin");
    assert!(
        (fg.critical_omega_dt_stepped.unwrap() - 6f64.sqrt()).abs() < 1e-6,
        "{fg:?}"
    );
    // Average acceleration (2β ≥ γ = ½): unconditionally stable.
    let aa = get("average_acceleration");
    assert_eq!(aa.critical_omega_dt, None);
    assert_eq!(aa.critical_omega_dt_stepped, None);
    // Every scheme of the family: the stepped value matches the theory formula.
    for s in &r.schemes {
        if let Some(th) = s.critical_omega_dt_theory {
            let st = s.critical_omega_dt_stepped.unwrap();
            assert!((st - th).abs() < 1e-6 * th, "{s:?}");
        }
        for (what, o) in [("x", s.order_x), ("v", s.order_v)] {
            if let Some(o) = o {
                assert!(
                    (o - s.expected_order as f64).abs() <= 0.1,
                    "{} order in {what}: {o}, claimed {}",
                    s.id,
                    s.expected_order
                );
            }
        }
    }
}

#[test]
fn stability_boundaries_agree_with_theory() {
    let cat = Catalog::standard();
    let opts = stability::Options::new(false);
    let fe = stability::analyze_method(&cat, "forward_euler", &opts).unwrap();
    assert!((fe.real_axis_left.unwrap() + 2.0).abs() < 1e-9, "{fe:?}");
    assert!(
        (fe.real_axis_left_stepped.unwrap() + 2.0).abs() < 1e-9,
        "{fe:?}"
    );
    assert_eq!(fe.imag_axis_limit, Some(0.0));

    let rk4 = stability::analyze_method(&cat, "rk4", &opts).unwrap();
    assert!(
        (rk4.real_axis_left.unwrap() + 2.785_293_563).abs() < 1e-6,
        "{rk4:?}"
    );
    assert!(
        (rk4.real_axis_left_stepped.unwrap() + 2.785_293_563).abs() < 1e-6,
        "{rk4:?}"
    );
    assert!(
        (rk4.imag_axis_limit.unwrap() - 8f64.sqrt()).abs() < 1e-6,
        "{rk4:?}"
    );

    let rk3 = stability::analyze_method(&cat, "ssp_rk3", &opts).unwrap();
    assert!(
        (rk3.imag_axis_limit.unwrap() - 3f64.sqrt()).abs() < 1e-6,
        "{rk3:?}"
    );

    // Every method: the stepped boundary equals the one from R(z), and a
    // method measured A-stable has no boundary at all.
    for id in cat.ids() {
        let m = stability::analyze_method(&cat, id, &opts).unwrap();
        match (m.real_axis_left, m.real_axis_left_stepped) {
            (Some(a), Some(b)) => assert!((a - b).abs() < 1e-6 * a.abs(), "{m:?}"),
            (a, b) => assert_eq!(a.is_none(), b.is_none(), "{m:?}"),
        }
        if m.a_stable {
            assert_eq!(m.real_axis_left, None, "{m:?}");
            assert_eq!(m.real_axis_left_stepped, None, "{m:?}");
            assert_eq!(m.imag_axis_limit, None, "{m:?}");
        }
        if let Some(claim) = m.a_stable_claimed {
            assert_eq!(
                claim, m.a_stable,
                "{id}: claimed A-stability disagrees with R(z)"
            );
        }
    }
}

#[test]
fn forward_euler_example_matches_the_lecture() {
    let ex = stability::forward_euler_example(&Catalog::standard()).unwrap();
    let stable = ex.iter().find(|r| r.dt == 0.5).unwrap();
    let unstable = ex.iter().find(|r| r.dt == 3.0).unwrap();
    // yⁿ = (1 − Δt)ⁿ.
    for (n, y) in stable.y.iter().enumerate() {
        assert!((y - 0.5f64.powi(n as i32)).abs() < 1e-15);
    }
    for (n, y) in unstable.y.iter().enumerate() {
        assert_eq!(*y, (-2f64).powi(n as i32));
    }
}

#[test]
fn fitted_orders_agree_with_theory() {
    // Stiff problems are reported only (order reduction by design), so the
    // sweep leaves them out here; a work cap of 2·10⁵ steps × dimension still
    // puts ≥ 5 points of every method in the fit window.
    let opts = convergence::Options {
        skip_stiff: true,
        work_cap: 200_000,
        ..convergence::Options::new(false)
    };
    let r = convergence::analyze(&Catalog::standard(), &opts, false).unwrap();
    for run in &r.runs {
        // Where the error curve is a straight line (both halves of the fit
        // window agree), its slope must be the method's order. Stiff
        // problems show order reduction by design and are reported only.
        if run.stiff || !run.asymptotic {
            continue;
        }
        let p = run.fitted_order.unwrap();
        assert!(run.fit_points.len() >= 5);
        assert!(
            (p - run.expected_order as f64).abs() <= 0.1,
            "{} on {}: fitted {p}, expected {}",
            run.method,
            run.problem,
            run.expected_order
        );
    }
    // No method escapes the check: each has at least two asymptotic fits
    // on non-stiff problems.
    for id in Catalog::standard().ids() {
        let n = r
            .runs
            .iter()
            .filter(|x| x.method == id && !x.stiff && x.asymptotic)
            .count();
        assert!(n >= 2, "{id}: only {n} asymptotic fits");
    }
}

#[test]
fn a_registered_tableau_appears_in_the_studies() {
    let mut cat = Catalog::standard();
    cat.register_tableau(kutta3()).unwrap();
    let opts = stability::Options::new(true);
    let st = stability::analyze(&cat, &opts, false).unwrap();
    let m = st
        .methods
        .iter()
        .find(|m| m.id == "kutta3_test")
        .expect("registered method in the stability study");
    // Same R(z) as SSP RK3: boundary −2.5127.
    assert!(
        (m.real_axis_left.unwrap() + 2.512_745_3).abs() < 1e-6,
        "{m:?}"
    );
    assert!(st.sweeps.iter().any(|s| s.method == "kutta3_test"));

    let cv = convergence::analyze(&cat, &convergence::Options::new(true), false).unwrap();
    let run = cv
        .runs
        .iter()
        .find(|r| r.method == "kutta3_test" && r.problem == "riccati_manufactured")
        .expect("registered method in the convergence study");
    assert!((run.fitted_order.unwrap() - 3.0).abs() <= 0.1, "{run:?}");

    // The written files (every contract JSON and the per-method pages) are
    // checked for this method by `quick_all_writes_every_contract_file_with_every_method`,
    // whose `study all` run carries it.
}

#[test]
fn stiff_spring_limit_is_predicted_by_the_jacobian_eigenvalues() {
    let st =
        study::scenes::stiff_springs(&Catalog::standard(), &ode::mechanical::catalog(), 2.0, 2000)
            .unwrap();
    // The fastest mode of a pinned chain of unit springs is below 2√(k/m).
    assert!(st.omega_max < 2.0 * (st.k / st.mass).sqrt());
    assert!(st.limits.iter().any(|l| l.id == "rk4"));
    for l in &st.limits {
        let r = l
            .ratio
            .unwrap_or_else(|| panic!("{}: no prediction or no blow-up", l.id));
        assert!((r - 1.0).abs() < 0.05, "{}: measured/predicted = {r}", l.id);
    }
    // Undamped theory for RK4 along the imaginary axis: Δt ≈ 2√2/ω_max;
    // with light damping the limit lies close to it.
    let rk4 = st.limits.iter().find(|l| l.id == "rk4").unwrap();
    let undamped = 8f64.sqrt() / st.omega_max;
    assert!(
        (rk4.predicted_dt.unwrap() / undamped - 1.0).abs() < 0.2,
        "{rk4:?}"
    );
}
