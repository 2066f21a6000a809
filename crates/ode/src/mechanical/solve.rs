//! The implicit equation of the second-order schemes, on the crate's one
//! Newton ([`crate::nonlinear::Newton`]).
//!
//! Every implicit mechanical scheme here solves one residual form,
//!
//! s·M (u − ψ) = c·F(t, x₀ + cₓu, v₀ + c_v u),  u = 0 on kinematic degrees of freedom,
//!
//! ([`MechResidual`]) for an acceleration-like unknown u. Newmark solves it
//! for u = aₙ₊₁ with (cₓ, c_v) = (βΔt², γΔt), s = c = 1, ψ = 0; the
//! lecture's half-steps (slide "Implicit Solve") for u = (vₙ₊½ − vₙ)/(Δt/2)
//! with (cₓ, c_v) = (0, Δt/2); an α-scheme weights M and F differently and
//! carries the old acceleration in ψ. It is a stage equation
//! D (u − ψ) = c·g(u) with D = sM and g(u) = F(t, x₀ + cₓu, v₀ + c_v u), so
//! Newton's matrix is W = sM − c(cₓ∂F/∂x + c_v∂F/∂v): SPD for springs and
//! damping (∂F/∂x and ∂F/∂v symmetric negative semidefinite) at small
//! enough steps, hence solved by Jacobi-preconditioned CG matrix-free
//! through [`MechanicalSystem::force_dx`] / [`MechanicalSystem::force_dv`]
//! (one difference of F along the direction when they are absent), or by
//! sparse LU on the assembled Jacobians.

use std::cell::RefCell;

use super::MechanicalSystem;
use crate::OdeError;
use crate::linear::CgParams;
use crate::nonlinear::{Convergence, LinearChoice, Linearity, Newton, NewtonParams, StageFunction};
use crate::stepper::StepStats;

/// Tolerances of the implicit solves, shared by [`super::Newmark`] and
/// [`super::LectureNewmark`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitOptions {
    /// Newton has converged when its estimated remaining error in u moves
    /// x and v (by cₓδu, c_vδu) by at most `newton_rtol` of their size (plus
    /// `newton_atol`), in the RMS norm over the degrees of freedom. Default
    /// 1e-10.
    pub newton_rtol: f64,
    /// Absolute part of the Newton test (units of x and v). Default 1e-150:
    /// only a floor below which CG's squared norms would underflow, so the
    /// test is relative at every physically meaningful scale.
    pub newton_atol: f64,
    /// Newton iteration cap. Default 20.
    pub newton_max_iters: usize,
    /// CG relative residual tolerance for each Newton increment. Default 1e-10.
    pub cg_rel_tol: f64,
    /// CG iteration cap per solve. Default 10 000.
    pub cg_max_iters: usize,
}

impl Default for ImplicitOptions {
    fn default() -> Self {
        ImplicitOptions {
            newton_rtol: 1e-10,
            newton_atol: 1e-150,
            newton_max_iters: 20,
            cg_rel_tol: 1e-10,
            cg_max_iters: 10_000,
        }
    }
}

impl ImplicitOptions {
    pub(crate) fn validate(&self) -> Result<(), OdeError> {
        let pos = |name, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(OdeError::InvalidOption {
                    name,
                    value: v.to_string(),
                    allowed: "finite and ≥ 0",
                })
            }
        };
        pos("newton_rtol", self.newton_rtol)?;
        pos("newton_atol", self.newton_atol)?;
        pos("cg_rel_tol", self.cg_rel_tol)?;
        if self.newton_max_iters == 0 || self.cg_max_iters == 0 {
            return Err(OdeError::InvalidOption {
                name: "newton_max_iters / cg_max_iters",
                value: "0".into(),
                allowed: "at least 1",
            });
        }
        Ok(())
    }
}

/// The residual form s·M (u − ψ) = c·F(t, x₀ + cₓu, v₀ + c_v u) of an
/// implicit second-order scheme (module docs), with u = 0 on kinematic
/// degrees of freedom. A new scheme is one of these per implicit solve.
#[derive(Debug, Clone, Copy)]
pub struct MechResidual<'a> {
    /// Time at which F is evaluated.
    pub t: f64,
    /// Predicted positions x₀.
    pub x0: &'a [f64],
    /// Predicted velocities v₀.
    pub v0: &'a [f64],
    /// ∂x/∂u.
    pub cx: f64,
    /// ∂v/∂u.
    pub cv: f64,
    /// ψ, or `None` for 0.
    pub psi: Option<&'a [f64]>,
    /// s, the weight of the inertia term (1 for Newmark).
    pub mass_scale: f64,
    /// c, the weight of the force (1 for Newmark).
    pub force_scale: f64,
}

/// g(u) = F(t, x₀ + cₓu, v₀ + c_v u) on free degrees of freedom, 0 on
/// kinematic ones, as a stage function with D = sM.
struct MechStage<'a, M: ?Sized> {
    sys: &'a M,
    r: &'a MechResidual<'a>,
    mass: &'a [f64],
    linear: bool,
    xt: &'a RefCell<Vec<f64>>,
    vt: &'a RefCell<Vec<f64>>,
    tmp: &'a RefCell<Vec<f64>>,
    cvals: &'a RefCell<Vec<f64>>,
    pattern: &'a [(usize, usize)],
}

impl<M: MechanicalSystem + ?Sized> MechStage<'_, M> {
    /// x̃ = x₀ + cₓu, ṽ = v₀ + c_v u into the scratch.
    fn point(&self, u: &[f64]) {
        let (mut x, mut v) = (self.xt.borrow_mut(), self.vt.borrow_mut());
        let (cx, cv) = (self.r.cx, self.r.cv);
        for i in 0..u.len() {
            x[i] = self.r.x0[i] + cx * u[i];
            v[i] = self.r.v0[i] + cv * u[i];
        }
    }
    fn zero_kinematic(&self, out: &mut [f64]) {
        for (o, w) in out.iter_mut().zip(self.sys.inv_mass()) {
            if *w == 0.0 {
                *o = 0.0;
            }
        }
    }
    fn uses_v(&self) -> bool {
        self.r.cv != 0.0 && self.sys.velocity_dependent()
    }
}

impl<M: MechanicalSystem + ?Sized> StageFunction for MechStage<'_, M> {
    fn dim(&self) -> usize {
        self.mass.len()
    }
    fn eval(&self, u: &[f64], out: &mut [f64]) {
        self.point(u);
        self.sys
            .force(self.r.t, &self.xt.borrow(), &self.vt.borrow(), out);
        self.zero_kinematic(out);
    }
    fn jvp(&self, u: &[f64], d: &[f64], out: &mut [f64]) -> bool {
        self.point(u);
        let (x, v) = (self.xt.borrow(), self.vt.borrow());
        let mut tmp = self.tmp.borrow_mut();
        out.fill(0.0);
        if self.r.cx != 0.0 {
            if !self.sys.force_dx(self.r.t, &x, &v, d, &mut tmp) {
                return false;
            }
            for (o, k) in out.iter_mut().zip(tmp.iter()) {
                *o += self.r.cx * k;
            }
        }
        // ∂F/∂v = 0 for velocity-independent forces: no operator needed.
        if self.uses_v() {
            if !self.sys.force_dv(self.r.t, &x, &v, d, &mut tmp) {
                return false;
            }
            for (o, c) in out.iter_mut().zip(tmp.iter()) {
                *o += self.r.cv * c;
            }
        }
        self.zero_kinematic(out);
        true
    }
    fn diagonal(&self, u: &[f64], out: &mut [f64]) -> bool {
        self.point(u);
        let (x, v) = (self.xt.borrow(), self.vt.borrow());
        let mut tmp = self.tmp.borrow_mut();
        out.fill(0.0);
        if self.r.cx != 0.0 {
            if !self.sys.force_dx_diagonal(self.r.t, &x, &v, &mut tmp) {
                return false;
            }
            for (o, k) in out.iter_mut().zip(tmp.iter()) {
                *o += self.r.cx * k;
            }
        }
        if self.uses_v() {
            if !self.sys.force_dv_diagonal(self.r.t, &x, &v, &mut tmp) {
                return false;
            }
            for (o, c) in out.iter_mut().zip(tmp.iter()) {
                *o += self.r.cv * c;
            }
        }
        self.zero_kinematic(out);
        true
    }
    /// Only for sparse LU: CG runs matrix-free at the current iterate,
    /// storing nothing (a cloth of 10⁴ nodes pays no sparse Jacobian).
    fn pattern(&self) -> Option<Vec<(usize, usize)>> {
        (!self.pattern.is_empty()).then(|| self.pattern.to_vec())
    }
    fn sparse_values(&self, u: &[f64], values: &mut [f64]) -> bool {
        self.point(u);
        let (x, v) = (self.xt.borrow(), self.vt.borrow());
        let t = self.r.t;
        values.fill(0.0);
        if self.r.cx != 0.0 && !self.sys.force_dx_values(t, &x, &v, values) {
            return false;
        }
        for k in values.iter_mut() {
            *k *= self.r.cx;
        }
        if self.uses_v() {
            let mut c = self.cvals.borrow_mut();
            if c.len() != values.len() {
                // Sized once, at the first sparse linearization.
                c.resize(values.len(), 0.0);
            }
            c.fill(0.0);
            if !self.sys.force_dv_values(t, &x, &v, &mut c) {
                return false;
            }
            for (k, cv) in values.iter_mut().zip(c.iter()) {
                *k += self.r.cv * cv;
            }
        }
        // Kinematic rows and columns drop out: W is D there.
        let w = self.sys.inv_mass();
        for (k, &(i, j)) in values.iter_mut().zip(self.pattern) {
            if w[i] == 0.0 || w[j] == 0.0 {
                *k = 0.0;
            }
        }
        true
    }
    fn mass(&self) -> Option<&[f64]> {
        Some(self.mass)
    }
    fn linearity(&self) -> Linearity {
        if self.linear {
            Linearity::Affine
        } else {
            Linearity::Nonlinear
        }
    }
}

/// The implicit solver of the second-order schemes: [`MechResidual`] on the
/// shared Newton (matrix-free CG by default, sparse LU on request).
#[derive(Debug)]
pub struct ImplicitSolver {
    pub(crate) opts: ImplicitOptions,
    core: Newton,
    /// D = sM (1 on kinematic degrees of freedom).
    mass: Vec<f64>,
    scale: Vec<f64>,
    typical: Vec<f64>,
    zero: Vec<f64>,
    xt: RefCell<Vec<f64>>,
    vt: RefCell<Vec<f64>>,
    tmp: RefCell<Vec<f64>>,
    cvals: RefCell<Vec<f64>>,
    /// The force Jacobians' pattern (sparse LU only).
    pattern: Vec<(usize, usize)>,
    /// (cₓ, c_v, s, c) of the kept Jacobian: W depends on them.
    shape: [f64; 4],
}

impl ImplicitSolver {
    /// A solver for `n` degrees of freedom with matrix-free CG.
    pub fn new(n: usize, opts: ImplicitOptions) -> Self {
        let cg = CgParams {
            rel_tol: opts.cg_rel_tol,
            max_iters: opts.cg_max_iters,
            ..CgParams::default()
        };
        Self::with_linear(n, opts, LinearChoice::Cg(cg))
    }

    fn with_linear(n: usize, opts: ImplicitOptions, linear: LinearChoice) -> Self {
        let params = NewtonParams {
            linear,
            max_iters: opts.newton_max_iters,
            ..NewtonParams::default()
        };
        let v = || vec![0.0; n];
        ImplicitSolver {
            opts,
            core: Newton::new(n, params).expect("valid Newton parameters"),
            mass: v(),
            scale: v(),
            typical: v(),
            zero: v(),
            xt: RefCell::new(v()),
            vt: RefCell::new(v()),
            tmp: RefCell::new(v()),
            cvals: RefCell::new(Vec::new()),
            pattern: Vec::new(),
            shape: [f64::NAN; 4],
        }
    }

    /// Like [`new`](Self::new), but Newton's matrix is assembled from the
    /// system's sparse force Jacobians and factored by sparse LU (any
    /// non-singular W, SPD or not). Errors: [`OdeError::Unsupported`] if the
    /// system has no pattern.
    pub fn with_sparse_lu<M: MechanicalSystem + ?Sized>(
        sys: &M,
        opts: ImplicitOptions,
        method: &str,
    ) -> Result<Self, OdeError> {
        let Some(pattern) = sys.force_jacobian_pattern() else {
            return Err(OdeError::Unsupported {
                method: method.to_string(),
                reason: "sparse LU needs MechanicalSystem::force_jacobian_pattern".into(),
            });
        };
        let mut s = Self::with_linear(sys.dof(), opts, LinearChoice::SparseLu);
        s.cvals = RefCell::new(vec![0.0; pattern.len()]);
        s.pattern = pattern;
        Ok(s)
    }

    /// Forget the kept Jacobian and the Newton rate memory, so a run after a
    /// reset repeats a fresh run bit for bit.
    pub fn reset(&mut self) {
        self.core.reset();
        self.shape = [f64::NAN; 4];
    }

    /// Solve M u = F(t, x₀ + cₓu, v₀ + c_v u) for `u` (Newmark's form: ψ = 0,
    /// s = c = 1); see [`solve_residual`](Self::solve_residual).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve<M: MechanicalSystem + ?Sized>(
        &mut self,
        sys: &M,
        t: f64,
        x0: &[f64],
        v0: &[f64],
        cx: f64,
        cv: f64,
        linear: bool,
        u: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        let r = MechResidual {
            t,
            x0,
            v0,
            cx,
            cv,
            psi: None,
            mass_scale: 1.0,
            force_scale: 1.0,
        };
        self.solve_residual(sys, &r, linear, u)
    }

    /// Solve the residual form for `u` (initial guess in, solution out;
    /// kinematic entries are set to 0). With `linear` (F affine in u, e.g.
    /// cₓ = 0 and F affine in v) one Newton step with analytic operators is
    /// exact and the convergence check is skipped. Errors carry the time
    /// `r.t`.
    pub fn solve_residual<M: MechanicalSystem + ?Sized>(
        &mut self,
        sys: &M,
        r: &MechResidual<'_>,
        linear: bool,
        u: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        let w = sys.inv_mass();
        for (ui, &wi) in u.iter_mut().zip(w) {
            if wi == 0.0 {
                *ui = 0.0;
            }
        }
        let mut stats_extra_eval = false;
        let shape = [r.cx, r.cv, r.mass_scale, r.force_scale];
        if shape != self.shape {
            // W = sM − c(cₓK + c_vC) changed with Δt: a kept J no longer fits.
            self.core.reset();
            self.shape = shape;
        }
        for (m, &wi) in self.mass.iter_mut().zip(w) {
            *m = if wi == 0.0 { 1.0 } else { r.mass_scale / wi };
        }
        // The unknown's tolerance: the change of x (by cₓδu) and of v (by
        // c_vδu) within rtol of the state's size. The residual of a stiff
        // network has a round-off floor ~ ω²_max·ε·|x| (positions known to
        // ε), so a test on x and v, not on the residual, is what a
        // converged state can meet.
        //
        // The sizes come from the predicted state and the guess. Where one
        // of them is 0 there (a body at rest with no acceleration yet: x̃
        // or ṽ and u all 0, though the solution moves), its size is not
        // known before the solve and a test against it alone would demand
        // |δu| ≤ atol; the other's size, carried over through the step's
        // own ratio c_v/cₓ, stands in. With both 0, the size of the first
        // acceleration M⁻¹F(t, x̃, ṽ)/s does (one extra force evaluation,
        // only then).
        let (rt, at) = (self.opts.newton_rtol, self.opts.newton_atol);
        let mut umax = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let (mut xs, mut vs) = (0.0f64, r.cv.abs() * umax);
        for ((x0, v0), ui) in r.x0.iter().zip(r.v0).zip(u.iter()) {
            xs = xs.max((x0 + r.cx * ui).abs());
            vs = vs.max((v0 + r.cv * ui).abs());
        }
        if xs == 0.0 && vs == 0.0 && umax == 0.0 {
            let mut tmp = self.tmp.borrow_mut();
            sys.force(r.t, r.x0, r.v0, &mut tmp);
            stats_extra_eval = true;
            for (f, &wi) in tmp.iter().zip(w) {
                umax = umax.max((wi * f * r.force_scale / r.mass_scale).abs());
            }
            xs = r.cx.abs() * umax;
            vs = r.cv.abs() * umax;
        }
        if r.cx != 0.0 && r.cv != 0.0 {
            let ratio = (r.cv / r.cx).abs();
            if vs == 0.0 {
                vs = xs * ratio;
            } else if xs == 0.0 {
                xs = vs / ratio;
            }
        }
        let mut sc = f64::INFINITY;
        if r.cx != 0.0 {
            sc = sc.min((rt * xs + at) / r.cx.abs());
        }
        if r.cv != 0.0 {
            sc = sc.min((rt * vs + at) / r.cv.abs());
        }
        if !sc.is_finite() {
            sc = rt * umax + at;
        }
        self.scale.fill(sc.max(f64::MIN_POSITIVE));
        self.typical.fill(if rt > 0.0 { sc / rt } else { 1.0 });
        self.core.set_typical(&self.typical);
        self.core.begin_step();
        let g = MechStage {
            sys,
            r,
            mass: &self.mass,
            linear,
            xt: &self.xt,
            vt: &self.vt,
            tmp: &self.tmp,
            cvals: &self.cvals,
            pattern: &self.pattern,
        };
        let conv = Convergence {
            scale: &self.scale,
            kappa: 1.0,
            alt_start: None,
        };
        let psi = r.psi.unwrap_or(&self.zero);
        let mut stats = StepStats::default();
        stats.rhs_evals += u64::from(stats_extra_eval);
        self.core
            .solve_stage(&g, psi, r.force_scale, u, conv, r.t, &mut stats)?;
        Ok(stats)
    }
}
