//! The one Newton iteration of odelab: a stage-equation solver over the
//! linear solvers, with one Jacobian store, one rate-based convergence test,
//! one Jacobian/factorization reuse policy and one set of counters.

use std::cell::{Cell, RefCell};

use super::jacobian::{
    FdScheme, LINEAR_STEP, NONLINEAR_STEP, SparseFd, color_columns, fd_dense, fd_dense_central,
    fd_jvp, fd_sparse,
};
use super::rate::{RDIV, RateTest, Verdict};
use super::stage::{Linearity, OdeStage, StageFunction};
use crate::linear::{
    Cg, DenseLu, LinearOperator, LinearSolver, SparseLu, coo_matvec, dense_matvec,
};
use crate::{LinearError, OdeError, OdeSystem, StepStats};

pub use super::params::{LinearChoice, NewtonMode, NewtonParams};

mod shifted;

/// Where J lives between linearizations.
#[derive(Debug)]
enum Store {
    /// Column-major n×n.
    Dense(Vec<f64>),
    /// J's values in the function's pattern order; W's pattern is J's
    /// followed by the n diagonal entries.
    Sparse {
        pattern: Vec<(usize, usize)>,
        values: Vec<f64>,
        color: Vec<usize>,
        ncolors: usize,
        incr: Vec<f64>,
    },
    /// Nothing stored: J·v at the current point, analytic or by one
    /// difference against the point's own g (CG without a pattern).
    MatrixFree,
    /// Not set up yet (sparse and CG choose at the first linearization).
    Pending,
}

/// W = D − cJ as a [`LinearOperator`].
struct WOperator<'a, G: ?Sized> {
    n: usize,
    c: f64,
    mass: Option<&'a [f64]>,
    store: &'a Store,
    g: &'a G,
    /// Point and g there, for matrix-free products.
    z: &'a [f64],
    gz: &'a [f64],
    analytic_jvp: bool,
    /// Apply a stored sparse J through the function's analytic products at
    /// the linearization point instead (CG: a stencil beats a triplet
    /// product); the stored values still give the Jacobi diagonal.
    sparse_jvp: bool,
    work: &'a RefCell<Vec<f64>>,
    fd_evals: &'a Cell<u64>,
}

impl<G: StageFunction + ?Sized> WOperator<'_, G> {
    #[inline]
    fn d(&self, i: usize) -> f64 {
        self.mass.map_or(1.0, |m| m[i])
    }
}

impl<G: StageFunction + ?Sized> LinearOperator for WOperator<'_, G> {
    fn dim(&self) -> usize {
        self.n
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        match self.store {
            Store::Dense(j) => dense_matvec(self.n, j, x, out),
            Store::Sparse { .. } if self.sparse_jvp => {
                self.g.jvp(self.z, x, out);
            }
            Store::Sparse {
                pattern, values, ..
            } => coo_matvec(pattern, values, x, out),
            Store::MatrixFree if self.analytic_jvp => {
                self.g.jvp(self.z, x, out);
            }
            Store::MatrixFree => {
                let mut w = self.work.borrow_mut();
                fd_jvp(self.g, self.z, self.gz, x, out, &mut w);
                self.fd_evals.set(self.fd_evals.get() + 1);
            }
            Store::Pending => out.fill(0.0),
        }
        match self.mass {
            None => {
                for (o, xi) in out.iter_mut().zip(x) {
                    *o = xi - self.c * *o;
                }
            }
            Some(m) => {
                for ((o, xi), mi) in out.iter_mut().zip(x).zip(m) {
                    *o = mi * xi - self.c * *o;
                }
            }
        }
    }
    fn diagonal(&self, d: &mut [f64]) -> bool {
        match self.store {
            Store::Dense(j) => {
                for (i, di) in d.iter_mut().enumerate() {
                    *di = self.d(i) - self.c * j[i + i * self.n];
                }
            }
            Store::Sparse {
                pattern, values, ..
            } => {
                for (i, di) in d.iter_mut().enumerate() {
                    *di = self.d(i);
                }
                for (&(i, j), v) in pattern.iter().zip(values) {
                    if i == j {
                        d[i] -= self.c * v;
                    }
                }
            }
            Store::MatrixFree | Store::Pending => {
                // diag(D − cJ) where g gives diag J, else D alone: a positive
                // stand-in. A diagonal pushed non-positive (geometric
                // stiffness under compression) is no SPD evidence either
                // way; then fall back on D and let CG's curvature test judge.
                let analytic = self.g.diagonal(self.z, d);
                if analytic {
                    for (i, di) in d.iter_mut().enumerate() {
                        *di = self.d(i) - self.c * *di;
                    }
                }
                if !analytic || d.iter().any(|di| !(*di > 0.0 && di.is_finite())) {
                    for (i, di) in d.iter_mut().enumerate() {
                        *di = self.d(i);
                    }
                }
            }
        }
        true
    }
    fn dense(&self, a: &mut [f64]) -> bool {
        let n = self.n;
        match self.store {
            Store::Dense(j) => {
                for (ai, ji) in a.iter_mut().zip(j) {
                    *ai = -self.c * ji;
                }
            }
            Store::Sparse {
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
            a[i + i * n] += self.d(i);
        }
        true
    }
    fn sparse_values(&self, w: &mut [f64]) -> bool {
        let Store::Sparse { values, .. } = self.store else {
            return false;
        };
        let m = values.len();
        for (wk, v) in w[..m].iter_mut().zip(values) {
            *wk = -self.c * v;
        }
        for (i, wk) in w[m..].iter_mut().enumerate() {
            *wk = self.d(i);
        }
        true
    }
}

/// W = D − cJ over the solver's stores, borrowing only the fields it reads
/// (so the linear solver, another field, can be borrowed mutably beside it).
macro_rules! w_operator {
    ($s:ident, $g:ident, $c:ident) => {
        WOperator {
            n: $s.n,
            c: $c,
            mass: $g.mass(),
            store: &$s.store,
            g: $g,
            z: if $s.sparse_jvp {
                &$s.z_lin
            } else {
                &$s.z_point
            },
            gz: &$s.gz,
            analytic_jvp: $s.analytic_jvp,
            sparse_jvp: $s.sparse_jvp,
            work: &$s.jvp_work,
            fd_evals: &$s.fd_evals,
        }
    };
}

/// η = θ/(1 − θ) assumed for a first iteration with a kept J and no rate
/// measured with the current W (θ = 0.99).
const ETA_UNKNOWN: f64 = 100.0;

/// How a stage solve is judged converged.
#[derive(Debug, Clone, Copy)]
pub struct Convergence<'a> {
    /// Per-component tolerance scale sᵢ (e.g. atolᵢ + rtolᵢ|yᵢ|): the
    /// increment norm is the RMS of δᵢ/sᵢ, so 1 means "at the tolerance".
    pub scale: &'a [f64],
    /// Converged when η‖δ‖ ≤ κ, η = θ/(1 − θ) the estimated contraction
    /// factor of the remaining iterations (Hairer & Wanner, *Solving ODEs
    /// II*, §IV.8, eq. (8.10)).
    pub kappa: f64,
    /// A second starting guess, tried once if Newton from the given start
    /// with J evaluated there makes no progress (a start on the wrong side
    /// of a quadratic rate law's root).
    pub alt_start: Option<&'a [f64]>,
}

/// What a converged stage solve did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NewtonInfo {
    /// Newton iterations (linear solves of the iteration).
    pub iterations: usize,
    /// Largest contraction rate θ = ‖δₖ‖/‖δₖ₋₁‖ seen with the Jacobian the
    /// solve ended with (0 if it took one step with it): how good the J
    /// that will be kept is.
    pub rate: f64,
    /// Re-linearizations inside the solve after it stalled or diverged.
    pub refreshes: usize,
}

/// Why one run of iterations stopped without converging.
enum Stop {
    Diverged,
    /// A true Newton step (J at its start) larger than the previous true
    /// Newton step: the iteration diverges from here whatever J it takes.
    DivergedExact,
    /// The cap itself: the solve has had its iterations.
    Cap,
    NonFinite(usize, f64),
    Linear(LinearError),
    /// A re-linearization inside the run failed (full Newton).
    Hard(OdeError),
}

/// The one Newton iteration of odelab (lecture slide "Backward Euler":
/// "Newton iteration.... linearize, solve, linearize, solve"; "Some
/// applications ... only use one linearize and solve cycle"; "Sometimes f is
/// already linear in y").
///
/// It solves stage equations D (z − ψ) = c·g(z) ([`StageFunction`]): each
/// iteration solves W δ = c g(z) + D(ψ − z) with W = D − cJ, J ≈ ∂g/∂z, and
/// sets z ← z + δ. Every implicit family of the crate runs on it: the DIRK
/// methods, TR-BDF2, the BDF/NDF corrector, and the implicit second-order
/// schemes; methods that need only J and W (error filters, linearly
/// implicit stages) use [`linearize`](Self::linearize),
/// [`factor`](Self::factor) and [`solve_w`](Self::solve_w).
///
/// **Convergence** (Hairer & Wanner, *Solving ODEs II*, §IV.8): with θₖ =
/// ‖δₖ‖/‖δₖ₋₁‖ and ηₖ = θₖ/(1 − θₖ), the solve has converged when
/// ηₖ‖δₖ‖ ≤ κ in the caller's weighted norm; the first iteration uses the
/// previous solve's η^0.8. It stops early when θ ≥ 1 (divergence) or when
/// θ^(iterations left)·η‖δ‖ > κ predicts missing the cap.
///
/// **Reuse policy** ([`NewtonMode::Modified`], the default): J and the
/// factorization of W are kept across iterations, stages and steps. J is
/// re-evaluated (1) before a solve when the previous one converged with
/// θ > [`NewtonParams::refresh_rate`], after [`note_rejected`](Self::note_rejected)
/// (a step rejected by the error test with a J that is not from this step),
/// and when it is older than [`NewtonParams::max_jac_age`] steps; (2) inside
/// a solve that stalled or diverged, at its best iterate (the start of the
/// smallest increment), up to [`NewtonParams::max_refreshes`] times; a solve
/// that makes no progress with J evaluated at its own start fails at once
/// (or restarts from [`Convergence::alt_start`]). W is refactored when c
/// changes by more than [`NewtonParams::refactor_tol`] or J is new.
/// [`NewtonMode::Full`] re-linearizes every iteration;
/// [`NewtonMode::Linearized`] takes one iteration with J from the start of
/// the step. A [`Linearity::Constant`] function gets J once and one iteration
/// per solve; a [`Linearity::Affine`] one a fresh J and one iteration when J
/// is analytic.
///
/// **Jacobian**: analytic when the function provides it (dense, sparse
/// values, or products), else the one finite-difference Jacobian of
/// [`super::jacobian`](crate::nonlinear): dense or coloured sparse forward
/// differences with increments √ε·max(|zⱼ|, sⱼ) ([`set_typical`](Self::set_typical))
/// around g evaluated freshly at the linearization point, or one difference
/// per product for matrix-free CG.
///
/// **Errors** (all carry the step time, iterations and the RMS of the last
/// residual c g(z) + D(ψ − z)): [`OdeError::NewtonDiverged`],
/// [`OdeError::NewtonNotConverged`], [`OdeError::NonFinite`] (g not finite at
/// an iterate), [`OdeError::NonFiniteJacobian`], [`OdeError::Linear`].
///
/// All storage is allocated in [`new`](Self::new), except the sparse and
/// matrix-free set-up at the first linearization (pattern analysis,
/// colouring); after that nothing allocates.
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
/// // Cubic has no jacobian(): J came from differences around a fresh f(z).
/// assert!(stats.jac_evals >= 1 && stats.rhs_evals >= stats.newton_iters + 2 * stats.jac_evals);
/// ```
#[derive(Debug)]
pub struct Newton {
    n: usize,
    params: NewtonParams,
    store: Store,
    solver: Option<Box<dyn LinearSolverDebug>>,
    jac_valid: bool,
    jac_current: bool,
    jac_stale: bool,
    jac_analytic: bool,
    jac_age: u32,
    c_factored: Option<f64>,
    eta: f64,
    /// `eta` was measured (θ over two or more iterations) with the current
    /// W, so it may predict the next solve's first iteration.
    eta_measured: bool,
    typical: Vec<f64>,
    scale: Vec<f64>,
    /// g at `z_point`: the residual's evaluation, the differences' base.
    gz: Vec<f64>,
    z_point: Vec<f64>,
    /// Where the stored J was evaluated.
    z_lin: Vec<f64>,
    /// The solve's starting iterate, when J was evaluated there.
    z_start: Vec<f64>,
    sparse_jvp: bool,
    delta: Vec<f64>,
    zbest: Vec<f64>,
    z_work: Vec<f64>,
    g_work: Vec<f64>,
    jvp_work: RefCell<Vec<f64>>,
    fd_evals: Cell<u64>,
    analytic_jvp: bool,
    /// The factorization of σD − J for a complex σ (Radau IIA), set up at
    /// its first use.
    shift: Option<shifted::ShiftSolver>,
    sigma_factored: Option<num_complex::Complex64>,
}

/// `LinearSolver + Debug`, so `Newton` can derive `Debug`.
trait LinearSolverDebug: LinearSolver + std::fmt::Debug {}
impl<T: LinearSolver + std::fmt::Debug> LinearSolverDebug for T {}

impl Newton {
    /// A stage solver for dimension n; validates `params`.
    pub fn new(n: usize, params: NewtonParams) -> Result<Self, OdeError> {
        params.validate()?;
        let (store, solver): (Store, Option<Box<dyn LinearSolverDebug>>) = match params.linear {
            LinearChoice::DenseLu => (
                Store::Dense(vec![0.0; n * n]),
                Some(Box::new(DenseLu::new(n))),
            ),
            LinearChoice::SparseLu => (Store::Pending, None),
            LinearChoice::Cg(p) => (Store::Pending, Some(Box::new(Cg::new(n, p)))),
        };
        let v = || vec![0.0; n];
        let mut s = Newton {
            n,
            params,
            store,
            solver,
            jac_valid: false,
            jac_current: false,
            jac_stale: false,
            jac_analytic: false,
            jac_age: 0,
            c_factored: None,
            eta: 1.0,
            eta_measured: false,
            typical: v(),
            scale: v(),
            gz: v(),
            z_point: v(),
            z_lin: v(),
            z_start: v(),
            sparse_jvp: false,
            delta: v(),
            zbest: v(),
            z_work: v(),
            g_work: v(),
            jvp_work: RefCell::new(v()),
            fd_evals: Cell::new(0),
            analytic_jvp: false,
            shift: None,
            sigma_factored: None,
        };
        s.set_tolerances(params.rtol, params.atol);
        Ok(s)
    }

    /// The parameters.
    pub fn params(&self) -> &NewtonParams {
        &self.params
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Change the standalone tolerances of [`solve`](Self::solve) (and the
    /// typical magnitudes sⱼ = atol/rtol of the difference increments).
    pub fn set_tolerances(&mut self, rtol: f64, atol: f64) {
        self.params.rtol = rtol;
        self.params.atol = atol;
        let s = if rtol > 0.0 && atol > 0.0 {
            atol / rtol
        } else {
            1.0
        };
        self.typical.fill(s);
    }

    /// Typical magnitudes sⱼ of the unknowns for the difference increments
    /// √ε·max(|zⱼ|, sⱼ) (adaptive methods pass atolⱼ/rtolⱼ). Panics if the
    /// length is not n (a programming error).
    #[track_caller]
    pub fn set_typical(&mut self, typical: &[f64]) {
        assert_eq!(typical.len(), self.n, "typical magnitudes");
        for (s, &t) in self.typical.iter_mut().zip(typical) {
            *s = if t > 0.0 && t.is_finite() { t } else { 1.0 };
        }
    }

    /// Name of the linear solver ("dense_lu", "sparse_lu", "cg"; before the
    /// first sparse linearization "sparse_lu" is reported from the choice).
    pub fn linear_solver_name(&self) -> &'static str {
        match (&self.solver, self.params.linear) {
            (Some(s), _) => s.name(),
            (None, LinearChoice::SparseLu) => "sparse_lu",
            (None, _) => "dense_lu",
        }
    }

    /// A new step begins: a Jacobian from before is no longer "current" (a
    /// stalled solve then re-linearizes; a stalled solve with a current J
    /// fails), and its age grows.
    pub fn begin_step(&mut self) {
        self.jac_current = false;
        self.jac_age = self.jac_age.saturating_add(1);
        if self.jac_age > self.params.max_jac_age {
            self.jac_stale = true;
        }
    }

    /// The step was rejected by an error test: re-evaluate J before the
    /// next solve unless it was evaluated during this step (a rejected step
    /// with an old J may have been judged through a poor W).
    pub fn note_rejected(&mut self) {
        if !self.jac_current {
            self.jac_stale = true;
        }
    }

    /// Ask for a new J at the next solve.
    pub fn mark_stale(&mut self) {
        self.jac_stale = true;
    }

    /// `true` if the next solve would re-evaluate J (none yet, or the
    /// policy marked it stale): a family that has g at a better point than
    /// its stage predictor (f at the step's start) linearizes there itself.
    pub fn needs_jacobian(&self) -> bool {
        !self.jac_valid || self.jac_stale
    }

    /// The c of the current factorization of W = D − cJ, if any.
    pub fn factored_c(&self) -> Option<f64> {
        self.c_factored
    }

    /// Change the iteration limits: the cap per run, the rate above which a
    /// converged solve marks J stale, and the refreshes allowed per solve.
    pub fn set_iteration(&mut self, max_iters: usize, refresh_rate: f64, max_refreshes: usize) {
        self.params.max_iters = max_iters.max(1);
        self.params.refresh_rate = refresh_rate;
        self.params.max_refreshes = max_refreshes;
    }

    /// `true` if J was evaluated during the current step.
    pub fn jacobian_is_current(&self) -> bool {
        self.jac_current
    }

    /// `true` if J came from the system, not from differences.
    pub fn jacobian_is_analytic(&self) -> bool {
        self.jac_analytic
    }

    /// Forget J, the factorization and the rate memory (before a new solve
    /// of a new problem, or when the stage function's shape changed).
    pub fn reset(&mut self) {
        self.jac_valid = false;
        self.jac_current = false;
        self.jac_stale = false;
        self.jac_age = 0;
        self.c_factored = None;
        self.sigma_factored = None;
        self.eta = 1.0;
        self.eta_measured = false;
    }

    /// Solve the stage equation z = ψ + c·f(τ, z) of a first-order system
    /// from the guess in `z`, to the standalone tolerances of
    /// [`NewtonParams`] (‖δ‖ weighted by atol + rtol·max(|ψᵢ|, |zᵢ|), κ =
    /// [`NewtonParams::kappa`]). `t_step` is the step's start, reported in
    /// errors. See [`solve_stage`](Self::solve_stage) for everything else.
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
        let (rt, at) = (self.params.rtol, self.params.atol);
        let mut scale = std::mem::take(&mut self.scale);
        for ((s, p), zi) in scale.iter_mut().zip(psi).zip(z.iter()) {
            *s = at + rt * p.abs().max(zi.abs());
        }
        let conv = Convergence {
            scale: &scale,
            kappa: self.params.kappa,
            alt_start: None,
        };
        let r = self.solve_stage(&OdeStage { sys, t: tau }, psi, c, z, conv, t_step, stats);
        self.scale = scale;
        r.map(|_| ())
    }

    /// Solve D (z − ψ) = c·g(z) from the guess in `z` (the solution on
    /// return; on error `z` holds the last iterate). `t` is reported in
    /// errors.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_stage<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        psi: &[f64],
        c: f64,
        z: &mut [f64],
        conv: Convergence<'_>,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<NewtonInfo, OdeError> {
        self.counting_fd(stats, |nw, st| nw.solve_inner(g, psi, c, z, conv, t, st))
    }

    /// Evaluate J ≈ ∂g/∂z at z into the store (analytic, else differences
    /// around g(z): `g_at_z` if the caller has evaluated exactly g(z), else
    /// a fresh evaluation). The first call sets the sparse / matrix-free
    /// store up (allocates once).
    pub fn linearize<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        z: &[f64],
        g_at_z: Option<&[f64]>,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.counting_fd(stats, |nw, st| nw.linearize_inner(g, z, g_at_z, t, st))
    }

    /// Factor W = D − cJ at the last linearization (D from `g`).
    pub fn factor<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        c: f64,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.counting_fd(stats, |nw, st| nw.factor_inner(g, c, t, st))
    }

    /// `true` if W is factored for c (within `rel`, relative).
    pub fn is_factored_for(&self, c: f64, rel: f64) -> bool {
        self.c_factored
            .is_some_and(|cf| (c - cf).abs() <= rel * cf.abs())
    }

    /// Overwrite `b` with W⁻¹b, W = D − cJ as last factored (`c` must be the
    /// factored one; matrix-free CG applies J at the last point of g).
    pub fn solve_w<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        c: f64,
        b: &mut [f64],
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        if matches!(self.store, Store::Dense(_) | Store::Sparse { .. })
            && !matches!(self.params.linear, LinearChoice::Cg(_))
        {
            // A direct solver uses its factorization only: solve in `b`,
            // no copies, no difference products to count.
            crate::error::check_dim("right-hand side", self.n, b.len())?;
            let op = w_operator!(self, g, c);
            let solver = self.solver.as_mut().expect("solver set up with the store");
            solver
                .solve_in_place(&op, b)
                .map_err(|e| OdeError::linear(t, e))?;
            stats.linear_solves += 1;
            return Ok(());
        }
        self.delta.copy_from_slice(b);
        let r = self.counting_fd(stats, |nw, st| nw.solve_linear(g, c, st));
        b.copy_from_slice(&self.delta);
        r.map_err(|e| OdeError::linear(t, e))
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

    /// Whether one Newton step is the solution for this function.
    fn one_shot(&self, lin: Linearity) -> bool {
        match lin {
            _ if self.params.mode == NewtonMode::Linearized => true,
            Linearity::Constant => true,
            Linearity::Affine => self.jac_analytic,
            Linearity::Nonlinear => false,
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn solve_inner<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        psi: &[f64],
        c: f64,
        z: &mut [f64],
        conv: Convergence<'_>,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<NewtonInfo, OdeError> {
        crate::error::check_dim("stage function", self.n, g.dim())?;
        let lin = g.linearity();
        let mode = self.params.mode;
        let need_j = !self.jac_valid
            || match lin {
                Linearity::Constant => false,
                // Its J may differ from the last function's.
                Linearity::Affine => true,
                Linearity::Nonlinear => {
                    self.jac_stale
                        || mode == NewtonMode::Full
                        || (mode == NewtonMode::Linearized && !self.jac_current)
                }
            };
        // Matrix-free products are taken where the iteration stands: once
        // set up, J is always "at the start" and never stale.
        if need_j && !(matches!(self.store, Store::MatrixFree) && self.jac_valid) {
            self.linearize_inner(g, z, None, t, stats)?;
        }
        let matrix_free = matches!(self.store, Store::MatrixFree);
        let one_shot = self.one_shot(lin);
        // Drivers land on output times with steps that differ in the last
        // bits, and adaptive steps change by small factors: a one-shot solve
        // needs W exactly (rounding-level c), an iterated one only a good W.
        let rel = if one_shot || mode == NewtonMode::Full {
            1e-12
        } else {
            self.params.refactor_tol
        };
        let w_same = !need_j && self.is_factored_for(c, rel);
        if !self.is_factored_for(c, rel)
            && let Err(e) = self.factor_inner(g, c, t, stats)
        {
            if self.jac_current || !self.jac_valid {
                return Err(e);
            }
            // A singular W from an old J: try once with a new one.
            self.linearize_inner(g, z, None, t, stats)?;
            self.factor_inner(g, c, t, stats)?;
        }
        self.zbest.copy_from_slice(z);
        // The previous solve's rate predicts this one's first iteration only
        // with the same W (Hairer's η^0.8); with a new J or c, or full
        // Newton's quadratic end-game rate, demand a second iterate.
        let shortcut = w_same && self.eta_measured && mode != NewtonMode::Full;
        // Without a rate, a first increment from a J of this step (or
        // products at the iterate) is a Newton step and is judged as it is;
        // from an old J a small W⁻¹r proves little, so the rate is taken
        // as θ = 0.99 (η = 100, as diffsol does after a step change) and
        // the increment must be a hundred times smaller. (Van der Pol
        // μ = 1000 after its jump kept the J of the jump, |cJ| ≈ 10⁵ too
        // large, for 500 time units of one-iteration "convergence" with
        // residuals of 10²; the step then ran over the next fold.)
        let fresh_j = self.jac_current || matches!(self.store, Store::MatrixFree);
        let eta0 = if shortcut {
            self.eta.max(f64::EPSILON).powf(0.8)
        } else if fresh_j {
            1.0
        } else {
            ETA_UNKNOWN
        };
        let mut test = RateTest::with_first(conv.kappa, eta0, true);
        let mut info = NewtonInfo::default();
        let mut alt_used = false;
        // Is the first step of the next run a true Newton step (J evaluated
        // at its start), and how long was the last such step?
        let mut exact_start = need_j || matches!(self.store, Store::MatrixFree);
        let start_linearized = exact_start;
        if start_linearized {
            self.z_start.copy_from_slice(z);
        }
        let mut exact_prev: Option<f64> = None;
        loop {
            let mut residual = f64::NAN;
            let stop = self.run(
                g,
                psi,
                c,
                z,
                t,
                &conv,
                one_shot,
                exact_start,
                &mut exact_prev,
                &mut test,
                &mut info,
                &mut residual,
                stats,
            );
            let stop = match stop {
                None => {
                    if !one_shot {
                        self.eta = test.eta();
                    }
                    if info.rate > self.params.refresh_rate {
                        self.jac_stale = true;
                    }
                    return Ok(info);
                }
                Some(s) => s,
            };
            let fail = |s: Stop| match s {
                Stop::Diverged | Stop::DivergedExact => OdeError::NewtonDiverged {
                    t,
                    iterations: info.iterations,
                    residual,
                },
                Stop::Cap => OdeError::NewtonNotConverged {
                    t,
                    iterations: info.iterations,
                    residual,
                },
                Stop::NonFinite(index, value) => OdeError::NonFinite { t, index, value },
                Stop::Linear(e) => OdeError::linear(t, e),
                Stop::Hard(e) => e,
            };
            // Full Newton took a Newton step at every iterate: nowhere
            // better to linearize.
            let full = mode == NewtonMode::Full;
            let cap = matches!(stop, Stop::Cap | Stop::Hard(_));
            if matrix_free || full || cap || info.refreshes >= self.params.max_refreshes {
                return Err(fail(stop));
            }
            // Where to linearize anew: a slow but contracting run where it
            // stands; a diverging step (or a singular W) where that step
            // started, if J was not taken there (a modified step from a
            // poor J: Robertson's y₀ = (1, 0, 0) lacks the stiff entries the
            // first iterate has); else at the best iterate; else once at
            // the alternative start. A Newton step from where J was taken
            // that still fails, with nowhere else to go, is the failure.
            let (z_lin, z_start) = (&self.z_lin, &self.z_start);
            let fresh =
                |p: &[f64]| !(same_bits(p, z_lin) || start_linearized && same_bits(p, z_start));
            // A true Newton step that grew (DivergedExact) is no place to
            // linearize again: back to the best iterate, which is fresh.
            let restart = match stop {
                // Diverging from the predictor itself: the predictor is
                // suspect (an extrapolation past the root of a quadratic
                // rate law); the family's other guess goes first.
                Stop::Diverged | Stop::DivergedExact
                    if info.refreshes == 0 && conv.alt_start.is_some() =>
                {
                    false
                }
                Stop::Diverged | Stop::Linear(_) if fresh(&self.z_point) => {
                    self.zbest.copy_from_slice(&self.z_point);
                    true
                }
                _ => fresh(&self.zbest),
            };
            if !restart {
                match conv.alt_start {
                    Some(alt) if !alt_used => {
                        alt_used = true;
                        self.zbest.copy_from_slice(alt);
                    }
                    _ => return Err(fail(stop)),
                }
            }
            info.refreshes += 1;
            z.copy_from_slice(&self.zbest);
            self.linearize_inner(g, z, None, t, stats)?;
            self.factor_inner(g, c, t, stats)?;
            exact_start = true;
            // The rate seen with the old W says nothing about the new one:
            // demand a second iterate before trusting η.
            test.restart();
        }
    }

    /// One run of at most `max_iters` iterations with the current W; keeps
    /// `self.zbest` = the start of the smallest increment. `None` when
    /// converged.
    #[allow(clippy::too_many_arguments)]
    fn run<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        psi: &[f64],
        c: f64,
        z: &mut [f64],
        t: f64,
        conv: &Convergence<'_>,
        one_shot: bool,
        exact_start: bool,
        exact_prev: &mut Option<f64>,
        test: &mut RateTest,
        info: &mut NewtonInfo,
        residual: &mut f64,
        stats: &mut StepStats,
    ) -> Option<Stop> {
        let mode = self.params.mode;
        let mut best = f64::INFINITY;
        let mass = g.mass();
        let kept_j = mode != NewtonMode::Full && !matches!(self.store, Store::MatrixFree);
        let mut exact_start = exact_start;
        let mut res_run_start = f64::NAN;
        // The rate counts the iterations since J was last taken (for θ);
        // the cap counts all of the solve's.
        test.begin_run();
        while info.iterations < self.params.max_iters {
            g.eval(z, &mut self.gz);
            stats.rhs_evals += 1;
            self.z_point.copy_from_slice(z);
            let mut ss = 0.0;
            match mass {
                None => {
                    for (((d, p), gi), zi) in
                        self.delta.iter_mut().zip(psi).zip(&self.gz).zip(z.iter())
                    {
                        *d = p + c * gi - zi;
                        ss += *d * *d;
                    }
                }
                Some(m) => {
                    for ((((d, p), gi), zi), mi) in self
                        .delta
                        .iter_mut()
                        .zip(psi)
                        .zip(&self.gz)
                        .zip(z.iter())
                        .zip(m)
                    {
                        *d = c * gi + mi * (p - zi);
                        ss += *d * *d;
                    }
                }
            }
            *residual = (ss / self.n.max(1) as f64).sqrt();
            if info.iterations == 0 || !test.has_rate() && res_run_start.is_nan() {
                res_run_start = *residual;
            }
            if !residual.is_finite() {
                let i = self.gz.iter().position(|v| !v.is_finite());
                return Some(match i {
                    Some(i) => Stop::NonFinite(i, self.gz[i]),
                    None => Stop::Diverged,
                });
            }
            if let Err(e) = self.solve_linear(g, c, stats) {
                return Some(Stop::Linear(e));
            }
            info.iterations += 1;
            stats.newton_iters += 1;
            let nrm = rms_scaled(&self.delta, conv.scale);
            if !test.has_rate() && exact_start {
                if exact_prev.is_some_and(|p| nrm > RDIV * p) {
                    return Some(Stop::DivergedExact);
                }
                *exact_prev = Some(nrm);
            }
            if nrm < best {
                // ‖δ‖ estimates the distance of the iterate it starts from
                // to the solution: that iterate is the best linearization
                // point seen so far.
                best = nrm;
                self.zbest.copy_from_slice(z);
            }
            for (zi, d) in z.iter_mut().zip(&self.delta) {
                *zi += d;
            }
            if one_shot {
                return None;
            }
            if test.has_rate() {
                let theta = test.theta(nrm);
                // ... unless the step into that start already made the
                // residual much worse (an overshoot past the root of a
                // quadratic rate law, TR-BDF2's BDF2 stage from an
                // extrapolated predictor): then the family's other guess.
                let overshoot = *residual > RDIV * res_run_start;
                if theta >= 1.0 && overshoot && conv.alt_start.is_some() {
                    return Some(Stop::Diverged);
                }
                if theta >= 1.0 && kept_j && !same_bits(&self.z_point, &self.z_lin) {
                    // A step with a kept J that grew: undo it and take a
                    // Newton step from where it started (Robertson's first
                    // step from y₀ = (1, 0, 0), whose J lacks the stiff
                    // entries the first iterate has).
                    z.copy_from_slice(&self.z_point);
                    info.refreshes += 1;
                    if let Err(e) = self
                        .linearize_inner(g, z, None, t, stats)
                        .and_then(|()| self.factor_inner(g, c, t, stats))
                    {
                        return Some(Stop::Hard(e));
                    }
                    test.restart();
                    exact_start = true;
                    continue;
                }
            }
            let had_rate = test.has_rate();
            let left = self.params.max_iters - info.iterations;
            match test.observe(nrm, left, self.params.refresh_rate) {
                Verdict::Diverged => return Some(Stop::Diverged),
                Verdict::Converged => {
                    if had_rate {
                        self.eta_measured = true;
                    }
                    info.rate = test.rate();
                    return None;
                }
                // A slow rate with a kept J: re-linearize where the
                // iteration stands and go on (a full Newton step there),
                // within the refresh budget. (A Newton step at every
                // iterate converges faster than any rate it showed so far:
                // no prediction there.)
                Verdict::Slow if kept_j => {
                    if info.refreshes >= self.params.max_refreshes {
                        return Some(Stop::Cap);
                    }
                    info.refreshes += 1;
                    if let Err(e) = self
                        .linearize_inner(g, z, None, t, stats)
                        .and_then(|()| self.factor_inner(g, c, t, stats))
                    {
                        return Some(Stop::Hard(e));
                    }
                    test.restart();
                    exact_start = true;
                    continue;
                }
                Verdict::Slow | Verdict::Continue => {}
            }
            if mode == NewtonMode::Full
                && let Err(e) = self
                    .linearize_inner(g, z, None, t, stats)
                    .and_then(|()| self.factor_inner(g, c, t, stats))
            {
                return Some(Stop::Hard(e));
            }
        }
        Some(Stop::Cap)
    }

    fn linearize_inner<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        z: &[f64],
        g_at_z: Option<&[f64]>,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        if matches!(self.store, Store::Pending) {
            self.setup(g, t)?;
        }
        let rel = if g.linearity() == Linearity::Nonlinear {
            NONLINEAR_STEP
        } else {
            LINEAR_STEP
        };
        let n = self.n;
        let base = |gz: &mut Vec<f64>, stats: &mut StepStats| match g_at_z {
            Some(f) => gz.copy_from_slice(f),
            None => {
                g.eval(z, gz);
                stats.rhs_evals += 1;
            }
        };
        self.z_point.copy_from_slice(z);
        self.z_lin.copy_from_slice(z);
        match &mut self.store {
            Store::Dense(j) => {
                self.jac_analytic = g.jacobian(z, j);
                if !self.jac_analytic {
                    if self.params.fd == FdScheme::Central && rel == NONLINEAR_STEP {
                        let gm = self.jvp_work.get_mut();
                        fd_dense_central(
                            g,
                            t,
                            z,
                            &self.typical,
                            j,
                            &mut self.z_work,
                            &mut self.g_work,
                            gm,
                        )?;
                        stats.rhs_evals += 2 * n as u64;
                    } else {
                        base(&mut self.gz, stats);
                        fd_dense(
                            g,
                            t,
                            z,
                            &self.gz,
                            &self.typical,
                            rel,
                            j,
                            &mut self.z_work,
                            &mut self.g_work,
                        )?;
                        stats.rhs_evals += n as u64;
                    }
                } else if let Some((row, column)) = first_non_finite(j, n) {
                    return Err(OdeError::NonFiniteJacobian {
                        t,
                        row,
                        column,
                        value: j[row + column * n],
                    });
                }
            }
            Store::Sparse {
                pattern,
                values,
                color,
                ncolors,
                incr,
            } => {
                self.jac_analytic = g.sparse_values(z, values);
                self.sparse_jvp = matches!(self.params.linear, LinearChoice::Cg(_))
                    && g.jvp(z, z, &mut self.g_work);
                if !self.jac_analytic {
                    base(&mut self.gz, stats);
                    let sp = SparseFd {
                        pattern,
                        color,
                        ncolors: *ncolors,
                        incr,
                    };
                    fd_sparse(
                        g,
                        t,
                        z,
                        &self.gz,
                        &self.typical,
                        rel,
                        sp,
                        values,
                        &mut self.z_work,
                        &mut self.g_work,
                    )?;
                    stats.rhs_evals += *ncolors as u64;
                } else if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                    return Err(OdeError::NonFiniteJacobian {
                        t,
                        row: pattern[k].0,
                        column: pattern[k].1,
                        value: values[k],
                    });
                }
            }
            Store::MatrixFree => {
                self.analytic_jvp = g.jvp(z, z, &mut self.g_work);
                self.jac_analytic = self.analytic_jvp;
                if !self.analytic_jvp {
                    base(&mut self.gz, stats);
                }
            }
            Store::Pending => unreachable!("set up above"),
        }
        stats.jac_evals += 1;
        self.jac_valid = true;
        self.jac_current = true;
        self.jac_stale = false;
        self.jac_age = 0;
        self.c_factored = None;
        self.sigma_factored = None;
        Ok(())
    }

    /// First-use set-up of the sparse / matrix-free stores (allocates once).
    fn setup<G: StageFunction + ?Sized>(&mut self, g: &G, t: f64) -> Result<(), OdeError> {
        let n = self.n;
        let pattern = g.pattern();
        if let Some(p) = &pattern
            && let Some(&(i, j)) = p.iter().find(|(i, j)| *i >= n || *j >= n)
        {
            return Err(OdeError::DimensionMismatch {
                what: "jacobian pattern index",
                expected: n,
                found: i.max(j) + 1,
            });
        }
        let sparse = |pattern: Vec<(usize, usize)>| {
            let (color, ncolors) = color_columns(n, &pattern);
            Store::Sparse {
                values: vec![0.0; pattern.len()],
                pattern,
                color,
                ncolors,
                incr: vec![0.0; n],
            }
        };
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
                let lu = SparseLu::new(n, &w_pattern).map_err(|e| OdeError::linear(t, e))?;
                self.solver = Some(Box::new(lu));
                self.store = sparse(pattern);
            }
            // CG: a stored sparse J (its diagonal for Jacobi, its values or
            // the function's products for the operator) where there is a
            // pattern, else products at the current point.
            (_, Some(pattern)) => self.store = sparse(pattern),
            (_, None) => self.store = Store::MatrixFree,
        }
        Ok(())
    }

    fn factor_inner<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        c: f64,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.c_factored = None;
        self.eta_measured = false;
        if !matches!(self.store, Store::MatrixFree) {
            let op = w_operator!(self, g, c);
            let solver = self.solver.as_mut().expect("solver set up with the store");
            solver.factor(&op).map_err(|e| OdeError::linear(t, e))?;
            stats.factorizations += 1;
        }
        self.c_factored = Some(c);
        Ok(())
    }

    /// δ ← W⁻¹δ in place (matrix-free: J at `z_point`, Jacobi from there).
    fn solve_linear<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        c: f64,
        stats: &mut StepStats,
    ) -> Result<(), LinearError> {
        let op = WOperator {
            n: self.n,
            c,
            mass: g.mass(),
            store: &self.store,
            g,
            z: if self.sparse_jvp {
                &self.z_lin
            } else {
                &self.z_point
            },
            gz: &self.gz,
            analytic_jvp: self.analytic_jvp,
            sparse_jvp: self.sparse_jvp,
            work: &self.jvp_work,
            fd_evals: &self.fd_evals,
        };
        let solver = self.solver.as_mut().expect("solver set up with the store");
        if matches!(self.store, Store::MatrixFree) {
            // The preconditioner follows the point the products are taken at.
            solver.factor(&op)?;
        }
        let info = solver.solve_in_place(&op, &mut self.delta)?;
        stats.linear_solves += 1;
        stats.cg_iters += info.iterations as u64;
        Ok(())
    }
}

/// The first (row, column) of a column-major n×n matrix that is not finite.
fn first_non_finite(j: &[f64], n: usize) -> Option<(usize, usize)> {
    if crate::explicit::kernels::all_finite(j) {
        return None;
    }
    j.iter()
        .position(|v| !v.is_finite())
        .map(|k| (k % n, k / n))
}

/// Bitwise equality of two states (branch-free, so it vectorises).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .fold(0u64, |acc, (x, y)| acc | (x.to_bits() ^ y.to_bits()))
        == 0
}

/// RMS of δᵢ/sᵢ.
#[inline]
fn rms_scaled(delta: &[f64], scale: &[f64]) -> f64 {
    let s: f64 = delta
        .iter()
        .zip(scale)
        .map(|(d, s)| (d / s) * (d / s))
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
