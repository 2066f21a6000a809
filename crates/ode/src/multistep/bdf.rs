//! Variable-step, variable-order BDF and NDF in the quasi-constant step
//! size form of Shampine & Reichelt (MATLAB's `ode15s`, SciPy's `BDF`,
//! diffsol's BDF).

use num_complex::Complex64;

use super::lmm::{NDF_KAPPA, gamma};
use crate::adaptive::{AdaptiveStepper, Attempt, Tolerances};
use crate::error::{check_dim, check_dt, check_finite};
use crate::implicit::Dirk;
use crate::nonlinear::{Convergence, Newton, NewtonParams, OdeStage};
use crate::stepper::{Method, StabilityProperties, StepStats, Stepper};
use crate::{OdeError, OdeSystem};

/// Highest order of `bdf` and `ndf`.
pub const MAX_ORDER: usize = 5;
/// Newton iterations per corrector solve (SciPy's `NEWTON_MAXITER`).
const NEWTON_MAXITER: usize = 4;
/// Smallest factor of a retried step.
const MIN_FACTOR: f64 = 0.2;
/// After an accepted step h changes only if the optimal factor leaves the
/// dead zone (0.9, 2) (diffsol's defaults; LSODE and `ode15s` keep h
/// similarly): a growth is exactly ×2, a shrink at most ×0.5. Holding h
/// keeps W = I − (h/α)J valid and, because h is then below its optimum,
/// the local errors below tolerance: on Van der Pol μ = 1000 at rtol 10⁻⁴
/// the global error fell from 13·tol to 1.6·tol for 15 % more steps.
const GROW: f64 = 2.0;
const HOLD_BELOW: f64 = 0.9;
const MIN_ACCEPTED_FACTOR: f64 = 0.5;
/// The local test is TOL_MARGIN·‖e‖ ≤ 1. A BDF step's error is controlled
/// per step, so the global error grows like the number of steps times the
/// local error on non-dissipative components (error-per-step control,
/// Hairer–Nørsett–Wanner I §II.4): on the stiff test set (HIRES,
/// Robertson, Van der Pol, Oregonator, Brusselator, rtol 10⁻⁴…10⁻¹⁰) the
/// margin 5 moved the share of runs (analytic and finite-difference J)
/// within 10·tol of the reference from 65 % to 88 % (`bdf`) and 60 % to
/// 80 % (`ndf`) for 6 % more RHS evaluations; the largest error fell from
/// 101 to 22·tol (`bdf`) and 87 to 45·tol (`ndf`). Work at matched error does
/// not depend on it.
const TOL_MARGIN: f64 = 5.0;
/// Newton's target is κ times the local tolerance: loose enough that a
/// step costs 1–2 iterations, well below the truncation error the margin
/// allows, and never below what rounding can reach.
const NEWTON_KAPPA: f64 = 0.03;

/// Which constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Bdf,
    Ndf,
}

/// Variable-step, variable-order BDF (`bdf`) and NDF (`ndf`), orders 1–5
/// (lecture slide "Backward Euler": order 1 is backward Euler; Shampine &
/// Reichelt, *The MATLAB ODE Suite*, SIAM J. Sci. Comput. 18 (1997) 1–22).
///
/// **Formulas.** With the backward differences ∇ of the solution history,
/// the order-k corrector is
///
/// Σ_{j=1}^k (1/j) ∇^j y_{n+1} − κ_k γ_k (y_{n+1} − y⁰_{n+1}) = h f(t_{n+1}, y_{n+1}),
///
/// γ_k = Σ_{j≤k} 1/j, y⁰_{n+1} the predictor (the interpolating polynomial of
/// the last k + 1 values, extrapolated), κ = 0 for BDF and Klopfenstein–
/// Shampine's κ = (−0.1850, −1/9, −0.0823, −0.0415, 0) for NDF. NDF_k is
/// as accurate as BDF_k with an error constant up to 26 % smaller and
/// loses little A(α) (NDF 90°, 90°, 80°, 66°, 51°; BDF 90°, 90°, 86°, 73°,
/// 52°; see [`super::lmm`]). Orders 1 and 2 are A-stable, all L(α)-stable:
/// R → 0 as hλ → −∞.
///
/// **Form** (and why). The history is kept as the modified divided
/// differences D₀ = yₙ, D_j = ∇^j yₙ at the current step h (Shampine's
/// "quasi-constant step size" form), not as a Nordsieck array or with
/// fixed-leading-coefficient weights: a change of h is the exact
/// re-interpolation D ← (RU)ᵀD with two (k+1)×(k+1) matrices, so every step
/// is a constant-step formula with the textbook coefficients and error
/// constant, BDF and NDF are one code differing in κ, and the corrector
/// has the same form for every order:
///
/// y_{n+1} = y⁰ + d,  d = (h/α_k) f(t_{n+1}, y⁰ + d) − ψ,  α_k = (1 − κ_k)γ_k,
///
/// i.e. the stage equation z = (y⁰ − ψ) + (h/α_k) f(t_{n+1}, z) of the
/// shared Newton ([`crate::nonlinear::Newton`]), with W = I − (h/α_k)J kept
/// across steps while Newton converges (J re-evaluated only when a
/// corrector fails, at most once per attempt; the step is halved when it
/// fails with a J of this step).
///
/// **Error and control.** The local error is e = (κ_kγ_k + 1/(k+1))·d in the
/// weighted RMS norm, tested as 5‖e‖ ≤ 1 (see `TOL_MARGIN` in the source
/// for the measurement behind the 5). A step that fails the test is retried
/// with h·max(0.2, s·(5‖e‖)^{−1/(k+1)}), s = 0.9(2·4 + 1)/(2·4 + Newton
/// iterations), at order k − 1 if that order's estimate allows a larger
/// step (as `ode15s` does). After k + 1 steps at constant h and order, the error
/// estimates of orders k − 1 and k + 1 (from D_k and D_{k+2}) decide the
/// next order and h, as in `ode15s`; h then changes only outside the dead
/// zone (0.9, 2), by ×2 up or at most ×0.5 down, as in diffsol. The method chooses its own step ([`AdaptiveStepper::proposed_step`]);
/// the driver only bounds it. Dense output: the interpolating polynomial
/// of the stored differences (order k on the last step).
///
/// **Fixed steps** ([`Stepper`]): order [`MAX_ORDER`] at constant Δt, the
/// first k steps taken by `esdirk` (order 4, L-stable) so that the start
/// does not limit the order (each start-up step's local error is O(Δt⁵)
/// and there are only k of them).
///
/// ```
/// use ode::adaptive::{AdaptiveStepper, Tolerances};
/// use ode::multistep::Bdf;
/// use ode::{Method, OdeSystem};
/// // y' = −1000 (y − cos t), y(0) = 1: stiff; after the transient
/// // y = (10⁶ cos t + 10³ sin t)/(10⁶ + 1).
/// struct Stiff;
/// impl OdeSystem for Stiff {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) { d[0] = -1000.0 * (y[0] - t.cos()); }
/// }
/// let mut m = Bdf::bdf(1);
/// assert_eq!((m.id(), m.order()), ("bdf", 5));
/// let tol = Tolerances::new(1e-6, 1e-9, 1).unwrap();
/// let (mut t, mut y, mut h): (f64, Vec<f64>, f64) = (0.0, vec![1.0], 1e-4);
/// let mut y1 = vec![0.0];
/// while t < 1.0 {
///     let dt = h.min(1.0 - t);
///     let a = AdaptiveStepper::<Stiff>::attempt(&mut m, &Stiff, t, dt, &y, &mut y1, &tol).unwrap();
///     if a.err <= 1.0 {
///         AdaptiveStepper::<Stiff>::accept(&mut m);
///         t += dt;
///         y.copy_from_slice(&y1);
///     }
///     h = AdaptiveStepper::<Stiff>::proposed_step(&m).unwrap();
/// }
/// let exact = (1e6 * 1.0f64.cos() + 1e3 * 1.0f64.sin()) / (1e6 + 1.0);
/// assert!((y[0] - exact).abs() < 1e-5);
/// ```
#[derive(Debug)]
pub struct Bdf {
    n: usize,
    kind: Kind,
    /// γ_j, α_j = (1 − κ_j)γ_j and the error constants, j = 0…K+1.
    gammas: [f64; MAX_ORDER + 2],
    alphas: [f64; MAX_ORDER + 2],
    error_consts: [f64; MAX_ORDER + 2],
    core: Newton,
    /// D₀…D_{K+2}, row j at j·n.
    d: Vec<f64>,
    order: usize,
    /// The step the differences are scaled to.
    h: f64,
    /// Time of D₀.
    t: f64,
    n_equal: usize,
    started: bool,
    /// Order decided at the last accepted step, applied at the next attempt.
    next_order: usize,
    proposed: Option<f64>,
    y_pred: Vec<f64>,
    psi: Vec<f64>,
    z: Vec<f64>,
    corr: Vec<f64>,
    err: Vec<f64>,
    scale: Vec<f64>,
    typical: Vec<f64>,
    f0: Vec<f64>,
    /// Error norm and Newton iterations of the last attempt.
    last_err: f64,
    last_iters: usize,
    /// U = R(1) for each order (constant).
    u_tables: [[[f64; MAX_ORDER + 1]; MAX_ORDER + 1]; MAX_ORDER + 1],
    rows: Vec<f64>,
    /// Fixed-step start-up.
    start: Box<Dirk>,
    fixed_steps: usize,
    fixed_tol: Tolerances,
    last_failure: (usize, f64),
}

impl Bdf {
    /// `bdf` for dimension n (dense LU; see [`Bdf::with_newton`]).
    #[allow(clippy::self_named_constructors)] // `Bdf::bdf` beside `Bdf::ndf`
    pub fn bdf(n: usize) -> Self {
        Self::build(n, Kind::Bdf, NewtonParams::default()).expect("default Newton parameters")
    }
    /// `ndf` for dimension n.
    pub fn ndf(n: usize) -> Self {
        Self::build(n, Kind::Ndf, NewtonParams::default()).expect("default Newton parameters")
    }
    /// `bdf` (or `ndf` with `ndf = true`) with the linear solver and
    /// Newton settings of `params` (dense LU, sparse LU or CG, as for
    /// `trbdf2`); the iteration cap is always 4 per corrector.
    pub fn with_newton(n: usize, ndf: bool, params: NewtonParams) -> Result<Self, OdeError> {
        Self::build(n, if ndf { Kind::Ndf } else { Kind::Bdf }, params)
    }

    fn build(n: usize, kind: Kind, params: NewtonParams) -> Result<Self, OdeError> {
        let params = NewtonParams {
            max_iters: NEWTON_MAXITER,
            max_refreshes: 1,
            ..params
        };
        let v = || vec![0.0; n];
        let kappa = |k: usize| match kind {
            Kind::Ndf if (1..=MAX_ORDER).contains(&k) => NDF_KAPPA[k - 1],
            _ => 0.0,
        };
        let mut gammas = [0.0; MAX_ORDER + 2];
        let mut alphas = [0.0; MAX_ORDER + 2];
        let mut error_consts = [0.0; MAX_ORDER + 2];
        for k in 0..MAX_ORDER + 2 {
            gammas[k] = gamma(k);
            alphas[k] = (1.0 - kappa(k)) * gammas[k];
            error_consts[k] = kappa(k) * gammas[k] + 1.0 / (k + 1) as f64;
        }
        Ok(Bdf {
            n,
            kind,
            gammas,
            alphas,
            error_consts,
            core: Newton::new(n, params)?,
            d: vec![0.0; (MAX_ORDER + 3) * n],
            order: 1,
            h: 0.0,
            t: f64::NAN,
            n_equal: 0,
            started: false,
            next_order: 1,
            proposed: None,
            y_pred: v(),
            psi: v(),
            z: v(),
            corr: v(),
            err: v(),
            scale: v(),
            typical: v(),
            f0: v(),
            last_err: f64::NAN,
            last_iters: 0,
            u_tables: std::array::from_fn(|k| compute_r(k, 1.0)),
            rows: vec![0.0; (MAX_ORDER + 1) * n],
            start: Box::new(Dirk::esdirk(n)),
            fixed_steps: 0,
            fixed_tol: Tolerances::new(1e-10, 1e-12, n).expect("valid tolerances"),
            last_failure: (0, f64::NAN),
        })
    }

    /// The order the last step used (1…5).
    pub fn current_order(&self) -> usize {
        self.order
    }

    /// α_k = (1 − κ_k)γ_k.
    fn alpha(&self, k: usize) -> f64 {
        self.alphas[k]
    }
    /// The error constant κ_kγ_k + 1/(k + 1).
    fn error_const(&self, k: usize) -> f64 {
        self.error_consts[k]
    }

    fn row(&self, j: usize) -> &[f64] {
        &self.d[j * self.n..(j + 1) * self.n]
    }

    /// Re-interpolate D₀…D_k from step h to step factor·h: D ← (RU)ᵀD with
    /// R(factor) and U = R(1) (Shampine & Reichelt's change of step, as in
    /// `ode15s`).
    #[allow(clippy::needless_range_loop)] // (RU)ᵢⱼ as in the formula
    fn change_d(&mut self, k: usize, factor: f64) {
        if factor == 1.0 {
            return;
        }
        let r = compute_r(k, factor);
        let u = &self.u_tables[k];
        let mut ru = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
        for (i, ri) in r.iter().enumerate().take(k + 1) {
            for (m, &rim) in ri.iter().enumerate().take(k + 1) {
                if rim != 0.0 {
                    for (j, rij) in ru[i].iter_mut().enumerate().take(k + 1) {
                        *rij += rim * u[m][j];
                    }
                }
            }
        }
        let n = self.n;
        // new D_j = Σ_i (RU)_{ij} D_i, through a scratch copy of the rows.
        self.rows[..(k + 1) * n].copy_from_slice(&self.d[..(k + 1) * n]);
        for j in 0..=k {
            let out = &mut self.d[j * n..(j + 1) * n];
            out.fill(0.0);
            for (i, src) in self.rows[..(k + 1) * n].chunks_exact(n).enumerate() {
                let w = ru[i][j];
                if w != 0.0 {
                    for (o, s) in out.iter_mut().zip(src) {
                        *o += w * s;
                    }
                }
            }
        }
    }

    /// Start the history at (t, y) with step h: D₀ = y, D₁ = h f(t, y).
    fn start_history<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        h: f64,
        seeded: bool,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let n = self.n;
        self.d.fill(0.0);
        self.d[..n].copy_from_slice(y);
        if !seeded {
            sys.rhs(t, y, &mut self.f0);
            stats.rhs_evals += 1;
        }
        check_finite(t, &self.f0)?;
        for i in 0..n {
            self.d[n + i] = h * self.f0[i];
        }
        self.t = t;
        self.h = h;
        self.order = 1;
        self.next_order = 1;
        self.n_equal = 0;
        self.started = true;
        Ok(())
    }

    /// One corrector attempt from the current history with step self.h;
    /// `Ok(false)` when Newton fails (the step must shrink).
    fn correct<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        tol: &Tolerances,
        stats: &mut StepStats,
    ) -> Result<bool, OdeError> {
        let (n, k, h) = (self.n, self.order, self.h);
        let alpha = self.alpha(k);
        self.y_pred.fill(0.0);
        self.psi.fill(0.0);
        for j in 0..=k {
            let gj = self.gammas[j] / alpha;
            let row = &self.d[j * n..(j + 1) * n];
            for ((p, s), r) in self.y_pred.iter_mut().zip(self.psi.iter_mut()).zip(row) {
                *p += r;
                if j >= 1 {
                    *s += gj * r;
                }
            }
        }
        // z = (y⁰ − ψ) + c f(t + h, z): reuse `psi` for the known part.
        for (s, p) in self.psi.iter_mut().zip(&self.y_pred) {
            *s = p - *s;
        }
        for i in 0..n {
            self.scale[i] = tol.atol(i) + tol.rtol(i) * self.y_pred[i].abs();
        }
        self.z.copy_from_slice(&self.y_pred);
        let rtol = (0..n).map(|i| tol.rtol(i)).fold(f64::INFINITY, f64::min);
        let kappa = (10.0 * f64::EPSILON / rtol).max(NEWTON_KAPPA);
        let conv = Convergence {
            scale: &self.scale,
            kappa,
            alt_start: None,
        };
        let c = h / alpha;
        let g = OdeStage { sys, t: self.t + h };
        match self
            .core
            .solve_stage(&g, &self.psi, c, &mut self.z, conv, self.t, stats)
        {
            Ok(info) => {
                self.last_iters = info.iterations;
                Ok(true)
            }
            Err(e) if e.may_pass_with_smaller_step() => {
                self.last_failure = match e {
                    OdeError::NewtonDiverged {
                        iterations,
                        residual,
                        ..
                    }
                    | OdeError::NewtonNotConverged {
                        iterations,
                        residual,
                        ..
                    } => (iterations, residual),
                    _ => (0, f64::NAN),
                };
                Ok(false)
            }
            Err(e) => Err(e),
        }
    }

    /// Append the accepted correction to the differences (D₀ becomes yₙ₊₁):
    /// D_{k+2} = d − D_{k+1}, D_{k+1} = d, D_j += D_{j+1} for j = k…0.
    fn push_history(&mut self) {
        let (n, k) = (self.n, self.order);
        let (_, high) = self.d.split_at_mut((k + 1) * n);
        let (dk1, dk2) = high.split_at_mut(n);
        for ((a, b), c) in dk2[..n].iter_mut().zip(dk1.iter_mut()).zip(&self.corr) {
            *a = c - *b;
            *b = *c;
        }
        for j in (0..=k).rev() {
            let (below, above) = self.d.split_at_mut((j + 1) * n);
            for (r, a) in below[j * n..].iter_mut().zip(&above[..n]) {
                *r += a;
            }
        }
        // D₀ is y⁰ + d up to rounding; keep the very state handed out, so
        // the next attempt recognises it as the continuation.
        self.d[..n].copy_from_slice(&self.z);
        self.t += self.h;
    }
}

/// R(factor) of Shampine & Reichelt: R_{0j} = 1, R_{ij} = Π_{m≤i} (m − 1 −
/// factor·j)/m.
#[allow(clippy::needless_range_loop)] // the indices are the formula's
fn compute_r(k: usize, factor: f64) -> [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] {
    let mut m = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    for j in 0..=k {
        m[0][j] = 1.0;
    }
    for i in 1..=k {
        for j in 1..=k {
            m[i][j] = (i as f64 - 1.0 - factor * j as f64) / i as f64;
        }
    }
    // Cumulative product down each column.
    for i in 1..=k {
        for j in 0..=k {
            m[i][j] *= m[i - 1][j];
        }
    }
    m
}

/// RMS of eᵢ/sᵢ.
fn rms(e: &[f64], s: &[f64]) -> f64 {
    let acc: f64 = e.iter().zip(s).map(|(a, b)| (a / b) * (a / b)).sum();
    (acc / e.len().max(1) as f64).sqrt()
}

impl Method for Bdf {
    fn id(&self) -> &str {
        match self.kind {
            Kind::Bdf => "bdf",
            Kind::Ndf => "ndf",
        }
    }
    /// The highest order (the fixed-step order).
    fn order(&self) -> u32 {
        MAX_ORDER as u32
    }
    fn is_implicit(&self) -> bool {
        true
    }
    /// A multistep method has no one-step R(z): see
    /// [`super::lmm::Lmm`] for its boundary locus.
    fn stability(&self, z: Complex64) -> Option<Complex64> {
        let _ = z;
        None
    }
    /// The fixed-step formula: BDF5 or NDF5 (order [`MAX_ORDER`]).
    fn linear_multistep(&self) -> Option<super::Lmm> {
        Some(match self.kind {
            Kind::Bdf => super::Lmm::bdf(MAX_ORDER),
            Kind::Ndf => super::Lmm::ndf(MAX_ORDER),
        })
    }
    fn stability_properties(&self) -> Option<StabilityProperties> {
        // Order 5 is A(α)-stable only (α ≈ 52°), not A-stable.
        Some(StabilityProperties {
            a_stable: false,
            l_stable: false,
        })
    }
}

impl<S: OdeSystem + ?Sized> AdaptiveStepper<S> for Bdf {
    /// The estimate at order k behaves like h^{k+1}; the driver's
    /// controller is not used (the method proposes its steps).
    fn error_order(&self) -> u32 {
        self.order as u32 + 1
    }
    fn dense_order(&self) -> u32 {
        self.order as u32
    }
    /// Order 1 at the start: h₀ = (0.01/max(d₁, d₂))^(1/2).
    fn initial_step_order(&self) -> u32 {
        2
    }
    fn dim(&self) -> usize {
        self.n
    }

    fn seed_derivative(&mut self, t: f64, y: &[f64], f: &[f64]) {
        // Kept for the first attempt's D₁ = h f(t₀, y₀).
        self.f0.copy_from_slice(f);
        self.started = false;
        self.t = t;
        self.z.copy_from_slice(y);
    }

    fn attempt(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
        tol: &Tolerances,
    ) -> Result<Attempt, OdeError> {
        check_dt(dt)?;
        let n = self.n;
        check_dim("y", n, y.len())?;
        check_dim("y_new", n, y_new.len())?;
        check_dim("system", n, sys.dim())?;
        check_dim("tolerances", n, tol.dim())?;
        let mut stats = StepStats::default();
        self.core.begin_step();
        let continues = self.started && t == self.t && y == self.row(0);
        if !continues {
            // A new start (first step, or the state was changed: an event
            // reset). f(t₀, y₀) from `seed_derivative` if it is for this point.
            let seeded = !self.started && t == self.t && y == self.z.as_slice();
            self.start_history(sys, t, y, dt, seeded, &mut stats)?;
        } else {
            if self.next_order != self.order {
                self.order = self.next_order;
                self.n_equal = 0;
            }
            if dt != self.h {
                let k = self.order;
                self.change_d(k, dt / self.h);
                self.h = dt;
                self.n_equal = 0;
            }
        }
        for i in 0..n {
            let (rt, at) = (tol.rtol(i), tol.atol(i));
            self.typical[i] = if rt > 0.0 && at > 0.0 { at / rt } else { 1.0 };
        }
        self.core.set_typical(&self.typical);
        if !self.correct(sys, tol, &mut stats)? {
            self.proposed = Some(0.5 * self.h);
            return Ok(Attempt {
                err: f64::INFINITY,
                stats,
            });
        }
        let k = self.order;
        let ec = self.error_const(k);
        for i in 0..n {
            self.corr[i] = self.z[i] - self.y_pred[i];
            self.err[i] = ec * self.corr[i];
            self.scale[i] = tol.atol(i) + tol.rtol(i) * self.z[i].abs();
        }
        let err = TOL_MARGIN * rms(&self.err, &self.scale);
        self.last_err = err;
        let safety =
            0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + self.last_iters) as f64;
        // NaN fails the test as well as err > 1.
        let passed = err <= 1.0;
        if !passed {
            let mut f = if err.is_finite() {
                (safety * err.powf(-1.0 / (k as f64 + 1.0))).max(MIN_FACTOR)
            } else {
                MIN_FACTOR
            };
            // As `ode15s` does after a failed error test: if order k − 1
            // (estimate ∝ D_k + d, its difference of order k after this
            // step) allows a larger step, retry at k − 1 with at most h.
            // Without it a step whose high-order estimate does not fall with
            // h (BDF5 near its 52° sector) was cut again and again at order
            // 5: HIRES at rtol 10⁻⁶ had runs of up to 10 failures.
            if k > 1 && err.is_finite() {
                let ecm = self.error_const(k - 1);
                let row = &self.d[k * n..(k + 1) * n];
                let acc: f64 = row
                    .iter()
                    .zip(&self.corr)
                    .zip(&self.scale)
                    .map(|((r, c), s)| (ecm * (r + c) / s).powi(2))
                    .sum();
                let em = TOL_MARGIN * (acc / n as f64).sqrt();
                let fm = (safety * em.powf(-1.0 / k as f64)).min(1.0);
                if fm > f {
                    f = fm.max(MIN_FACTOR);
                    self.next_order = k - 1;
                }
            }
            self.proposed = Some(self.h * f);
        } else {
            self.proposed = None;
        }
        y_new.copy_from_slice(&self.z);
        Ok(Attempt {
            err: if err.is_finite() { err } else { f64::INFINITY },
            stats,
        })
    }

    fn accept(&mut self) {
        self.push_history();
        self.n_equal += 1;
        let k = self.order;
        let (n, h) = (self.n, self.h);
        if self.n_equal < k + 1 {
            self.proposed = Some(h);
            return;
        }
        // Error estimates at orders k − 1 and k + 1 from the differences.
        let norm_of = |row: usize, c: f64, d: &[f64], s: &[f64]| {
            let acc: f64 = d[row * n..(row + 1) * n]
                .iter()
                .zip(s)
                .map(|(v, si)| (c * v / si) * (c * v / si))
                .sum();
            (acc / n.max(1) as f64).sqrt()
        };
        let em = if k > 1 {
            TOL_MARGIN * norm_of(k, self.error_const(k - 1), &self.d, &self.scale)
        } else {
            f64::INFINITY
        };
        let ep = if k < MAX_ORDER {
            TOL_MARGIN * norm_of(k + 2, self.error_const(k + 1), &self.d, &self.scale)
        } else {
            f64::INFINITY
        };
        let candidates = [(k - 1, em), (k, self.last_err), (k + 1, ep)];
        let (mut best_k, mut best_f) = (k, 0.0f64);
        for (order, e) in candidates {
            if order == 0 || order > MAX_ORDER {
                continue;
            }
            let f = if e == 0.0 {
                f64::INFINITY
            } else {
                e.powf(-1.0 / (order as f64 + 1.0))
            };
            if f > best_f {
                best_f = f;
                best_k = order;
            }
        }
        let safety =
            0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + self.last_iters) as f64;
        let factor = (safety * best_f).clamp(MIN_ACCEPTED_FACTOR, GROW);
        if best_k == k && factor > HOLD_BELOW && factor < GROW {
            // Same order, h held: keep counting equal steps so the order
            // is reconsidered after the next step.
            self.proposed = Some(h);
            return;
        }
        self.next_order = best_k;
        self.n_equal = 0;
        self.proposed = Some(h * factor);
    }

    fn proposed_step(&self) -> Option<f64> {
        self.proposed
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        // y(tₙ + θh) on the last step [tₙ, tₙ₊₁], tₙ₊₁ = self.t:
        // D₀ + Σ_j D_j Π_{m<j} (τ + m)/(m + 1), τ = θ − 1 (in units of h).
        let n = self.n;
        out.copy_from_slice(&self.d[..n]);
        let tau = theta - 1.0;
        let mut p = 1.0;
        for j in 1..=self.order {
            p *= (tau + (j - 1) as f64) / j as f64;
            let row = &self.d[j * n..(j + 1) * n];
            for (o, r) in out.iter_mut().zip(row) {
                *o += p * r;
            }
        }
    }

    fn reset(&mut self) {
        self.started = false;
        self.proposed = None;
        self.t = f64::NAN;
        self.core.reset();
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for Bdf {
    /// Order-5 steps at constant Δt; the first five are `esdirk` steps
    /// that build the history. A changed Δt or a state that is not the one
    /// the last step returned restarts the history.
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        check_dt(dt)?;
        let n = self.n;
        check_dim("y", n, y.len())?;
        check_dim("system", n, sys.dim())?;
        let continues = self.fixed_steps > 0
            && (dt - self.h).abs() <= 1e-10 * dt
            && (t - self.t).abs() <= 1e-12 * t.abs().max(1.0)
            && y == self.row(0);
        if !continues {
            self.fixed_steps = 0;
            self.h = dt;
        }
        let mut stats = StepStats::default();
        if self.fixed_steps < MAX_ORDER {
            // Start-up: keep y₀…y_k in the rows, newest first, then form the
            // backward differences once k + 1 values are there.
            let j = self.fixed_steps;
            if j == 0 {
                self.rows[..n].copy_from_slice(y);
            }
            stats += Stepper::<S>::step(self.start.as_mut(), sys, t, dt, y)?;
            self.rows.copy_within(0..(MAX_ORDER) * n, n);
            self.rows[..n].copy_from_slice(y);
            self.fixed_steps += 1;
            self.t = t + dt;
            self.d[..n].copy_from_slice(y);
            if self.fixed_steps == MAX_ORDER {
                // D_j = ∇^j y_n from y_n … y_{n−k}.
                let k = MAX_ORDER;
                for j in 0..=k {
                    self.d[j * n..(j + 1) * n].copy_from_slice(&self.rows[j * n..(j + 1) * n]);
                }
                for level in 1..=k {
                    for j in (level..=k).rev() {
                        for i in 0..n {
                            self.d[j * n + i] = self.d[(j - 1) * n + i] - self.d[j * n + i];
                        }
                    }
                }
                // The loop above leaves D_j = ∇^j y_n in row j.
                self.order = k;
                self.next_order = k;
                self.h = dt;
                self.started = true;
            }
            return Ok(stats);
        }
        self.core.begin_step();
        let tol = self.fixed_tol.clone();
        if !self.correct(sys, &tol, &mut stats)? {
            return Err(OdeError::NewtonNotConverged {
                t,
                iterations: self.last_failure.0,
                residual: self.last_failure.1,
            });
        }
        for i in 0..n {
            self.corr[i] = self.z[i] - self.y_pred[i];
        }
        self.push_history();
        self.fixed_steps += 1;
        y.copy_from_slice(self.row(0));
        check_finite(t + dt, y)?;
        Ok(stats)
    }

    fn reset(&mut self) {
        self.fixed_steps = 0;
        self.started = false;
        self.core.reset();
        Stepper::<S>::reset(self.start.as_mut());
    }
}
