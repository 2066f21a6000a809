//! The 3-stage Radau IIA method with Hairer's RADAU5 design.

use num_complex::Complex64;

use super::constants::RadauConstants;
use crate::adaptive::{AdaptiveStepper, Attempt, ControllerConfig, Tolerances};
use crate::error::{check_dim, check_dt};
use crate::nonlinear::{LinearChoice, Newton, NewtonParams, OdeStage, RateTest, Verdict};
use crate::stepper::{Method, StabilityProperties, StepStats, Stepper};
use crate::{OdeError, OdeSystem, Tableau};

/// Newton iterations per attempt (RADAU5's NIT = 7).
const MAX_ITERS: usize = 7;
/// Iterations of a fixed step, converged to the fixed-step tolerances.
const FIXED_MAX_ITERS: usize = 30;
/// Contraction rate of a converged iteration up to which J is kept for the
/// next step (RADAU5's THET = 0.001): only a nearly exact simplified Newton
/// keeps its Jacobian, because the error estimate is filtered through
/// (I − hJ/γ̂)⁻¹ and a poor J bends it.
pub const RADAU5_KEEP_JACOBIAN_RATE: f64 = 1e-3;

/// Hairer & Wanner's 3-stage Radau IIA method (`radau5`; *Solving ODEs
/// II*, §IV.5 and §IV.8; Hairer's code RADAU5): collocation at the Radau
/// points c = ((4 − √6)/10, (4 + √6)/10, 1), order 5 (stage order 3),
/// L-stable and stiffly accurate, R(z) the (2, 3) Padé approximant of eᶻ,
///
/// R(z) = (1 + 2z/5 + z²/20) / (1 − 3z/5 + 3z²/20 − z³/60).
///
/// **Stage equations.** The stage increments Z = (z₁, z₂, z₃), zᵢ =
/// Yᵢ − yₙ, solve Z = h(A⊗I)F(Z), F(Z)ᵢ = f(tₙ + cᵢh, yₙ + zᵢ). Simplified
/// Newton with J ≈ f′(yₙ) would need one 3n×3n matrix I − hA⊗J; with
/// T⁻¹A⁻¹T = [[γ̂, 0, 0], [0, α, β], [0, −β, α]] (γ̂ ≈ 3.6378, α ± iβ ≈
/// 2.6811 ± 3.0504i the eigenvalues of A⁻¹) and W = (T⁻¹⊗I)Z it decouples
/// into one real and one complex n×n system per iteration,
///
/// (γ̂/h − J)Δw₁ = G₁ − (γ̂/h)w₁,
/// (σ − J)(Δw₂ + iΔw₃) = (G₂ + iG₃) − σ(w₂ + iw₃),  σ = (α − iβ)/h,
///
/// G = (T⁻¹⊗I)F(Z): two factorizations (a real one through the core's
/// W = I − (h/γ̂)J, a complex one through
/// [`Newton::factor_shifted`]) instead of a 3n×3n one. The iteration starts
/// from the previous step's collocation polynomial extrapolated to the new
/// nodes (zero on the first step) and runs at most 7 iterations with the
/// core's rate test ([`RateTest`]: converged when η‖ΔW‖ ≤ κ, κ =
/// max(10ε/rtol′, min(0.03, √rtol′)) as in RADAU5); a diverging or too
/// slow iteration re-evaluates an old J once where the step starts, and
/// otherwise rejects the attempt (the controller cuts Δt).
///
/// **Error estimate.** err = (I − (h/γ̂)J)⁻¹ γ̂⁻¹(h f(tₙ, yₙ) + Σ dᵢzᵢ),
/// d = (−(13 + 7√6)/3, (−13 + 7√6)/3, −1/3), the difference to an embedded
/// order-3 formula filtered by the real factorization (so it stays bounded
/// on stiff components), of size O(h⁴); on the first step and after a
/// rejection an estimate ≥ 1 is recomputed once with f at yₙ + err
/// (Hairer & Wanner's second filter, which removes the estimate's
/// non-stiff overshoot on very stiff problems). As in RADAU5 the user's
/// tolerances are mapped before they meet the order-4 estimate of an
/// order-5 method, here to rtol′ = 0.3·rtol^(4/5), atol′ = rtol′·atol/rtol,
/// so that the achieved error follows the requested one (RADAU5's
/// 0.1·rtol^(2/3) lets it drift to 10·tol and beyond at rtol ≤ 10⁻¹⁰; see
/// the measured reason at the map's definition).
///
/// **Reuse** (the core's policy, RADAU5's thresholds): J is kept across
/// steps while the Newton rate of the accepted steps stays below
/// [`RADAU5_KEEP_JACOBIAN_RATE`], re-evaluated after an error-test
/// rejection unless it is from this step, and the factorizations are kept
/// while h does not change (the implicit controller holds Δt when the
/// proposal is within [1, 1.2]). **Controller**: Gustafsson's predictive
/// controller ([`Radau5::controller`]) when the solve is given it;
/// `crate::solve()` runs the implicit PI controller by default.
///
/// **Dense output**: the collocation polynomial u(θ) = yₙ + Σ zᵢLᵢ(θ)
/// (Lagrange basis on {0, c₁, c₂, c₃}), order 3, continuous.
///
/// **Without a user Jacobian**: J from the core's forward differences;
/// the order is unaffected (J only steers the simplified Newton, whose
/// fixed point is the collocation solution), only the rate and the filter
/// of the estimate see the O(√ε) error of J. Linear algebra: dense LU
/// (complex faer LU for the shifted system) or sparse LU (the shifted
/// system as its real 2n×2n form); CG is refused (the complex system is
/// not SPD). Everything is allocated in the constructor or at the first
/// step; steps do not allocate.
///
/// ```
/// use ode::radau::Radau5;
/// use ode::{Complex64, Method, OdeSystem, Stepper};
/// let m = Radau5::new(1);
/// let z = Complex64::new(-2.0, 1.0);
/// let pade = (1.0 + 0.4 * z + z * z / 20.0) / (1.0 - 0.6 * z + 0.15 * z * z - z * z * z / 60.0);
/// assert!((m.stability(z).unwrap() - pade).norm() < 1e-14);
/// ```
#[derive(Debug)]
pub struct Radau5 {
    n: usize,
    k: RadauConstants,
    core: Newton,
    /// Stage increments Z (three blocks of n).
    z: Vec<f64>,
    /// Transformed W = (T⁻¹⊗I)Z.
    w: Vec<f64>,
    /// Z of the last accepted step (dense output, extrapolation).
    z_acc: Vec<f64>,
    h_acc: f64,
    has_acc: bool,
    /// f at the stages, then the transformed residuals.
    fz: Vec<f64>,
    f0: Vec<f64>,
    f0_valid: bool,
    y0: Vec<f64>,
    y1: Vec<f64>,
    t0: f64,
    h: f64,
    arg: Vec<f64>,
    err: Vec<f64>,
    scale: Vec<f64>,
    typical: Vec<f64>,
    /// (rtol, atol) per component as last seen, and mapped for the
    /// estimate (see [`map_rtol`]).
    tol_seen: Vec<(f64, f64)>,
    tol_mapped: Vec<(f64, f64)>,
    /// η of the last converged iteration and whether the matrices have
    /// changed since.
    eta: f64,
    eta_valid: bool,
    /// Largest rate of the last converged iteration (reported to the core
    /// when the step is accepted).
    rate: f64,
    accepted: bool,
    attempt_open: bool,
    rejected_last: bool,
    first: bool,
    fixed: Option<Tolerances>,
}

/// The real shift c = h/γ̂ of W = I − cJ.
#[inline]
fn real_c(h: f64, gamma: f64) -> f64 {
    h / gamma
}

/// How a compute ends when it does not converge.
enum Failure {
    /// f, J at the step's start: no smaller step helps.
    Start(OdeError),
    /// A smaller step may pass (Newton, singular matrices, non-finite
    /// stage values).
    Stage(OdeError),
}

impl Radau5 {
    /// Workspace for dimension `n` with dense LU.
    pub fn new(n: usize) -> Self {
        Self::with_linear(n, LinearChoice::DenseLu).expect("dense LU needs no parameters")
    }

    /// Workspace for dimension `n` with the given linear solver:
    /// [`LinearChoice::DenseLu`] or [`LinearChoice::SparseLu`] (the system
    /// must give a [`jacobian_pattern`](OdeSystem::jacobian_pattern)).
    /// [`LinearChoice::Cg`] is [`OdeError::Unsupported`].
    pub fn with_linear(n: usize, linear: LinearChoice) -> Result<Self, OdeError> {
        if matches!(linear, LinearChoice::Cg(_)) {
            return Err(OdeError::Unsupported {
                method: "radau5".into(),
                reason: "its complex-shifted Newton matrix is not SPD, so CG cannot solve it; \
                         use dense or sparse LU"
                    .into(),
            });
        }
        let k = RadauConstants::new().expect("the Radau IIA constants check out");
        let core = Newton::new(
            n,
            NewtonParams {
                linear,
                refresh_rate: RADAU5_KEEP_JACOBIAN_RATE,
                ..NewtonParams::default()
            },
        )?;
        let v = |m: usize| vec![0.0; m];
        Ok(Radau5 {
            n,
            k,
            core,
            z: v(3 * n),
            w: v(3 * n),
            z_acc: v(3 * n),
            h_acc: 0.0,
            has_acc: false,
            fz: v(3 * n),
            f0: v(n),
            f0_valid: false,
            y0: v(n),
            y1: v(n),
            t0: f64::NAN,
            h: 0.0,
            arg: v(n),
            err: v(n),
            scale: v(n),
            typical: v(n),
            tol_seen: vec![(f64::NAN, f64::NAN); n],
            tol_mapped: vec![(0.0, 0.0); n],
            eta: 1.0,
            eta_valid: false,
            rate: 0.0,
            accepted: false,
            attempt_open: false,
            rejected_last: false,
            first: true,
            fixed: Some(Tolerances::new(1e-12, 1e-12, n).expect("valid defaults")),
        })
    }

    /// Gustafsson's predictive step-size controller as RADAU5 runs it
    /// (safety 0.9, factors in [0.2, 8], the hold band [1, 1.2] that
    /// keeps the factorizations): pass it as
    /// [`SolveOptions::controller`](crate::SolveOptions::controller).
    pub fn controller() -> ControllerConfig {
        ControllerConfig::predictive()
    }

    /// The Butcher tableau (A, b, c), validated to order 5.
    pub fn tableau(&self) -> &Tableau {
        &self.k.tableau
    }

    /// Name of the linear solver ("dense_lu", "sparse_lu").
    pub fn linear_solver_name(&self) -> &'static str {
        self.core.linear_solver_name()
    }

    /// f and J at (t, y), unless they are there from a rejected attempt;
    /// the bookkeeping of a new step after an accepted one.
    fn start<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let mut new_step = false;
        if self.accepted {
            // The accepted step's Z moves aside for the dense output it no
            // longer serves and for the next predictor, which it serves
            // only if this step continues from its end (not after an
            // event's reset).
            std::mem::swap(&mut self.z, &mut self.z_acc);
            self.h_acc = self.h;
            // (Drivers compute t from a grid, not as t₀ + h: compare to
            // rounding.)
            let t_end = self.t0 + self.h;
            self.has_acc = (t - t_end).abs() <= 4.0 * f64::EPSILON * t.abs().max(self.h.abs())
                && y == self.y1.as_slice();
            self.first = false;
            self.rejected_last = false;
            self.accepted = false;
            new_step = true;
        } else if self.attempt_open {
            // The last attempt was rejected (error test or Newton).
            self.core.note_rejected();
            self.rejected_last = true;
        }
        if !(self.f0_valid && t == self.t0 && y == self.y0.as_slice()) {
            self.y0.copy_from_slice(y);
            self.t0 = t;
            sys.rhs(t, y, &mut self.f0);
            stats.rhs_evals += 1;
            self.f0_valid = true;
            if let Some(i) = self.f0.iter().position(|v| !v.is_finite()) {
                self.f0_valid = false;
                return Err(OdeError::NonFinite {
                    t,
                    index: i,
                    value: self.f0[i],
                });
            }
            new_step = true;
        }
        if new_step {
            self.core.begin_step();
        }
        self.attempt_open = true;
        if self.core.needs_jacobian() {
            self.core.set_typical(&self.typical);
            let g = OdeStage { sys, t };
            self.core
                .linearize(&g, &self.y0, Some(&self.f0), t, stats)?;
            self.eta_valid = false;
        }
        Ok(())
    }

    /// Factor both matrices for h unless they are factored for it.
    fn factor<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let g = OdeStage { sys, t: self.t0 };
        let c = real_c(h, self.k.gamma);
        let sigma = Complex64::new(self.k.alpha, -self.k.beta) / h;
        if !self.core.is_factored_for(c, 0.0) {
            self.core.factor(&g, c, self.t0, stats)?;
            self.eta_valid = false;
        }
        if !self.core.is_shift_factored_for(sigma) {
            self.core.factor_shifted(&g, sigma, self.t0, stats)?;
            self.eta_valid = false;
        }
        Ok(())
    }

    /// Newton's starting values: the last accepted step's collocation
    /// polynomial at the new nodes, zᵢ = u(1 + cᵢh/h_acc) − y₁ (zero on the
    /// first step), and W = (T⁻¹⊗I)Z.
    fn predict(&mut self, h: f64) {
        let n = self.n;
        if !self.has_acc {
            self.z.fill(0.0);
            self.w.fill(0.0);
            return;
        }
        let r = h / self.h_acc;
        let (za, z) = (&self.z_acc, &mut self.z);
        for i in 0..3 {
            let l = self.k.lagrange(1.0 + self.k.c[i] * r);
            let zi = &mut z[i * n..(i + 1) * n];
            for (p, zv) in zi.iter_mut().enumerate() {
                *zv = l[0] * za[p] + l[1] * za[n + p] + (l[2] - 1.0) * za[2 * n + p];
            }
        }
        transform(&self.k.ti, &self.z, &mut self.w, n);
    }

    /// The simplified Newton iteration on the transformed system. `kappa`
    /// in the norm of `self.scale`.
    fn iterate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        kappa: f64,
        max_iters: usize,
        trust_first: bool,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let n = self.n;
        let t = self.t0;
        let (gamma, alpha, beta) = (self.k.gamma, self.k.alpha, self.k.beta);
        let c = real_c(h, gamma);
        let (sr, si) = (alpha / h, -beta / h);
        let mut refreshed = false;
        loop {
            // The first increment is judged with the last solve's η when
            // the matrices are unchanged, else with η = 1 when J is from
            // this step (the core's rule); fixed steps always demand a
            // measured rate.
            let mut test = if !trust_first {
                RateTest::new(kappa, None)
            } else if self.eta_valid {
                RateTest::new(kappa, Some(self.eta))
            } else if self.core.jacobian_is_current() {
                RateTest::new(kappa, Some(1.0))
            } else {
                RateTest::new(kappa, None)
            };
            let mut verdict = Verdict::Continue;
            let mut it = 0;
            let mut residual = f64::NAN;
            while it < max_iters {
                for i in 0..3 {
                    let zi = &self.z[i * n..(i + 1) * n];
                    for ((a, y), zv) in self.arg.iter_mut().zip(&self.y0).zip(zi) {
                        *a = y + zv;
                    }
                    let fi = &mut self.fz[i * n..(i + 1) * n];
                    sys.rhs(t + self.k.c[i] * h, &self.arg, fi);
                    stats.rhs_evals += 1;
                    if let Some(p) = fi.iter().position(|v| !v.is_finite()) {
                        return Err(OdeError::NonFinite {
                            t: t + self.k.c[i] * h,
                            index: p,
                            value: fi[p],
                        });
                    }
                }
                // G = (T⁻¹⊗I)F in place, then the right-hand sides
                // G₁ − (γ̂/h)w₁ and (G₂ + iG₃) − σ(w₂ + iw₃).
                let ti = &self.k.ti;
                let mut ss = 0.0;
                for p in 0..n {
                    let (f1, f2, f3) = (self.fz[p], self.fz[n + p], self.fz[2 * n + p]);
                    let g1 = ti[0][0] * f1 + ti[0][1] * f2 + ti[0][2] * f3;
                    let g2 = ti[1][0] * f1 + ti[1][1] * f2 + ti[1][2] * f3;
                    let g3 = ti[2][0] * f1 + ti[2][1] * f2 + ti[2][2] * f3;
                    let (w1, w2, w3) = (self.w[p], self.w[n + p], self.w[2 * n + p]);
                    let r1 = g1 - gamma / h * w1;
                    let r2 = g2 - (sr * w2 - si * w3);
                    let r3 = g3 - (sr * w3 + si * w2);
                    ss += r1 * r1 + r2 * r2 + r3 * r3;
                    // (γ̂/h − J)⁻¹ = c (I − cJ)⁻¹.
                    self.fz[p] = c * r1;
                    self.fz[n + p] = r2;
                    self.fz[2 * n + p] = r3;
                }
                residual = (ss / (3 * n).max(1) as f64).sqrt();
                let g = OdeStage { sys, t };
                let (d1, rest) = self.fz.split_at_mut(n);
                let (d2, d3) = rest.split_at_mut(n);
                self.core.solve_w(&g, c, d1, t, stats)?;
                self.core.solve_shifted(d2, d3, t, stats)?;
                it += 1;
                stats.newton_iters += 1;
                let mut acc = 0.0;
                for p in 0..n {
                    let s = self.scale[p];
                    for b in 0..3 {
                        let d = self.fz[b * n + p] / s;
                        acc += d * d;
                    }
                }
                let nrm = (acc / (3 * n).max(1) as f64).sqrt();
                for (wv, d) in self.w.iter_mut().zip(&self.fz) {
                    *wv += d;
                }
                transform(&self.k.t, &self.w, &mut self.z, n);
                verdict = test.observe(nrm, max_iters - it, 1.0);
                if verdict != Verdict::Continue {
                    break;
                }
            }
            if verdict == Verdict::Converged {
                self.eta = test.eta();
                self.eta_valid = true;
                self.rate = test.rate();
                return Ok(());
            }
            // An old J: once more with J where the step starts.
            if !refreshed && !self.core.jacobian_is_current() {
                refreshed = true;
                let g = OdeStage { sys, t };
                self.core
                    .linearize(&g, &self.y0, Some(&self.f0), t, stats)?;
                self.eta_valid = false;
                self.factor(sys, h, stats)?;
                self.predict(h);
                continue;
            }
            self.eta_valid = false;
            return Err(match verdict {
                Verdict::Diverged => OdeError::NewtonDiverged {
                    t,
                    iterations: it,
                    residual,
                },
                _ => OdeError::NewtonNotConverged {
                    t,
                    iterations: it,
                    residual,
                },
            });
        }
    }

    /// err = (I − cJ)⁻¹ γ̂⁻¹(h f + Σ dᵢzᵢ) with f = f(t₀, y₀) (or f at
    /// y₀ + err for the second filter) into `self.err`.
    fn estimate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        second: bool,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let n = self.n;
        let d = self.k.d;
        let gi = 1.0 / self.k.gamma;
        if second {
            for ((a, y), e) in self.arg.iter_mut().zip(&self.y0).zip(&self.err) {
                *a = y + e;
            }
            // The derivative at the filtered point goes into `err`.
            sys.rhs(self.t0, &self.arg, &mut self.err);
            stats.rhs_evals += 1;
        } else {
            self.err.copy_from_slice(&self.f0);
        }
        for p in 0..n {
            let sum = d[0] * self.z[p] + d[1] * self.z[n + p] + d[2] * self.z[2 * n + p];
            self.err[p] = gi * (h * self.err[p] + sum);
        }
        let g = OdeStage { sys, t: self.t0 };
        let c = real_c(h, self.k.gamma);
        self.core.solve_w(&g, c, &mut self.err, self.t0, stats)
    }

    /// RMS of the estimate against the mapped tolerances, scale from y₀ and
    /// y₁ as every odelab estimate.
    fn error_norm(&self) -> f64 {
        let mut acc = 0.0;
        for i in 0..self.n {
            let (r, a) = self.tol_mapped[i];
            let sc = a + r * self.y0[i].abs().max(self.y1[i].abs());
            acc += (self.err[i] / sc) * (self.err[i] / sc);
        }
        (acc / self.n.max(1) as f64).sqrt()
    }

    /// One attempt; `adaptive` carries the tolerances of the error control
    /// (else fixed-step: Newton to the fixed tolerances, no estimate).
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)] // per-component tolerances
    fn compute<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        y: &[f64],
        tol: &Tolerances,
        adaptive: bool,
        stats: &mut StepStats,
    ) -> Result<f64, Failure> {
        let n = self.n;
        // RADAU5's tolerances for an order-4 estimate of an order-5 method,
        // mapped once per change of the tolerances (a power per component).
        let mut rmin = f64::INFINITY;
        for i in 0..n {
            let (rt, at) = (tol.rtol(i), tol.atol(i));
            if adaptive && (rt, at) != self.tol_seen[i] {
                self.tol_seen[i] = (rt, at);
                let r = map_rtol(rt);
                self.tol_mapped[i] = (r, r * at / rt);
            }
            let (rt2, at2) = if adaptive {
                self.tol_mapped[i]
            } else {
                (rt, at)
            };
            rmin = rmin.min(rt2);
            self.scale[i] = at2 + rt2 * y[i].abs();
            self.typical[i] = if rt > 0.0 && at > 0.0 { at / rt } else { 1.0 };
        }
        self.start(sys, t, y, stats).map_err(Failure::Start)?;
        self.h = h;
        self.factor(sys, h, stats).map_err(Failure::Stage)?;
        self.predict(h);
        let (kappa, iters) = if adaptive {
            (
                (10.0 * f64::EPSILON / rmin).max(0.03f64.min(rmin.sqrt())),
                MAX_ITERS,
            )
        } else {
            (0.01, FIXED_MAX_ITERS)
        };
        self.iterate(sys, h, kappa, iters, adaptive, stats)
            .map_err(Failure::Stage)?;
        for (y1, (y, z3)) in self.y1.iter_mut().zip(self.y0.iter().zip(&self.z[2 * n..])) {
            *y1 = y + z3;
        }
        if !adaptive {
            return Ok(0.0);
        }
        // The error norm with the transformed tolerances, scale from y₀ and
        // y₁ as every odelab estimate.
        self.estimate(sys, h, false, stats)
            .map_err(Failure::Stage)?;
        let mut err = self.error_norm();
        if err >= 1.0 && (self.first || self.rejected_last) {
            self.estimate(sys, h, true, stats).map_err(Failure::Stage)?;
            err = self.error_norm();
        }
        Ok(if err.is_finite() { err } else { f64::INFINITY })
    }
}

/// The relative tolerance the order-4 estimate is held to for a requested
/// rtol: rtol′ = 0.3·rtol^(4/5). With the estimate C_e h⁴ held at rtol′ the
/// global error of the order-5 method is ∝ rtol′^(5/4), so the exponent
/// 4/5 keeps it proportional to rtol. RADAU5's own map 0.1·rtol^(2/3)
/// agrees with this one near rtol = 10⁻³ but lets the error grow like
/// rtol^(5/6): measured on HIRES at rtol 10⁻¹⁰ it ended 11·tol off the
/// reference (16·tol at 10⁻¹²). The factor 0.3 is measured too: over HIRES,
/// Robertson to 10¹¹, Van der Pol μ = 1000 and the Oregonator at rtol
/// 10⁻⁴ … 10⁻¹² the final error stays within 0.001 … 5 of the tolerance.
#[inline]
fn map_rtol(rt: f64) -> f64 {
    0.3 * rt.powf(0.8)
}

/// out_b = Σ_c m[b][c]·in_c per component, for the three blocks of n.
#[inline]
fn transform(m: &[[f64; 3]; 3], input: &[f64], out: &mut [f64], n: usize) {
    for p in 0..n {
        let (a, b, c) = (input[p], input[n + p], input[2 * n + p]);
        out[p] = m[0][0] * a + m[0][1] * b + m[0][2] * c;
        out[n + p] = m[1][0] * a + m[1][1] * b + m[1][2] * c;
        out[2 * n + p] = m[2][0] * a + m[2][1] * b + m[2][2] * c;
    }
}

impl Method for Radau5 {
    fn id(&self) -> &str {
        "radau5"
    }
    fn order(&self) -> u32 {
        5
    }
    fn is_implicit(&self) -> bool {
        true
    }
    fn stability(&self, z: Complex64) -> Option<Complex64> {
        self.k.tableau.stability(z)
    }
    fn stability_properties(&self) -> Option<StabilityProperties> {
        Some(StabilityProperties {
            a_stable: true,
            l_stable: true,
        })
    }
}

impl<S: OdeSystem + ?Sized> AdaptiveStepper<S> for Radau5 {
    fn error_order(&self) -> u32 {
        4
    }
    fn dense_order(&self) -> u32 {
        3
    }
    fn dim(&self) -> usize {
        self.n
    }

    fn seed_derivative(&mut self, t: f64, y: &[f64], f: &[f64]) {
        if self.f0_valid && t == self.t0 && y == self.y0.as_slice() {
            return;
        }
        self.t0 = t;
        self.y0.copy_from_slice(y);
        self.f0.copy_from_slice(f);
        self.f0_valid = f.iter().all(|v| v.is_finite());
        // A new start: the old polynomial says nothing about it.
        self.has_acc = false;
        self.accepted = false;
        self.attempt_open = false;
        self.first = true;
        self.core.begin_step();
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
        let err = match self.compute(sys, t, dt, y, tol, true, &mut stats) {
            Ok(e) => e,
            Err(Failure::Stage(e)) if e.may_pass_with_smaller_step() => f64::INFINITY,
            Err(Failure::Start(e) | Failure::Stage(e)) => return Err(e),
        };
        y_new.copy_from_slice(&self.y1);
        Ok(Attempt { err, stats })
    }

    fn accept(&mut self) {
        self.accepted = true;
        self.attempt_open = false;
        self.core.note_rate(self.rate);
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        let n = self.n;
        let l = self.k.lagrange(theta);
        // Read after `accept`: Z of this step is still in `z` until the next
        // attempt moves it to `z_acc`.
        let z = &self.z;
        for p in 0..n {
            out[p] = self.y0[p] + l[0] * z[p] + l[1] * z[n + p] + l[2] * z[2 * n + p];
        }
    }

    fn reset(&mut self) {
        self.core.reset();
        self.f0_valid = false;
        self.has_acc = false;
        self.accepted = false;
        self.attempt_open = false;
        self.rejected_last = false;
        self.first = true;
        self.eta_valid = false;
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for Radau5 {
    /// One fixed step, Newton converged to 10⁻¹² (relative and absolute)
    /// with κ = 0.01 and never on its first increment (a fixed-step
    /// convergence study sums the Newton errors of thousands of steps, and
    /// on Kepler's orbit over five periods the phase error amplifies them:
    /// accepting a first increment on the previous step's rate left a floor
    /// at 1.4·10⁻⁸ where the order-5 error was 2·10⁻⁹); a failure is the
    /// error.
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        check_dt(dt)?;
        check_dim("y", self.n, y.len())?;
        check_dim("system", self.n, sys.dim())?;
        let mut stats = StepStats::default();
        // A fixed step is always at a point of its own: f there is
        // evaluated there, never taken from an earlier call (which may have
        // been another system at the same (t, y)).
        self.f0_valid = false;
        let tol = self.fixed.take().expect("fixed-step tolerances present");
        let r = self.compute(sys, t, dt, y, &tol, false, &mut stats);
        self.fixed = Some(tol);
        match r {
            Ok(_) => {}
            Err(Failure::Start(e) | Failure::Stage(e)) => {
                self.attempt_open = false;
                return Err(e);
            }
        }
        AdaptiveStepper::<S>::accept(self);
        y.copy_from_slice(&self.y1);
        Ok(stats)
    }

    fn reset(&mut self) {
        AdaptiveStepper::<S>::reset(self);
    }
}
