//! TR-BDF2: the adaptive L-stable stiff method (lecture slides "Trapezoidal
//! Rule" and "Backward Euler").

use num_complex::Complex64;

use super::newton::NewtonConfig;
use super::{AdaptiveStepper, Attempt, Tolerances, hermite_cubic};
use crate::error::{check_dim, check_dt};
use crate::linear::DenseLu;
use crate::nonlinear::{LinearChoice, Newton, NewtonParams};
use crate::stepper::{Method, StabilityProperties, StepStats, Stepper};
use crate::{OdeError, OdeSystem, Tableau};

const SQRT2: f64 = std::f64::consts::SQRT_2;
/// γ = 2 − √2: the trapezoidal stage ends at tₙ + γΔt.
const GAMMA: f64 = 2.0 - SQRT2;
/// d = γ/2, the diagonal of the ESDIRK form.
const D: f64 = GAMMA / 2.0;
/// w = √2/4, the BDF2 stage's weight on f₀ and f_γ.
const W: f64 = SQRT2 / 4.0;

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
/// Jacobian policy: J is evaluated at (tₙ, yₙ) at the first step and then
/// kept across steps; for the next step it is re-evaluated when the
/// observed contraction rate exceeds [`NewtonConfig::refresh_rate`]. When a
/// stage's Newton iteration diverges or stalls, J is re-evaluated where
/// that stage is being solved — at (t_stage, z) for the iterate z with the
/// smallest Newton update seen so far (the predictor if none was better) —
/// W is refactored and the stage is resumed from z. If Newton started from
/// z with J(z) makes no progress (a wrong-side start on a quadratic rate
/// law), the stage restarts once from its other guess (yₙ for the
/// trapezoidal stage, z_γ for the BDF2 stage). At most
/// [`NewtonConfig::max_refreshes`] refreshes per stage; only then is the attempt
/// failed (adaptive: Δt is cut; fixed step:
/// [`OdeError::NewtonNotConverged`]). Re-evaluating at yₙ instead would not
/// help when J(tₙ, yₙ) misses the stiffness the stage meets (Robertson at
/// y₀ = (1, 0, 0), where the −6·10⁷y₂ entries vanish). W is refactored only
/// when dΔt changes or J is new. Dense output: cubic Hermite on
/// (yₙ, fₙ, yₙ₊₁, fₙ₊₁).
///
/// Linear algebra: [`TrBdf2::new`] keeps J dense (n² storage, analytic or
/// forward differences, faer dense LU); [`TrBdf2::with_linear`] with
/// [`LinearChoice::SparseLu`] or [`LinearChoice::Cg`] uses the Newton
/// module's stores instead: the system's sparse pattern (values analytic
/// or by coloured differences, symbolic analysis once, at the first step)
/// or matrix-free CG, so the storage and the work per factorization follow
/// the non-zeros, not n².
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
    lin: WSolve,
    jac_valid: bool,
    jac_fresh: bool,
    jac_stale: bool,
    lu_dh: f64,
    f0: Vec<f64>,
    f2: Vec<f64>,
    f3: Vec<f64>,
    z: Vec<f64>,
    psi: Vec<f64>,
    delta: Vec<f64>,
    fz: Vec<f64>,
    /// Iterate with the smallest Newton update so far in the stage.
    zbest: Vec<f64>,
    /// The stage's second starting guess, tried when re-linearizing at the
    /// best iterate stops helping.
    zalt: Vec<f64>,
    /// Point of a Jacobian evaluation, f there, and its FD perturbation.
    jy: Vec<f64>,
    fj: Vec<f64>,
    jz: Vec<f64>,
    t0: f64,
    y0: Vec<f64>,
    y1: Vec<f64>,
    h: f64,
    t1: f64,
    k0_valid: bool,
    accepted_pending: bool,
    eta: f64,
    fixed_tol: Option<Tolerances>,
    out: Vec<f64>,
    last_failure: (usize, f64),
}

/// Where J and W = I − dΔt J live.
#[derive(Debug)]
enum WSolve {
    /// J column-major n×n, W and its dense LU.
    Dense {
        jac: Vec<f64>,
        w: Vec<f64>,
        lu: DenseLu,
    },
    /// The Newton module's sparse-LU or CG store, driven through its
    /// linearize / factor / solve calls (its own stage iteration unused).
    Shared(Box<Newton>),
}

/// Why a stage's Newton iteration stopped without converging.
struct NewtonFailure {
    iters: usize,
    residual: f64,
}

/// A failed stage: Newton did not converge (the attempt is rejected and Δt
/// cut), or the set-up cannot work at any Δt (no sparse pattern, bad
/// pattern index), which ends the solve.
enum Failure {
    Newton(NewtonFailure),
    Fatal(OdeError),
}

impl From<NewtonFailure> for Failure {
    fn from(f: NewtonFailure) -> Self {
        Failure::Newton(f)
    }
}

/// A linearization that failed at this Δt (e.g. a non-finite J) rejects
/// the attempt like a Newton failure; a set-up error ends the solve.
fn classify(e: OdeError, newton: NewtonFailure) -> Failure {
    if e.may_pass_with_smaller_step() {
        Failure::Newton(newton)
    } else {
        Failure::Fatal(e)
    }
}

/// b ← W⁻¹b with W as last factored (c = dΔt); `false` if the solve failed.
fn solve_w<S: OdeSystem + ?Sized>(
    lin: &mut WSolve,
    sys: &S,
    t: f64,
    c: f64,
    b: &mut [f64],
    stats: &mut StepStats,
) -> bool {
    match lin {
        WSolve::Dense { lu, .. } => {
            let ok = lu.solve_vec(b).is_ok();
            stats.linear_solves += ok as u64;
            ok
        }
        WSolve::Shared(nw) => nw.solve_w(sys, t, c, b, stats).is_ok(),
    }
}

impl TrBdf2 {
    /// Workspace for a system of dimension `n`, with a dense J and LU.
    pub fn new(n: usize) -> Self {
        Self::build(
            n,
            WSolve::Dense {
                jac: vec![0.0; n * n],
                w: vec![0.0; n * n],
                lu: DenseLu::new(n),
            },
        )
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
        if linear == LinearChoice::DenseLu {
            return Ok(Self::new(n));
        }
        let params = NewtonParams {
            linear,
            ..NewtonParams::default()
        };
        Ok(Self::build(
            n,
            WSolve::Shared(Box::new(Newton::new(n, params)?)),
        ))
    }

    /// Name of the linear solver for W ("dense_lu", "sparse_lu", "cg").
    pub fn linear_solver_name(&self) -> &'static str {
        match &self.lin {
            WSolve::Dense { .. } => "dense_lu",
            WSolve::Shared(nw) => nw.linear_solver_name(),
        }
    }

    fn build(n: usize, lin: WSolve) -> Self {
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
        TrBdf2 {
            n,
            tableau,
            newton: NewtonConfig::default(),
            lin,
            jac_valid: false,
            jac_fresh: false,
            jac_stale: false,
            lu_dh: f64::NAN,
            f0: v(),
            f2: v(),
            f3: v(),
            z: v(),
            psi: v(),
            delta: v(),
            fz: v(),
            zbest: v(),
            zalt: v(),
            jy: v(),
            fj: v(),
            jz: v(),
            t0: f64::NAN,
            y0: v(),
            y1: v(),
            h: 0.0,
            t1: f64::NAN,
            k0_valid: false,
            accepted_pending: false,
            eta: 1.0,
            fixed_tol: Some(Tolerances::new(1e-10, 1e-12, n).expect("valid defaults")),
            out: v(),
            last_failure: (0, f64::NAN),
        }
    }

    /// The ESDIRK tableau (A, b, c, b̂).
    pub fn tableau(&self) -> &Tableau {
        &self.tableau
    }

    /// J at (t, `self.jy`), or at the step start (tₙ, yₙ) when `at_start`
    /// (whose f₀ the dense forward differences can reuse). Errors come from
    /// the shared stores only (set-up, non-finite values).
    fn evaluate_jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        at_start: bool,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let n = self.n;
        if at_start {
            self.jy.copy_from_slice(&self.y0);
        }
        self.lu_dh = f64::NAN;
        match &mut self.lin {
            WSolve::Dense { jac, .. } => {
                stats.jac_evals += 1;
                if !sys.jacobian(t, &self.jy, jac) {
                    if at_start {
                        self.fj.copy_from_slice(&self.f0);
                    } else {
                        sys.rhs(t, &self.jy, &mut self.fj);
                        stats.rhs_evals += 1;
                    }
                    self.jz.copy_from_slice(&self.jy);
                    for j in 0..n {
                        let yj = self.jy[j];
                        let dy = f64::EPSILON.sqrt() * yj.abs().max(1e-5);
                        self.jz[j] = yj + dy;
                        sys.rhs(t, &self.jz, &mut self.fz);
                        stats.rhs_evals += 1;
                        for i in 0..n {
                            jac[i + j * n] = (self.fz[i] - self.fj[i]) / dy;
                        }
                        self.jz[j] = yj;
                    }
                }
            }
            WSolve::Shared(nw) => nw.linearize_at(sys, self.t0, t, &self.jy, stats)?,
        }
        self.jac_valid = true;
        self.jac_fresh = true;
        self.jac_stale = false;
        Ok(())
    }

    fn factor<S: OdeSystem + ?Sized>(&mut self, sys: &S, dh: f64, stats: &mut StepStats) -> bool {
        let n = self.n;
        let ok = match &mut self.lin {
            WSolve::Dense { jac, w, lu } => {
                for j in 0..n {
                    for i in 0..n {
                        let id = if i == j { 1.0 } else { 0.0 };
                        w[i + j * n] = id - dh * jac[i + j * n];
                    }
                }
                stats.factorizations += 1;
                lu.factor_col_major(w).is_ok()
            }
            WSolve::Shared(nw) => nw.factor_w(sys, self.t0, dh, stats).is_ok(),
        };
        self.lu_dh = if ok { dh } else { f64::NAN };
        ok
    }

    /// Simplified Newton for z − dh f(tz, z) = ψ from the guess in `self.z`.
    /// On divergence or stalling, J is re-evaluated at the iterate with the
    /// smallest update so far, W refactored and the iteration resumed from
    /// there, at most [`NewtonConfig::max_refreshes`] times. `rate` gets the
    /// largest contraction rate of the run that converged.
    fn newton<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        tz: f64,
        dh: f64,
        tol: &Tolerances,
        stats: &mut StepStats,
        rate: &mut f64,
    ) -> Result<(), Failure> {
        self.zbest.copy_from_slice(&self.z);
        let mut eta = self.eta.max(f64::EPSILON).powf(0.8);
        let mut iters = 0;
        let mut refreshes = 0;
        let mut j_at_start = false;
        let mut alt_used = false;
        loop {
            let mut theta_max: f64 = 0.0;
            let mut moved = false;
            let r = self.iterate(
                sys,
                tz,
                dh,
                tol,
                stats,
                &mut eta,
                &mut theta_max,
                &mut iters,
                &mut moved,
            );
            match r {
                Ok(()) => {
                    self.eta = eta;
                    *rate = rate.max(theta_max);
                    return Ok(());
                }
                Err(residual) => {
                    let failure = NewtonFailure { iters, residual };
                    if refreshes >= self.newton.max_refreshes {
                        return Err(failure.into());
                    }
                    if j_at_start && !moved {
                        // Newton with J at its own start went nowhere (e.g.
                        // towards the wrong root of a quadratic rate law):
                        // start once from the other guess instead.
                        if alt_used {
                            return Err(failure.into());
                        }
                        alt_used = true;
                        self.zbest.copy_from_slice(&self.zalt);
                    }
                    refreshes += 1;
                    self.jy.copy_from_slice(&self.zbest);
                    if let Err(e) = self.evaluate_jacobian(sys, tz, false, stats) {
                        return Err(classify(e, failure));
                    }
                    if !self.factor(sys, dh, stats) {
                        return Err(failure.into());
                    }
                    self.z.copy_from_slice(&self.zbest);
                    j_at_start = true;
                    // The rate seen with the old W says nothing about the new
                    // one: demand a second iterate before trusting η.
                    eta = 1.0;
                }
            }
        }
    }

    /// One run of at most `max_iters` simplified Newton iterations with the
    /// current LU; keeps `self.zbest` = the iterate whose update was
    /// smallest. `Err` carries the last update's weighted norm.
    #[allow(clippy::too_many_arguments)]
    fn iterate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        tz: f64,
        dh: f64,
        tol: &Tolerances,
        stats: &mut StepStats,
        eta: &mut f64,
        theta_max: &mut f64,
        iters: &mut usize,
        moved: &mut bool,
    ) -> Result<(), f64> {
        let n = self.n;
        let mut prev = f64::NAN;
        let mut best = f64::INFINITY;
        for it in 1..=self.newton.max_iters {
            sys.rhs(tz, &self.z, &mut self.fz);
            stats.rhs_evals += 1;
            for i in 0..n {
                self.delta[i] = self.psi[i] + dh * self.fz[i] - self.z[i];
            }
            if !solve_w(&mut self.lin, sys, self.t0, dh, &mut self.delta, stats) {
                return Err(f64::NAN);
            }
            stats.newton_iters += 1;
            *iters += 1;
            let mut acc = 0.0;
            for i in 0..n {
                let r = self.delta[i] / tol.scale(i, self.y0[i], self.z[i] + self.delta[i]);
                acc += r * r;
            }
            let nrm = (acc / n.max(1) as f64).sqrt();
            if !nrm.is_finite() {
                return Err(nrm);
            }
            if nrm < best {
                // ‖Δ‖ estimates the distance of the iterate it starts from
                // to the solution: that iterate is the best linearization
                // point seen so far.
                best = nrm;
                self.zbest.copy_from_slice(&self.z);
                *moved = it > 1;
            }
            for i in 0..n {
                self.z[i] += self.delta[i];
            }
            if it > 1 {
                let theta = nrm / prev;
                *theta_max = theta_max.max(theta);
                if theta >= 1.0 {
                    return Err(nrm);
                }
                *eta = theta / (1.0 - theta);
            }
            if nrm == 0.0 || *eta * nrm <= self.newton.kappa {
                return Ok(());
            }
            // Hairer & Wanner's rule: at rate θ the remaining iterations
            // reduce the update at best to θ^left·‖Δ‖; if even that misses
            // κ, linearize anew now instead of spending them.
            let left = (self.newton.max_iters - it) as i32;
            if it > 1 && *eta * nrm * (nrm / prev).powi(left) > self.newton.kappa {
                return Err(nrm);
            }
            prev = nrm;
        }
        // Still contracting but not done: the last iterate is the best.
        self.zbest.copy_from_slice(&self.z);
        *moved = true;
        Err(prev)
    }

    /// Both stages of a step of size dt from (t0, y0); `Err` if a stage's
    /// Newton iteration fails even after re-linearizing where it is solved.
    fn stages<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        dt: f64,
        tol: &Tolerances,
        stats: &mut StepStats,
    ) -> Result<f64, Failure> {
        let n = self.n;
        let t = self.t0;
        let dh = D * dt;
        let singular = NewtonFailure {
            iters: 0,
            residual: f64::NAN,
        };
        let setup = |e| {
            classify(
                e,
                NewtonFailure {
                    iters: 0,
                    residual: f64::NAN,
                },
            )
        };
        if self.jac_stale || !self.jac_valid {
            self.evaluate_jacobian(sys, t, true, stats).map_err(setup)?;
        }
        // A fixed-step driver's Δt = tₖ₊₁ − tₖ varies by ≈ ε·t/Δt relative
        // (rounding of the grid points); W with dΔt off by that little is as
        // good a Newton matrix, so only a real change of Δt refactors (a
        // NaN lu_dh always does). 1e-10 covers t/Δt up to ~10⁶.
        let same_dh = (dh - self.lu_dh).abs() <= 1e-10 * dh;
        if !same_dh && !self.factor(sys, dh, stats) {
            if self.jac_fresh {
                return Err(singular.into());
            }
            self.evaluate_jacobian(sys, t, true, stats).map_err(setup)?;
            if !self.factor(sys, dh, stats) {
                return Err(singular.into());
            }
        }
        let mut rate: f64 = 0.0;
        for i in 0..n {
            self.psi[i] = self.y0[i] + dh * self.f0[i];
            self.z[i] = self.y0[i] + GAMMA * dt * self.f0[i];
        }
        self.zalt.copy_from_slice(&self.y0);
        self.newton(sys, t + GAMMA * dt, dh, tol, stats, &mut rate)?;
        for i in 0..n {
            self.f2[i] = (self.z[i] - self.psi[i]) / dh;
            self.zalt[i] = self.z[i];
            self.psi[i] = self.y0[i] + W * dt * (self.f0[i] + self.f2[i]);
            self.z[i] = self.psi[i] + dh * self.f2[i];
        }
        self.newton(sys, t + dt, dh, tol, stats, &mut rate)?;
        for i in 0..n {
            self.f3[i] = (self.z[i] - self.psi[i]) / dh;
        }
        self.y1.copy_from_slice(&self.z);
        Ok(rate)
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
        self.jac_fresh = false;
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
        if self.accepted_pending {
            self.accepted_pending = false;
            self.k0_valid = false;
            if t == self.t1 && y == self.y1.as_slice() {
                std::mem::swap(&mut self.y0, &mut self.y1);
                std::mem::swap(&mut self.f0, &mut self.f3);
                self.t0 = t;
                self.k0_valid = true;
                self.jac_fresh = false;
            }
        }
        if !(self.k0_valid && t == self.t0 && y == self.y0.as_slice()) {
            self.y0.copy_from_slice(y);
            self.t0 = t;
            sys.rhs(t, y, &mut self.f0);
            stats.rhs_evals += 1;
            self.k0_valid = true;
            self.jac_fresh = false;
        }
        self.h = dt;
        let rate = match self.stages(sys, dt, tol, &mut stats) {
            Ok(r) => r,
            Err(Failure::Newton(e)) => {
                self.last_failure = (e.iters, e.residual);
                return Ok(Attempt {
                    err: f64::INFINITY,
                    stats,
                });
            }
            Err(Failure::Fatal(e)) => return Err(e),
        };
        if rate > self.newton.refresh_rate {
            self.jac_stale = true;
        }
        // e = Δt Σ (b − b̂)ᵢ fᵢ, with b − b̂ = ((4w−1)/3, −1/3, 2d/3).
        let (e0, e2, e3) = ((4.0 * W - 1.0) / 3.0, -1.0 / 3.0, 2.0 * D / 3.0);
        for i in 0..self.n {
            self.delta[i] = dt * (e0 * self.f0[i] + e2 * self.f2[i] + e3 * self.f3[i]);
        }
        // A failed filter solve (CG not converging) rejects the step.
        let filtered = solve_w(
            &mut self.lin,
            sys,
            t,
            self.lu_dh,
            &mut self.delta,
            &mut stats,
        );
        let err = if filtered {
            tol.norm(&self.delta, &self.y0, &self.y1)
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
        self.t1 = self.t0 + self.h;
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        hermite_cubic(theta, self.h, &self.y0, &self.f0, &self.y1, &self.f3, out);
    }

    fn reset(&mut self) {
        self.k0_valid = false;
        self.accepted_pending = false;
        self.jac_valid = false;
        self.lu_dh = f64::NAN;
        self.eta = 1.0;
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
        let a = AdaptiveStepper::<S>::attempt(self, sys, t, dt, y, &mut y_new, &tol);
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
