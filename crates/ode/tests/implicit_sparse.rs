//! Sparse Jacobians inside the implicit steppers, on the stiff 1-D
//! Brusselator of the problem catalog (banded, half-bandwidth 2, at most
//! four entries per row): sparse LU with analytic sparse values, sparse LU
//! with coloured finite differences, and dense LU must take the same steps.
//!
//! Theory: columns j and k of a banded pattern with half-bandwidth w share a
//! row only if |j − k| ≤ 2w, so greedy colouring needs at most 2w + 1 = 5
//! colours; each coloured FD Jacobian costs one rhs evaluation per colour
//! plus f at the base point, instead of 1 + n for a dense FD Jacobian.

use ode::implicit::{Dirk, ImplicitConfig};
use ode::nonlinear::{LinearChoice, NewtonParams};
use ode::problems::{Brusselator1d, Problem};
use ode::{OdeSystem, StepStats, Stepper};

/// The Brusselator without analytic Jacobian values (pattern only).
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

fn run<S: OdeSystem>(
    sys: &S,
    y0: &[f64],
    linear: LinearChoice,
    steps: usize,
) -> (Vec<f64>, StepStats) {
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            linear,
            ..NewtonParams::default()
        },
    };
    let mut s = Dirk::by_id("sdirk3", sys.dim(), cfg).unwrap();
    let mut y = y0.to_vec();
    let mut tot = StepStats::default();
    let dt = 0.05;
    for n in 0..steps {
        tot += s.step(sys, n as f64 * dt, dt, &mut y).unwrap();
    }
    (y, tot)
}

#[test]
fn sparse_analytic_sparse_fd_and_dense_agree_on_the_brusselator() {
    let b = Brusselator1d::new(40);
    // Diffusion eigenvalues reach ≈ −4α(N+1)² ≈ −134: Δt = 0.05 is 6.7 times
    // the forward-Euler limit, so the run exercises the stiff solve.
    let y0 = b.y0();
    let steps = 40;
    let (y_sparse, st_sparse) = run(&b, &y0, LinearChoice::SparseLu, steps);
    let (y_dense, st_dense) = run(&b, &y0, LinearChoice::DenseLu, steps);
    let po = PatternOnly(b.clone());
    let (y_fd, st_fd) = run(&po, &y0, LinearChoice::SparseLu, steps);
    let diff = |a: &[f64], c: &[f64]| {
        a.iter()
            .zip(c)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    // All three converge Newton to rtol 1e-10 on the same stage equations.
    assert!(
        diff(&y_sparse, &y_dense) < 1e-8,
        "{}",
        diff(&y_sparse, &y_dense)
    );
    assert!(diff(&y_sparse, &y_fd) < 1e-8, "{}", diff(&y_sparse, &y_fd));
    assert!(y_sparse.iter().all(|v| v.is_finite() && *v > 0.0));
    for st in [st_sparse, st_dense, st_fd] {
        assert!(st.factorizations >= 1 && st.linear_solves == st.newton_iters);
    }
    // Coloured FD: per Jacobian 1 + (colours ≤ 5) rhs evaluations instead of
    // 1 + 2N = 81 for a dense FD Jacobian.
    let fd_rhs = st_fd.rhs_evals - st_fd.newton_iters;
    assert!(st_fd.jac_evals >= 1);
    assert!(fd_rhs <= 6 * st_fd.jac_evals, "{st_fd:?}");
}
