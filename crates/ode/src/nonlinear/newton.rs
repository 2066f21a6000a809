//! Newton's method for the stage equation of an implicit Runge–Kutta method.

use std::cell::{Cell, RefCell};

use super::jacobian::{
    FdScheme, LINEAR_STEP, NONLINEAR_STEP, color_columns, fd_jacobian_central, fd_jacobian_rel,
    fd_jacobian_sparse, fd_jvp,
};
use crate::linear::{
    Cg, DenseLu, LinearOperator, LinearSolver, SparseLu, coo_matvec, dense_matvec,
};
use crate::{OdeError, OdeSystem, StepStats};

pub use super::params::{LinearChoice, NewtonMode, NewtonParams};

/// Where J lives between linearizations.
#[derive(Debug)]
enum Jac {
    /// Column-major n×n.
    Dense(Vec<f64>),
    /// J's values in the system's pattern order; W's pattern is J's
    /// followed by the n diagonal entries.
    Sparse {
        pattern: Vec<(usize, usize)>,
        values: Vec<f64>,
        coloring: Option<(Vec<usize>, usize)>,
        incr: Vec<f64>,
    },
    /// Only products J·v, analytic (`true`) or by finite differences.
    MatrixFree(bool),
    /// Not set up yet (sparse / CG decide at the first linearization).
    Pending,
}

/// W = I − cJ at the stored linearization point, as a [`LinearOperator`].
struct IterationMatrix<'a, S: ?Sized> {
    n: usize,
    c: f64,
    jac: &'a Jac,
    sys: &'a S,
    t: f64,
    y: &'a [f64],
    f0: &'a [f64],
    work: &'a RefCell<Vec<f64>>,
    fd_evals: &'a Cell<u64>,
    /// Apply stored sparse J through the system's analytic J·v instead
    /// (matrix-free CG: a stencil beats a triplet product).
    use_jvp: bool,
}

impl<S: OdeSystem + ?Sized> LinearOperator for IterationMatrix<'_, S> {
    fn dim(&self) -> usize {
        self.n
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        match self.jac {
            Jac::Dense(j) => dense_matvec(self.n, j, x, out),
            Jac::Sparse { .. } | Jac::MatrixFree(true) if self.use_jvp => {
                self.sys.jvp(self.t, self.y, x, out);
            }
            Jac::Sparse {
                pattern, values, ..
            } => coo_matvec(pattern, values, x, out),
            Jac::MatrixFree(true) => {
                self.sys.jvp(self.t, self.y, x, out);
            }
            Jac::MatrixFree(false) => {
                let mut w = self.work.borrow_mut();
                fd_jvp(self.sys, self.t, self.y, self.f0, x, out, &mut w);
                self.fd_evals.set(self.fd_evals.get() + 1);
            }
            Jac::Pending => out.fill(0.0),
        }
        for (o, xi) in out.iter_mut().zip(x) {
            *o = xi - self.c * *o;
        }
    }
    fn diagonal(&self, d: &mut [f64]) -> bool {
        match self.jac {
            Jac::Dense(j) => {
                for (i, di) in d.iter_mut().enumerate() {
                    *di = 1.0 - self.c * j[i + i * self.n];
                }
                true
            }
            Jac::Sparse {
                pattern, values, ..
            } => {
                d.fill(1.0);
                for (&(i, j), v) in pattern.iter().zip(values) {
                    if i == j {
                        d[i] -= self.c * v;
                    }
                }
                true
            }
            _ => false,
        }
    }
    fn dense(&self, a: &mut [f64]) -> bool {
        let n = self.n;
        match self.jac {
            Jac::Dense(j) => {
                for (ai, ji) in a.iter_mut().zip(j) {
                    *ai = -self.c * ji;
                }
            }
            Jac::Sparse {
                pattern, values, ..
            } => {
                a.fill(0.0);
                for (&(i, j), v) in pattern.iter().zip(values) {
                    a[i + j * n] -= self.c * v;
                }
            }
            _ => return false,
        }
        for i in 0..n {
            a[i + i * n] += 1.0;
        }
        true
    }
    fn sparse_values(&self, w: &mut [f64]) -> bool {
        let Jac::Sparse { values, .. } = self.jac else {
            return false;
        };
        let m = values.len();
        for (wk, v) in w[..m].iter_mut().zip(values) {
            *wk = -self.c * v;
        }
        w[m..].fill(1.0);
        true
    }
}

/// Newton's method for one implicit stage, z = ψ + c·f(τ, z) (lecture slide
/// "Backward Euler": "linearize, solve, linearize, solve").
///
/// Each iteration solves W δ = ψ + c f(τ, z) − z with W = I − cJ and sets
/// z ← z + δ. Convergence is judged on the scaled increment ‖δ‖_w ≤ 1 (see
/// [`NewtonParams::rtol`]). With [`NewtonMode::Modified`], J and the
/// factorization of W are kept across iterations and steps; J is
/// re-evaluated at the current iterate when the contraction rate
/// θ = ‖δₖ‖/‖δₖ₋₁‖ exceeds [`NewtonParams::refresh_rate`] or predicts missing
/// the cap, and a kept-J step whose increment grows (θ ≥ 1) is undone and
/// redone with J at its starting point. Divergence — a true Newton step (J
/// at its starting iterate) larger than the previous true Newton step, or a
/// non-finite iterate — is [`OdeError::NewtonDiverged`]; the iteration cap is
/// [`OdeError::NewtonNotConverged`]; both carry the iteration count and the
/// RMS norm of the last residual ψ + c f(τ, z) − z.
///
/// Systems with [`is_linear`](OdeSystem::is_linear) take the fast path: J is
/// evaluated once, W factored once per distinct c, and each stage costs one
/// rhs evaluation and one linear solve (exact up to rounding and, for a
/// finite-difference J, the √ε error of J).
///
/// All dense storage is allocated in [`new`](Self::new); with
/// [`LinearChoice::DenseLu`] solving does not allocate.
///
/// ```
/// use ode::{OdeSystem, StepStats};
/// use ode::nonlinear::{Newton, NewtonParams};
/// /// y' = −y³
/// struct Cubic;
/// impl OdeSystem for Cubic {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0].powi(3); }
/// }
/// let mut newton = Newton::new(1, NewtonParams::default()).unwrap();
/// let mut stats = StepStats::default();
/// // Backward Euler from y = 1 with h = 0.5: z = 1 − 0.5 z³.
/// let mut z = [1.0];
/// newton.solve(&Cubic, 0.0, 0.5, 0.5, &[1.0], &mut z, &mut stats).unwrap();
/// assert!((z[0] + 0.5 * z[0].powi(3) - 1.0).abs() < 1e-10);
/// // Cubic has no jacobian(): J came from finite differences, n = 1 extra f each.
/// assert!(stats.jac_evals >= 1 && stats.rhs_evals >= stats.newton_iters + 2 * stats.jac_evals);
/// ```
#[derive(Debug)]
pub struct Newton {
    n: usize,
    params: NewtonParams,
    jac: Jac,
    solver: Option<Box<dyn LinearSolverDebug>>,
    /// Linearization point and f there (f only needed for finite differences).
    t_j: f64,
    y_j: Vec<f64>,
    f_j: Vec<f64>,
    have_f_j: bool,
    jac_valid: bool,
    jac_fresh: bool,
    c_factored: Option<f64>,
    res: Vec<f64>,
    delta: Vec<f64>,
    z0: Vec<f64>,
    y_work: Vec<f64>,
    f_work: Vec<f64>,
    jvp_work: RefCell<Vec<f64>>,
    fd_evals: Cell<u64>,
    use_jvp: bool,
}

/// `LinearSolver + Debug`, so `Newton` can derive `Debug`.
trait LinearSolverDebug: LinearSolver + std::fmt::Debug {}
impl<T: LinearSolver + std::fmt::Debug> LinearSolverDebug for T {}

impl Newton {
    /// A Newton solver for systems of dimension n; validates `params`.
    pub fn new(n: usize, params: NewtonParams) -> Result<Self, OdeError> {
        params.validate()?;
        let (jac, solver): (Jac, Option<Box<dyn LinearSolverDebug>>) = match params.linear {
            LinearChoice::DenseLu => (
                Jac::Dense(vec![0.0; n * n]),
                Some(Box::new(DenseLu::new(n))),
            ),
            LinearChoice::SparseLu => (Jac::Pending, None),
            LinearChoice::Cg(p) => (Jac::Pending, Some(Box::new(Cg::new(n, p)))),
        };
        Ok(Newton {
            n,
            params,
            jac,
            solver,
            t_j: 0.0,
            y_j: vec![0.0; n],
            f_j: vec![0.0; n],
            have_f_j: false,
            jac_valid: false,
            jac_fresh: false,
            c_factored: None,
            res: vec![0.0; n],
            delta: vec![0.0; n],
            z0: vec![0.0; n],
            y_work: vec![0.0; n],
            f_work: vec![0.0; n],
            jvp_work: RefCell::new(vec![0.0; n]),
            fd_evals: Cell::new(0),
            use_jvp: false,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &NewtonParams {
        &self.params
    }

    /// Set the convergence tolerances of the scaled increment (see
    /// [`NewtonParams::rtol`]); an adaptive method ties them to its error
    /// tolerance. Values are not re-validated: callers pass positive ones.
    pub(crate) fn set_tolerances(&mut self, rtol: f64, atol: f64) {
        self.params.rtol = rtol;
        self.params.atol = atol;
    }

    /// Name of the linear solver in use ("dense_lu", "sparse_lu", "cg").
    pub fn linear_solver_name(&self) -> &'static str {
        match self.params.linear {
            LinearChoice::DenseLu => "dense_lu",
            LinearChoice::SparseLu => "sparse_lu",
            LinearChoice::Cg(_) => "cg",
        }
    }

    /// Start a new step: the kept Jacobian becomes stale (it may still be
    /// used, but a stall now triggers re-evaluation).
    pub fn begin_step(&mut self) {
        self.jac_fresh = false;
    }

    /// Forget the Jacobian and the factorization (e.g. before a new solve).
    pub fn reset(&mut self) {
        self.jac_valid = false;
        self.jac_fresh = false;
        self.c_factored = None;
    }

    /// Solve z = ψ + c·f(τ, z) in place, starting from the predictor in `z`.
    /// `t_step` (the step's start time) goes into errors; work is added to
    /// `stats`.
    #[allow(clippy::too_many_arguments)]
    pub fn solve<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        tau: f64,
        c: f64,
        psi: &[f64],
        z: &mut [f64],
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        crate::error::check_dim("newton stage", self.n, z.len())?;
        crate::error::check_dim("newton stage", self.n, psi.len())?;
        self.counting_fd(stats, |nw, st| nw.iterate(sys, t_step, tau, c, psi, z, st))
    }

    #[allow(clippy::too_many_arguments)]
    fn iterate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        tau: f64,
        c: f64,
        psi: &[f64],
        z: &mut [f64],
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let linear = sys.is_linear();
        let mode = self.params.mode;
        let one_shot = linear || mode == NewtonMode::Linearized;
        let needs_jac = !self.jac_valid
            || (!linear && mode == NewtonMode::Linearized && !self.jac_fresh)
            || (!linear && mode == NewtonMode::Full);
        if needs_jac {
            self.linearize(sys, t_step, tau, z, stats)?;
        }
        // Drivers land on output times with steps that differ in the last
        // bits, and adaptive steps change by small factors: a one-shot solve
        // needs W exactly (rounding-level c), an iterated one only a good W.
        let tol = if one_shot || mode == NewtonMode::Full {
            1e-12
        } else {
            self.params.refactor_tol
        };
        if !self
            .c_factored
            .is_some_and(|cf| ((c - cf) / cf).abs() <= tol)
        {
            self.factor(sys, t_step, c, stats)?;
        }
        // `exact_step`: J was evaluated at the iterate the next δ starts
        // from, so δ is a true Newton step. Divergence is a true Newton step
        // larger than the previous true Newton step (or a non-finite one); a
        // modified step that grows (θ ≥ 1 against the previous step with the
        // same J) is undone and retried with J at its starting point.
        let mut exact_step = needs_jac;
        let mut prev: Option<f64> = None;
        let mut prev_exact: Option<f64> = None;
        let mut iters = 0usize;
        loop {
            sys.rhs(tau, z, &mut self.res);
            stats.rhs_evals += 1;
            for ((r, p), zi) in self.res.iter_mut().zip(psi).zip(z.iter()) {
                *r = p + c * *r - zi;
            }
            let residual = rms(&self.res);
            self.delta.copy_from_slice(&self.res);
            self.solve_linear(sys, t_step, c, stats)?;
            self.z0.copy_from_slice(z);
            for (zi, d) in z.iter_mut().zip(&self.delta) {
                *zi += d;
            }
            iters += 1;
            stats.newton_iters += 1;
            if one_shot {
                return Ok(());
            }
            let norm = weighted_rms(&self.delta, z, psi, self.params.rtol, self.params.atol);
            let finite = norm.is_finite() && residual.is_finite();
            if norm <= 1.0 && finite {
                return Ok(());
            }
            let was_exact = exact_step;
            exact_step = false;
            if was_exact && (!finite || prev_exact.is_some_and(|p| norm >= p)) {
                return Err(OdeError::NewtonDiverged {
                    t: t_step,
                    iterations: iters,
                    residual,
                });
            }
            let theta = match prev {
                _ if !finite => f64::INFINITY,
                Some(p) => norm / p,
                None => 0.0,
            };
            if was_exact {
                prev_exact = Some(norm);
            }
            if theta >= 1.0 {
                // Undo the modified step; linearize where it started.
                z.copy_from_slice(&self.z0);
                self.linearize(sys, t_step, tau, z, stats)?;
                self.factor(sys, t_step, c, stats)?;
                exact_step = true;
                prev = None;
            } else {
                prev = Some(norm);
            }
            if iters >= self.params.max_iters {
                return Err(OdeError::NewtonNotConverged {
                    t: t_step,
                    iterations: iters,
                    residual,
                });
            }
            if exact_step {
                continue;
            }
            // Hairer–Wanner's rate test: with contraction θ the remaining
            // iterations reduce the increment at best to θ^(left)·‖δ‖.
            let left = (self.params.max_iters - iters) as i32;
            let too_slow = theta > self.params.refresh_rate
                || (theta > 0.0 && theta.powi(left) / (1.0 - theta) * norm > 1.0);
            if mode == NewtonMode::Full || too_slow {
                // Re-linearize where we are: the next step is a Newton step.
                self.linearize(sys, t_step, tau, z, stats)?;
                self.factor(sys, t_step, c, stats)?;
                exact_step = true;
                prev = None;
            }
        }
    }

    /// J at (t, y) into the store of the chosen linear solver (first use
    /// sets the store up: the sparse pattern's symbolic analysis and the
    /// column colouring allocate once). For methods that run their own
    /// stage iteration on this module's Jacobians and solvers (`trbdf2`).
    pub(crate) fn linearize_at<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        t: f64,
        y: &[f64],
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.counting_fd(stats, |nw, st| nw.linearize(sys, t_step, t, y, st))
    }

    /// Factor W = I − cJ at the last linearization (see [`Self::linearize_at`]).
    pub(crate) fn factor_w<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        c: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.counting_fd(stats, |nw, st| nw.factor(sys, t_step, c, st))
    }

    /// Overwrite `b` with W⁻¹b, W = I − cJ as last factored.
    pub(crate) fn solve_w<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        c: f64,
        b: &mut [f64],
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.delta.copy_from_slice(b);
        let r = self.counting_fd(stats, |nw, st| nw.solve_linear(sys, t_step, c, st));
        b.copy_from_slice(&self.delta);
        r
    }

    /// Run `f`, adding the finite-difference J·v evaluations it makes
    /// through the operator (counted in a `Cell`) to `stats`.
    fn counting_fd<R>(
        &mut self,
        stats: &mut StepStats,
        f: impl FnOnce(&mut Self, &mut StepStats) -> R,
    ) -> R {
        self.fd_evals.set(0);
        let r = f(self, stats);
        stats.rhs_evals += self.fd_evals.get();
        r
    }

    /// Evaluate J at (t, y) into the store chosen by the linear solver.
    fn linearize<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        t: f64,
        y: &[f64],
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        if matches!(self.jac, Jac::Pending) {
            self.setup(sys, t_step)?;
        }
        self.t_j = t;
        self.y_j.copy_from_slice(y);
        self.have_f_j = false;
        let n = self.n;
        let rel = if sys.is_linear() {
            LINEAR_STEP
        } else {
            NONLINEAR_STEP
        };
        match &mut self.jac {
            Jac::Dense(j) => {
                if !sys.jacobian(t, y, j) {
                    sys.rhs(t, y, &mut self.f_j);
                    self.have_f_j = true;
                    if self.params.fd == FdScheme::Central && !sys.is_linear() {
                        let fm = self.jvp_work.get_mut();
                        fd_jacobian_central(sys, t, y, j, &mut self.y_work, &mut self.f_work, fm);
                        stats.rhs_evals += 1 + 2 * n as u64;
                    } else {
                        fd_jacobian_rel(
                            sys,
                            t,
                            y,
                            &self.f_j,
                            j,
                            &mut self.y_work,
                            &mut self.f_work,
                            rel,
                        );
                        stats.rhs_evals += 1 + n as u64;
                    }
                }
            }
            Jac::Sparse {
                pattern,
                values,
                coloring,
                incr,
            } => {
                self.use_jvp = matches!(self.params.linear, LinearChoice::Cg(_))
                    && sys.jvp(t, y, y, &mut self.f_work);
                if !sys.jacobian_sparse_values(t, y, values) {
                    let col = coloring.get_or_insert_with(|| color_columns(n, pattern));
                    sys.rhs(t, y, &mut self.f_j);
                    fd_jacobian_sparse(
                        sys,
                        t,
                        y,
                        &self.f_j,
                        pattern,
                        (&col.0, col.1),
                        values,
                        &mut self.y_work,
                        &mut self.f_work,
                        incr,
                        rel,
                    );
                    stats.rhs_evals += 1 + col.1 as u64;
                    self.have_f_j = true;
                }
            }
            Jac::MatrixFree(analytic) => {
                *analytic = sys.jvp(t, y, y, &mut self.f_work);
                self.use_jvp = *analytic;
                if !*analytic {
                    sys.rhs(t, y, &mut self.f_j);
                    stats.rhs_evals += 1;
                    self.have_f_j = true;
                }
            }
            Jac::Pending => unreachable!("set up above"),
        }
        if self.jac.values_non_finite() {
            return Err(OdeError::NonFinite {
                t,
                index: 0,
                value: f64::NAN,
            });
        }
        stats.jac_evals += 1;
        self.jac_valid = true;
        self.jac_fresh = true;
        self.c_factored = None;
        Ok(())
    }

    /// First-use set-up of the sparse / matrix-free stores (allocates once).
    fn setup<S: OdeSystem + ?Sized>(&mut self, sys: &S, t_step: f64) -> Result<(), OdeError> {
        let n = self.n;
        let pattern = sys.jacobian_pattern();
        if let Some(p) = &pattern
            && let Some(&(i, j)) = p.iter().find(|(i, j)| *i >= n || *j >= n)
        {
            return Err(OdeError::DimensionMismatch {
                what: "jacobian pattern index",
                expected: n,
                found: i.max(j) + 1,
            });
        }
        match (self.params.linear, pattern) {
            (LinearChoice::SparseLu, None) => {
                return Err(OdeError::Unsupported {
                    method: "newton(sparse_lu)".into(),
                    reason: "the system gives no jacobian_pattern".into(),
                });
            }
            (LinearChoice::SparseLu, Some(pattern)) => {
                let mut w_pattern = pattern.clone();
                w_pattern.extend((0..n).map(|i| (i, i)));
                let lu = SparseLu::new(n, &w_pattern).map_err(|e| OdeError::linear(t_step, e))?;
                self.solver = Some(Box::new(lu));
                self.jac = sparse_store(pattern, n);
            }
            (_, Some(pattern)) => self.jac = sparse_store(pattern, n),
            (_, None) => self.jac = Jac::MatrixFree(false),
        }
        Ok(())
    }

    fn factor<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        c: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.ensure_f_j(sys, stats);
        self.c_factored = None;
        self.with_operator(sys, c, |solver, op, _| solver.factor(op))
            .map_err(|e| OdeError::linear(t_step, e))?;
        stats.factorizations += 1;
        self.c_factored = Some(c);
        Ok(())
    }

    /// Solve W δ = r in place in `self.delta`.
    fn solve_linear<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_step: f64,
        c: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let info = self
            .with_operator(sys, c, |solver, op, delta| solver.solve_in_place(op, delta))
            .map_err(|e| OdeError::linear(t_step, e))?;
        stats.linear_solves += 1;
        stats.cg_iters += info.iterations as u64;
        Ok(())
    }

    /// Run `f` on the linear solver, W = I − cJ at the linearization point
    /// and `self.delta`.
    fn with_operator<S: OdeSystem + ?Sized, R>(
        &mut self,
        sys: &S,
        c: f64,
        f: impl FnOnce(&mut dyn LinearSolverDebug, &IterationMatrix<'_, S>, &mut [f64]) -> R,
    ) -> R {
        let op = IterationMatrix {
            n: self.n,
            c,
            jac: &self.jac,
            sys,
            t: self.t_j,
            y: &self.y_j,
            f0: &self.f_j,
            work: &self.jvp_work,
            fd_evals: &self.fd_evals,
            use_jvp: self.use_jvp,
        };
        let solver = self
            .solver
            .as_mut()
            .expect("solver set up with the Jacobian");
        f(solver.as_mut(), &op, &mut self.delta)
    }

    /// Finite-difference J·v needs f at the linearization point.
    fn ensure_f_j<S: OdeSystem + ?Sized>(&mut self, sys: &S, stats: &mut StepStats) {
        if matches!(self.jac, Jac::MatrixFree(false)) && !self.have_f_j {
            sys.rhs(self.t_j, &self.y_j, &mut self.f_j);
            stats.rhs_evals += 1;
            self.have_f_j = true;
        }
    }
}

fn sparse_store(pattern: Vec<(usize, usize)>, n: usize) -> Jac {
    let m = pattern.len();
    Jac::Sparse {
        pattern,
        values: vec![0.0; m],
        coloring: None,
        incr: vec![0.0; n],
    }
}

impl Jac {
    fn values_non_finite(&self) -> bool {
        let v: &[f64] = match self {
            Jac::Dense(j) => j,
            Jac::Sparse { values, .. } => values,
            _ => return false,
        };
        v.iter().map(|x| x * 0.0).sum::<f64>() != 0.0
    }
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// RMS of δᵢ/(atol + rtol·max(|zᵢ|, |ψᵢ|)).
fn weighted_rms(delta: &[f64], z: &[f64], psi: &[f64], rtol: f64, atol: f64) -> f64 {
    let s: f64 = delta
        .iter()
        .zip(z)
        .zip(psi)
        .map(|((d, zi), pi)| {
            let w = atol + rtol * zi.abs().max(pi.abs());
            (d / w).powi(2)
        })
        .sum();
    (s / delta.len().max(1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Cubic;
    impl OdeSystem for Cubic {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -y[0].powi(3);
        }
        fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
            j[0] = -3.0 * y[0] * y[0];
            true
        }
    }

    #[test]
    fn full_newton_converges_quadratically() {
        let p = NewtonParams {
            mode: NewtonMode::Full,
            ..NewtonParams::default()
        };
        let mut nw = Newton::new(1, p).unwrap();
        let mut st = StepStats::default();
        let mut z = [1.0];
        nw.solve(&Cubic, 0.0, 1.0, 1.0, &[1.0], &mut z, &mut st)
            .unwrap();
        // z + z³ = 1 has the root 0.6823278038280193 (Cardano).
        assert!((z[0] - 0.682_327_803_828_019_3).abs() < 1e-10);
        assert!(st.newton_iters <= 6, "{st:?}");
        assert_eq!(st.jac_evals, st.factorizations);
    }

    #[test]
    fn modified_newton_keeps_the_factorization_across_solves() {
        let mut nw = Newton::new(1, NewtonParams::default()).unwrap();
        let mut st = StepStats::default();
        let mut y = 1.0;
        for _ in 0..5 {
            nw.begin_step();
            let mut z = [y];
            nw.solve(&Cubic, 0.0, 0.0, 0.01, &[y], &mut z, &mut st)
                .unwrap();
            y = z[0];
        }
        assert_eq!(st.factorizations, 1, "{st:?}");
        assert_eq!(st.jac_evals, 1);
    }

    #[test]
    fn bad_params_are_rejected() {
        let p = NewtonParams {
            max_iters: 0,
            ..NewtonParams::default()
        };
        assert!(matches!(
            Newton::new(1, p),
            Err(OdeError::InvalidOption { .. })
        ));
    }
}
