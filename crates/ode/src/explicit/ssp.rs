use super::kernels::{dt_ok, update_checked};
use crate::error::{check_dim, check_dt, check_finite};
use crate::stepper::{StepStats, Stepper};
use crate::tableau::{Tableau, known};
use crate::{OdeError, OdeSystem};

/// One forward-Euler step `out = y + dt f(t, y)` in the pass that
/// evaluates f (the system's [`OdeSystem::rhs_axpy`]).
#[inline(always)]
fn euler<S: OdeSystem + ?Sized>(sys: &S, t: f64, dt: f64, y: &[f64], out: &mut [f64]) {
    // The stage's finiteness is not needed: the average's check sees it.
    sys.rhs_axpy(t, y, y, dt, out, None);
}

/// `y[i] = avg(y[i], h[i], f[i])` in blocks checked for finiteness while in L1.
#[inline(always)]
fn average_in_place(
    y: &mut [f64],
    h: &[f64],
    f: &[f64],
    avg: impl Fn(f64, f64, f64) -> f64,
) -> bool {
    update_checked(y, |s, blk| {
        for ((yv, h), f) in blk.iter_mut().zip(&h[s..]).zip(&f[s..]) {
            *yv = avg(*yv, *h, *f);
        }
    })
}

/// `out[i] = avg(y[i], h[i], f[i])`, the same arithmetic out of place.
#[inline(always)]
fn average_into(
    y: &[f64],
    out: &mut [f64],
    h: &[f64],
    f: &[f64],
    avg: impl Fn(f64, f64, f64) -> f64,
) -> bool {
    update_checked(out, |s, blk| {
        for (((o, yv), h), f) in blk.iter_mut().zip(&y[s..]).zip(&h[s..]).zip(&f[s..]) {
            *o = avg(*yv, *h, *f);
        }
    })
}

fn checks<S: OdeSystem + ?Sized>(sys: &S, n: usize, dt: f64, len: usize) -> Result<(), OdeError> {
    if !dt_ok(dt) {
        check_dt(dt)?;
    }
    check_dim("y", n, len)?;
    check_dim("system", n, sys.dim())
}

/// SSP RK2 as the lecture writes it (slide "2nd Order (Accurate) Runge
/// Kutta"): two successive forward-Euler steps, then the average
///
/// ỹ₁ = yₙ + Δt f(tₙ, yₙ),  ỹ₂ = ỹ₁ + Δt f(tₙ₊₁, ỹ₁),  yₙ₊₁ = ½yₙ + ½ỹ₂.
///
/// Order 2. R(z) = 1 + z + z²/2 (from the equivalent tableau, Heun's
/// method); real-axis interval [−2, 0]. Strong-stability preserving: a convex
/// combination of forward-Euler steps, so any norm bound forward Euler keeps
/// at Δt, this keeps too.
///
/// ```
/// use ode::{SspRk2, Method};
/// let m = SspRk2::new(3);
/// assert_eq!((m.id(), m.order()), ("ssp_rk2", 2));
/// ```
#[derive(Debug, Clone)]
pub struct SspRk2 {
    tableau: Tableau,
    f: Vec<f64>,
    y1: Vec<f64>,
}

impl SspRk2 {
    /// Workspace for dimension `n`.
    pub fn new(n: usize) -> Self {
        SspRk2 {
            tableau: known::ssp_rk2(),
            f: vec![0.0; n],
            y1: vec![0.0; n],
        }
    }
}

crate::explicit::explicit_tableau_method!(SspRk2);

/// ỹ₂ = ỹ₁ + Δt f(ỹ₁) is formed inside the average (same roundings,
/// one pass fewer over memory).
#[inline(always)]
fn rk2_avg(dt: f64) -> impl Fn(f64, f64, f64) -> f64 {
    move |y, y1, f| 0.5 * y + 0.5 * (y1 + dt * f)
}

impl<S: OdeSystem + ?Sized> Stepper<S> for SspRk2 {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        checks(sys, self.f.len(), dt, y.len())?;
        euler(sys, t, dt, y, &mut self.y1);
        sys.rhs(t + dt, &self.y1, &mut self.f);
        if !average_in_place(y, &self.y1, &self.f, rk2_avg(dt)) {
            check_finite(t + dt, y)?;
        }
        Ok(StepStats {
            rhs_evals: 2,
            ..StepStats::default()
        })
    }

    /// Out of place, bitwise [`Stepper::step`]: the average writes `y_new`.
    fn step_into(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        checks(sys, self.f.len(), dt, y.len())?;
        check_dim("y_new", y.len(), y_new.len())?;
        euler(sys, t, dt, y, &mut self.y1);
        sys.rhs(t + dt, &self.y1, &mut self.f);
        if !average_into(y, y_new, &self.y1, &self.f, rk2_avg(dt)) {
            check_finite(t + dt, y_new)?;
        }
        Ok(StepStats {
            rhs_evals: 2,
            ..StepStats::default()
        })
    }
}

/// SSP RK3 as the lecture writes it (slide "3rd Order (Accurate) Runge
/// Kutta"):
///
/// ỹ₁ = yₙ + Δt f(tₙ, yₙ),  ỹ₂ = ỹ₁ + Δt f(tₙ₊₁, ỹ₁),
/// yₙ₊½ = ¾yₙ + ¼ỹ₂,  ỹ₃ = yₙ₊½ + Δt f(tₙ₊½, yₙ₊½),
/// yₙ₊₁ = ⅓yₙ + ⅔ỹ₃.
///
/// Order 3 (Shu–Osher). R(z) = 1 + z + z²/2 + z³/6; real-axis boundary
/// ≈ −2.513, and unlike forward Euler and SSP RK2 it includes a piece of the
/// imaginary axis (|Im z| ≤ √3), the lecture's "better stability properties".
///
/// ```
/// use ode::{SspRk3, Method};
/// let m = SspRk3::new(3);
/// assert_eq!((m.id(), m.order()), ("ssp_rk3", 3));
/// ```
#[derive(Debug, Clone)]
pub struct SspRk3 {
    tableau: Tableau,
    f: Vec<f64>,
    y1: Vec<f64>,
}

impl SspRk3 {
    /// Workspace for dimension `n`.
    pub fn new(n: usize) -> Self {
        SspRk3 {
            tableau: known::ssp_rk3(),
            f: vec![0.0; n],
            y1: vec![0.0; n],
        }
    }
}

crate::explicit::explicit_tableau_method!(SspRk3);

impl SspRk3 {
    /// The first two stages: ỹ₁ = y + Δt f(y), then ỹ₁ is overwritten by
    /// yₙ₊½ = ¾yₙ + ¼(ỹ₁ + Δt f(ỹ₁)) (same roundings as storing ỹ₂, one
    /// pass fewer over memory), and f ← f(tₙ₊½, yₙ₊½).
    #[inline(always)]
    fn stages<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, y: &[f64]) {
        euler(sys, t, dt, y, &mut self.y1);
        sys.rhs(t + dt, &self.y1, &mut self.f);
        for ((h, yv), f) in self.y1.iter_mut().zip(y.iter()).zip(&self.f) {
            *h = 0.75 * yv + 0.25 * (*h + dt * f);
        }
        sys.rhs(t + 0.5 * dt, &self.y1, &mut self.f);
    }
}

/// ỹ₃ is formed inside the last average.
#[inline(always)]
fn rk3_avg(dt: f64) -> impl Fn(f64, f64, f64) -> f64 {
    move |y, h, f| y / 3.0 + 2.0 / 3.0 * (h + dt * f)
}

impl<S: OdeSystem + ?Sized> Stepper<S> for SspRk3 {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        checks(sys, self.f.len(), dt, y.len())?;
        self.stages(sys, t, dt, y);
        if !average_in_place(y, &self.y1, &self.f, rk3_avg(dt)) {
            check_finite(t + dt, y)?;
        }
        Ok(StepStats {
            rhs_evals: 3,
            ..StepStats::default()
        })
    }

    /// Out of place, bitwise [`Stepper::step`]: the average writes `y_new`.
    fn step_into(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        checks(sys, self.f.len(), dt, y.len())?;
        check_dim("y_new", y.len(), y_new.len())?;
        self.stages(sys, t, dt, y);
        if !average_into(y, y_new, &self.y1, &self.f, rk3_avg(dt)) {
            check_finite(t + dt, y_new)?;
        }
        Ok(StepStats {
            rhs_evals: 3,
            ..StepStats::default()
        })
    }
}
