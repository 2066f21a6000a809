//! The stepper contract shared by every one-step method.
//!
//! A stepper owns its whole workspace, sized once in its constructor for a
//! given dimension; [`Stepper::step`] then advances y from t to t + Δt in place
//! without allocating. Step-size control lives outside the stepper (the
//! fixed-step driver, the adaptive controller).

use num_complex::Complex64;
use serde::Serialize;
use std::ops::AddAssign;

use crate::OdeError;
use crate::system::OdeSystem;

/// Work done by one step (or, summed, by a whole solve).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct StepStats {
    /// Right-hand-side evaluations f(t, y).
    pub rhs_evals: u64,
    /// Jacobian evaluations (analytic or finite-difference).
    pub jac_evals: u64,
    /// Matrix factorizations (LU, Cholesky, preconditioner set-up).
    pub factorizations: u64,
    /// Linear solves with a factorization or by CG.
    pub linear_solves: u64,
    /// Newton iterations over all stages.
    pub newton_iters: u64,
    /// Conjugate-gradient iterations over all solves.
    pub cg_iters: u64,
}

impl AddAssign for StepStats {
    fn add_assign(&mut self, o: Self) {
        self.rhs_evals += o.rhs_evals;
        self.jac_evals += o.jac_evals;
        self.factorizations += o.factorizations;
        self.linear_solves += o.linear_solves;
        self.newton_iters += o.newton_iters;
        self.cg_iters += o.cg_iters;
    }
}

/// What every method knows about itself, independent of the system it runs.
pub trait Method {
    /// Stable snake_case id (`forward_euler`, `rk4`, ...). Reports key on it.
    fn id(&self) -> &str;
    /// Classical order of accuracy p (global error O(Δtᵖ)).
    fn order(&self) -> u32;
    /// `true` if a step solves equations in the new state.
    fn is_implicit(&self) -> bool;
    /// The stability function R(z) with y_{n+1} = R(z) y_n on y' = λy,
    /// z = λΔt; `None` for methods that have none (multistep, second order).
    fn stability(&self, z: Complex64) -> Option<Complex64> {
        let _ = z;
        None
    }
    /// Theory-side stability facts (A-, L-stability); `None` where unknown.
    fn stability_properties(&self) -> Option<StabilityProperties> {
        None
    }
    /// For a multistep method, which has no one-step R(z): its fixed-step
    /// formula as a linear multistep method ρ(ζ) = zσ(ζ), so studies can
    /// draw the boundary locus, measure A(α) and zero-stability, and use
    /// the largest root |ζ(z)| where a one-step method's |R(z)| goes.
    fn linear_multistep(&self) -> Option<crate::multistep::Lmm> {
        None
    }
}

/// A- and L-stability as claimed by a method's theory.
///
/// Studies check these claims against R(z) sampled on the imaginary axis and
/// at large |z|; the flags here are what the method's documentation asserts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StabilityProperties {
    /// |R(z)| ≤ 1 on the whole closed left half-plane.
    pub a_stable: bool,
    /// A-stable and R(z) → 0 as z → ∞.
    pub l_stable: bool,
}

/// A one-step method for first-order systems y' = f(t, y).
///
/// Generic over the system type so that concrete systems are monomorphised
/// (no dynamic dispatch in the hot loop), while `S = dyn OdeSystem` gives the
/// object-safe form the method catalog hands out.
pub trait Stepper<S: OdeSystem + ?Sized>: Method {
    /// Advance `y` in place from `t` to `t + dt`.
    ///
    /// Errors: [`OdeError::InvalidStep`] for a non-positive or non-finite Δt,
    /// [`OdeError::DimensionMismatch`] if `y` or the system does not match the
    /// workspace, [`OdeError::NonFinite`] if the new state is not finite, and
    /// solver errors for implicit methods.
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError>;

    /// Advance from (t, `y`) to t + dt writing the new state into `y_new`
    /// and leaving `y` as it was. The drivers of [`crate::solve()`] own two
    /// state buffers and alternate them, so a failed step leaves the last
    /// good state intact, and a method whose stage update is an axpy
    /// (forward Euler, RK4, the SSP forms) writes it in the pass that
    /// evaluates f ([`OdeSystem::rhs_axpy`]). Bitwise the result of
    /// [`step`](Self::step); the default copies `y` into `y_new` and steps
    /// there.
    fn step_into(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        if y_new.len() != y.len() {
            return Err(OdeError::DimensionMismatch {
                what: "y_new",
                expected: y.len(),
                found: y_new.len(),
            });
        }
        y_new.copy_from_slice(y);
        self.step(sys, t, dt, y_new)
    }

    /// Forget anything carried between steps (FSAL values, kept
    /// factorizations). Called by drivers before a new solve.
    fn reset(&mut self) {}
}

/// A boxed stepper over any first-order system, as the catalog returns it.
/// It accepts systems of any lifetime (a system borrowing local data runs
/// through it like an owned one).
pub type DynStepper = Box<dyn for<'a> Stepper<dyn OdeSystem + 'a>>;
