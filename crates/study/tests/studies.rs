//! The studies' contracts and their agreement with theory.
//!
//! Expected values come from theory: forward Euler's real-axis boundary −2
//! (|1 + z| = 1), RK4's −2.785293563 (the real root of
//! 1 + x + x²/2 + x³/6 + x⁴/24 = −1, Hairer–Wanner II Table IV.2.1),
//! SSP RK3's imaginary-axis limit √3 and RK4's 2√2, DOPRI5's stability
//! polynomial Σ_{k≤5} zᵏ/k! + z⁶/600, the classical order p of each method,
//! Newmark's 1/√(γ/2 − β), and the error constant T c A^(p+1) y(T) of a
//! linear problem.

use std::path::PathBuf;

use ode::{Catalog, Tableau};
use serde_json::Value;
use study::output::Manifest;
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
    let summary = study::run(&Study::EACH, &cfg).expect("study all --quick runs");
    assert!(summary.seconds > 0.0);
    assert!(out.join("README.md").is_file());
    let ids: Vec<String> = cfg.catalog.ids().map(String::from).collect();
    assert!(ids.iter().any(|i| i == "kutta3_test"));

    // Every written file is listed in the manifest and reads back through
    // its type with the current schema version; every JSON file in the
    // directory is a listed one.
    let manifest = Manifest::load(&out).unwrap();
    let errors = study::schema::read_back_all(&out, &manifest);
    assert!(errors.is_empty(), "{errors:#?}");
    let owned = manifest.owned();
    let mut stack = vec![out.clone()];
    let mut json_files = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p
                    .strip_prefix(&out)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                if rel == "manifest.json" || rel == "README.md" {
                    continue;
                }
                assert!(owned.contains(&rel), "{rel} is not in the manifest");
                if rel.ends_with(".json") {
                    json_files += 1;
                    let v = read(p.clone());
                    assert_eq!(v["schema_version"], study::SCHEMA_VERSION, "{rel}");
                }
            }
        }
    }
    assert!(json_files > 30, "only {json_files} JSON files");
    // Timings live apart, in a directory git ignores; the committed files
    // carry none.
    assert!(out.join("timings/.gitignore").is_file());
    assert!(out.join("timings/work_precision.json").is_file());

    // Figures: no two labelled series of one chart share colour and line
    // style; the per-method stability pages that repeated the overview are
    // gone.
    for f in manifest.studies.values().flat_map(|r| r.files.iter()) {
        if f.kind == study::output::Kind::Figure {
            let page: study::plot::PageFile =
                serde_json::from_str(&std::fs::read_to_string(out.join(&f.path)).unwrap()).unwrap();
            for fig in &page.page.panels {
                assert!(
                    fig.style_clashes().is_empty(),
                    "{}: {:?}",
                    f.path,
                    fig.style_clashes()
                );
            }
        }
    }
    for id in &ids {
        assert!(!out.join("stability").join(format!("{id}.png")).exists());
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
            "r_at_infinity",
            "abs_r_at_minus_1e8",
            "same_r_as",
        ] {
            assert!(m.get(key).is_some(), "{id}: key {key} missing");
        }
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
                "signed_errors",
                "fitted_order",
                "expected_order",
                "no_fit_reason",
                "error_constant",
                "error_constant_theory",
            ] {
                assert!(r.get(key).is_some(), "{id}: key {key} missing");
            }
            assert_eq!(
                r["dts"].as_array().map(Vec::len),
                r["errors"].as_array().map(Vec::len)
            );
            // Every run: an order within ±0.1 of theory, or a reason.
            let within = r["fitted_order"]
                .as_f64()
                .is_some_and(|p| (p - r["expected_order"].as_f64().unwrap()).abs() <= 0.1);
            assert!(
                within || r["no_fit_reason"].is_string(),
                "{id} on {}: {r}",
                r["problem"]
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
            let points = r["points"].as_array().expect("points array");
            assert!(!points.is_empty(), "{id} on {}: no points", r["problem"]);
            for p in points {
                for key in [
                    "setting",
                    "error",
                    "error_final",
                    "error_l2",
                    "rhs_evals",
                    "seconds",
                ] {
                    assert!(p.get(key).is_some(), "{id}: point key {key} missing");
                }
                // Wall time is run-dependent: never in the committed file.
                assert!(p["seconds"].is_null() && p.get("timing").is_none());
            }
        }
    }
    for re in wp["references"].as_array().unwrap() {
        assert!(re["cross_check"].is_object(), "{}", re["problem"]);
    }
    let timings: study::work_precision::TimingsFile = serde_json::from_str(
        &std::fs::read_to_string(out.join("timings/work_precision.json")).unwrap(),
    )
    .unwrap();
    for (_, _, _, t) in &timings.points {
        let t = t.expect("every point timed");
        assert!(
            t.runs >= 3 && t.min <= t.median && t.median <= t.max,
            "{t:?}"
        );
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
            "critical_omega_dt_theory",
            "stability_theory",
            "order_x",
            "order_v",
            "order_x_undamped",
            "order_v_undamped",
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
    for key in [
        "critical_omega_dt",
        "critical_omega_dt_stepped",
        "critical_omega_dt_theory",
    ] {
        let v = cd[key].as_f64().unwrap_or_else(|| panic!("{key}: {cd}"));
        assert!((v - 2.0).abs() < 1e-6, "central_difference {key} = {v}");
    }
    // Average acceleration (2β ≥ γ = ½) is unconditionally stable: null,
    // and the theory says so in words (so null never also means 0).
    let aa = schemes
        .iter()
        .find(|s| s["id"] == "average_acceleration")
        .unwrap();
    assert!(aa["critical_omega_dt"].is_null() && aa["critical_omega_dt_stepped"].is_null());
    assert_eq!(aa["stability_theory"], "unconditional");

    for key in ["stiff", "ssp", "newton", "cloth"] {
        assert!(
            read(out.join("lecture.json"))[key].is_object(),
            "lecture.json: {key}"
        );
    }
    let sc = read(out.join("scenes.json"));
    assert!(sc["checks"].as_array().is_some_and(|c| c.len() == 5));
    for s in sc["scenes"].as_array().unwrap() {
        assert!(
            s["budget"]["relative_residual"].is_number(),
            "{}",
            s["name"]
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The numbers as written to `stability.json` and `convergence.json` (not
/// the in-memory structs): forward Euler's boundary −2 (|1 + x| = 1), RK4's
/// −2.785293563 (Hairer–Wanner II, Table IV.2.1), Kutta's order-3 method the
/// 3-stage order-3 root −2.5127453 (1 + x + x²/2 + x³/6 = −1), `null` for
/// every A-stable method, and every fitted order within ±0.1 of the
/// method's order unless a reason is given.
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
    // Kutta's method and SSP RK3 have the same R(z), found from R alone.
    assert!(
        method("kutta3_test")["same_r_as"]
            .as_array()
            .unwrap()
            .iter()
            .any(|v| v == "ssp_rk3")
    );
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
    assert!(a_stable >= 6, "only {a_stable} A-stable methods");
    for r in cv["runs"].as_array().unwrap() {
        if r["no_fit_reason"].is_null() {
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
        }
    }
}

#[test]
fn newmark_critical_omegas_and_orders_agree_with_theory() {
    let mut cfg = Config::new(temp_dir("newmark"));
    cfg.quick = false;
    let r = newmark::analyze(&cfg).unwrap();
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
    assert_eq!(aa.stability_theory, newmark::StabilityTheory::Unconditional);
    // The constant-acceleration equations (γ = 0 < ½): unstable at every Ω,
    // 0 in theory and from the eigenvalues — not "—".
    let ca = get("constant_acceleration");
    assert_eq!(ca.stability_theory, newmark::StabilityTheory::Unstable);
    assert_eq!(ca.critical_omega_dt_theory, Some(0.0));
    assert_eq!(ca.critical_omega_dt, Some(0.0));
    // Every conditionally stable scheme has a theory value, and it matches
    // the eigenvalues of the stepped amplification matrix and stepping:
    // symplectic Euler and the lecture's scheme 2 (tr A = 2 − Ω²), Yoshida-4
    // from the trace of its drift–kick product.
    for s in &r.schemes {
        assert_ne!(
            s.stability_theory,
            newmark::StabilityTheory::Unknown,
            "{}",
            s.id
        );
        if s.stability_theory == newmark::StabilityTheory::Conditional {
            let th = s.critical_omega_dt_theory.unwrap();
            let a = s.critical_omega_dt.unwrap();
            let st = s.critical_omega_dt_stepped.unwrap();
            assert!(
                (a - th).abs() < 1e-6 * th,
                "{}: from A {a}, theory {th}",
                s.id
            );
            assert!(
                (st - th).abs() < 1e-6 * th,
                "{}: stepped {st}, theory {th}",
                s.id
            );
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
    for id in ["symplectic_euler", "lecture_newmark"] {
        assert!((get(id).critical_omega_dt_theory.unwrap() - 2.0).abs() < 1e-12);
    }
    // The lecture's scheme: second order when a does not depend on v, first
    // order with damping.
    let ln = get("lecture_newmark");
    for (o, p) in [
        (ln.order_x_undamped, 2.0),
        (ln.order_v_undamped, 2.0),
        (ln.order_x, 1.0),
        (ln.order_v, 1.0),
    ] {
        assert!((o.unwrap() - p).abs() <= 0.1, "{ln:?}");
    }
    // Second order iff γ = ½.
    assert_eq!(r.gamma_sweep.len(), newmark::GAMMAS.len());
    for g in &r.gamma_sweep {
        for o in [g.order_x, g.order_v] {
            let o = o.unwrap_or_else(|| panic!("γ = {}: no fit", g.gamma));
            let theory = if g.gamma == 0.5 { 2.0 } else { 1.0 };
            assert!((o - theory).abs() <= 0.1, "γ = {}: order {o}", g.gamma);
        }
    }
    // β = ¼ is the trapezoidal rule: on a linear problem the same numbers.
    let t = r.trapezoid_check.unwrap();
    assert!(t.max_diff_x < 1e-12 && t.max_diff_v < 1e-12, "{t:?}");
    assert!(t.identity_residual < 1e-12, "{t:?}");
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
    // |R(−10⁸)| = |1 − 10⁸|; the limit at −∞ is unbounded (a polynomial).
    assert!((fe.abs_r_at_minus_1e8.unwrap() - (1e8 - 1.0)).abs() < 1e-6);
    assert_eq!(fe.r_at_infinity, None);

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
    // DOPRI5: R(z) = Σ_{k≤5} zᵏ/k! + z⁶/600 (Hairer–Nørsett–Wanner I,
    // §II.4); at z = −10⁸ that is 1.6666665833·10⁴⁵.
    let d5 = stability::analyze_method(&cat, "dopri5", &opts).unwrap();
    let x: f64 = -1e8;
    let poly = 1.0
        + x
        + x * x / 2.0
        + x.powi(3) / 6.0
        + x.powi(4) / 24.0
        + x.powi(5) / 120.0
        + x.powi(6) / 600.0;
    assert!(
        (d5.abs_r_at_minus_1e8.unwrap() / poly - 1.0).abs() < 1e-12,
        "{d5:?}"
    );
    // Limits at −∞: backward Euler 1/(1 − z) → 0; the trapezoidal rule and
    // implicit midpoint (1 + z/2)/(1 − z/2) → −1.
    let be = stability::analyze_method(&cat, "backward_euler", &opts).unwrap();
    assert!(be.r_at_infinity.unwrap() < 1e-12, "{be:?}");
    for id in ["trapezoidal", "implicit_midpoint"] {
        let m = stability::analyze_method(&cat, id, &opts).unwrap();
        assert!((m.r_at_infinity.unwrap() - 1.0).abs() < 1e-9, "{m:?}");
    }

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
        if m.l_stable {
            assert!(m.r_at_infinity.unwrap() < 1e-6, "{m:?}");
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
fn coinciding_stability_functions_and_exact_step_limits() {
    let cat = Catalog::standard();
    let r = stability::analyze(&cat, &stability::Options::new(true)).unwrap();
    let m = |id: &str| r.methods.iter().find(|m| m.id == id).unwrap();
    // Pairs with one R(z) by theory: the trapezoidal rule and implicit
    // midpoint ((1 + z/2)/(1 − z/2)); SSP RK3 and BS3 (Σ_{k≤3} zᵏ/k!: BS3's
    // fourth stage has weight 0); SDIRK2 and TR-BDF2 (both L-stable order 2
    // with γ = 1 − 1/√2).
    for (a, b) in [
        ("trapezoidal", "implicit_midpoint"),
        ("ssp_rk3", "bs3"),
        ("sdirk2", "trbdf2"),
    ] {
        assert!(
            m(a).same_r_as.iter().any(|x| x == b),
            "{a}: {:?}",
            m(a).same_r_as
        );
        assert!(
            m(b).same_r_as.iter().any(|x| x == a),
            "{b}: {:?}",
            m(b).same_r_as
        );
    }
    // And no others: RK4, DOPRI5, DOP853 share their R with no method here.
    for id in ["rk4", "dopri5", "dop853", "forward_euler"] {
        assert!(m(id).same_r_as.is_empty(), "{id}: {:?}", m(id).same_r_as);
    }
    // The exact Δt limits: the boundary along λ's ray over |λ|.
    let sw = |id: &str, case: &str| {
        r.sweeps
            .iter()
            .find(|s| s.method == id && s.case == case)
            .unwrap()
    };
    let fe = sw("forward_euler", "stiff");
    assert_eq!(fe.dt_max_kind, "limit");
    assert!((fe.dt_max_exact.unwrap() - 2.0 / 1000.0).abs() < 1e-12);
    assert_eq!(sw("forward_euler", "oscillatory").dt_max_kind, "no_dt");
    let rk4 = sw("rk4", "oscillatory");
    assert!((rk4.dt_max_exact.unwrap() - 8f64.sqrt() / 10.0).abs() < 1e-9);
    assert_eq!(sw("backward_euler", "stiff").dt_max_kind, "every_dt");
    // The stepped first-unstable Δt lies at or past the exact limit.
    assert!(fe.first_unstable_dt.unwrap() >= fe.dt_max_exact.unwrap());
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
fn fitted_orders_and_error_constants_agree_with_theory() {
    // The lecture's methods on the non-stiff problems with a closed form,
    // at full size: every one must show its order (no reason code). Kepler
    // is left to the report for the implicit lecture methods (backward
    // Euler needs 8·10⁶ Newton steps there) but forward Euler runs it.
    let lecture = [
        "forward_euler",
        "ssp_rk2",
        "ssp_rk3",
        "backward_euler",
        "trapezoidal",
    ];
    let opts = convergence::Options {
        skip_stiff: true,
        ..convergence::Options::new(false)
    };
    let cat = Catalog::standard();
    for p in convergence::problems() {
        if p.is_stiff() {
            continue;
        }
        for id in lecture {
            if p.name() == "kepler" && id != "forward_euler" {
                continue;
            }
            let run = convergence::run_one(&cat, id, p.as_ref(), &opts).unwrap();
            assert!(
                run.no_fit_reason.is_none(),
                "{id} on {}: {:?} {:?}",
                run.problem,
                run.no_fit_reason,
                run.no_fit_detail
            );
            let q = run.fitted_order.unwrap();
            assert!((q - run.expected_order as f64).abs() <= 0.1, "{run:?}");
            assert!(run.fit_points.len() >= 5);
        }
    }
    // Error constants on the linear problems, every method: the measured C
    // (signed) equals T c A^(p+1) y(T) from R's Taylor coefficient within 5 %.
    let mut compared = 0;
    for p in convergence::problems() {
        if !p.is_linear() || p.is_stiff() {
            continue;
        }
        for id in cat.ids() {
            let run = convergence::run_one(&cat, id, p.as_ref(), &opts).unwrap();
            if let (Some(c), Some(t)) = (run.error_constant, run.error_constant_theory) {
                assert!(
                    (c - t).abs() <= 0.05 * t.abs(),
                    "{id} on {}: C = {c}, theory {t}",
                    run.problem
                );
                compared += 1;
            }
        }
    }
    assert!(compared >= 30, "only {compared} error constants compared");
}

#[test]
fn a_registered_tableau_appears_in_the_studies() {
    let mut cat = Catalog::standard();
    cat.register_tableau(kutta3()).unwrap();
    let opts = stability::Options::new(true);
    let st = stability::analyze(&cat, &opts).unwrap();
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

    let cv = convergence::analyze(&cat, &convergence::Options::new(true)).unwrap();
    let run = cv
        .runs
        .iter()
        .find(|r| r.method == "kutta3_test" && r.problem == "riccati_manufactured")
        .expect("registered method in the convergence study");
    assert!((run.fitted_order.unwrap() - 3.0).abs() <= 0.1, "{run:?}");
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
        match l.limit_kind.as_str() {
            "limit" if l.solver_failure.is_none() => {
                let r = l
                    .ratio
                    .unwrap_or_else(|| panic!("{}: no prediction or no blow-up", l.id));
                assert!((r - 1.0).abs() < 0.05, "{}: measured/predicted = {r}", l.id);
            }
            "limit" => {}
            // No mode has a limit: the A-stable first-order methods run the
            // (nonlinear) chain at 10, 100 and 1000 × 2/ω_max.
            _ if l.kind == "first_order" => {
                assert!(l.blew_up_at.is_none() && l.stable_up_to.is_some(), "{l:?}")
            }
            _ => {}
        }
    }
    for id in ["backward_euler", "trapezoidal", "average_acceleration"] {
        let l = st.limits.iter().find(|l| l.id == id).unwrap();
        assert_eq!(l.limit_kind, "no_limit", "{l:?}");
    }
    // The lecture's scheme is implicit in v only: it has a limit.
    let ln = st
        .limits
        .iter()
        .find(|l| l.id == "lecture_newmark")
        .unwrap();
    assert!(ln.implicit && ln.limit_kind == "limit", "{ln:?}");
    // Undamped theory for RK4 along the imaginary axis: Δt ≈ 2√2/ω_max;
    // with light damping the limit lies close to it.
    let rk4 = st.limits.iter().find(|l| l.id == "rk4").unwrap();
    let undamped = 8f64.sqrt() / st.omega_max;
    assert!(
        (rk4.predicted_dt.unwrap() / undamped - 1.0).abs() < 0.2,
        "{rk4:?}"
    );
}

/// BDF5 (the catalog's fixed-step `bdf`) has no single R(z): its A(α) from
/// the boundary locus matches the published angle, stepping the method on
/// rays of the left half-plane finds the same sector, and the whole
/// negative real axis is stable both ways. Every formula of the `lmm`
/// table matches its published angle; BDF7 fails the root condition.
#[test]
fn multistep_stability_from_roots_and_by_stepping() {
    let cat = Catalog::standard();
    let opts = stability::Options::new(true);
    for id in ["bdf", "ndf"] {
        let m = stability::analyze_method(&cat, id, &opts).unwrap();
        let f = m.multistep.clone().expect("multistep facts");
        assert_eq!((f.formula.as_str(), f.order), (&*format!("{id}5"), 5));
        // NDF5 has κ = 0: it is BDF5.
        assert!((f.alpha_degrees - 51.84).abs() < 0.01, "{f:?}");
        let stepped = f
            .alpha_degrees_stepped
            .expect("a stable sector by stepping");
        assert!(
            (stepped - f.alpha_degrees).abs() < 0.5,
            "{id}: stepped A(α) {stepped}° vs locus {}°",
            f.alpha_degrees
        );
        assert!(f.zero_stable && !m.a_stable && !m.l_stable, "{m:?}");
        assert!(
            m.real_axis_left.is_none() && m.real_axis_left_stepped.is_none(),
            "{m:?}"
        );
    }
    let rows = stability::lmm_rows();
    assert_eq!(rows.len(), 12);
    for r in &rows {
        if let Some(a) = r.alpha_degrees_reference {
            // BDF angles are published to 0.01°, NDF's as whole degrees.
            let tol = if r.id == "bdf" { 0.01 } else { 1.0 };
            assert!((r.alpha_degrees - a).abs() <= tol, "{r:?}");
            assert!(r.zero_stable, "{r:?}");
        }
    }
    let bdf7 = rows.iter().find(|r| r.id == "bdf" && r.order == 7).unwrap();
    assert!(!bdf7.zero_stable);
}

/// The study's guard is what keeps a blow-up out of the report: every
/// shipped scene runs to its end under it (with its own integrator), and
/// the cloth stepped by `forward_euler` — unstable for its springs at this
/// Δt (the stiff-spring study predicts a limit far below 10⁻³ s) — is
/// stopped by it with the bound named, long before its end time.
#[test]
fn the_study_guard_stops_a_blow_up_and_passes_the_shipped_scenes() {
    use particles::{ParticleError, Scene, run_scene};
    use study::scenes::{STUDY_GUARD, scene_paths, with_study_guard};
    for path in scene_paths().unwrap() {
        let mut spec = Scene::load(&path).unwrap().spec;
        spec.guard = with_study_guard(spec.guard);
        assert!(spec.guard.energy.is_some() && spec.guard.stretch.is_some());
        let scene = Scene::from_spec(spec).unwrap();
        let out = run_scene(&scene, None);
        assert!(out.is_ok(), "{}: {:?}", path.display(), out.err());
    }
    let mut spec = Scene::load(study::scenes::scene_dir().join("cloth.json"))
        .unwrap()
        .spec;
    spec.integrator = "forward_euler".into();
    spec.guard = STUDY_GUARD;
    let t_end = spec.t_end;
    let err = run_scene(&Scene::from_spec(spec).unwrap(), None).unwrap_err();
    match err {
        ParticleError::GuardTripped {
            what,
            value,
            bound,
            t,
            ..
        } => {
            assert!(what == "energy" || what == "stretch", "{what}");
            assert!(value > bound, "{value} <= {bound}");
            assert!(t < t_end, "tripped at the end ({t})");
        }
        e => panic!("expected GuardTripped, got {e}"),
    }
}
