//! `trbdf2` with sparse LU and CG for W = I − dΔt J: the same solution as
//! the dense path to the tolerance, the exact heat-equation mode at a size
//! where dense storage would be n² = 4·10⁸ doubles, and a clear error when
//! the system has no sparse pattern.

use ode::adaptive::{Tolerances, TrBdf2};
use ode::linear::CgParams;
use ode::nonlinear::LinearChoice;
use ode::problems::{Brusselator1d, Heat1d, Problem, VanDerPol};
use ode::solve::{Ivp, Output, Solution, SolveOptions, solve_adaptive};
use ode::{OdeError, OdeSystem};

fn run(m: &mut TrBdf2, p: &dyn Problem, t1: f64, rtol: f64) -> Result<Solution, OdeError> {
    let y0 = p.y0();
    let tol = Tolerances::new(rtol, 1e-3 * rtol, y0.len())?;
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    solve_adaptive(m, &Ivp::new(p, (p.t0(), t1), &y0), &tol, &opts).map_err(OdeError::from)
}

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// The Brusselator with its sparsity pattern but no Jacobian values, so
/// the sparse path colours the columns and differences them.
struct PatternOnly(Brusselator1d);

impl OdeSystem for PatternOnly {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        self.0.rhs(t, y, d)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.0.jacobian_pattern()
    }
}

impl Problem for PatternOnly {
    fn name(&self) -> &str {
        "brusselator_pattern_only"
    }
    fn y0(&self) -> Vec<f64> {
        self.0.y0()
    }
    fn t1(&self) -> f64 {
        self.0.t1()
    }
}

#[test]
fn sparse_lu_solves_the_brusselator_like_dense_lu() {
    let p = Brusselator1d::new(40);
    let t1 = p.t1();
    let n = p.dim();
    let rtol = 1e-6;
    let dense = run(&mut TrBdf2::new(n), &p, t1, rtol).unwrap();
    let mut sparse_m = TrBdf2::with_linear(n, LinearChoice::SparseLu).unwrap();
    assert_eq!(sparse_m.linear_solver_name(), "sparse_lu");
    let sparse = run(&mut sparse_m, &p, t1, rtol).unwrap();
    // Same analytic J in both stores: only the LU's rounding differs, so
    // the same steps and work, and states that agree to rounding level.
    let (d, s) = (&dense.stats, &sparse.stats);
    assert_eq!((d.accepted, d.rejected), (s.accepted, s.rejected));
    assert_eq!(d.work, s.work);
    let diff = rel_diff(&sparse.y_end, &dense.y_end);
    assert!(diff < 1e-9, "dense vs sparse {diff:e}");

    // Pattern only: coloured finite differences. A tridiagonal-by-blocks
    // pattern needs a handful of colours, not n = 80 columns.
    let fd = PatternOnly(p.clone());
    let mut fd_m = TrBdf2::with_linear(n, LinearChoice::SparseLu).unwrap();
    let coloured = run(&mut fd_m, &fd, t1, rtol).unwrap();
    let reference = run(&mut TrBdf2::new(n), &p, t1, 1e-10).unwrap();
    let (ed, ec) = (
        rel_diff(&dense.y_end, &reference.y_end),
        rel_diff(&coloured.y_end, &reference.y_end),
    );
    assert!(
        ed < 1e-4 && (ec / ed - 1.0).abs() < 0.1,
        "errors {ed:e} {ec:e}"
    );
    let c = &coloured.stats.work;
    let per_jac = (c.rhs_evals - s.work.rhs_evals) as f64 / c.jac_evals as f64;
    assert!(per_jac < 10.0, "{per_jac} evaluations per Jacobian: {c:?}");
}

#[test]
fn sparse_and_cg_reach_the_exact_heat_mode_at_n_20000() {
    // Dense storage for J and W at this size would be 2·n² doubles (6.4 GB).
    let p = Heat1d::new(20_000);
    let n = p.dim();
    let t1 = 1e-5;
    let mut exact = vec![0.0; n];
    assert!(p.exact(t1, &mut exact));
    let cg = LinearChoice::Cg(CgParams::default());
    for linear in [LinearChoice::SparseLu, cg] {
        let mut m = TrBdf2::with_linear(n, linear).unwrap();
        let s = run(&mut m, &p, t1, 1e-5).unwrap();
        let e = rel_diff(&s.y_end, &exact);
        // Global error of the order of the tolerance (TR-BDF2 on a linear
        // problem, error per unit step controlled to 1e-5).
        assert!(e < 1e-4, "{}: error {e:e}", m.linear_solver_name());
        assert!(s.stats.accepted < 200, "{} steps", s.stats.accepted);
        if matches!(linear, LinearChoice::Cg(_)) {
            assert!(s.stats.work.cg_iters > 0);
        }
    }
}

#[test]
fn sparse_lu_without_a_pattern_is_an_error() {
    let p = VanDerPol::new(10.0);
    let mut m = TrBdf2::with_linear(2, LinearChoice::SparseLu).unwrap();
    let r = run(&mut m, &p, 1.0, 1e-6);
    assert!(
        matches!(r, Err(OdeError::Unsupported { .. })),
        "{:?}",
        r.map(|s| s.stats)
    );
}
