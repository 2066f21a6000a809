//! The Rosenbrock stepper: linearly implicit stages on the one implicit
//! core's Jacobian and W = I − hγJ.

use num_complex::Complex64;

use super::tableau::RosenbrockTableau;
use crate::adaptive::{AdaptiveStepper, Attempt, Tolerances, hermite_cubic};
use crate::error::{check_dim, check_dt};
use crate::nonlinear::{
    FdScheme, LinearChoice, Linearity, Newton, NewtonParams, OdeStage, StageFunction,
    fd_time_derivative,
};
use crate::stepper::{Method, StabilityProperties, StepStats, Stepper};
use crate::{OdeError, OdeSystem};

/// A Rosenbrock (linearly implicit Runge–Kutta) method driven by a
/// [`RosenbrockTableau`]: `rodas5p` (order 5) and `rodas4` (order 4), both
/// L-stable and stiffly accurate, are its catalog constructors (Hairer & Wanner, *Solving
/// ODEs II*, §IV.7; the lecture's "some applications only use one
/// linearize and solve cycle", made high order).
///
/// A step from (tₙ, yₙ) of size h evaluates J = ∂f/∂y(tₙ, yₙ) and the time
/// derivative f_t, factors W = I − hγJ once, and solves every stage with it:
///
/// W uᵢ = hγ (f(tₙ + αᵢh, yₙ + Σⱼaᵢⱼuⱼ) + Σⱼ(Cᵢⱼ/h)uⱼ + γᵢh f_t),
/// yₙ₊₁ = yₙ + Σ mᵢuᵢ,
///
/// no Newton iteration and no convergence test: s linear solves per step.
/// The error estimate is yₙ₊₁ − ŷₙ₊₁ = Σ(mᵢ − m̂ᵢ)uᵢ in the weighted RMS
/// norm; the controller exponent is 1/(p̂ + 1).
///
/// **The Jacobian must be f′(yₙ) for the order**: J comes from the system
/// ([`OdeSystem::jacobian`], sparse values or products) or, without one,
/// from the core's finite-difference Jacobian, re-evaluated at every step
/// (a rejected attempt from the same point keeps it and refactors W only).
/// An approximate J = f′ + E makes the method a W-method with a
/// perturbation: the error gains terms of size ‖E‖h^(q+1) with q the W-order
/// ([`RosenbrockTableau::w_order`]: 2 for Rodas5P, 1 for Rodas4), which
/// the error estimate sees and the controller answers with small steps.
/// Forward differences (‖E‖ ≈ √ε relative) made Rodas5P take 7 times the
/// analytic steps on Robertson to 10¹¹ at rtol 10⁻⁸ and 18 times at 10⁻¹⁰;
/// so the dense store uses central differences (ε^(2/3), exact up to
/// rounding for quadratic f such as mass-action kinetics, 2n evaluations
/// per step), which brought the step counts back to the analytic ones on
/// HIRES, Robertson, Van der Pol μ = 1000 and the Oregonator (within 1 %,
/// `tests/rosenbrock.rs`). The sparse (coloured) and matrix-free
/// differences are forward only. No W-method variant with a kept J is
/// offered: Rodas5P would be an order-2 method. f_t comes from
/// [`fd_time_derivative`]: one evaluation per step for an autonomous
/// system (which it detects), two (a central difference) otherwise.
///
/// Linear algebra: [`Rosenbrock::with_linear`] takes dense LU (default),
/// sparse LU on the system's pattern, or CG (W must be SPD). A system with
/// [`OdeSystem::is_linear`] gets J once per solve. Dense output: the
/// tableau's own (Rodas5P order 4, Rodas4 order 3, from the stages), cubic
/// Hermite for tableaus without one
/// (its f(tₙ₊₁, yₙ₊₁) is the next step's first stage, so it costs nothing
/// extra when the solve continues). All storage is allocated in the
/// constructor (the sparse and CG stores at the first step); steps do not
/// allocate.
///
/// ```
/// use ode::rosenbrock::Rosenbrock;
/// use ode::{Method, OdeSystem, Stepper};
/// // y' = −1000 (y − cos t): stiff, smooth solution ≈ cos t.
/// struct Stiff;
/// impl OdeSystem for Stiff {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) { d[0] = -1000.0 * (y[0] - t.cos()); }
/// }
/// let mut m = Rosenbrock::rodas5p(1);
/// assert_eq!((m.id(), m.order()), ("rodas5p", 5));
/// let mut y = [1.0];
/// for k in 0..10 {
///     m.step(&Stiff, k as f64 * 0.1, 0.1, &mut y).unwrap();
/// }
/// // Past the layer the solution is cos t + sin t/1000 + O(10⁻⁶).
/// assert!((y[0] - (1f64.cos() + 1f64.sin() / 1000.0)).abs() < 1e-5);
/// ```
#[derive(Debug)]
pub struct Rosenbrock {
    tab: RosenbrockTableau,
    n: usize,
    core: Newton,
    /// uᵢ, stage-major.
    u: Vec<f64>,
    /// f(t₀, y₀), evaluated there.
    f0: Vec<f64>,
    f0_valid: bool,
    /// f(t₁, y₁) for the Hermite dense output (and the next f₀).
    f1: Vec<f64>,
    f1_valid: bool,
    ft: Vec<f64>,
    arg: Vec<f64>,
    fi: Vec<f64>,
    rhs: Vec<f64>,
    err: Vec<f64>,
    y0: Vec<f64>,
    y1: Vec<f64>,
    t0: f64,
    h: f64,
    /// J and f_t were evaluated at (t₀, y₀).
    jac_here: bool,
    /// Stage i has the argument and time of stage i − 1: reuse its f.
    same_as_prev: Vec<bool>,
    /// aᵢⱼ and γCᵢⱼ, row-major s×s.
    coef_a: Vec<f64>,
    coef_gc: Vec<f64>,
    /// The dense-output coefficients kⱼ = ΣᵢHⱼᵢuᵢ, row-major.
    dense_k: Vec<f64>,
    dense_ready: bool,
    accepted: bool,
    typical: Vec<f64>,
    fixed_tol: Option<Tolerances>,
}

/// Why a step could not be computed.
enum Failure {
    /// At the step's start (f, J or f_t there): no smaller step helps.
    Start(OdeError),
    /// In the stages (singular W, non-finite stage): a smaller step may.
    Stage(OdeError),
}

impl Rosenbrock {
    /// A stepper for dimension `n` running `tableau`, with the given linear
    /// solver for W and central differences for J where the system has none
    /// (errors: invalid CG parameters).
    pub fn with_linear(
        tableau: RosenbrockTableau,
        n: usize,
        linear: LinearChoice,
    ) -> Result<Self, OdeError> {
        Self::with_params(
            tableau,
            n,
            NewtonParams {
                linear,
                // The order needs J = f′: central differences (error
                // ε^(2/3), exact for quadratic f) where the system has no
                // Jacobian; see the type's docs for the measured reason.
                fd: FdScheme::Central,
                ..NewtonParams::default()
            },
        )
    }

    /// A stepper with the core's parameters given in full: of them a
    /// Rosenbrock step uses the linear solver and the difference scheme
    /// ([`FdScheme::Forward`] saves n evaluations per step at the cost
    /// described in the type's docs). Errors: invalid parameters.
    pub fn with_params(
        tableau: RosenbrockTableau,
        n: usize,
        params: NewtonParams,
    ) -> Result<Self, OdeError> {
        let s = tableau.stages();
        let core = Newton::new(n, params)?;
        let same_as_prev = (0..s)
            .map(|i| {
                i > 1
                    && tableau.nodes()[i] == tableau.nodes()[i - 1]
                    && (0..i).all(|j| tableau.a(i, j) == tableau.a(i - 1, j))
            })
            .collect();
        let rows = tableau.dense_rows().len();
        let v = || vec![0.0; n];
        Ok(Rosenbrock {
            n,
            core,
            u: vec![0.0; s * n],
            f0: v(),
            f0_valid: false,
            f1: if rows == 0 { v() } else { Vec::new() },
            f1_valid: false,
            ft: v(),
            arg: v(),
            fi: v(),
            rhs: v(),
            err: v(),
            y0: v(),
            y1: v(),
            t0: f64::NAN,
            h: 0.0,
            jac_here: false,
            same_as_prev,
            coef_a: (0..s * s).map(|k| tableau.a(k / s, k % s)).collect(),
            coef_gc: (0..s * s)
                .map(|k| tableau.gamma() * tableau.c(k / s, k % s))
                .collect(),
            dense_k: vec![0.0; rows * n],
            dense_ready: false,
            accepted: false,
            typical: v(),
            fixed_tol: Some(Tolerances::new(1e-10, 1e-12, n).expect("valid defaults")),
            tab: tableau,
        })
    }

    /// A stepper with dense LU (panics only for an invalid built-in
    /// configuration, which the tests rule out).
    pub fn new(tableau: RosenbrockTableau, n: usize) -> Self {
        Self::with_linear(tableau, n, LinearChoice::DenseLu).expect("dense LU needs no parameters")
    }

    /// `rodas5p` ([`super::rodas5p`]) with dense LU.
    pub fn rodas5p(n: usize) -> Self {
        Self::new(super::rodas5p(), n)
    }

    /// `rodas4` ([`super::rodas4`]) with dense LU.
    pub fn rodas4(n: usize) -> Self {
        Self::new(super::rodas4(), n)
    }

    /// ROS3P ([`super::ros3p`]) with dense LU (not in the catalog).
    pub fn ros3p(n: usize) -> Self {
        Self::new(super::ros3p(), n)
    }

    /// The tableau.
    pub fn tableau(&self) -> &RosenbrockTableau {
        &self.tab
    }

    /// Name of the linear solver for W ("dense_lu", "sparse_lu", "cg").
    pub fn linear_solver_name(&self) -> &'static str {
        self.core.linear_solver_name()
    }

    /// One step's stages from (t, y) of size dt into `self.y1` and the error
    /// vector into `self.err`.
    fn compute<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        tol: &Tolerances,
        stats: &mut StepStats,
    ) -> Result<(), Failure> {
        self.start(sys, t, y, tol, stats).map_err(Failure::Start)?;
        self.stages(sys, t, dt, stats).map_err(Failure::Stage)
    }

    /// f, J and f_t at (t, y), unless they are there from a rejected
    /// attempt.
    fn start<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        tol: &Tolerances,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let new_point = !(self.f0_valid && t == self.t0 && y == self.y0.as_slice());
        if new_point {
            if self.f1_valid && self.accepted && t == self.t0 + self.h && y == self.y1.as_slice() {
                // The Hermite derivative at the end of the last step is f
                // evaluated at this very point.
                std::mem::swap(&mut self.f0, &mut self.f1);
            } else {
                sys.rhs(t, y, &mut self.f0);
                stats.rhs_evals += 1;
            }
            self.y0.copy_from_slice(y);
            self.t0 = t;
            self.f0_valid = true;
            self.jac_here = false;
            if let Some(i) = self.f0.iter().position(|v| !v.is_finite()) {
                self.f0_valid = false;
                return Err(OdeError::NonFinite {
                    t,
                    index: i,
                    value: self.f0[i],
                });
            }
        }
        self.f1_valid = false;
        self.accepted = false;
        self.dense_ready = false;
        let g0 = OdeStage { sys, t };
        if !self.jac_here {
            for (i, s) in self.typical.iter_mut().enumerate() {
                let (rt, at) = (tol.rtol(i), tol.atol(i));
                *s = if rt > 0.0 && at > 0.0 { at / rt } else { 1.0 };
            }
            self.core.set_typical(&self.typical);
            self.core.begin_step();
            // A constant J (f = Ay + b(t)) is evaluated once per solve.
            let constant = g0.linearity() == Linearity::Constant;
            if !constant || self.core.needs_jacobian() {
                self.core
                    .linearize(&g0, &self.y0, Some(&self.f0), t, stats)?;
            }
            stats.rhs_evals +=
                fd_time_derivative(sys, t, &self.y0, &self.f0, &mut self.ft, &mut self.fi)?;
            self.jac_here = true;
        }
        Ok(())
    }

    /// The stages from the start prepared by [`start`](Self::start).
    fn stages<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let n = self.n;
        self.h = dt;
        let g0 = OdeStage { sys, t };
        let gamma = self.tab.gamma();
        let c = dt * gamma;
        if !self.core.is_factored_for(c, 0.0) {
            self.core.factor(&g0, c, t, stats)?;
        }
        let s = self.tab.stages();
        for i in 0..s {
            let tau = t + self.tab.nodes()[i] * dt;
            // One pass over the components for both sums of the stage,
            // Σⱼ aᵢⱼuⱼ (its argument) and Σⱼ γCᵢⱼuⱼ (c·ΣCᵢⱼuⱼ/h with
            // c = hγ): for the small systems of the stiff test set the
            // per-(i, j) loop set-up cost more than the arithmetic.
            let ar = &self.coef_a[i * s..i * s + i];
            let cr = &self.coef_gc[i * s..i * s + i];
            let done = &self.u[..i * n];
            for p in 0..n {
                let (mut sa, mut sc) = (0.0, 0.0);
                for j in 0..i {
                    let uj = done[j * n + p];
                    sa += ar[j] * uj;
                    sc += cr[j] * uj;
                }
                self.arg[p] = self.y0[p] + sa;
                self.rhs[p] = sc;
            }
            if i == 0 {
                self.fi.copy_from_slice(&self.f0);
            } else if !self.same_as_prev[i] {
                sys.rhs(tau, &self.arg, &mut self.fi);
                stats.rhs_evals += 1;
                if let Some(k) = self.fi.iter().position(|v| !v.is_finite()) {
                    return Err(OdeError::NonFinite {
                        t: tau,
                        index: k,
                        value: self.fi[k],
                    });
                }
            }
            let gt = self.tab.time_coefficients()[i] * dt;
            for ((r, f), ft) in self.rhs.iter_mut().zip(&self.fi).zip(&self.ft) {
                *r += c * (f + gt * ft);
            }
            let g = OdeStage { sys, t: tau };
            self.core.solve_w(&g, c, &mut self.rhs, t, stats)?;
            self.u[i * n..(i + 1) * n].copy_from_slice(&self.rhs);
        }
        let (m, e) = (self.tab.m(), self.tab.error_weights());
        for p in 0..n {
            let (mut sy, mut se) = (0.0, 0.0);
            for q in 0..s {
                let u = self.u[q * n + p];
                sy += m[q] * u;
                se += e[q] * u;
            }
            self.y1[p] = self.y0[p] + sy;
            self.err[p] = se;
        }
        if let Some(k) = self.y1.iter().position(|v| !v.is_finite()) {
            return Err(OdeError::NonFinite {
                t: t + dt,
                index: k,
                value: self.y1[k],
            });
        }
        Ok(())
    }
}

impl Method for Rosenbrock {
    fn id(&self) -> &str {
        self.tab.id()
    }
    fn order(&self) -> u32 {
        self.tab.order()
    }
    fn is_implicit(&self) -> bool {
        true
    }
    fn stability(&self, z: Complex64) -> Option<Complex64> {
        self.tab.stability(z)
    }
    fn stability_properties(&self) -> Option<StabilityProperties> {
        Some(self.tab.stability_properties())
    }
}

impl<S: OdeSystem + ?Sized> AdaptiveStepper<S> for Rosenbrock {
    fn error_order(&self) -> u32 {
        self.tab.embedded_order() + 1
    }
    fn dense_order(&self) -> u32 {
        self.tab.dense_order()
    }
    fn dim(&self) -> usize {
        self.n
    }

    fn seed_derivative(&mut self, t: f64, y: &[f64], f: &[f64]) {
        self.t0 = t;
        self.y0.copy_from_slice(y);
        self.f0.copy_from_slice(f);
        self.f0_valid = f.iter().all(|v| v.is_finite());
        self.jac_here = false;
        self.accepted = false;
        self.f1_valid = false;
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
        match self.compute(sys, t, dt, y, tol, &mut stats) {
            Ok(()) => {}
            Err(Failure::Stage(e)) if e.may_pass_with_smaller_step() => {
                return Ok(Attempt {
                    err: f64::INFINITY,
                    stats,
                });
            }
            Err(Failure::Start(e) | Failure::Stage(e)) => return Err(e),
        }
        let err = tol.norm(&self.err, &self.y0, &self.y1);
        y_new.copy_from_slice(&self.y1);
        Ok(Attempt {
            err: if err.is_finite() { err } else { f64::INFINITY },
            stats,
        })
    }

    fn accept(&mut self) {
        self.accepted = true;
    }

    fn prepare_dense(&mut self, sys: &S) -> StepStats {
        let mut st = StepStats::default();
        if self.dense_ready || !self.accepted {
            return st;
        }
        let n = self.n;
        let rows = self.tab.dense_rows();
        if rows.is_empty() {
            sys.rhs(self.t0 + self.h, &self.y1, &mut self.f1);
            st.rhs_evals += 1;
            self.f1_valid = self.f1.iter().all(|v| v.is_finite());
        } else {
            self.dense_k.fill(0.0);
            for (r, row) in rows.iter().enumerate() {
                let k = &mut self.dense_k[r * n..(r + 1) * n];
                for (i, &hri) in row.iter().enumerate() {
                    if hri != 0.0 {
                        for (kv, u) in k.iter_mut().zip(&self.u[i * n..(i + 1) * n]) {
                            *kv += hri * u;
                        }
                    }
                }
            }
        }
        self.dense_ready = true;
        st
    }

    #[allow(clippy::needless_range_loop)] // component i of four arrays
    fn dense(&self, theta: f64, out: &mut [f64]) {
        let n = self.n;
        let rows = self.tab.dense_rows().len();
        if rows == 0 {
            hermite_cubic(theta, self.h, &self.y0, &self.f0, &self.y1, &self.f1, out);
            return;
        }
        // y(θ) = (1−θ)y₀ + θ(y₁ + (1−θ)(k₁ + θ(k₂ + θ(k₃ + …)))), Horner.
        let th1 = 1.0 - theta;
        for i in 0..n {
            let mut acc = self.dense_k[(rows - 1) * n + i];
            for r in (0..rows - 1).rev() {
                acc = self.dense_k[r * n + i] + theta * acc;
            }
            out[i] = th1 * self.y0[i] + theta * (self.y1[i] + th1 * acc);
        }
    }

    fn reset(&mut self) {
        self.core.reset();
        self.f0_valid = false;
        self.f1_valid = false;
        self.jac_here = false;
        self.accepted = false;
        self.dense_ready = false;
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for Rosenbrock {
    /// One fixed step (no tolerance enters a Rosenbrock step except the
    /// difference increments, which use atol/rtol = 10⁻²); any failure
    /// (singular W, non-finite f) is the error.
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        check_dt(dt)?;
        check_dim("y", self.n, y.len())?;
        check_dim("system", self.n, sys.dim())?;
        let mut stats = StepStats::default();
        // A fixed step is always at a point of its own: f and J there are
        // evaluated there, never taken from an earlier call (which may have
        // been another system at the same (t, y)).
        self.f0_valid = false;
        // Moving the tolerances out (and back) lets `compute` borrow self.
        let tol = self
            .fixed_tol
            .take()
            .expect("fixed-step tolerances present");
        let r = self.compute(sys, t, dt, y, &tol, &mut stats);
        self.fixed_tol = Some(tol);
        if let Err(Failure::Start(e) | Failure::Stage(e)) = r {
            return Err(e);
        }
        self.accepted = true;
        y.copy_from_slice(&self.y1);
        Ok(stats)
    }

    fn reset(&mut self) {
        AdaptiveStepper::<S>::reset(self);
    }
}
