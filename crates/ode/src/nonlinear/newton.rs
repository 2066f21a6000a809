//! Newton's method for the stage equation of an implicit Runge–Kutta method.

use std::cell::{Cell, RefCell};

use super::jacobian::{
    LINEAR_STEP, NONLINEAR_STEP, color_columns, fd_jacobian_rel, fd_jacobian_sparse, fd_jvp,
};
use crate::linear::{
    Cg, CgParams, DenseLu, LinearOperator, LinearSolver, SparseLu, coo_matvec, dense_matvec,
};
use crate::{OdeError, OdeSystem, StepStats};

/// Which linear solver handles W = I − cJ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum LinearChoice {
    /// Dense LU (faer): J dense n×n, analytic or by finite differences
    /// (n rhs evaluations). The default; storage n² allocated up front.
    #[default]
    DenseLu,
    /// Sparse LU (faer) on the system's
    /// [`jacobian_pattern`](OdeSystem::jacobian_pattern), values analytic or by
    /// coloured finite differences; symbolic analysis once (at the first
    /// step, which therefore allocates), numeric refactorization per Jacobian.
    SparseLu,
    /// Matrix-free CG with these parameters. W must be SPD (J symmetric and
    /// c·λ_max(J) < 1, e.g. diffusion). Uses the sparse Jacobian if the system
    /// has a pattern (then Jacobi-preconditioned), else J·v from
    /// [`jvp`](OdeSystem::jvp) or by one finite difference per product
    /// (unpreconditioned).
    Cg(CgParams),
}

/// How often Newton re-linearizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NewtonMode {
    /// Modified (simplified) Newton: keep J and the factorization of W
    /// across iterations and steps while the iteration contracts; re-evaluate
    /// J when the contraction rate θ exceeds
    /// [`NewtonParams::refresh_rate`], refactor W when c = hγ changes. The
    /// default.
    #[default]
    Modified,
    /// Full Newton: new J and factorization every iteration (quadratic
    /// convergence, one factorization per iteration).
    Full,
    /// The lecture's "one linearize and solve cycle": J at the start of each
    /// step, one Newton iteration per stage from the predictor and no
    /// convergence test (linearly implicit / Rosenbrock–Euler for backward
    /// Euler; keeps the order of the underlying one-stage methods because J
    /// is exact at yₙ).
    Linearized,
}

/// Parameters of [`Newton`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonParams {
    /// Re-linearization policy. Default [`NewtonMode::Modified`].
    pub mode: NewtonMode,
    /// Linear solver for W. Default [`LinearChoice::DenseLu`].
    pub linear: LinearChoice,
    /// Relative tolerance of the scaled increment: converged when
    /// ‖δ‖_w ≤ 1 with the RMS norm weighted by wᵢ = atol + rtol·max(|zᵢ|, |ψᵢ|),
    /// ψ the stage's known part (≈ yₙ). Default 1e-10, well below the
    /// discretization error at any step size the order tests use; an
    /// adaptive controller should pass κ·tol with κ ≈ 0.01–0.1.
    pub rtol: f64,
    /// Absolute tolerance (same units as y). Default 1e-12.
    pub atol: f64,
    /// Iteration cap per stage solve (per Jacobian). Default 12.
    pub max_iters: usize,
    /// Contraction rate θ = ‖δₖ‖/‖δₖ₋₁‖ above which modified Newton
    /// re-evaluates the Jacobian at the current iterate (also done when
    /// θ^(iterations left)·‖δ‖/(1 − θ) predicts that the cap would be hit).
    /// Default 0.3. Increments that grow (θ ≥ 1) with a Jacobian evaluated
    /// in this step are divergence.
    pub refresh_rate: f64,
}

impl Default for NewtonParams {
    fn default() -> Self {
        NewtonParams {
            mode: NewtonMode::Modified,
            linear: LinearChoice::DenseLu,
            rtol: 1e-10,
            atol: 1e-12,
            max_iters: 12,
            refresh_rate: 0.3,
        }
    }
}

impl NewtonParams {
    /// Check the ranges: tolerances finite and ≥ 0 with rtol + atol > 0,
    /// `max_iters` ≥ 1, 0 < `refresh_rate` < 1, CG tolerances > 0.
    pub fn validate(&self) -> Result<(), OdeError> {
        let bad = |name, value: f64, allowed| OdeError::InvalidOption {
            name,
            value: value.to_string(),
            allowed,
        };
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return Err(bad("newton.rtol", self.rtol, "finite and >= 0"));
        }
        if !(self.atol.is_finite() && self.atol >= 0.0) || self.atol + self.rtol == 0.0 {
            return Err(bad(
                "newton.atol",
                self.atol,
                "finite, >= 0, and rtol + atol > 0",
            ));
        }
        if self.max_iters == 0 {
            return Err(bad("newton.max_iters", 0.0, ">= 1"));
        }
        if !(self.refresh_rate > 0.0 && self.refresh_rate < 1.0) {
            return Err(bad("newton.refresh_rate", self.refresh_rate, "in (0, 1)"));
        }
        if let LinearChoice::Cg(p) = self.linear {
            if !(p.rel_tol > 0.0 || p.abs_tol > 0.0) || p.rel_tol.is_nan() || p.abs_tol.is_nan() {
                return Err(bad("cg.rel_tol", p.rel_tol, "rel_tol or abs_tol > 0"));
            }
            if p.max_iters == 0 {
                return Err(bad("cg.max_iters", 0.0, ">= 1"));
            }
        }
        Ok(())
    }
}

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
}

impl<S: OdeSystem + ?Sized> LinearOperator for IterationMatrix<'_, S> {
    fn dim(&self) -> usize {
        self.n
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        match self.jac {
            Jac::Dense(j) => dense_matvec(self.n, j, x, out),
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
/// [`NewtonParams::rtol`]); increments that grow (θ = ‖δₖ‖/‖δₖ₋₁‖ ≥ 1) under
/// a Jacobian evaluated in this step are [`OdeError::NewtonDiverged`], the
/// iteration cap is [`OdeError::NewtonNotConverged`], both with the
/// iteration count and the RMS norm of the last residual. With
/// [`NewtonMode::Modified`] a stale J (from an earlier step) that stalls or
/// diverges is first re-evaluated, and the stage restarted from its predictor.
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
        })
    }

    /// The parameters.
    pub fn params(&self) -> &NewtonParams {
        &self.params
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
        self.fd_evals.set(0);
        let result = self.iterate(sys, t_step, tau, c, psi, z, stats);
        stats.rhs_evals += self.fd_evals.get();
        result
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
        if self.c_factored != Some(c) {
            self.factor(sys, t_step, c, stats)?;
        }
        self.z0.copy_from_slice(z);
        let mut restarted = false;
        let mut prev: Option<f64> = None;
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
            for (zi, d) in z.iter_mut().zip(&self.delta) {
                *zi += d;
            }
            iters += 1;
            stats.newton_iters += 1;
            if one_shot {
                return Ok(());
            }
            let norm = weighted_rms(&self.delta, z, psi, self.params.rtol, self.params.atol);
            if norm <= 1.0 {
                return Ok(());
            }
            let theta = match prev {
                _ if !norm.is_finite() || !residual.is_finite() => f64::INFINITY,
                Some(p) => norm / p,
                None => 0.0,
            };
            let stale = !self.jac_fresh;
            if theta >= 1.0 {
                if stale && !restarted {
                    // A Jacobian from an earlier step may simply be too old.
                    restarted = true;
                    z.copy_from_slice(&self.z0);
                    self.linearize(sys, t_step, tau, z, stats)?;
                    self.factor(sys, t_step, c, stats)?;
                    prev = None;
                    iters = 0;
                    continue;
                }
                return Err(OdeError::NewtonDiverged {
                    t: t_step,
                    iterations: iters,
                    residual,
                });
            }
            if iters >= self.params.max_iters {
                if stale && !restarted {
                    restarted = true;
                    z.copy_from_slice(&self.z0);
                    self.linearize(sys, t_step, tau, z, stats)?;
                    self.factor(sys, t_step, c, stats)?;
                    prev = None;
                    iters = 0;
                    continue;
                }
                return Err(OdeError::NewtonNotConverged {
                    t: t_step,
                    iterations: iters,
                    residual,
                });
            }
            // Hairer–Wanner's rate test: with contraction θ the remaining
            // iterations reduce the increment at best to θ^(left)·‖δ‖.
            let left = (self.params.max_iters - iters) as i32;
            let too_slow = theta > self.params.refresh_rate
                || (prev.is_some() && theta.powi(left) / (1.0 - theta) * norm > 1.0);
            if mode == NewtonMode::Full || too_slow {
                // Re-linearize where we are: the next step is a full Newton step.
                self.linearize(sys, t_step, tau, z, stats)?;
                self.factor(sys, t_step, c, stats)?;
                prev = None;
                continue;
            }
            prev = Some(norm);
        }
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
                    self.have_f_j = true;
                }
            }
            Jac::Sparse {
                pattern,
                values,
                coloring,
                incr,
            } => {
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
        };
        let solver = self
            .solver
            .as_mut()
            .expect("solver set up with the Jacobian");
        self.c_factored = None;
        solver
            .factor(&op)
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
        };
        let solver = self
            .solver
            .as_mut()
            .expect("solver set up with the Jacobian");
        let info = solver
            .solve_in_place(&op, &mut self.delta)
            .map_err(|e| OdeError::linear(t_step, e))?;
        stats.linear_solves += 1;
        stats.cg_iters += info.iterations as u64;
        Ok(())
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
