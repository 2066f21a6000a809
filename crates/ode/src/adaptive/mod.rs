//! Adaptive time stepping: embedded pairs, error control, dense output, events
//! (lecture slide "Time discretization": "Δt can be either fixed or
//! adaptively varied for better accuracy and stability").
//!
//! An adaptive method takes a trial step of size Δt together with an
//! embedded lower-order solution; their difference estimates the local error,
//! which the weighted RMS norm of [`Tolerances`] measures. The
//! [`PiController`] accepts the step if the norm is ≤ 1 and proposes the next
//! Δt. Each accepted step also yields a continuous extension (dense output),
//! so output at any time and event location cost no extra steps.
//!
//! Methods: [`EmbeddedRk`] runs `bs3`, `dopri5` and `dop853`; [`TrBdf2`] is
//! the L-stable adaptive stiff method `trbdf2` (order 2) and
//! [`crate::implicit::Dirk::esdirk`] the order-4 L-stable `esdirk`. The one entry point that
//! drives them (and the fixed-step methods) is [`crate::solve()`].

// Index loops over components and stages mirror the formulas.
#![allow(clippy::needless_range_loop)]

mod controller;
pub(crate) mod driver;
mod erk;
mod events;
mod hermite;
mod newton;
mod tableaus;
mod tolerance;
mod trbdf2;

pub use controller::{ControllerConfig, PiController, initial_step};
pub use driver::Guarded;
pub use erk::{EmbeddedPair, EmbeddedRk};
pub use events::{Direction, Event, EventRecord, ZENO_RESOLUTIONS};
pub use hermite::hermite_cubic;
pub use newton::NewtonConfig;
pub use tableaus::{
    BS3_DENSE, DOP853_A, DOP853_BHAT3, DOP853_C, DOP853_D, DOP853_E5, DOPRI5_DENSE, bs3, dop853,
    dopri5,
};
pub use tolerance::{Tol, Tolerances};
pub use trbdf2::{TRBDF2_MAX_JAC_AGE, TRBDF2_PROPORTIONAL_BELOW, TrBdf2};

pub(crate) use events::EventScanner;

use crate::stepper::{Method, StepStats};
use crate::{OdeError, OdeSystem};

/// The outcome of one trial step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attempt {
    /// Weighted RMS norm of the error estimate; ≤ 1 means acceptable, ∞
    /// means the step could not be computed (an implicit solve failed).
    pub err: f64,
    /// Work done by the attempt.
    pub stats: StepStats,
}

/// A one-step method with an embedded error estimate and a continuous
/// extension, driven by an adaptive controller.
///
/// Protocol: [`attempt`](Self::attempt) a step from (t, y) to `y_new`; if
/// the controller accepts it, call [`accept`](Self::accept); then
/// [`dense`](Self::dense) interpolates on that accepted step until the next
/// attempt. Like [`crate::Stepper`], the workspace is allocated in the
/// constructor and no call allocates.
pub trait AdaptiveStepper<S: OdeSystem + ?Sized>: Method {
    /// The exponent k with ‖error estimate‖ ∝ Δtᵏ, which sets the
    /// controller's exponent 1/k.
    fn error_order(&self) -> u32;

    /// Order of the continuous extension (the interpolation error between
    /// steps is O(Δtᵖ⁺¹) locally).
    fn dense_order(&self) -> u32;

    /// An upper bound on the degree in θ of the continuous extension
    /// [`dense`](Self::dense), which is a polynomial on each step: a
    /// solution that keeps its dense output ([`crate::Solution::at`])
    /// samples it at degree + 1 Chebyshev points per step, which reproduces
    /// it exactly (up to round-off). Default max(dense order, 3), right for
    /// the cubic Hermite extension; a method whose polynomial has a higher
    /// degree than its order must say so.
    fn dense_degree(&self) -> u32 {
        self.dense_order().max(3)
    }

    /// The step-size controller this method runs with unless the caller
    /// sets one: [`ControllerConfig::implicit`] for implicit methods,
    /// DOPRI5's defaults ([`ControllerConfig::default`]) otherwise.
    fn default_controller(&self) -> ControllerConfig {
        if self.is_implicit() {
            ControllerConfig::implicit(self.error_order())
        } else {
            ControllerConfig::default()
        }
    }

    /// The exponent m in the automatic initial step's
    /// h₁ = (0.01 / max(d₁, d₂))^(1/m) (see [`initial_step`]). Default
    /// m = p + 1, the rule of *Solving ODEs I* §II.4 for a method of order p;
    /// `dopri5` overrides it with the `IORD = 5` of Hairer's DOPRI5 code;
    /// `dop853` keeps p + 1 = 9 rather than DOP853's `IORD = 8` (see
    /// [`EmbeddedRk::dop853`]'s source for the measured reason).
    fn initial_step_order(&self) -> u32 {
        self.order() + 1
    }

    /// Dimension the workspace was built for.
    fn dim(&self) -> usize;

    /// Hand in f(t, y) if the driver already evaluated it, so the first
    /// stage is not recomputed (FSAL methods only; default: ignored).
    fn seed_derivative(&mut self, t: f64, y: &[f64], f: &[f64]) {
        let _ = (t, y, f);
    }

    /// Trial step from (t, y) of size `dt`; writes the candidate into `y_new`.
    fn attempt(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
        tol: &Tolerances,
    ) -> Result<Attempt, OdeError>;

    /// The last attempt was accepted: keep what the next step and the dense
    /// output need.
    fn accept(&mut self);

    /// Make the dense output of the accepted step available; methods whose
    /// extension needs extra stages (DOP853) evaluate them here, once per
    /// step, and report the work.
    fn prepare_dense(&mut self, sys: &S) -> StepStats {
        let _ = sys;
        StepStats::default()
    }

    /// y(t + θΔt) on the last accepted step, θ ∈ [0, 1], into `out`
    /// (after [`prepare_dense`](Self::prepare_dense)).
    fn dense(&self, theta: f64, out: &mut [f64]);

    /// The Δt the method wants next, if it chooses its own steps (BDF/NDF
    /// select step and order together from their error estimates at
    /// neighbouring orders): asked after a rejected attempt and after
    /// [`accept`](Self::accept); the driver then uses it in place of its
    /// controller's proposal, still bounded by `h_max` and the end of the
    /// span. Default `None`: the driver's controller decides.
    fn proposed_step(&self) -> Option<f64> {
        None
    }

    /// Forget carried state (FSAL derivative, kept Jacobian): the driver
    /// calls it before a solve, after an event's reset (the state jumped)
    /// and after an attempt that came out non-finite (what was carried may
    /// hold the non-finite values), then hands the step's start derivative
    /// in again through [`seed_derivative`](Self::seed_derivative).
    fn reset(&mut self);
}

/// A boxed adaptive stepper over any system, as the catalog returns it
/// (systems of any lifetime).
pub type DynAdaptive = Box<dyn for<'a> AdaptiveStepper<dyn OdeSystem + 'a>>;

/// The adaptive family's catalog entries: `bs3`, `dopri5` and `dop853`
/// (compiled for the caller's system by [`crate::solve()`]) and `trbdf2`.
pub fn catalog_entries() -> Vec<crate::Entry> {
    vec![
        crate::Entry::pair(EmbeddedPair::bs3()),
        crate::Entry::pair(EmbeddedPair::dopri5()),
        crate::Entry::pair(EmbeddedPair::dop853()),
        crate::Entry::adaptive("trbdf2", |n| Ok(TrBdf2::new(n))).expect("trbdf2 builds"),
    ]
}
