//! The linear solvers on the 2-D 5-point Laplacian (the heat-equation
//! operator of the implicit benchmark) and on matrices that must fail.
//!
//! Expected values come from theory: the Laplacian is SPD, so CG converges
//! in at most n steps (in practice O(√κ) = O(m) for an m×m grid); an
//! indefinite matrix must produce a direction with pᵀAp ≤ 0; all three
//! solvers must reproduce a manufactured solution.

use ode::LinearError;
use ode::linear::{Cg, CgParams, CooMatrix, DenseLu, LinearOperator, LinearSolver, SparseLu};

/// −Δ_h on an m×m interior grid with Dirichlet boundaries, scaled by h² = 1:
/// 4 on the diagonal, −1 to each grid neighbour. SPD with eigenvalues in
/// (0, 8).
fn laplacian(m: usize) -> CooMatrix {
    let n = m * m;
    let mut pattern = Vec::new();
    let mut values = Vec::new();
    for gy in 0..m {
        for gx in 0..m {
            let i = gy * m + gx;
            pattern.push((i, i));
            values.push(4.0);
            let mut nb = |j: usize| {
                pattern.push((i, j));
                values.push(-1.0);
            };
            if gx > 0 {
                nb(i - 1);
            }
            if gx + 1 < m {
                nb(i + 1);
            }
            if gy > 0 {
                nb(i - m);
            }
            if gy + 1 < m {
                nb(i + m);
            }
        }
    }
    CooMatrix::new(n, pattern, values).unwrap()
}

fn manufactured(n: usize) -> Vec<f64> {
    (0..n).map(|i| ((i as f64) * 0.37).sin() + 0.5).collect()
}

fn residual(a: &dyn LinearOperator, x: &[f64], b: &[f64]) -> f64 {
    let mut ax = vec![0.0; b.len()];
    a.apply(x, &mut ax);
    let r: f64 = ax.iter().zip(b).map(|(p, q)| (p - q).powi(2)).sum();
    let bn: f64 = b.iter().map(|v| v * v).sum();
    (r / bn).sqrt()
}

#[test]
fn cg_converges_on_the_spd_laplacian() {
    let m = 30;
    let a = laplacian(m);
    let n = m * m;
    let x_true = manufactured(n);
    let mut b = vec![0.0; n];
    a.apply(&x_true, &mut b);
    let mut cg = Cg::new(
        n,
        CgParams {
            rel_tol: 1e-10,
            ..CgParams::default()
        },
    );
    cg.set_preconditioner(&a).unwrap();
    let mut x = vec![0.0; n];
    let info = cg.solve(&a, &b, &mut x).unwrap();
    // κ(A) ≈ 8/(2π²/(m+1)²) ≈ 390 for m = 30: CG needs about
    // ½√κ·ln(2/tol) ≈ 230 iterations, far fewer than n = 900.
    assert!(info.iterations < n / 2, "{info:?}");
    assert!(info.residual <= 1e-10);
    // The recursive residual must agree with the true one.
    assert!(residual(&a, &x, &b) < 1e-9);
    let err = x
        .iter()
        .zip(&x_true)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-7, "max error {err}");
}

#[test]
fn cg_reports_not_spd_on_an_indefinite_matrix() {
    // diag(1, −1, 2, 3): indefinite; Jacobi off so the negative diagonal
    // reaches the CG iteration.
    let a = CooMatrix::new(
        4,
        vec![(0, 0), (1, 1), (2, 2), (3, 3)],
        vec![1.0, -1.0, 2.0, 3.0],
    )
    .unwrap();
    let mut cg = Cg::new(
        4,
        CgParams {
            jacobi: false,
            ..CgParams::default()
        },
    );
    // b = (1, 2, 0, 0): p₀ = b, p₀ᵀAp₀ = 1 − 4 = −3 ≤ 0.
    let mut x = [0.0; 4];
    match cg.solve(&a, &[1.0, 2.0, 0.0, 0.0], &mut x) {
        Err(LinearError::NotSpd {
            iteration,
            curvature,
        }) => {
            assert_eq!(iteration, 0);
            assert!((curvature + 3.0).abs() < 1e-14, "{curvature}");
        }
        other => panic!("expected NotSpd, got {other:?}"),
    }
    // With Jacobi on, the negative diagonal is caught while building M.
    let mut cg = Cg::new(4, CgParams::default());
    assert!(matches!(
        cg.set_preconditioner(&a),
        Err(LinearError::Preconditioner { .. })
    ));
}

#[test]
fn cg_reports_non_convergence_with_iterations_and_residual() {
    let m = 30;
    let a = laplacian(m);
    let n = m * m;
    let b = manufactured(n);
    let cap = 10;
    let mut cg = Cg::new(
        n,
        CgParams {
            max_iters: cap,
            rel_tol: 1e-12,
            ..CgParams::default()
        },
    );
    cg.set_preconditioner(&a).unwrap();
    let mut x = vec![0.0; n];
    match cg.solve(&a, &b, &mut x) {
        Err(LinearError::NotConverged {
            solver,
            iterations,
            residual: r,
            tolerance,
        }) => {
            assert_eq!(solver, "cg");
            assert_eq!(iterations, cap);
            assert_eq!(tolerance, 1e-12);
            // The reported residual is the true one of the returned iterate,
            // and 10 iterations cannot reach 1e-12 on κ ≈ 390.
            assert!(r > 1e-12);
            assert!((r - residual(&a, &x, &b)).abs() < 1e-8 * r.max(1e-300) + 1e-12);
            assert!(r < 1.0, "CG must still reduce the residual: {r}");
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn all_solvers_agree_through_the_trait() {
    let m = 12;
    let a = laplacian(m);
    let n = m * m;
    let x_true = manufactured(n);
    let mut b = vec![0.0; n];
    a.apply(&x_true, &mut b);
    let mut solvers: Vec<Box<dyn LinearSolver>> = vec![
        Box::new(DenseLu::new(n)),
        Box::new(SparseLu::new(n, a.pattern()).unwrap()),
        Box::new(Cg::new(
            n,
            CgParams {
                rel_tol: 1e-13,
                ..CgParams::default()
            },
        )),
    ];
    for s in &mut solvers {
        s.factor(&a).unwrap();
        // Solve twice with one factorization: the factors must survive a solve.
        for _ in 0..2 {
            let mut x = b.clone();
            let info = s.solve_in_place(&a, &mut x).unwrap();
            let err = x
                .iter()
                .zip(&x_true)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-10, "{}: error {err}, {info:?}", s.name());
        }
    }
}

#[test]
fn solvers_reject_operators_without_what_they_need() {
    struct Apply;
    impl LinearOperator for Apply {
        fn dim(&self) -> usize {
            2
        }
        fn apply(&self, x: &[f64], y: &mut [f64]) {
            y.copy_from_slice(x);
        }
    }
    let mut lu = DenseLu::new(2);
    assert!(matches!(
        lu.factor(&Apply),
        Err(LinearError::Unsupported { .. })
    ));
    let mut sp = SparseLu::new(2, &[(0, 0), (1, 1)]).unwrap();
    assert!(matches!(
        sp.factor(&Apply),
        Err(LinearError::Unsupported { .. })
    ));
    // CG needs only products; without a diagonal it runs unpreconditioned.
    let mut cg = Cg::new(2, CgParams::default());
    cg.factor(&Apply).unwrap();
    let mut b = [3.0, 4.0];
    cg.solve_in_place(&Apply, &mut b).unwrap();
    assert_eq!(b, [3.0, 4.0]);
}
