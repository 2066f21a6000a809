//! Explicit embedded Runge–Kutta pairs with FSAL and dense output
//! (lecture slides "Runge-Kutta Schemes" and "Time discretization").

use super::tableaus::{self, BS3_DENSE, DOP853_A, DOP853_BHAT3, DOP853_C, DOP853_D, DOP853_E5};
use super::{AdaptiveStepper, Attempt, Tolerances};
use crate::error::{check_dim, check_dt, check_finite};
use crate::stepper::{StepStats, Stepper};
use crate::{OdeError, OdeSystem, Tableau};

/// How the local error is estimated.
#[derive(Debug, Clone)]
enum Estimate {
    /// e = Δt Σ (bᵢ − b̂ᵢ) kᵢ, judged in the weighted RMS norm.
    Embedded(Vec<(usize, f64)>),
    /// DOP853's combination of a 5th- and a 3rd-order estimate (Hairer,
    /// Nørsett & Wanner, *Solving ODEs I*, §II.10, eq. (10.17)):
    /// err = |Δt| · S₅ / sqrt(n (S₅ + 0.01 S₃)), with S_q = Σᵢ (e_q,ᵢ/scᵢ)²
    /// and e_q = Σ (b − b̂_q)ⱼ kⱼ. It behaves like Δt⁸ for small Δt and
    /// stays reliable (the S₃ term) for large Δt.
    Dop853 {
        e5: Vec<(usize, f64)>,
        e3: Vec<(usize, f64)>,
    },
}

/// The continuous extension.
#[derive(Debug, Clone)]
enum Dense {
    /// y(tₙ + θΔt) = yₙ + Δt Σᵢ kᵢ Σₘ Pᵢₘ θᵐ⁺¹ over the stages.
    Poly(Vec<Vec<f64>>),
    /// DOP853's 7th-order interpolant from 3 extra stages.
    Dop853 { rows: Vec<Vec<(usize, f64)>> },
}

/// `self.f::<S, ST, N>(args)` for the stage count and dimension of `self`
/// among the compiled instantiations (ST from the list, N = 1…6), `$miss`
/// for any other pair: the fixed-size kernels are chosen once per call by
/// one `match`.
macro_rules! small_dispatch {
    ($self:ident . $f:ident $args:tt for [$($st:literal),*] else $miss:expr) => {
        match ($self.tableau.stages(), $self.n) {
            $(
                ($st, 1) => $self.$f::<S, $st, 1> $args,
                ($st, 2) => $self.$f::<S, $st, 2> $args,
                ($st, 3) => $self.$f::<S, $st, 3> $args,
                ($st, 4) => $self.$f::<S, $st, 4> $args,
                ($st, 5) => $self.$f::<S, $st, 5> $args,
                ($st, 6) => $self.$f::<S, $st, 6> $args,
            )*
            _ => $miss,
        }
    };
}

/// An explicit embedded Runge–Kutta pair: `bs3`, `dopri5` or `dop853`.
///
/// Stages kᵢ = f(tₙ + cᵢΔt, yₙ + Δt Σⱼ aᵢⱼkⱼ); the step
/// yₙ₊₁ = yₙ + Δt Σ bᵢkᵢ is of order p and the embedded
/// ŷₙ₊₁ = yₙ + Δt Σ b̂ᵢkᵢ of order p̂ < p; their difference estimates the
/// error of ŷ, and the step continues with y (local extrapolation). The last
/// stage is f(tₙ₊₁, yₙ₊₁) (FSAL), reused as the next step's first stage, so
/// an accepted step costs s − 1 evaluations. Stability: R(z) of b, a
/// polynomial; not A-stable.
///
/// | id | p(p̂) | stages | evals/step | dense order |
/// |----|------|--------|------------|-------------|
/// | `bs3` | 3(2) | 4 | 3 | 3 (Hermite) |
/// | `dopri5` | 5(4) | 7 | 6 | 4 (Shampine) |
/// | `dop853` | 8(5,3) | 13 | 12 | 7 (+3 evals when used) |
///
/// ```
/// use ode::adaptive::{AdaptiveStepper, EmbeddedRk, Tolerances};
/// use ode::{Method, OdeSystem};
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
/// }
/// let mut m = EmbeddedRk::dopri5(1);
/// let tol = Tolerances::new(1e-8, 1e-10, 1).unwrap();
/// let mut y1 = [0.0];
/// let a = AdaptiveStepper::<Decay>::attempt(&mut m, &Decay, 0.0, 0.1, &[1.0], &mut y1, &tol).unwrap();
/// assert!(a.err < 1.0 && (y1[0] - (-0.1f64).exp()).abs() < 1e-9);
/// ```
#[derive(Debug, Clone)]
pub struct EmbeddedRk {
    tableau: Tableau,
    n: usize,
    rows: Vec<Vec<(usize, f64)>>,
    weights: Vec<(usize, f64)>,
    fsal: bool,
    estimate: Estimate,
    /// b − b̂ for every stage (zeros included) when the estimate is
    /// [`Estimate::Embedded`]; the fused small-system attempt reads it.
    err_weights: Vec<f64>,
    dense: Dense,
    error_order: u32,
    dense_order: u32,
    /// Exponent m of the automatic initial step's (0.01/max(d₁, d₂))^(1/m).
    initial_step_order: u32,
    /// Stage derivatives, stage-major; DOP853 has 3 extra dense stages.
    k: Vec<f64>,
    stage: Vec<f64>,
    /// Start (t₀, y₀) of the current step; k[0] = f(t₀, y₀) when `k0_valid`.
    t0: f64,
    y0: Vec<f64>,
    k0_valid: bool,
    /// End of the last accepted step, and y₁ = its solution.
    h: f64,
    t1: f64,
    y1: Vec<f64>,
    accepted_pending: bool,
    dense_ready: bool,
    /// DOP853 interpolation coefficients F₀…F₆ (7n).
    poly: Vec<f64>,
}

impl EmbeddedRk {
    fn build(
        tableau: Tableau,
        estimate: Estimate,
        dense: Dense,
        error_order: u32,
        dense_order: u32,
        extra_stages: usize,
        n: usize,
    ) -> Self {
        let s = tableau.stages();
        let (rows, weights) = (tableau.lower_nonzeros(), tableau.nonzero_weights());
        let fsal = tableau.c()[s - 1] == 1.0
            && tableau.b()[s - 1] == 0.0
            && (0..s).all(|j| tableau.a(s - 1, j) == tableau.b()[j]);
        let mut err_weights = Vec::new();
        if let Estimate::Embedded(d) = &estimate {
            err_weights = vec![0.0; s];
            for &(j, v) in d {
                err_weights[j] = v;
            }
        }
        EmbeddedRk {
            err_weights,
            n,
            rows,
            weights,
            fsal,
            estimate,
            dense,
            error_order,
            dense_order,
            initial_step_order: tableau.order() + 1,
            k: vec![0.0; (s + extra_stages) * n],
            stage: vec![0.0; n],
            t0: f64::NAN,
            y0: vec![0.0; n],
            k0_valid: false,
            h: 0.0,
            t1: f64::NAN,
            y1: vec![0.0; n],
            accepted_pending: false,
            dense_ready: false,
            poly: vec![0.0; if extra_stages > 0 { 7 * n } else { 0 }],
            tableau,
        }
    }

    fn embedded_diff(tableau: &Tableau) -> Vec<(usize, f64)> {
        let (bh, _) = tableau.embedded().expect("pair has embedded weights");
        tableau
            .b()
            .iter()
            .zip(bh)
            .enumerate()
            .map(|(i, (b, bh))| (i, b - bh))
            .filter(|(_, d)| *d != 0.0)
            .collect()
    }

    /// Bogacki–Shampine 3(2), FSAL, cubic Hermite dense output (`bs3`).
    pub fn bs3(n: usize) -> Self {
        let t = tableaus::bs3();
        let d = Self::embedded_diff(&t);
        let p = BS3_DENSE.iter().map(|r| r.to_vec()).collect();
        Self::build(t, Estimate::Embedded(d), Dense::Poly(p), 3, 3, 0, n)
    }

    /// Dormand–Prince 5(4), FSAL, Shampine's 4th-order dense output (`dopri5`).
    pub fn dopri5(n: usize) -> Self {
        let t = tableaus::dopri5();
        let d = Self::embedded_diff(&t);
        let p = tableaus::DOPRI5_DENSE.iter().map(|r| r.to_vec()).collect();
        let mut m = Self::build(t, Estimate::Embedded(d), Dense::Poly(p), 5, 4, 0, n);
        // Hairer's DOPRI5 calls HINIT with IORD = 5, the exponent of its
        // error estimate, not the book's p + 1 = 6; the peer ode_solvers
        // Dopri5 does the same (powf(1/5)). That first step saves one
        // step on the Lorenz benchmark at tol 1e-6 and 1e-8.
        m.initial_step_order = 5;
        m
    }

    /// Dormand–Prince 8(5,3) with DOP853's error estimator and its 7th-order
    /// dense output (`dop853`).
    pub fn dop853(n: usize) -> Self {
        let t = tableaus::dop853();
        let e5 = DOP853_E5.to_vec();
        let mut e3: Vec<f64> = t.b()[..12].to_vec();
        for &(j, v) in DOP853_BHAT3 {
            e3[j] -= v;
        }
        let e3 = e3
            .into_iter()
            .enumerate()
            .filter(|(_, v)| *v != 0.0)
            .collect();
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); 3];
        for &(i, j, v) in DOP853_A.iter().filter(|e| e.0 >= 13) {
            rows[i - 13].push((j, v));
        }
        // DOP853's HINIT gets IORD = 8, but this pair keeps the book's
        // p + 1 = 9: with 8, the loose-tolerance Kepler runs come out more
        // accurate than tolerance-proportional (fitted slope 0.83, outside
        // the 1 ± 0.15 of tests/adaptive_accuracy.rs).
        Self::build(
            t,
            Estimate::Dop853 { e5, e3 },
            Dense::Dop853 { rows },
            8,
            7,
            3,
            n,
        )
    }

    /// The tableau (main weights b, embedded b̂).
    pub fn tableau(&self) -> &Tableau {
        &self.tableau
    }

    /// `true` if the last stage is f(tₙ₊₁, yₙ₊₁) and is reused.
    pub fn is_fsal(&self) -> bool {
        self.fsal
    }

    /// Compute all stages of a step from (t, y) of size dt into `self.k`
    /// and the solution into `self.y1`; returns the RHS evaluations made.
    fn stages<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, y: &[f64]) -> u64 {
        let n = self.n;
        let mut evals = 0;
        // The first stage is reused when the step starts where the last
        // accepted one ended (FSAL) or where the last rejected one started.
        let reuse = if self.accepted_pending {
            self.accepted_pending = false;
            self.k0_valid = false;
            if self.fsal && t == self.t1 && y == self.y1.as_slice() {
                let s = self.tableau.stages();
                let (first, rest) = self.k.split_at_mut((s - 1) * n);
                copy_small(&mut first[..n], &rest[..n]);
                copy_small(&mut self.y0, y);
                self.t0 = t;
                self.k0_valid = true;
                true
            } else {
                false
            }
        } else {
            self.k0_valid && t == self.t0 && y == self.y0.as_slice()
        };
        if !reuse {
            copy_small(&mut self.y0, y);
            self.t0 = t;
            sys.rhs(t, y, &mut self.k[..n]);
            evals += 1;
            self.k0_valid = true;
        }
        let s = self.tableau.stages();
        if !self.fixed_kernel(sys, t, dt, y) {
            let c = self.tableau.c();
            for i in 1..s {
                let last_fsal = self.fsal && i == s - 1;
                let (done, rest) = self.k.split_at_mut(i * n);
                let target: &mut [f64] = if last_fsal {
                    &mut self.y1
                } else {
                    &mut self.stage
                };
                combine(target, Some(y), done, &self.rows[i], dt);
                sys.rhs(t + c[i] * dt, target, &mut rest[..n]);
            }
            if !self.fsal {
                self.y1.copy_from_slice(y);
                for &(i, bi) in &self.weights {
                    let h = dt * bi;
                    for (yv, kv) in self.y1.iter_mut().zip(&self.k[i * n..(i + 1) * n]) {
                        *yv += h * kv;
                    }
                }
            }
        }
        evals += s as u64 - 1;
        self.h = dt;
        self.dense_ready = false;
        evals
    }

    /// Stages 2…s with the stage count S and dimension N known at compile
    /// time (the FSAL pairs at n ≤ 6): every loop unrolls and the stage
    /// derivatives stay on the stack until the step is done. Returns `false`
    /// if (s, n) has no instantiation; the generic path then runs.
    #[inline]
    fn fixed_kernel<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, y: &[f64]) -> bool {
        if !self.fsal {
            return false;
        }
        small_dispatch!(self.kernel(sys, t, dt, y) for [4, 7, 13] else return false);
        true
    }

    fn kernel<S: OdeSystem + ?Sized, const ST: usize, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
    ) {
        let mut k = [[0.0; N]; ST];
        k[0].copy_from_slice(&self.k[..N]);
        let mut y0 = [0.0; N];
        y0.copy_from_slice(&y[..N]);
        let y1 = stage_loop(sys, &self.tableau, t, dt, &y0, &mut k);
        self.y1[..N].copy_from_slice(&y1);
        for (i, ki) in k.iter().enumerate().skip(1) {
            self.k[i * N..(i + 1) * N].copy_from_slice(ki);
        }
    }

    /// The whole trial step of an FSAL pair with an embedded estimate
    /// (`bs3`, `dopri5`) when the stage count ST and dimension N are known
    /// at compile time (n ≤ 6): first-stage reuse, the stages, the candidate
    /// and the weighted error norm in one pass with the stage derivatives
    /// and the error vector on the stack. The arithmetic and its order are
    /// those of the generic path ([`Self::stages`] then
    /// [`Self::error_norm`]), so both give the same bits; small systems,
    /// which dominate adaptive benchmarks, then pay for the arithmetic
    /// rather than for loops, calls and reloads. Returns `None` if (s, n)
    /// has no instantiation, else (‖e‖, RHS evaluations).
    #[inline]
    fn fused_attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
        tol: &Tolerances,
    ) -> Option<(f64, u64)> {
        if !self.fsal || self.err_weights.is_empty() {
            return None;
        }
        Some(small_dispatch!(
            self.fused(sys, t, dt, y, y_new, tol) for [4, 7] else return None
        ))
    }

    #[allow(clippy::too_many_arguments)]
    fn fused<S: OdeSystem + ?Sized, const ST: usize, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
        tol: &Tolerances,
    ) -> (f64, u64) {
        let mut y0 = [0.0; N];
        y0.copy_from_slice(&y[..N]);
        let mut k = [[0.0; N]; ST];
        let mut evals = ST as u64 - 1;
        // The same reuse rule as `stages`: after an accepted step, the FSAL
        // stage if this step continues from its end; after a rejection, the
        // first stage if the retry starts from the same point.
        if self.accepted_pending && t == self.t1 && y0[..] == self.y1[..N] {
            k[0].copy_from_slice(&self.k[(ST - 1) * N..ST * N]);
        } else if !self.accepted_pending && self.k0_valid && t == self.t0 && y0[..] == self.y0[..N]
        {
            k[0].copy_from_slice(&self.k[..N]);
        } else {
            sys.rhs(t, &y0, &mut k[0]);
            evals += 1;
        }
        self.accepted_pending = false;
        self.k0_valid = true;
        self.t0 = t;
        self.y0[..N].copy_from_slice(&y0);
        let y1 = stage_loop(sys, &self.tableau, t, dt, &y0, &mut k);
        let d = &self.err_weights[..ST];
        let mut e = [0.0; N];
        for j in 0..ST {
            let hd = dt * d[j];
            for m in 0..N {
                e[m] += hd * k[j][m];
            }
        }
        let (acc, nonfinite) = tol.weighted_sum_sq(&e, &y0, &y1);
        let err = if nonfinite != 0.0 {
            f64::INFINITY
        } else {
            (acc / N as f64).sqrt()
        };
        for (i, ki) in k.iter().enumerate() {
            self.k[i * N..(i + 1) * N].copy_from_slice(ki);
        }
        self.y1[..N].copy_from_slice(&y1);
        y_new[..N].copy_from_slice(&y1);
        self.h = dt;
        self.dense_ready = false;
        (err, evals)
    }

    /// Weighted RMS norm of the error estimate; ∞ if yₙ₊₁ is not finite (a
    /// non-finite candidate is an infinitely bad step: the controller shrinks
    /// Δt instead of the solve failing on an overflow it can avoid).
    #[inline(always)]
    fn error_norm(&mut self, tol: &Tolerances) -> f64 {
        let n = self.n;
        match &self.estimate {
            Estimate::Embedded(d) => {
                // e = Δt Σ dⱼ kⱼ by axpys into the free stage buffer, then one
                // fused pass for the norm and the finiteness of yₙ₊₁.
                let e = &mut self.stage;
                combine(e, None, &self.k, d, self.h);
                let (acc, nonfinite) = tol.weighted_sum_sq(e, &self.y0, &self.y1);
                if nonfinite != 0.0 || n == 0 {
                    return if n == 0 { 0.0 } else { f64::INFINITY };
                }
                (acc / n as f64).sqrt()
            }
            Estimate::Dop853 { e5, e3 } => {
                let (y0, y1, k) = (&self.y0, &self.y1, &self.k);
                if check_finite(0.0, y1).is_err() {
                    return f64::INFINITY;
                }
                let (mut s5, mut s3) = (0.0, 0.0);
                for i in 0..n {
                    let sc = tol.scale(i, y0[i], y1[i]);
                    let (mut a, mut b) = (0.0, 0.0);
                    for &(j, dj) in e5 {
                        a += dj * k[j * n + i];
                    }
                    for &(j, dj) in e3 {
                        b += dj * k[j * n + i];
                    }
                    s5 += (a / sc) * (a / sc);
                    s3 += (b / sc) * (b / sc);
                }
                if s5 == 0.0 && s3 == 0.0 {
                    return 0.0;
                }
                self.h.abs() * s5 / (n as f64 * (s5 + 0.01 * s3)).sqrt()
            }
        }
    }
}

/// Stages 2…ST of an explicit tableau with ST and N known at compile time:
/// kᵢ = f(t + cᵢΔt, y₀ + Δt Σⱼ<ᵢ aᵢⱼ kⱼ) on the stack, k₀ given. Returns the
/// last stage's argument, which is yₙ₊₁ for an FSAL pair.
#[inline(always)]
fn stage_loop<S: OdeSystem + ?Sized, const ST: usize, const N: usize>(
    sys: &S,
    tableau: &Tableau,
    t: f64,
    dt: f64,
    y0: &[f64; N],
    k: &mut [[f64; N]; ST],
) -> [f64; N] {
    // One bounds check per slice instead of one per coefficient.
    let a = &tableau.a_flat()[..ST * ST];
    let c = &tableau.c()[..ST];
    let mut last = *y0;
    for i in 1..ST {
        let mut acc = *y0;
        for j in 0..i {
            let h = dt * a[i * ST + j];
            for m in 0..N {
                acc[m] += h * k[j][m];
            }
        }
        sys.rhs(t + c[i] * dt, &acc, &mut k[i]);
        if i == ST - 1 {
            last = acc;
        }
    }
    last
}

/// dst ← src for the short vectors of small systems without a `memcpy`
/// call (which dominates a copy of 2–8 values).
#[inline(always)]
fn copy_small(dst: &mut [f64], src: &[f64]) {
    match dst.len() {
        1 => dst[..1].copy_from_slice(&src[..1]),
        2 => dst[..2].copy_from_slice(&src[..2]),
        3 => dst[..3].copy_from_slice(&src[..3]),
        4 => dst[..4].copy_from_slice(&src[..4]),
        5 => dst[..5].copy_from_slice(&src[..5]),
        6 => dst[..6].copy_from_slice(&src[..6]),
        7 => dst[..7].copy_from_slice(&src[..7]),
        8 => dst[..8].copy_from_slice(&src[..8]),
        _ => dst.copy_from_slice(src),
    }
}

/// target = base + h Σⱼ aⱼ kⱼ (base 0 if `None`), kⱼ = k[j n..(j+1) n].
///
/// Small systems dominate adaptive benchmarks, where loop overhead of
/// length-n axpys costs more than the arithmetic; for n ≤ 8 the kernel is
/// instantiated with n known at compile time, so the component loops unroll
/// and the accumulator lives in registers (see `benches/adaptive.rs`).
#[inline(always)]
fn combine(target: &mut [f64], base: Option<&[f64]>, k: &[f64], row: &[(usize, f64)], h: f64) {
    match target.len() {
        1 => combine_n::<1>(target, base, k, row, h),
        2 => combine_n::<2>(target, base, k, row, h),
        3 => combine_n::<3>(target, base, k, row, h),
        4 => combine_n::<4>(target, base, k, row, h),
        5 => combine_n::<5>(target, base, k, row, h),
        6 => combine_n::<6>(target, base, k, row, h),
        7 => combine_n::<7>(target, base, k, row, h),
        8 => combine_n::<8>(target, base, k, row, h),
        n => {
            match base {
                Some(b) => target.copy_from_slice(b),
                None => target.fill(0.0),
            }
            for &(j, a) in row {
                let ha = h * a;
                for (t, kv) in target.iter_mut().zip(&k[j * n..(j + 1) * n]) {
                    *t += ha * kv;
                }
            }
        }
    }
}

#[inline(always)]
fn combine_n<const N: usize>(
    target: &mut [f64],
    base: Option<&[f64]>,
    k: &[f64],
    row: &[(usize, f64)],
    h: f64,
) {
    let mut acc = [0.0; N];
    if let Some(b) = base {
        acc.copy_from_slice(&b[..N]);
    }
    for &(j, a) in row {
        let ha = h * a;
        let kj = &k[j * N..(j + 1) * N];
        for c in 0..N {
            acc[c] += ha * kj[c];
        }
    }
    target[..N].copy_from_slice(&acc);
}

crate::explicit::explicit_tableau_method!(EmbeddedRk);

impl<S: OdeSystem + ?Sized> AdaptiveStepper<S> for EmbeddedRk {
    fn error_order(&self) -> u32 {
        self.error_order
    }
    fn dense_order(&self) -> u32 {
        self.dense_order
    }
    fn initial_step_order(&self) -> u32 {
        self.initial_step_order
    }
    fn dim(&self) -> usize {
        self.n
    }

    fn seed_derivative(&mut self, t: f64, y: &[f64], f: &[f64]) {
        let n = self.n;
        self.accepted_pending = false;
        self.t0 = t;
        self.y0.copy_from_slice(y);
        self.k[..n].copy_from_slice(f);
        self.k0_valid = true;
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
        // One branch on the fast path; the specific error only on failure.
        let n = self.n;
        if !(dt.is_finite() && dt > 0.0)
            || y.len() != n
            || y_new.len() != n
            || sys.dim() != n
            || tol.dim() != n
        {
            check_dt(dt)?;
            check_dim("y", n, y.len())?;
            check_dim("y_new", n, y_new.len())?;
            check_dim("system", n, sys.dim())?;
            check_dim("tolerances", n, tol.dim())?;
        }
        let (e, evals) = match self.fused_attempt(sys, t, dt, y, y_new, tol) {
            Some(r) => r,
            None => {
                let evals = self.stages(sys, t, dt, y);
                copy_small(y_new, &self.y1);
                (self.error_norm(tol), evals)
            }
        };
        let err = if e.is_nan() { f64::INFINITY } else { e };
        Ok(Attempt {
            err,
            stats: StepStats {
                rhs_evals: evals,
                ..StepStats::default()
            },
        })
    }

    fn accept(&mut self) {
        self.accepted_pending = true;
        self.t1 = self.t0 + self.h;
    }

    fn prepare_dense(&mut self, sys: &S) -> StepStats {
        let Dense::Dop853 { rows } = &self.dense else {
            return StepStats::default();
        };
        if self.dense_ready {
            return StepStats::default();
        }
        let n = self.n;
        let h = self.h;
        for (r, row) in rows.iter().enumerate() {
            let i = 13 + r;
            let (done, rest) = self.k.split_at_mut(i * n);
            self.stage.copy_from_slice(&self.y0);
            for &(j, a) in row {
                for (st, kv) in self.stage.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                    *st += h * a * kv;
                }
            }
            sys.rhs(self.t0 + DOP853_C[i] * h, &self.stage, &mut rest[..n]);
        }
        let (f, k) = (&mut self.poly, &self.k);
        for i in 0..n {
            let dy = self.y1[i] - self.y0[i];
            let (f0, f1) = (k[i], k[12 * n + i]);
            f[i] = dy;
            f[n + i] = h * f0 - dy;
            f[2 * n + i] = 2.0 * dy - h * (f1 + f0);
            for r in 0..4 {
                f[(3 + r) * n + i] = 0.0;
            }
        }
        for &(r, j, d) in DOP853_D {
            let hd = h * d;
            for i in 0..n {
                f[(3 + r) * n + i] += hd * k[j * n + i];
            }
        }
        self.dense_ready = true;
        StepStats {
            rhs_evals: 3,
            ..StepStats::default()
        }
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        let n = self.n;
        match &self.dense {
            Dense::Poly(p) => {
                let mut q = [0.0; 16];
                for (qi, row) in q.iter_mut().zip(p) {
                    // Horner in θ: Σₘ Pₘ θᵐ⁺¹.
                    let mut acc = 0.0;
                    for &c in row.iter().rev() {
                        acc = acc * theta + c;
                    }
                    *qi = acc * theta * self.h;
                }
                out.copy_from_slice(&self.y0);
                for (j, qj) in q.iter().take(p.len()).enumerate() {
                    if *qj != 0.0 {
                        for (o, kv) in out.iter_mut().zip(&self.k[j * n..(j + 1) * n]) {
                            *o += qj * kv;
                        }
                    }
                }
            }
            Dense::Dop853 { .. } => {
                debug_assert!(self.dense_ready, "prepare_dense before dense");
                let (x, f) = (theta, &self.poly);
                let x1 = 1.0 - x;
                for i in 0..n {
                    let c = |r: usize| f[r * n + i];
                    let v = c(5) + x * c(6);
                    let v = c(4) + x1 * v;
                    let v = c(3) + x * v;
                    let v = c(2) + x1 * v;
                    let v = c(1) + x * v;
                    let v = c(0) + x1 * v;
                    out[i] = self.y0[i] + x * v;
                }
            }
        }
    }

    fn reset(&mut self) {
        self.k0_valid = false;
        self.accepted_pending = false;
        self.dense_ready = false;
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for EmbeddedRk {
    /// One step with the main weights b (order p), no error control; the
    /// FSAL stage is reused when the next call continues from yₙ₊₁.
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        check_dt(dt)?;
        check_dim("y", self.n, y.len())?;
        check_dim("system", self.n, sys.dim())?;
        let evals = self.stages(sys, t, dt, y);
        y.copy_from_slice(&self.y1);
        check_finite(t + dt, y)?;
        self.accepted_pending = true;
        self.t1 = self.t0 + dt;
        Ok(StepStats {
            rhs_evals: evals,
            ..StepStats::default()
        })
    }

    fn reset(&mut self) {
        self.k0_valid = false;
        self.accepted_pending = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Method;

    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -y[0];
        }
    }

    #[test]
    fn all_pairs_are_fsal() {
        assert!(EmbeddedRk::bs3(1).is_fsal());
        assert!(EmbeddedRk::dopri5(1).is_fsal());
        assert!(EmbeddedRk::dop853(1).is_fsal());
    }

    #[test]
    fn dense_output_hits_both_endpoints() {
        let tol = Tolerances::new(1e-6, 1e-9, 1).unwrap();
        for mut m in [
            EmbeddedRk::bs3(1),
            EmbeddedRk::dopri5(1),
            EmbeddedRk::dop853(1),
        ] {
            let mut y1 = [0.0];
            AdaptiveStepper::<Decay>::attempt(&mut m, &Decay, 0.0, 0.2, &[1.0], &mut y1, &tol)
                .unwrap();
            AdaptiveStepper::<Decay>::accept(&mut m);
            AdaptiveStepper::<Decay>::prepare_dense(&mut m, &Decay);
            let mut out = [0.0];
            AdaptiveStepper::<Decay>::dense(&m, 0.0, &mut out);
            assert!((out[0] - 1.0).abs() < 1e-15, "{}", Method::id(&m));
            AdaptiveStepper::<Decay>::dense(&m, 1.0, &mut out);
            assert!((out[0] - y1[0]).abs() < 1e-14, "{}", Method::id(&m));
        }
    }

    #[test]
    fn fixed_step_form_has_the_pair_order() {
        // One dopri5 step on y' = −y: local error ≈ C Δt⁶.
        let mut m = EmbeddedRk::dopri5(1);
        let mut errs = Vec::new();
        for h in [0.4, 0.2] {
            let mut y = [1.0];
            Stepper::<Decay>::reset(&mut m);
            Stepper::<Decay>::step(&mut m, &Decay, 0.0, h, &mut y).unwrap();
            errs.push((y[0] - (-h).exp()).abs());
        }
        let slope = (errs[0] / errs[1]).log2();
        assert!((slope - 6.0).abs() < 0.3, "local slope {slope}");
    }
}
