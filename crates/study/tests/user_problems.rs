//! A user's own problem goes through the convergence and work-precision
//! studies exactly as a built-in one does: a built-in problem re-added
//! under another name gives bit-identical runs, a new problem with a closed
//! form shows each method's order, one without a closed form gets a
//! DOP853 reference with an independent cross-check, and a bad problem is
//! an error naming it.

use std::path::PathBuf;

use ode::problems::Problem;
use ode::{Catalog, OdeSystem};
use study::problems::ProblemSet;
use study::{Config, Study, StudyError, convergence, work_precision as wp};

/// A built-in problem under another name (every trait method forwarded).
struct Renamed(Box<dyn Problem>, &'static str);

impl OdeSystem for Renamed {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        self.0.rhs(t, y, d)
    }
    fn jacobian(&self, t: f64, y: &[f64], j: &mut [f64]) -> bool {
        self.0.jacobian(t, y, j)
    }
    fn jvp(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.0.jvp(t, y, v, out)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.0.jacobian_pattern()
    }
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], v: &mut [f64]) -> bool {
        self.0.jacobian_sparse_values(t, y, v)
    }
    fn is_linear(&self) -> bool {
        self.0.is_linear()
    }
}

impl Problem for Renamed {
    fn name(&self) -> &str {
        self.1
    }
    fn y0(&self) -> Vec<f64> {
        self.0.y0()
    }
    fn t0(&self) -> f64 {
        self.0.t0()
    }
    fn t1(&self) -> f64 {
        self.0.t1()
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        self.0.exact(t, out)
    }
    fn is_stiff(&self) -> bool {
        self.0.is_stiff()
    }
}

fn renamed(builtin: &str, name: &'static str) -> Renamed {
    Renamed(ode::problems::by_name(builtin).unwrap(), name)
}

/// y' = −2t y, y(0) = 1 on [0, 2]: y = e^(−t²) (not in the standard set;
/// non-autonomous, so no linear-order shortcut applies).
struct Gauss;

impl OdeSystem for Gauss {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -2.0 * t * y[0];
    }
}

impl Problem for Gauss {
    fn name(&self) -> &str {
        "gauss"
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0]
    }
    fn t1(&self) -> f64 {
        2.0
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        out[0] = (-t * t).exp();
        true
    }
}

/// The pendulum θ'' = −sin θ from θ = 1 rad at rest over [0, 10]: no
/// closed form in elementary functions; its energy ½ω² − cos θ is
/// conserved.
struct Pendulum;

impl OdeSystem for Pendulum {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -y[0].sin();
    }
}

impl Problem for Pendulum {
    fn name(&self) -> &str {
        "pendulum"
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }
    fn t1(&self) -> f64 {
        10.0
    }
}

fn small_catalog() -> Catalog {
    let mut cat = Catalog::standard();
    let keep = ["forward_euler", "ssp_rk3", "rk4", "dopri5", "radau5"];
    cat.retain(|e| keep.contains(&e.id.as_str()));
    cat
}

#[test]
fn a_builtin_problem_renamed_gives_identical_runs() {
    let cat = small_catalog();
    let mut set = ProblemSet::empty();
    set.add(renamed("linear_complex", "my_linear_complex"))
        .unwrap();
    set.add(renamed("kepler", "my_kepler")).unwrap();
    let opts = convergence::Options::new(true);
    let mine = convergence::analyze_problems(&cat, &set, &opts).unwrap();
    let builtin = convergence::analyze(&cat, &opts).unwrap();
    assert_eq!(mine.runs.len(), 2 * cat.ids().count());
    for r in &mine.runs {
        let twin = r.problem.strip_prefix("my_").unwrap();
        let b = builtin
            .runs
            .iter()
            .find(|b| b.problem == twin && b.method == r.method)
            .unwrap();
        assert_eq!(r.errors, b.errors, "{} {}", r.problem, r.method);
        assert_eq!(r.fitted_order, b.fitted_order);
        assert_eq!(r.expected_order, b.expected_order);
        assert_eq!(r.error_constant_theory, b.error_constant_theory);
    }
    // Work-precision: the same reference and the same points.
    let wopts = wp::Options::new(true);
    let p = renamed("kepler", "my_kepler");
    let r_mine = wp::reference_for(&p).unwrap();
    let r_builtin = wp::reference("kepler").unwrap();
    assert_eq!(r_mine.trajectory, r_builtin.trajectory);
    let kepler = ode::problems::by_name("kepler").unwrap();
    for id in cat.ids() {
        let a = wp::run_one(&cat, id, &p, &r_mine, &wopts).unwrap();
        let b = wp::run_one(&cat, id, kepler.as_ref(), &r_builtin, &wopts).unwrap();
        assert_eq!(a.points.len(), b.points.len());
        for (x, y) in a.points.iter().zip(&b.points) {
            assert_eq!(
                (x.error_final, x.rhs_evals),
                (y.error_final, y.rhs_evals),
                "{id}"
            );
        }
    }
}

#[test]
fn a_new_problem_with_a_closed_form_shows_each_method_order() {
    let cat = small_catalog();
    let mut set = ProblemSet::empty();
    let e = set.add(Gauss).unwrap();
    assert!(e.convergence && e.work_precision && e.user);
    let r = convergence::analyze_problems(&cat, &set, &convergence::Options::new(false)).unwrap();
    for (id, p) in [
        ("forward_euler", 1.0),
        ("ssp_rk3", 3.0),
        ("rk4", 4.0),
        ("dopri5", 5.0),
    ] {
        let run = r.runs.iter().find(|x| x.method == id).unwrap();
        let q = run.fitted_order.unwrap_or(f64::NAN);
        // Within ±0.1 of the order, or (a high order meeting round-off
        // early) flagged with the study's reason and still near it.
        let flagged = run.no_fit_reason.is_some() && (q - p).abs() <= 0.2;
        assert!(
            (q - p).abs() <= 0.1 || flagged,
            "{id}: fitted {q}, order {p}, {:?} {:?}",
            run.no_fit_reason,
            run.no_fit_detail
        );
        assert_eq!(run.no_fit_reason.is_none(), (q - p).abs() <= 0.1, "{id}");
    }
}

#[test]
fn a_problem_without_a_closed_form_gets_a_checked_reference() {
    let mut set = ProblemSet::empty();
    let e = set.add(Pendulum).unwrap();
    assert!(!e.convergence && e.work_precision);
    assert!(set.convergence().is_empty());
    let r = wp::reference_for(&Pendulum).unwrap();
    assert!(r.how.contains("DOP853"), "{}", r.how);
    let cc = r.cross_check.as_ref().unwrap();
    assert!(cc.max_rel_diff.unwrap() < 1e-8, "{cc:?}");
    // The reference conserves the pendulum's energy (an invariant it was
    // not computed from).
    let energy = |y: &[f64]| 0.5 * y[1] * y[1] - y[0].cos();
    let e0 = energy(&Pendulum.y0());
    for y in &r.trajectory {
        assert!((energy(y) - e0).abs() < 1e-10, "{}", energy(y) - e0);
    }
    let runs = wp::analyze_problems(&small_catalog(), &set, &wp::Options::new(true)).unwrap();
    let rk4 = runs.iter().find(|x| x.method == "rk4").unwrap();
    let errs: Vec<f64> = rk4.points.iter().filter_map(|p| p.error_final).collect();
    assert!(
        errs.len() >= 3 && errs.windows(2).all(|w| w[1] < w[0]),
        "{errs:?}"
    );
}

fn is_bad(r: Result<&study::problems::ProblemEntry, StudyError>, name: &str, what: &str) {
    match r {
        Err(StudyError::BadProblem { name: n, reason }) => {
            assert_eq!(n, name);
            assert!(reason.contains(what), "{reason}");
        }
        other => panic!("expected BadProblem for {name}, got {other:?}"),
    }
}

/// A problem with a settable name, y₀, span and a right-hand side that may
/// be NaN.
struct Bad {
    name: &'static str,
    y0: Vec<f64>,
    span: (f64, f64),
    nan: bool,
}

impl OdeSystem for Bad {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = if self.nan { f64::NAN } else { y[1] };
        d[1] = -y[0];
    }
}

impl Problem for Bad {
    fn name(&self) -> &str {
        self.name
    }
    fn y0(&self) -> Vec<f64> {
        self.y0.clone()
    }
    fn t0(&self) -> f64 {
        self.span.0
    }
    fn t1(&self) -> f64 {
        self.span.1
    }
}

#[test]
fn a_bad_problem_is_an_error_naming_it() {
    let ok = || Bad {
        name: "osc",
        y0: vec![1.0, 0.0],
        span: (0.0, 1.0),
        nan: false,
    };
    let mut set = ProblemSet::standard();
    is_bad(set.add(renamed("kepler", "kepler")), "kepler", "already");
    is_bad(
        set.add(Bad {
            name: "My Osc",
            ..ok()
        }),
        "My Osc",
        "snake_case",
    );
    is_bad(
        set.add(Bad {
            y0: vec![1.0],
            ..ok()
        }),
        "osc",
        "components",
    );
    is_bad(
        set.add(Bad {
            y0: vec![1.0, f64::INFINITY],
            ..ok()
        }),
        "osc",
        "y0[1]",
    );
    is_bad(
        set.add(Bad {
            span: (1.0, 1.0),
            ..ok()
        }),
        "osc",
        "t0 < t1",
    );
    is_bad(set.add(Bad { nan: true, ..ok() }), "osc", "f(t0, y0)[0]");
    let before = set.names().len();
    set.add(ok()).unwrap();
    assert_eq!(set.names().len(), before + 1);
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odelab-user-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn the_studies_file_a_user_problem_beside_the_builtin_ones() {
    let out = temp_dir("run");
    let mut cfg = Config::new(out.clone());
    cfg.quick = true;
    cfg.catalog = small_catalog();
    cfg.problems.add(Gauss).unwrap();
    cfg.problems.add(Pendulum).unwrap();
    study::run(&[Study::Convergence, Study::WorkPrecision], &cfg).unwrap();
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(f)).unwrap()).unwrap()
    };
    let cv = read("convergence.json");
    let problems = |v: &serde_json::Value| -> Vec<String> {
        let mut p: Vec<String> = v["runs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["problem"].as_str().unwrap().to_string())
            .collect();
        p.dedup();
        p
    };
    let cvp = problems(&cv);
    assert!(cvp.contains(&"gauss".to_string()) && cvp.contains(&"kepler".to_string()));
    assert!(
        !cvp.contains(&"pendulum".to_string()),
        "no closed form: {cvp:?}"
    );
    let wpj = read("work_precision.json");
    let wpp = problems(&wpj);
    // Built-in ones first, in their order, then the user's.
    let expected: Vec<String> = wp::PROBLEMS
        .iter()
        .map(|(n, _)| n.to_string())
        .chain(["gauss".into(), "pendulum".into()])
        .collect();
    assert_eq!(wpp, expected);
    for f in [
        "convergence/gauss.png",
        "work_precision/gauss.png",
        "work_precision/pendulum.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        readme.contains("pendulum"),
        "no report section for the user problem"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// The same problem from closures ([`ode::problems::Custom`] over
/// [`ode::from_fn`]) runs bit-identically to its struct form.
#[test]
fn a_problem_from_closures_runs_as_its_struct_form() {
    let cat = small_catalog();
    let closures = ode::problems::Custom::new(
        "gauss",
        ode::from_fn(1, |t, y: &[f64], d: &mut [f64]| d[0] = -2.0 * t * y[0]),
        (0.0, 2.0),
        vec![1.0],
    )
    .with_exact(|t, out| out[0] = (-t * t).exp());
    let opts = convergence::Options::new(true);
    let run = |p: Box<dyn Problem>| {
        let mut set = ProblemSet::empty();
        set.add_shared(p.into()).unwrap();
        convergence::analyze_problems(&cat, &set, &opts).unwrap()
    };
    let (a, b) = (run(Box::new(closures)), run(Box::new(Gauss)));
    assert_eq!(a.runs.len(), b.runs.len());
    for (x, y) in a.runs.iter().zip(&b.runs) {
        assert_eq!((&x.method, &x.errors), (&y.method, &y.errors));
    }
}
