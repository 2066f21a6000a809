//! The linear-solver choices and Newton modes inside the implicit steppers.
//!
//! The 2-D heat equation y' = Ay (A the 5-point Laplacian on an m×m grid,
//! Dirichlet boundaries, h = 1/(m + 1)) started from the discrete eigenmode
//! uᵢⱼ = sin(πih)sin(πjh) has the exact discrete solution
//! yₙ = R(λΔt)ⁿy₀ with λ = −(8/h²)sin²(πh/2): every solver choice must
//! reproduce it. Statistics are pinned from the algorithms (one
//! factorization and one solve per implicit stage on a linear system).

use ode::implicit::{Dirk, ImplicitConfig};
use ode::linear::CgParams;
use ode::nonlinear::{LinearChoice, NewtonMode, NewtonParams};
use ode::{Catalog, Complex64, Method, OdeSystem, Stepper, integrate_fixed};

mod implicit_common;
use implicit_common::{Logistic, fitted_order};

/// y' = A y with A = −Δ_h… (the negative-definite 5-point Laplacian).
struct Heat2d {
    m: usize,
    pattern: Vec<(usize, usize)>,
    values: Vec<f64>,
}

impl Heat2d {
    fn new(m: usize) -> Self {
        let h2 = ((m + 1) as f64).powi(2);
        let mut pattern = Vec::new();
        let mut values = Vec::new();
        for gy in 0..m {
            for gx in 0..m {
                let i = gy * m + gx;
                pattern.push((i, i));
                values.push(-4.0 * h2);
                let nbs = [
                    (gx > 0).then(|| i - 1),
                    (gx + 1 < m).then(|| i + 1),
                    (gy > 0).then(|| i - m),
                    (gy + 1 < m).then(|| i + m),
                ];
                for j in nbs.into_iter().flatten() {
                    pattern.push((i, j));
                    values.push(h2);
                }
            }
        }
        Heat2d { m, pattern, values }
    }
    fn eigenmode(&self) -> (Vec<f64>, f64) {
        let m = self.m;
        let h = 1.0 / (m + 1) as f64;
        let pi = std::f64::consts::PI;
        let y = (0..m * m)
            .map(|k| (pi * ((k % m) + 1) as f64 * h).sin() * (pi * ((k / m) + 1) as f64 * h).sin())
            .collect();
        (y, -8.0 / (h * h) * (pi * h / 2.0).sin().powi(2))
    }
}

impl OdeSystem for Heat2d {
    fn dim(&self) -> usize {
        self.m * self.m
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d.fill(0.0);
        for (&(i, j), v) in self.pattern.iter().zip(&self.values) {
            d[i] += v * y[j];
        }
    }
    fn jvp(&self, t: f64, _y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.rhs(t, v, out);
        true
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.pattern.clone())
    }
    fn jacobian_sparse_values(&self, _t: f64, _y: &[f64], values: &mut [f64]) -> bool {
        values.copy_from_slice(&self.values);
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

fn choices() -> [(&'static str, LinearChoice); 3] {
    [
        ("dense_lu", LinearChoice::DenseLu),
        ("sparse_lu", LinearChoice::SparseLu),
        (
            "cg",
            LinearChoice::Cg(CgParams {
                rel_tol: 1e-12,
                ..CgParams::default()
            }),
        ),
    ]
}

#[test]
fn every_linear_solver_reproduces_the_discrete_eigenmode_decay() {
    let heat = Heat2d::new(12);
    let (y0, lambda) = heat.eigenmode();
    let dt = 1e-3; // λΔt ≈ −0.19·…: mildly stiff for m = 12 (|λ_max|Δt ≈ 0.6)
    let steps = 20;
    for id in ode::implicit::IDS {
        for (name, linear) in choices() {
            let cfg = ImplicitConfig {
                newton: NewtonParams {
                    linear,
                    ..NewtonParams::default()
                },
            };
            let mut s = Dirk::by_id(id, heat.dim(), cfg).unwrap();
            assert_eq!(s.linear_solver_name(), name);
            let r = s.stability(Complex64::new(lambda * dt, 0.0)).unwrap().re;
            let mut y = y0.clone();
            let mut stats = ode::StepStats::default();
            for n in 0..steps {
                stats += s.step(&heat, n as f64 * dt, dt, &mut y).unwrap();
            }
            let g = r.powi(steps);
            let err = y
                .iter()
                .zip(&y0)
                .map(|(a, b)| (a - g * b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-9, "{id}/{name}: max error {err:e}");
            // Linear fast path: one solve per implicit stage, no Newton loop.
            let implicit_stages = (0..s.tableau().stages())
                .filter(|&i| s.tableau().a(i, i) != 0.0)
                .count() as u64;
            assert_eq!(
                stats.linear_solves,
                implicit_stages * steps as u64,
                "{id}/{name}"
            );
            assert_eq!(stats.newton_iters, stats.linear_solves);
            // J once (analytic), W factored once: all stages share aᵢᵢΔt.
            assert_eq!(stats.jac_evals, 1, "{id}/{name}");
            assert_eq!(stats.factorizations, 1, "{id}/{name}");
            if name == "cg" {
                assert!(stats.cg_iters > 0);
            } else {
                assert_eq!(stats.cg_iters, 0);
            }
        }
    }
}

/// The heat system without its J·v: CG then multiplies by the stored
/// sparse Jacobian.
struct NoJvp<'a>(&'a Heat2d);

impl OdeSystem for NoJvp<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        self.0.rhs(t, y, d)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.0.jacobian_pattern()
    }
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], v: &mut [f64]) -> bool {
        self.0.jacobian_sparse_values(t, y, v)
    }
    fn is_linear(&self) -> bool {
        true
    }
}

#[test]
fn cg_products_from_jvp_stored_sparse_j_and_finite_differences_agree() {
    let heat = Heat2d::new(10);
    let (y0, lambda) = heat.eigenmode();
    let dt = 1e-3;
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            linear: LinearChoice::Cg(CgParams {
                rel_tol: 1e-12,
                ..CgParams::default()
            }),
            ..NewtonParams::default()
        },
    };
    let r = 1.0 / (1.0 - lambda * dt); // backward Euler on the eigenmode
    let no_jvp = NoJvp(&heat);
    // Only rhs: J·v by finite differences, no Jacobi (no diagonal known).
    struct RhsOnly<'a>(&'a Heat2d);
    impl OdeSystem for RhsOnly<'_> {
        fn dim(&self) -> usize {
            self.0.dim()
        }
        fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
            self.0.rhs(t, y, d)
        }
        fn is_linear(&self) -> bool {
            true
        }
    }
    let rhs_only = RhsOnly(&heat);
    let systems: [(&str, &dyn OdeSystem, f64); 3] = [
        ("jvp", &heat, 1e-10),
        ("sparse", &no_jvp, 1e-10),
        ("fd", &rhs_only, 1e-6),
    ];
    for (name, sys, tol) in systems {
        let mut s = Dirk::backward_euler_with(heat.dim(), cfg).unwrap();
        let mut y = y0.clone();
        let st = Stepper::<dyn OdeSystem>::step(&mut s, sys, 0.0, dt, &mut y).unwrap();
        let err = y
            .iter()
            .zip(&y0)
            .map(|(a, b)| (a - r * b).abs())
            .fold(0.0, f64::max);
        assert!(err < tol, "{name}: error {err:e}");
        assert!(st.cg_iters > 0);
        if name == "fd" {
            // One rhs per CG product (plus the residual and f at the
            // linearization point).
            assert!(st.rhs_evals >= st.cg_iters, "{st:?}");
        }
    }
}

#[test]
fn sparse_lu_without_a_pattern_is_a_clear_error() {
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            linear: LinearChoice::SparseLu,
            ..NewtonParams::default()
        },
    };
    let mut s = Dirk::backward_euler_with(1, cfg).unwrap();
    let mut y = [0.5];
    let e = s.step(&Logistic, 0.0, 0.1, &mut y).unwrap_err();
    assert!(matches!(e, ode::OdeError::Unsupported { .. }), "{e}");
}

#[test]
fn cg_on_a_non_spd_iteration_matrix_reports_not_spd() {
    // y' = +100y: W = 1 − 100Δt < 0 for Δt = 0.1, so CG meets pᵀWp < 0.
    struct Growth;
    impl OdeSystem for Growth {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = 100.0 * y[0];
        }
        fn jvp(&self, _t: f64, _y: &[f64], v: &[f64], o: &mut [f64]) -> bool {
            o[0] = 100.0 * v[0];
            true
        }
        fn is_linear(&self) -> bool {
            true
        }
    }
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            linear: LinearChoice::Cg(CgParams::default()),
            ..NewtonParams::default()
        },
    };
    let mut s = Dirk::backward_euler_with(1, cfg).unwrap();
    let mut y = [1.0];
    match s.step(&Growth, 0.0, 0.1, &mut y) {
        Err(ode::OdeError::Linear {
            source: ode::LinearError::NotSpd { curvature, .. },
            ..
        }) => assert!(curvature < 0.0),
        other => panic!("expected NotSpd, got {other:?}"),
    }
}

#[test]
fn modified_newton_keeps_one_factorization_across_steps() {
    let cat = Catalog::standard();
    for id in ode::implicit::IDS {
        let mut s = cat.build(id, 1).unwrap();
        let mut y = [0.1];
        let tot =
            integrate_fixed(s.as_mut(), &Logistic, 0.0, 2.0, 0.01, &mut y, |_, _| {}).unwrap();
        // 200 steps of a mildly nonlinear problem: the Jacobian from step 1
        // keeps Newton contracting, so it is (almost) never refreshed.
        assert!(tot.stats.factorizations <= 3, "{id}: {:?}", tot.stats);
        assert!(tot.stats.jac_evals <= 3, "{id}: {:?}", tot.stats);
        // Keeping W changes the path of the iteration, not its root: full
        // Newton lands on the same solution to the Newton tolerance.
        let full = ImplicitConfig {
            newton: NewtonParams {
                mode: NewtonMode::Full,
                ..NewtonParams::default()
            },
        };
        let mut f = Dirk::by_id(id, 1, full).unwrap();
        let mut yf = [0.1];
        integrate_fixed(&mut f, &Logistic, 0.0, 2.0, 0.01, &mut yf, |_, _| {}).unwrap();
        assert!((y[0] - yf[0]).abs() < 1e-8, "{id}: {} vs {}", y[0], yf[0]);
    }
}

#[test]
fn full_newton_refactors_every_iteration() {
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            mode: NewtonMode::Full,
            ..NewtonParams::default()
        },
    };
    let mut s = Dirk::backward_euler_with(1, cfg).unwrap();
    let mut y = [0.1];
    let st = s.step(&Logistic, 0.0, 0.1, &mut y).unwrap();
    // One J and factorization before the first iteration and after each
    // unconverged one.
    assert_eq!(st.jac_evals, st.newton_iters);
    assert_eq!(st.factorizations, st.jac_evals);
}

#[test]
fn the_linearized_variant_keeps_the_order_of_one_stage_methods() {
    // One Newton step per stage with J(tₙ, yₙ): Rosenbrock–Euler (order 1),
    // the linearly implicit midpoint and trapezoidal rules (order 2; their
    // Taylor expansions match to h² because J is exact at yₙ).
    let dts = [0.1, 0.05, 0.025, 0.0125, 0.00625];
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            mode: NewtonMode::Linearized,
            ..NewtonParams::default()
        },
    };
    for (id, p) in [
        ("backward_euler", 1.0),
        ("implicit_midpoint", 2.0),
        ("trapezoidal", 2.0),
    ] {
        let errs: Vec<f64> = dts
            .iter()
            .map(|&dt| {
                let mut s = Dirk::by_id(id, 1, cfg).unwrap();
                let mut y = [0.1];
                let tot =
                    integrate_fixed(&mut s, &Logistic, 0.0, 2.0, dt, &mut y, |_, _| {}).unwrap();
                assert_eq!(
                    tot.stats.newton_iters, tot.steps,
                    "{id}: one iteration per step"
                );
                (y[0] - Logistic::exact(0.1, 2.0)).abs()
            })
            .collect();
        let q = fitted_order(&dts, &errs);
        assert!(
            (q - p).abs() <= 0.1,
            "{id} linearized: order {q:.3} ({errs:?})"
        );
    }
}

#[test]
fn bad_configuration_is_an_error_not_a_panic() {
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            rtol: -1.0,
            ..NewtonParams::default()
        },
    };
    assert!(matches!(
        Dirk::backward_euler_with(2, cfg),
        Err(ode::OdeError::InvalidOption { .. })
    ));
    let mut s = Dirk::sdirk2(2);
    let mut y = [1.0];
    assert!(matches!(
        s.step(&Logistic, 0.0, 0.1, &mut y),
        Err(ode::OdeError::DimensionMismatch { .. })
    ));
    let mut s = Dirk::sdirk2(1);
    assert!(matches!(
        s.step(&Logistic, 0.0, f64::NAN, &mut y),
        Err(ode::OdeError::InvalidStep { .. })
    ));
    assert!(matches!(
        Catalog::standard().build("no_such_method", 1),
        Err(ode::OdeError::UnknownMethod { .. })
    ));
}

#[test]
fn step_statistics_match_the_counted_system() {
    use implicit_common::{CosSquare, VanDerPol};
    use ode::Counted;
    for id in ode::implicit::IDS {
        // Analytic Jacobian: every f and J evaluation is the system's.
        let sys = Counted::new(VanDerPol { mu: 100.0 });
        let mut s = Catalog::standard().build(id, 2).unwrap();
        let mut y = [2.0, 0.0];
        let tot = integrate_fixed(s.as_mut(), &sys, 0.0, 0.5, 0.01, &mut y, |_, _| {}).unwrap();
        assert_eq!(tot.stats.rhs_evals, sys.rhs_evals(), "{id}");
        assert_eq!(tot.stats.jac_evals, sys.jac_evals(), "{id}");
        // Finite differences: the system sees n extra f per Jacobian and no
        // analytic J evaluation, and the stats count both.
        let sys = Counted::new(CosSquare);
        let mut s = Catalog::standard().build(id, 1).unwrap();
        let mut y = [0.5];
        let tot = integrate_fixed(s.as_mut(), &sys, 0.0, 0.5, 0.01, &mut y, |_, _| {}).unwrap();
        assert_eq!(tot.stats.rhs_evals, sys.rhs_evals(), "{id}");
        assert_eq!(sys.jac_evals(), 0);
        assert!(tot.stats.jac_evals >= 1);
    }
}
