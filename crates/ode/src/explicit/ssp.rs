use super::kernels::{dt_ok, update_checked};
use crate::error::{check_dim, check_dt, check_finite};
use crate::stepper::{StepStats, Stepper};
use crate::tableau::{Tableau, known};
use crate::{OdeError, OdeSystem};

/// One forward-Euler step `out = y + dt f(t, y)`, using `f` as scratch.
fn euler<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    dt: f64,
    y: &[f64],
    f: &mut [f64],
    out: &mut [f64],
) {
    sys.rhs(t, y, f);
    for ((o, yv), fv) in out.iter_mut().zip(y).zip(f.iter()) {
        *o = yv + dt * fv;
    }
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

impl<S: OdeSystem + ?Sized> Stepper<S> for SspRk2 {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        if !dt_ok(dt) {
            check_dt(dt)?;
        }
        check_dim("y", self.f.len(), y.len())?;
        check_dim("system", self.f.len(), sys.dim())?;
        euler(sys, t, dt, y, &mut self.f, &mut self.y1);
        sys.rhs(t + dt, &self.y1, &mut self.f);
        // ỹ₂ = ỹ₁ + Δt f(ỹ₁) is formed inside the average (same roundings,
        // one pass fewer over memory).
        let (y1, f) = (&self.y1, &self.f);
        let ok = update_checked(y, |s, blk| {
            for ((yv, y1), f) in blk.iter_mut().zip(&y1[s..]).zip(&f[s..]) {
                *yv = 0.5 * *yv + 0.5 * (y1 + dt * f);
            }
        });
        if !ok {
            check_finite(t + dt, y)?;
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

impl<S: OdeSystem + ?Sized> Stepper<S> for SspRk3 {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        if !dt_ok(dt) {
            check_dt(dt)?;
        }
        check_dim("y", self.f.len(), y.len())?;
        check_dim("system", self.f.len(), sys.dim())?;
        euler(sys, t, dt, y, &mut self.f, &mut self.y1);
        sys.rhs(t + dt, &self.y1, &mut self.f);
        // ỹ₁ is overwritten by yₙ₊½ = ¾yₙ + ¼(ỹ₁ + Δt f(ỹ₁)), and ỹ₃ is formed
        // inside the last average: same roundings as storing ỹ₂ and ỹ₃, two
        // passes fewer over memory.
        for ((h, yv), f) in self.y1.iter_mut().zip(y.iter()).zip(&self.f) {
            *h = 0.75 * yv + 0.25 * (*h + dt * f);
        }
        sys.rhs(t + 0.5 * dt, &self.y1, &mut self.f);
        let (y1, f) = (&self.y1, &self.f);
        let ok = update_checked(y, |s, blk| {
            for ((yv, h), f) in blk.iter_mut().zip(&y1[s..]).zip(&f[s..]) {
                *yv = *yv / 3.0 + 2.0 / 3.0 * (h + dt * f);
            }
        });
        if !ok {
            check_finite(t + dt, y)?;
        }
        Ok(StepStats {
            rhs_evals: 3,
            ..StepStats::default()
        })
    }
}
