//! The one implicit equation every implicit mechanical scheme here solves:
//!
//! M u = F(t, x₀ + cₓu, v₀ + c_v u),  u = 0 on kinematic degrees of freedom.
//!
//! Newmark solves it for u = aₙ₊₁ with (cₓ, c_v) = (βΔt², γΔt); the
//! lecture's half-steps (slide "Implicit Solve") for u = (vₙ₊½ − vₙ)/(Δt/2)
//! with (cₓ, c_v) = (0, Δt/2), i.e. M vₙ₊½ − (Δt/2)F(tₙ, xₙ, vₙ₊½) = M vₙ.
//! Newton's matrix is J = M − cₓ ∂F/∂x − c_v ∂F/∂v, SPD for springs and
//! damping (∂F/∂x and ∂F/∂v symmetric negative semidefinite) at small enough
//! steps, so the increments are solved by Jacobi-preconditioned CG,
//! matrix-free through [`MechanicalSystem::force_dx`] /
//! [`MechanicalSystem::force_dv`], or by finite differences of F along the
//! direction when the system does not provide them.

use super::MechanicalSystem;
use crate::linear::{Cg, CgParams, LinearOperator, LinearSolver, SparseLu};
use crate::stepper::StepStats;
use crate::{LinearError, OdeError};

/// Tolerances of the implicit solves, shared by [`super::Newmark`] and
/// [`super::LectureNewmark`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitOptions {
    /// Newton stops when the residual in acceleration units,
    /// maxᵢ |(Fᵢ − Mᵢuᵢ)/Mᵢ|, is ≤ `newton_atol + newton_rtol·max|u|`, or
    /// when an increment δu changes x and v (by cₓδu, c_vδu) by at most
    /// `newton_rtol` of their size (plus `newton_atol`). Default 1e-10.
    pub newton_rtol: f64,
    /// Absolute part of the Newton test (acceleration units). Default
    /// 1e-150: only a floor below which CG's squared norms would underflow,
    /// so the test is relative at every physically meaningful scale.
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

/// Workspace of the implicit solve.
#[derive(Debug)]
pub(crate) struct ImplicitSolver {
    pub(crate) opts: ImplicitOptions,
    cg: Cg,
    xt: Vec<f64>,
    vt: Vec<f64>,
    f: Vec<f64>,
    r: Vec<f64>,
    du: Vec<f64>,
    // Scratch lent to the Newton-matrix operator, which CG calls through `&self`.
    op_tmp: Vec<f64>,
    op_xp: Vec<f64>,
    op_vp: Vec<f64>,
    op_fp: Vec<f64>,
    sparse: Option<Box<SparseNewton>>,
}

/// Assembled Newton matrix J = M − cₓK − c_vC and its sparse LU.
#[derive(Debug)]
struct SparseNewton {
    lu: SparseLu,
    /// The n diagonal entries first, then the system's pattern.
    pattern: Vec<(usize, usize)>,
    values: Vec<f64>,
    kvals: Vec<f64>,
    cvals: Vec<f64>,
    method: String,
}

/// A borrowed coordinate-form matrix for the sparse solver.
struct Assembled<'a> {
    n: usize,
    pattern: &'a [(usize, usize)],
    values: &'a [f64],
}

impl LinearOperator for Assembled<'_> {
    fn dim(&self) -> usize {
        self.n
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for (&(i, j), v) in self.pattern.iter().zip(self.values) {
            y[i] += v * x[j];
        }
    }
    fn diagonal(&self, d: &mut [f64]) -> bool {
        d.fill(0.0);
        for (&(i, j), v) in self.pattern.iter().zip(self.values) {
            if i == j {
                d[i] += v;
            }
        }
        true
    }
    fn sparse_values(&self, values: &mut [f64]) -> bool {
        values.copy_from_slice(self.values);
        true
    }
}

impl SparseNewton {
    /// Assemble J at (t, x, v), factor it, and solve J δ = r into `du`.
    #[allow(clippy::too_many_arguments)]
    fn solve<M: MechanicalSystem + ?Sized>(
        &mut self,
        sys: &M,
        t: f64,
        x: &[f64],
        v: &[f64],
        cx: f64,
        cv: f64,
        r: &[f64],
        du: &mut [f64],
    ) -> Result<(), OdeError> {
        let w = sys.inv_mass();
        let n = w.len();
        let missing = |what: &str| OdeError::Unsupported {
            method: self.method.clone(),
            reason: format!("sparse LU needs MechanicalSystem::{what}"),
        };
        self.kvals.fill(0.0);
        self.cvals.fill(0.0);
        if cx != 0.0 && !sys.force_dx_values(t, x, v, &mut self.kvals) {
            return Err(missing("force_dx_values"));
        }
        if cv != 0.0 && sys.velocity_dependent() && !sys.force_dv_values(t, x, v, &mut self.cvals) {
            return Err(missing("force_dv_values"));
        }
        for (i, &wi) in w.iter().enumerate() {
            self.values[i] = if wi == 0.0 { 1.0 } else { 1.0 / wi };
        }
        // Kinematic rows and columns drop out: J is the identity there.
        for (e, &(i, j)) in self.pattern[n..].iter().enumerate() {
            self.values[n + e] = if w[i] == 0.0 || w[j] == 0.0 {
                0.0
            } else {
                -cx * self.kvals[e] - cv * self.cvals[e]
            };
        }
        let op = Assembled {
            n,
            pattern: &self.pattern,
            values: &self.values,
        };
        self.lu.factor(&op).map_err(|e| OdeError::linear(t, e))?;
        du.copy_from_slice(r);
        self.lu
            .solve_in_place(&op, du)
            .map_err(|e| OdeError::linear(t, e))?;
        Ok(())
    }
}

/// J = M − cₓK − c_vC at (t, x, v), restricted to free degrees of freedom
/// (identity rows and columns on kinematic ones).
struct NewtonMatrix<'a, M: MechanicalSystem + ?Sized> {
    sys: &'a M,
    t: f64,
    x: &'a [f64],
    v: &'a [f64],
    f: &'a [f64],
    cx: f64,
    cv: f64,
    tmp: std::cell::RefCell<&'a mut [f64]>,
    xp: std::cell::RefCell<&'a mut [f64]>,
    vp: std::cell::RefCell<&'a mut [f64]>,
    fp: std::cell::RefCell<&'a mut [f64]>,
    evals: std::cell::Cell<u64>,
}

impl<M: MechanicalSystem + ?Sized> LinearOperator for NewtonMatrix<'_, M> {
    fn dim(&self) -> usize {
        self.x.len()
    }

    fn apply(&self, d: &[f64], out: &mut [f64]) {
        let w = self.sys.inv_mass();
        for ((o, &di), &wi) in out.iter_mut().zip(d).zip(w) {
            *o = if wi == 0.0 { di } else { di / wi };
        }
        let mut tmp = self.tmp.borrow_mut();
        let mut fd_x = false;
        let mut fd_v = false;
        if self.cx != 0.0 {
            if self.sys.force_dx(self.t, self.x, self.v, d, &mut tmp) {
                axpy_free(w, -self.cx, &tmp, out);
            } else {
                fd_x = true;
            }
        }
        // ∂F/∂v = 0 for velocity-independent forces: no operator, no difference.
        if self.cv != 0.0 && self.sys.velocity_dependent() {
            if self.sys.force_dv(self.t, self.x, self.v, d, &mut tmp) {
                axpy_free(w, -self.cv, &tmp, out);
            } else {
                fd_v = true;
            }
        }
        if fd_x || fd_v {
            // One forward difference of F along (cₓd, c_v d) covers whichever
            // parts have no analytic operator; ε balances truncation against
            // round-off (√ε_mach relative to the state's size).
            let dn = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if dn == 0.0 {
                return;
            }
            let scale = self
                .x
                .iter()
                .chain(self.v)
                .fold(1.0f64, |m, v| m.max(v.abs()));
            let eps = f64::EPSILON.sqrt() * scale / dn;
            let (cx, cv) = (
                if fd_x { self.cx } else { 0.0 },
                if fd_v { self.cv } else { 0.0 },
            );
            let mut xp = self.xp.borrow_mut();
            let mut vp = self.vp.borrow_mut();
            let mut fp = self.fp.borrow_mut();
            for i in 0..d.len() {
                xp[i] = self.x[i] + eps * cx * d[i];
                vp[i] = self.v[i] + eps * cv * d[i];
            }
            self.sys.force(self.t, &xp, &vp, &mut fp);
            self.evals.set(self.evals.get() + 1);
            for i in 0..d.len() {
                if w[i] != 0.0 {
                    out[i] -= (fp[i] - self.f[i]) / eps;
                }
            }
        }
    }

    /// diag(J) when the system gives the force-Jacobian diagonals, else the
    /// mass diagonal alone (a positive stand-in); 1 on kinematic rows.
    fn diagonal(&self, d: &mut [f64]) -> bool {
        let w = self.sys.inv_mass();
        for (di, &wi) in d.iter_mut().zip(w) {
            *di = if wi == 0.0 { 1.0 } else { 1.0 / wi };
        }
        let mut tmp = self.tmp.borrow_mut();
        if self.cx != 0.0
            && self
                .sys
                .force_dx_diagonal(self.t, self.x, self.v, &mut tmp[..])
        {
            axpy_free(w, -self.cx, &tmp[..], d);
        }
        if self.cv != 0.0
            && self.sys.velocity_dependent()
            && self
                .sys
                .force_dv_diagonal(self.t, self.x, self.v, &mut tmp[..])
        {
            axpy_free(w, -self.cv, &tmp[..], d);
        }
        // A diagonal pushed non-positive (geometric stiffness under strong
        // compression) is no SPD evidence either way; fall back to the mass,
        // and let CG's curvature test judge the operator.
        if d.iter().any(|di| !(*di > 0.0 && di.is_finite())) {
            for (di, &wi) in d.iter_mut().zip(w) {
                *di = if wi == 0.0 { 1.0 } else { 1.0 / wi };
            }
        }
        true
    }
}

fn axpy_free(w: &[f64], s: f64, y: &[f64], out: &mut [f64]) {
    for ((o, &yi), &wi) in out.iter_mut().zip(y).zip(w) {
        if wi != 0.0 {
            *o += s * yi;
        }
    }
}

impl ImplicitSolver {
    /// Whether the increment δu (max |δu| = `dmax`) moves x and v by at most
    /// rtol of their size.
    fn increment_converged(&self, cx: f64, cv: f64, umax: f64, dmax: f64) -> bool {
        let xs = self.xt.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let vs = self.vt.iter().fold(cv * umax, |m, v| m.max(v.abs()));
        let (rt, at) = (self.opts.newton_rtol, self.opts.newton_atol);
        cx * dmax <= rt * xs + at && cv * dmax <= rt * vs + at
    }

    /// Like [`new`](Self::new), but Newton's matrix is assembled from the
    /// system's sparse force Jacobians and factored by sparse LU (any
    /// non-singular J, SPD or not). Errors: [`OdeError::Unsupported`] if the
    /// system has no pattern, [`OdeError::Linear`] if the pattern is invalid.
    pub(crate) fn with_sparse_lu<M: MechanicalSystem + ?Sized>(
        sys: &M,
        opts: ImplicitOptions,
        method: &str,
    ) -> Result<Self, OdeError> {
        let n = sys.dof();
        let sys_pattern = sys
            .force_jacobian_pattern()
            .ok_or_else(|| OdeError::Unsupported {
                method: method.to_string(),
                reason: "sparse LU needs MechanicalSystem::force_jacobian_pattern".into(),
            })?;
        let mut pattern: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        pattern.extend_from_slice(&sys_pattern);
        let lu = SparseLu::new(n, &pattern).map_err(|e| OdeError::linear(0.0, e))?;
        let nnz = sys_pattern.len();
        let mut s = Self::new(n, opts);
        s.sparse = Some(Box::new(SparseNewton {
            lu,
            values: vec![0.0; pattern.len()],
            pattern,
            kvals: vec![0.0; nnz],
            cvals: vec![0.0; nnz],
            method: method.to_string(),
        }));
        Ok(s)
    }

    pub(crate) fn new(n: usize, opts: ImplicitOptions) -> Self {
        let params = CgParams {
            rel_tol: opts.cg_rel_tol,
            max_iters: opts.cg_max_iters,
            ..CgParams::default()
        };
        ImplicitSolver {
            opts,
            cg: Cg::new(n, params),
            xt: vec![0.0; n],
            vt: vec![0.0; n],
            f: vec![0.0; n],
            r: vec![0.0; n],
            du: vec![0.0; n],
            op_tmp: vec![0.0; n],
            op_xp: vec![0.0; n],
            op_vp: vec![0.0; n],
            op_fp: vec![0.0; n],
            sparse: None,
        }
    }

    /// Solve M u = F(t, x₀ + cₓu, v₀ + c_v u) for `u` (initial guess in,
    /// solution out; kinematic entries are set to 0). With `linear` (F
    /// affine in the unknown, e.g. cₓ = 0 and F affine in v) one Newton step
    /// with the analytic operators is exact and the convergence check is
    /// skipped.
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
        let w = sys.inv_mass();
        for (ui, &wi) in u.iter_mut().zip(w) {
            if wi == 0.0 {
                *ui = 0.0;
            }
        }
        let mut stats = StepStats::default();
        let mut first_res = f64::NAN;
        let mut iters = 0;
        loop {
            for i in 0..u.len() {
                self.xt[i] = x0[i] + cx * u[i];
                self.vt[i] = v0[i] + cv * u[i];
            }
            sys.force(t, &self.xt, &self.vt, &mut self.f);
            stats.rhs_evals += 1;
            let mut res = 0.0f64;
            let mut umax = 0.0f64;
            for i in 0..u.len() {
                self.r[i] = if w[i] == 0.0 {
                    0.0
                } else {
                    self.f[i] - u[i] / w[i]
                };
                res = res.max((w[i] * self.r[i]).abs());
                umax = umax.max(u[i].abs());
            }
            if !res.is_finite() {
                return Err(OdeError::NewtonDiverged {
                    t,
                    iterations: iters,
                    residual: res,
                });
            }
            // Tested before the first solve too: a state decayed to nothing
            // (a dissipative scheme after many steps) needs no CG on
            // subnormal numbers, whose curvatures underflow to 0.
            if res <= self.opts.newton_atol + self.opts.newton_rtol * umax {
                break;
            }
            if iters == 0 {
                first_res = res;
            } else if res > 1e3 * first_res.max(f64::MIN_POSITIVE) {
                return Err(OdeError::NewtonDiverged {
                    t,
                    iterations: iters,
                    residual: res,
                });
            }
            if iters >= self.opts.newton_max_iters {
                return Err(OdeError::NewtonNotConverged {
                    t,
                    iterations: iters,
                    residual: res,
                });
            }
            if let Some(sp) = self.sparse.as_mut() {
                sp.solve(sys, t, &self.xt, &self.vt, cx, cv, &self.r, &mut self.du)?;
                stats.jac_evals += 1;
                stats.factorizations += 1;
                stats.linear_solves += 1;
                stats.newton_iters += 1;
                let mut dmax = 0.0f64;
                for (ui, di) in u.iter_mut().zip(&self.du) {
                    *ui += di;
                    dmax = dmax.max(di.abs());
                }
                iters += 1;
                if linear || self.increment_converged(cx, cv, umax, dmax) {
                    break;
                }
                continue;
            }
            let op = NewtonMatrix {
                sys,
                t,
                x: &self.xt,
                v: &self.vt,
                f: &self.f,
                cx,
                cv,
                tmp: std::cell::RefCell::new(&mut self.op_tmp),
                xp: std::cell::RefCell::new(&mut self.op_xp),
                vp: std::cell::RefCell::new(&mut self.op_vp),
                fp: std::cell::RefCell::new(&mut self.op_fp),
                evals: std::cell::Cell::new(0),
            };
            self.cg
                .set_preconditioner(&op)
                .map_err(|e| OdeError::linear(t, e))?;
            self.du.fill(0.0);
            let info = self
                .cg
                .solve(&op, &self.r, &mut self.du)
                .map_err(|e: LinearError| OdeError::linear(t, e))?;
            let used_fd = op.evals.get() > 0;
            stats.rhs_evals += op.evals.get();
            stats.linear_solves += 1;
            stats.cg_iters += info.iterations as u64;
            stats.newton_iters += 1;
            let mut dmax = 0.0f64;
            for (ui, di) in u.iter_mut().zip(&self.du) {
                *ui += di;
                dmax = dmax.max(di.abs());
            }
            iters += 1;
            // An increment that moves the state (x by cₓδu, v by c_vδu) by
            // less than rtol of its size also ends Newton. The residual of a
            // stiff network has a round-off floor ~ ω²_max·ε·|x| (positions
            // known to ε), which can sit above rtol·|u| while the state it
            // determines is already exact to round-off.
            if self.increment_converged(cx, cv, umax, dmax) {
                break;
            }
            // A finite-difference matrix is only √ε-accurate even for affine F,
            // so then Newton goes on to its convergence test.
            if linear && !used_fd {
                break;
            }
        }
        Ok(stats)
    }
}
