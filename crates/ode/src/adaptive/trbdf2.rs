//! TR-BDF2: the adaptive L-stable stiff method (lecture slides "Trapezoidal
//! Rule" and "Backward Euler").

use num_complex::Complex64;

use super::newton::NewtonConfig;
use super::{AdaptiveStepper, Attempt, Tolerances, hermite_cubic};
use crate::error::{check_dim, check_dt};
use crate::nonlinear::{Convergence, LinearChoice, Newton, NewtonParams, OdeStage};
use crate::stepper::{Method, StabilityProperties, StepStats, Stepper};
use crate::{OdeError, OdeSystem, Tableau};

const SQRT2: f64 = std::f64::consts::SQRT_2;
/// γ = 2 − √2: the trapezoidal stage ends at tₙ + γΔt.
const GAMMA: f64 = 2.0 - SQRT2;
/// d = γ/2, the diagonal of the ESDIRK form.
const D: f64 = GAMMA / 2.0;
/// w = √2/4, the BDF2 stage's weight on f₀ and f_γ.
const W: f64 = SQRT2 / 4.0;

/// Steps after which `trbdf2` re-evaluates a kept Jacobian even if Newton
/// converges: its error estimate is filtered through W = I − dΔtJ, and a J
/// from far back (Kepler: one J for 134 752 steps) bends the estimate.
pub const TRBDF2_MAX_JAC_AGE: u32 = 20;

/// Below this rtol `trbdf2` tightens its local test by
/// [`Tolerances::proportionality_factor`] (p = 2), so that its global error
/// is proportional to the tolerance there instead of growing like
/// tol^(2/3): error-per-step control alone left HIRES and the Oregonator at
/// 1.1·10³–7.3·10³·tol at rtol 10⁻⁸ and 10⁻¹⁰ (issue 11's bound is
/// 10³·tol); with it they stay at 2·10²–9·10²·tol, for 1.5× (10⁻⁸) and 3.2×
/// (10⁻¹⁰) the steps. An order-2 method needs N ∝ err^(−1/2) steps for a
/// global error err; that is the price of asking it for 10⁻¹⁰. At and
/// above 10⁻⁷ the test is the plain one.
pub const TRBDF2_PROPORTIONAL_BELOW: f64 = 1e-7;

/// TR-BDF2 (Bank et al. 1985; as an embedded ESDIRK pair by Hosea &
/// Shampine, *Analysis and implementation of TR-BDF2*, Appl. Numer. Math. 20
/// (1996) 21–37), the method of MATLAB's `ode23tb`.
///
/// A trapezoidal step to tₙ + γΔt, then BDF2 through yₙ, y_γ to tₙ₊₁:
///
/// z_γ = yₙ + dΔt (fₙ + f(tₙ + γΔt, z_γ)),
/// yₙ₊₁ = yₙ + Δt (w fₙ + w f_γ + d f(tₙ₊₁, yₙ₊₁)),
///
/// γ = 2 − √2, d = γ/2, w = √2/4. Both implicit stages have the same matrix
/// W = I − dΔt J, so one LU serves every Newton iteration of a step. Order 2,
/// L-stable (R(∞) = 0), stiffly accurate, FSAL. The embedded 3rd-order
/// weights b̂ = ((1−w)/3, (3w+1)/3, d/3) give the estimate
/// e = Δt Σ (bᵢ − b̂ᵢ) fᵢ, filtered as W⁻¹e (Shampine's device, which keeps
/// the estimate bounded on stiff components instead of collapsing Δt).
///
/// The stages are solved by the crate's one Newton
/// ([`crate::nonlinear::Newton`]) with the settings of
/// [`NewtonConfig`]: simplified Newton to κ·tol in the weighted norm of the
/// error control, J and the factorization of W kept across stages and
/// steps, J re-evaluated after a step the error test rejected (unless it is
/// from that step), when Newton contracted slower than
/// [`NewtonConfig::refresh_rate`], when it is older than
/// [`TRBDF2_MAX_JAC_AGE`] steps (the filtered estimate W⁻¹e is only as good
/// as W), and inside a stalled stage at its best iterate; a stage that makes
/// no progress from its start restarts once from its other guess (yₙ for
/// the trapezoidal stage, z_γ for the BDF2 stage). A stage that still fails
/// rejects the attempt (adaptive: Δt is cut; fixed step:
/// [`OdeError::NewtonNotConverged`]). At the step's start J is taken at
/// (tₙ, yₙ); a difference quotient there uses f(tₙ, yₙ) only when it was
/// evaluated at exactly that point, never the stage derivative
/// (z − ψ)/(dΔt) carried over from the previous step (issue 11: that base
/// point made Robertson's mass −7000 without an analytic Jacobian).
/// Dense output: cubic Hermite on (yₙ, fₙ, yₙ₊₁, fₙ₊₁).
///
/// Linear algebra: [`TrBdf2::new`] keeps J dense (n² storage, analytic or
/// forward differences, faer dense LU); [`TrBdf2::with_linear`] with
/// [`LinearChoice::SparseLu`] or [`LinearChoice::Cg`] keeps the system's
/// sparse pattern (values analytic or by coloured differences, symbolic
/// analysis once, at the first step) or runs matrix-free CG, so the
/// storage and the work per factorization follow the non-zeros, not n².
///
/// ```
/// use ode::adaptive::{AdaptiveStepper, TrBdf2, Tolerances};
/// use ode::{Method, OdeSystem};
/// // y' = −1000 (y − cos t): stiff, smooth solution ≈ cos t.
/// struct Stiff;
/// impl OdeSystem for Stiff {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) { d[0] = -1000.0 * (y[0] - t.cos()); }
/// }
/// let mut m = TrBdf2::new(1);
/// assert!(m.stability_properties().unwrap().l_stable);
/// let tol = Tolerances::new(1e-4, 1e-6, 1).unwrap();
/// let mut y1 = [0.0];
/// let a = AdaptiveStepper::<Stiff>::attempt(&mut m, &Stiff, 0.0, 0.1, &[1.0], &mut y1, &tol).unwrap();
/// assert!(a.err.is_finite() && (y1[0] - 0.1f64.cos()).abs() < 1e-3);
/// ```
#[derive(Debug)]
pub struct TrBdf2 {
    n: usize,
    tableau: Tableau,
    /// Newton settings.
    pub newton: NewtonConfig,
    core: Newton,
    f0: Vec<f64>,
    f2: Vec<f64>,
    f3: Vec<f64>,
    z: Vec<f64>,
    psi: Vec<f64>,
    delta: Vec<f64>,
    zalt: Vec<f64>,
    scale: Vec<f64>,
    /// The tolerance-proportionality factor of this attempt (1 for fixed
    /// steps, whose tolerances only bound Newton).
    tight: f64,
    in_fixed: bool,
    typical: Vec<f64>,
    t0: f64,
    y0: Vec<f64>,
    y1: Vec<f64>,
    h: f64,
    t1: f64,
    /// `f0` holds f(t0, y0) and was evaluated there (not carried over as a
    /// stage derivative), so a difference quotient may use it as its base.
    f0_evaluated: bool,
    k0_valid: bool,
    accepted_pending: bool,
    /// An attempt was made and not (yet) accepted.
    attempt_open: bool,
    fixed_tol: Option<Tolerances>,
    out: Vec<f64>,
    last_failure: (usize, f64),
}

/// The iteration and error-filter settings that `trbdf2` puts on the core.
fn core_params(linear: LinearChoice, cfg: &NewtonConfig) -> NewtonParams {
    NewtonParams {
        linear,
        max_iters: cfg.max_iters,
        refresh_rate: cfg.refresh_rate,
        max_refreshes: cfg.max_refreshes,
        max_jac_age: TRBDF2_MAX_JAC_AGE,
        ..NewtonParams::default()
    }
}

impl TrBdf2 {
    /// Workspace for a system of dimension `n`, with a dense J and LU.
    pub fn new(n: usize) -> Self {
        Self::with_linear(n, LinearChoice::DenseLu).expect("dense LU needs no parameters")
    }

    /// Workspace for dimension `n` with the given linear solver for W:
    /// [`LinearChoice::DenseLu`] is [`TrBdf2::new`]; [`LinearChoice::SparseLu`]
    /// needs the system's [`jacobian_pattern`](OdeSystem::jacobian_pattern)
    /// (else the first step returns [`OdeError::Unsupported`]);
    /// [`LinearChoice::Cg`] needs W SPD (J symmetric negative
    /// semi-definite, e.g. diffusion) and solves both the stage equations
    /// and the error filter W⁻¹e iteratively. Errors: invalid CG
    /// parameters ([`OdeError::InvalidOption`]).
    ///
    /// The catalog's `trbdf2` is the dense one; register a sparse variant
    /// to reach it through [`crate::solve()`]:
    ///
    /// ```
    /// use ode::adaptive::TrBdf2;
    /// use ode::nonlinear::LinearChoice;
    /// use ode::problems::{Heat1d, Problem};
    /// use ode::{Catalog, Ivp, OdeSystem, Output, Scheme, SolveOptions};
    /// let mut cat = Catalog::standard();
    /// cat.register_adaptive("trbdf2_sparse", |n| {
    ///     Ok(Box::new(TrBdf2::with_linear(n, LinearChoice::SparseLu)?))
    /// });
    /// let p = Heat1d::new(5000); // dense J and W would be 2 × 200 MB
    /// let opts = SolveOptions { output: Output::Final, ..Default::default() };
    /// let s = cat.solve(&Ivp::new(&p, (0.0, 1e-4), &p.y0()), "trbdf2_sparse",
    ///                   Scheme::adaptive(1e-5, 1e-8), &opts).unwrap();
    /// let mut exact = vec![0.0; p.dim()];
    /// assert!(p.exact(1e-4, &mut exact));
    /// assert!((s.y_end[2500] - exact[2500]).abs() < 1e-4);
    /// ```
    pub fn with_linear(n: usize, linear: LinearChoice) -> Result<Self, OdeError> {
        let newton = NewtonConfig::default();
        let core = Newton::new(n, core_params(linear, &newton))?;
        let tableau = Tableau::new(
            "trbdf2",
            2,
            vec![vec![0.0, 0.0, 0.0], vec![D, D, 0.0], vec![W, W, D]],
            vec![W, W, D],
            vec![0.0, GAMMA, 1.0],
        )
        .and_then(|t| t.with_embedded(vec![(1.0 - W) / 3.0, (3.0 * W + 1.0) / 3.0, D / 3.0], 3))
        .expect("TR-BDF2 coefficients satisfy their order conditions");
        let v = || vec![0.0; n];
        Ok(TrBdf2 {
            n,
            tableau,
            newton,
            core,
            f0: v(),
            f2: v(),
            f3: v(),
            z: v(),
            psi: v(),
            delta: v(),
            zalt: v(),
            scale: v(),
            tight: 1.0,
            in_fixed: false,
            typical: v(),
            t0: f64::NAN,
            y0: v(),
            y1: v(),
            h: 0.0,
            t1: f64::NAN,
            f0_evaluated: false,
            k0_valid: false,
            accepted_pending: false,
            attempt_open: false,
            fixed_tol: Some(Tolerances::new(1e-10, 1e-12, n).expect("valid defaults")),
            out: v(),
            last_failure: (0, f64::NAN),
        })
    }

    /// Name of the linear solver for W ("dense_lu", "sparse_lu", "cg").
    pub fn linear_solver_name(&self) -> &'static str {
        self.core.linear_solver_name()
    }

    /// The ESDIRK tableau (A, b, c, b̂).
    pub fn tableau(&self) -> &Tableau {
        &self.tableau
    }

    /// One stage z − dh f(τ, z) = ψ by the core, from the guess in `self.z`.
    fn stage<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        tau: f64,
        dh: f64,
        tol: &Tolerances,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        // Newton's target follows the tightened local test.
        for i in 0..self.n {
            self.scale[i] = tol.scale(i, self.y0[i], self.z[i]) / self.tight;
        }
        let conv = Convergence {
            scale: &self.scale,
            kappa: self.newton.kappa,
            alt_start: Some(&self.zalt),
        };
        let g = OdeStage { sys, t: tau };
        self.core
            .solve_stage(&g, &self.psi, dh, &mut self.z, conv, self.t0, stats)
            .map(|_| ())
    }

    /// Both stages of a step of size dt from (t0, y0).
    fn stages<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        dt: f64,
        tol: &Tolerances,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let n = self.n;
        let t = self.t0;
        let dh = D * dt;
        for i in 0..n {
            let (rt, at) = (tol.rtol(i), tol.atol(i));
            self.typical[i] = if rt > 0.0 && at > 0.0 { at / rt } else { 1.0 };
        }
        self.core.set_typical(&self.typical);
        self.core.set_iteration(
            self.newton.max_iters,
            self.newton.refresh_rate,
            self.newton.max_refreshes,
        );
        for i in 0..n {
            self.psi[i] = self.y0[i] + dh * self.f0[i];
            self.z[i] = self.y0[i] + GAMMA * dt * self.f0[i];
        }
        self.zalt.copy_from_slice(&self.y0);
        self.stage(sys, t + GAMMA * dt, dh, tol, stats)?;
        for i in 0..n {
            self.f2[i] = (self.z[i] - self.psi[i]) / dh;
            self.zalt[i] = self.z[i];
            self.psi[i] = self.y0[i] + W * dt * (self.f0[i] + self.f2[i]);
            self.z[i] = self.psi[i] + dh * self.f2[i];
        }
        self.stage(sys, t + dt, dh, tol, stats)?;
        for i in 0..n {
            self.f3[i] = (self.z[i] - self.psi[i]) / dh;
        }
        self.y1.copy_from_slice(&self.z);
        Ok(())
    }
}

impl Method for TrBdf2 {
    fn id(&self) -> &str {
        "trbdf2"
    }
    fn order(&self) -> u32 {
        2
    }
    fn is_implicit(&self) -> bool {
        true
    }
    fn stability(&self, z: Complex64) -> Option<Complex64> {
        self.tableau.stability(z)
    }
    fn stability_properties(&self) -> Option<StabilityProperties> {
        Some(StabilityProperties {
            a_stable: true,
            l_stable: true,
        })
    }
}

impl<S: OdeSystem + ?Sized> AdaptiveStepper<S> for TrBdf2 {
    fn error_order(&self) -> u32 {
        3
    }
    fn dense_order(&self) -> u32 {
        2
    }
    fn dim(&self) -> usize {
        self.n
    }

    fn seed_derivative(&mut self, t: f64, y: &[f64], f: &[f64]) {
        self.accepted_pending = false;
        self.t0 = t;
        self.y0.copy_from_slice(y);
        self.f0.copy_from_slice(f);
        self.k0_valid = true;
        // The driver evaluated f(t, y) itself.
        self.f0_evaluated = true;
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
        check_dim("y", self.n, y.len())?;
        check_dim("y_new", self.n, y_new.len())?;
        check_dim("system", self.n, sys.dim())?;
        check_dim("tolerances", self.n, tol.dim())?;
        let mut stats = StepStats::default();
        self.tight = if self.in_fixed {
            1.0
        } else {
            tol.proportionality_factor(2, TRBDF2_PROPORTIONAL_BELOW)
        };
        if self.attempt_open {
            // The last attempt was not accepted: the error test (or a stage)
            // rejected it.
            self.core.note_rejected();
        }
        self.core.begin_step();
        if self.accepted_pending {
            self.accepted_pending = false;
            self.k0_valid = false;
            if t == self.t1 && y == self.y1.as_slice() {
                std::mem::swap(&mut self.y0, &mut self.y1);
                std::mem::swap(&mut self.f0, &mut self.f3);
                self.t0 = t;
                self.k0_valid = true;
                // FSAL: f₀ is the BDF2 stage's (z − ψ)/(dΔt), equal to
                // f(t₀, y₀) only to the Newton tolerance times 1/(dΔt).
                self.f0_evaluated = false;
            }
        }
        if !(self.k0_valid && t == self.t0 && y == self.y0.as_slice()) {
            self.y0.copy_from_slice(y);
            self.t0 = t;
            sys.rhs(t, y, &mut self.f0);
            stats.rhs_evals += 1;
            self.k0_valid = true;
            self.f0_evaluated = true;
        }
        self.h = dt;
        self.attempt_open = true;
        match self.stages(sys, dt, tol, &mut stats) {
            Ok(()) => {}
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
                return Ok(Attempt {
                    err: f64::INFINITY,
                    stats,
                });
            }
            Err(e) => return Err(e),
        }
        // e = Δt Σ (b − b̂)ᵢ fᵢ, with b − b̂ = ((4w−1)/3, −1/3, 2d/3).
        let (e0, e2, e3) = ((4.0 * W - 1.0) / 3.0, -1.0 / 3.0, 2.0 * D / 3.0);
        for i in 0..self.n {
            self.delta[i] = dt * (e0 * self.f0[i] + e2 * self.f2[i] + e3 * self.f3[i]);
        }
        // Filtered as W⁻¹e with W as factored for the stages (Shampine's
        // device: bounded on stiff components). A failed filter solve (CG
        // not converging) rejects the step.
        let c = self.core.factored_c().unwrap_or(D * dt);
        let g = OdeStage { sys, t: t + dt };
        let filtered = self
            .core
            .solve_w(&g, c, &mut self.delta, t, &mut stats)
            .is_ok();
        let err = if filtered {
            self.tight * tol.norm(&self.delta, &self.y0, &self.y1)
        } else {
            f64::INFINITY
        };
        y_new.copy_from_slice(&self.y1);
        Ok(Attempt {
            err: if err.is_finite() { err } else { f64::INFINITY },
            stats,
        })
    }

    fn accept(&mut self) {
        self.accepted_pending = true;
        self.attempt_open = false;
        self.t1 = self.t0 + self.h;
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        hermite_cubic(theta, self.h, &self.y0, &self.f0, &self.y1, &self.f3, out);
    }

    fn reset(&mut self) {
        self.k0_valid = false;
        self.accepted_pending = false;
        self.attempt_open = false;
        self.core.reset();
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for TrBdf2 {
    /// One fixed step; Newton converges to rtol 1e-10, atol 1e-12, and a
    /// failure is [`OdeError::NewtonNotConverged`].
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        // Take the owned buffers out so `attempt` can borrow self mutably;
        // moving a Vec does not allocate.
        let tol = self
            .fixed_tol
            .take()
            .expect("fixed-step tolerances present");
        let mut y_new = std::mem::take(&mut self.out);
        self.in_fixed = true;
        let a = AdaptiveStepper::<S>::attempt(self, sys, t, dt, y, &mut y_new, &tol);
        self.in_fixed = false;
        self.fixed_tol = Some(tol);
        let a = match a {
            Ok(a) => a,
            Err(e) => {
                self.out = y_new;
                return Err(e);
            }
        };
        if !a.err.is_finite() {
            self.out = y_new;
            return Err(OdeError::NewtonNotConverged {
                t,
                iterations: self.last_failure.0,
                residual: self.last_failure.1,
            });
        }
        AdaptiveStepper::<S>::accept(self);
        y.copy_from_slice(&y_new);
        self.out = y_new;
        Ok(a.stats)
    }

    fn reset(&mut self) {
        AdaptiveStepper::<S>::reset(self);
    }
}
