//! The one entry point: solve y' = f(t, y) from t0 to t1 with any catalog
//! method, fixed-step or adaptive, with output times, events, dense output
//! and statistics (lecture slide "Time discretization": "Δt can be either
//! fixed or adaptively varied").
//!
//! A problem is a value ([`Ivp`]: the system, the span, y₀), the method an
//! id, the step-size choice a [`Scheme`], everything else
//! [`SolveOptions`] with defaults. Fixed-step and adaptive solves return
//! the same [`Solution`], so a study can put `rk4` at Δt = 10⁻³ and
//! `dopri5` at rtol = 10⁻⁸ in one table; a failed solve returns the
//! solution up to the failure with the error ([`SolveError`]).
//!
//! [`solve`] is compiled for the system's type: for the explicit methods
//! (tableaus, embedded pairs, the SSP forms) the right-hand side inlines
//! into the stage loop, and the id is looked up once per solve. Methods
//! registered from a builder (the implicit ones, a user's stepper) run
//! through a boxed stepper.
//!
//! ```
//! use ode::{Ivp, Output, Scheme, SolveOptions};
//! // The SIR model, parameters borrowed from the caller.
//! let (beta, gamma) = (0.3, 0.1);
//! let sir = ode::from_fn(3, |_t, y: &[f64], d: &mut [f64]| {
//!     let infection = beta * y[0] * y[1];
//!     d[0] = -infection;
//!     d[1] = infection - gamma * y[1];
//!     d[2] = gamma * y[1];
//! });
//! let days: Vec<f64> = (0..=160).map(f64::from).collect();
//! let opts = SolveOptions { output: Output::Times(days), ..Default::default() };
//! let sol = ode::solve(&Ivp::new(&sir, (0.0, 160.0), &[0.99, 0.01, 0.0]), "dopri5",
//!                      Scheme::adaptive(1e-8, 1e-10), &opts).unwrap();
//! let infected = sol.component(1);
//! let peak = infected.iter().cloned().fold(0.0, f64::max);
//! assert!(peak > 0.2 && peak < 0.4);
//! // S + I + R = 1 is conserved.
//! assert!((sol.y_end.iter().sum::<f64>() - 1.0).abs() < 1e-9);
//! ```

use std::borrow::Cow;

use crate::adaptive::driver::{Guarded, drive_adaptive, drive_fixed, up_front};
use crate::adaptive::{ControllerConfig, EmbeddedRk, Event, Tol, Tolerances};
use crate::catalog::not_adaptive;
use crate::entry::{Entry, Kind};
use crate::explicit::{ExplicitRk, SspRk2, SspRk3};
use crate::{Catalog, OdeError, OdeSystem};

pub use crate::adaptive::driver::{solve_adaptive, solve_fixed};
pub use crate::solution::{Solution, SolveError, SolveStats, Status};

/// An initial-value problem: y' = f(t, y) on [t0, t1] from y(t0) = y0.
/// The system is borrowed, so it may itself borrow parameters or a mesh.
///
/// ```
/// use ode::Ivp;
/// let k = 3.0;
/// let sys = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -k * y[0]);
/// let p = Ivp::new(&sys, (0.0, 1.0), &[2.0]);
/// assert_eq!((p.t0, p.t1, p.y0), (0.0, 1.0, &[2.0][..]));
/// ```
#[derive(Debug)]
pub struct Ivp<'a, S: ?Sized> {
    /// The right-hand side.
    pub system: &'a S,
    /// Start time.
    pub t0: f64,
    /// End time (≥ t0).
    pub t1: f64,
    /// The initial state (length `system.dim()`).
    pub y0: &'a [f64],
}

impl<S: ?Sized> Clone for Ivp<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: ?Sized> Copy for Ivp<'_, S> {}

impl<'a, S: OdeSystem + ?Sized> Ivp<'a, S> {
    /// The problem on `span` = (t0, t1) from `y0`.
    pub fn new(system: &'a S, span: (f64, f64), y0: &'a [f64]) -> Self {
        Ivp {
            system,
            t0: span.0,
            t1: span.1,
            y0,
        }
    }
}

/// How Δt is chosen.
///
/// ```
/// use ode::{Ivp, Scheme, SolveOptions};
/// let osc = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| { d[0] = y[1]; d[1] = -y[0]; });
/// let p = Ivp::new(&osc, (0.0, 1.0), &[1.0, 0.0]);
/// let o = SolveOptions::default();
/// // Any method fixed-step ...
/// let fixed = ode::solve(&p, "rk4", Scheme::fixed(1e-3), &o).unwrap();
/// assert_eq!(fixed.stats.accepted, 1000);
/// // ... the ones with an error estimate adaptively, to per-component tolerances.
/// let adaptive = ode::solve(&p, "dop853", Scheme::adaptive(1e-10, vec![1e-12, 1e-12]), &o).unwrap();
/// assert!((adaptive.y_end[0] - 1f64.cos()).abs() < 1e-9);
/// // A method without one is refused, not silently run fixed-step.
/// assert!(ode::solve(&p, "rk4", Scheme::adaptive(1e-6, 1e-9), &o).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Scheme {
    /// Constant Δt (the last step is shortened to land on t1).
    Fixed {
        /// Step size.
        dt: f64,
    },
    /// Error control with relative and absolute tolerances.
    Adaptive {
        /// Relative tolerance (> 0), scalar or per component.
        rtol: Tol,
        /// Absolute tolerance (≥ 0), scalar or per component.
        atol: Tol,
    },
}

impl Scheme {
    /// Fixed steps of size `dt`.
    pub fn fixed(dt: f64) -> Self {
        Scheme::Fixed { dt }
    }
    /// Error control to `rtol`, `atol`.
    pub fn adaptive(rtol: impl Into<Tol>, atol: impl Into<Tol>) -> Self {
        Scheme::Adaptive {
            rtol: rtol.into(),
            atol: atol.into(),
        }
    }
}

/// Which states the solution keeps.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// t0 and the end of every step (the default).
    Steps,
    /// Exactly these times (non-decreasing, inside [t0, t1]), interpolated
    /// by the dense output: they cost no extra steps.
    Times(Vec<f64>),
    /// Only the final state.
    Final,
}

/// Options of a solve; `Default` gives sensible values for every field.
///
/// ```
/// use ode::{Direction, Event, Ivp, Output, Scheme, SolveOptions, Status};
/// // A projectile: stop when it comes back to the ground (y[0] = 0).
/// let fly = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| { d[0] = y[1]; d[1] = -9.81; });
/// let opts = SolveOptions {
///     output: Output::Final,
///     events: vec![Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling).terminal()],
///     max_steps: 1_000,
///     ..Default::default()
/// };
/// let sol = ode::solve(&Ivp::new(&fly, (0.0, 10.0), &[0.0, 20.0]), "dopri5",
///                      Scheme::adaptive(1e-9, 1e-12), &opts).unwrap();
/// assert_eq!(sol.status, Status::Terminated { event: 0 });
/// assert!((sol.t_end - 2.0 * 20.0 / 9.81).abs() < 1e-9);
/// ```
#[derive(Debug)]
pub struct SolveOptions<'a> {
    /// Output selection (default [`Output::Steps`]).
    pub output: Output,
    /// Keep the method's dense output for [`Solution::at`] (default
    /// `false`, as SciPy's `dense_output`): it stores degree + 1 states per
    /// step, and costs `dop853` its 3 extra stages per step and fixed-step
    /// methods one derivative per step, which a solve that never asks
    /// should not pay.
    pub dense: bool,
    /// Budget of attempted steps (accepted + rejected; default 100 000).
    pub max_steps: u64,
    /// First adaptive step, and first step after an event's reset
    /// (default: Hairer's automatic choice).
    pub h0: Option<f64>,
    /// Largest adaptive step (default: unbounded).
    pub h_max: Option<f64>,
    /// Step-size controller (default: the method's own,
    /// [`crate::AdaptiveStepper::default_controller`]).
    pub controller: Option<ControllerConfig>,
    /// Event functions (default none).
    pub events: Vec<Event<'a>>,
    /// Samples of each event function and its slope per step (default 8):
    /// a pair of zeros is missed only if g has two extrema closer than
    /// Δt/`event_samples`.
    pub event_samples: usize,
    /// Event times are located to `event_tol · max(1, |t|)` (default 1e-12).
    pub event_tol: f64,
}

impl Default for SolveOptions<'_> {
    fn default() -> Self {
        SolveOptions {
            output: Output::Steps,
            dense: false,
            max_steps: 100_000,
            h0: None,
            h_max: None,
            controller: None,
            events: Vec::new(),
            event_samples: 8,
            event_tol: 1e-12,
        }
    }
}

/// Solve `problem` with the method `method` of [`Catalog::global`] (the
/// standard catalog): [`Scheme::Fixed`] runs any method, [`Scheme::Adaptive`]
/// the methods with an error estimate. For a method registered in a
/// catalog of one's own, call [`Catalog::solve`].
///
/// Errors ([`SolveError`], which keeps the solution up to the failure):
/// [`OdeError::UnknownMethod`], [`OdeError::Unsupported`] (adaptive
/// solve of a method without an error estimate), invalid input (interval,
/// dimensions, tolerances, options, a non-finite y₀), and whatever stops
/// the integration ([`OdeError::NonFinite`], [`OdeError::StepSizeUnderflow`],
/// [`OdeError::TooManySteps`], a Newton failure of a fixed implicit step,
/// [`OdeError::EventNotFinite`]).
///
/// ```
/// use ode::{Ivp, Output, Scheme, SolveOptions};
/// // Robertson's stiff kinetics with its analytic Jacobian, by esdirk.
/// let rober = ode::from_fn(3, |_t, y: &[f64], d: &mut [f64]| {
///     d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
///     d[2] = 3e7 * y[1] * y[1];
///     d[1] = -d[0] - d[2];
/// })
/// .with_jacobian(|_t, y: &[f64], j: &mut [f64]| {
///     // Column-major: j[i + 3 * k] = ∂fᵢ/∂yₖ.
///     j[0] = -0.04; j[3] = 1e4 * y[2]; j[6] = 1e4 * y[1];
///     j[2] = 0.0;   j[5] = 6e7 * y[1]; j[8] = 0.0;
///     j[1] = 0.04;  j[4] = -1e4 * y[2] - 6e7 * y[1]; j[7] = -1e4 * y[1];
/// });
/// let opts = SolveOptions { output: Output::Final, ..Default::default() };
/// let sol = ode::solve(&Ivp::new(&rober, (0.0, 40.0), &[1.0, 0.0, 0.0]), "esdirk",
///                      Scheme::adaptive(1e-6, 1e-10), &opts).unwrap();
/// // Hairer & Wanner's reference value y₁(40) = 0.7158270687.
/// assert!((sol.y_end[0] - 0.7158270687).abs() < 1e-5);
/// assert!((sol.y_end.iter().sum::<f64>() - 1.0).abs() < 1e-9);
/// ```
pub fn solve<S: OdeSystem + ?Sized>(
    problem: &Ivp<'_, S>,
    method: &str,
    scheme: Scheme,
    opts: &SolveOptions<'_>,
) -> Result<Solution, SolveError> {
    let catalog: &'static Catalog = Catalog::global();
    match catalog.entry(method) {
        // The process-wide catalog lives forever: the solution borrows its id.
        Some(e) => e.solve_as(problem, scheme, opts, Cow::Borrowed(e.id.as_str())),
        None => Err(up_front(
            problem,
            method,
            OdeError::UnknownMethod {
                id: method.to_string(),
            },
        )),
    }
}

impl Catalog {
    /// [`solve()`](crate::solve()) with a method of this catalog.
    ///
    /// ```
    /// use ode::{Catalog, Ivp, Scheme, SolveOptions, Tableau};
    /// // Kutta's third-order method, registered and solved by id.
    /// let kutta = Tableau::new("kutta3", 3,
    ///     vec![vec![0.0, 0.0, 0.0], vec![0.5, 0.0, 0.0], vec![-1.0, 2.0, 0.0]],
    ///     vec![1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0], vec![0.0, 0.5, 1.0]).unwrap();
    /// let mut cat = Catalog::standard();
    /// cat.register_tableau(kutta).unwrap();
    /// let decay = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
    /// let sol = cat.solve(&Ivp::new(&decay, (0.0, 1.0), &[1.0]), "kutta3",
    ///                     Scheme::fixed(0.01), &SolveOptions::default()).unwrap();
    /// assert!((sol.y_end[0] - (-1.0f64).exp()).abs() < 1e-6);
    /// ```
    pub fn solve<S: OdeSystem + ?Sized>(
        &self,
        problem: &Ivp<'_, S>,
        method: &str,
        scheme: Scheme,
        opts: &SolveOptions<'_>,
    ) -> Result<Solution, SolveError> {
        match self.entry(method) {
            Some(e) => e.solve(problem, scheme, opts),
            None => Err(up_front(
                problem,
                method,
                OdeError::UnknownMethod {
                    id: method.to_string(),
                },
            )),
        }
    }
}

impl Entry {
    /// Solve `problem` with this entry's method (see [`solve()`](crate::solve())).
    pub fn solve<S: OdeSystem + ?Sized>(
        &self,
        problem: &Ivp<'_, S>,
        scheme: Scheme,
        opts: &SolveOptions<'_>,
    ) -> Result<Solution, SolveError> {
        self.solve_as(problem, scheme, opts, Cow::Owned(self.id.clone()))
    }

    /// [`Entry::solve`] labelling the solution `label`.
    fn solve_as<S: OdeSystem + ?Sized>(
        &self,
        problem: &Ivp<'_, S>,
        scheme: Scheme,
        opts: &SolveOptions<'_>,
        label: Cow<'static, str>,
    ) -> Result<Solution, SolveError> {
        let n = problem.system.dim();
        let id = self.id.as_str();
        let sys = problem.system;
        // A boxed stepper takes `&dyn OdeSystem`; `&S` is a sized
        // `OdeSystem` even when S is not.
        let erased = &sys;
        match scheme {
            Scheme::Fixed { dt } => match &self.kind {
                Kind::Explicit(c) => {
                    let mut st = ExplicitRk::for_step_into(c.clone(), n);
                    drive_fixed(&mut st, sys, problem, dt, opts, label)
                }
                Kind::SspRk2 => drive_fixed(&mut SspRk2::new(n), sys, problem, dt, opts, label),
                Kind::SspRk3 => drive_fixed(&mut SspRk3::new(n), sys, problem, dt, opts, label),
                Kind::Pair(p) => {
                    let mut st = EmbeddedRk::from_shared(p.clone(), n);
                    drive_fixed(&mut st, sys, problem, dt, opts, label)
                }
                Kind::Boxed => {
                    let mut st = (self.build)(n).map_err(|e| up_front(problem, id, e))?;
                    drive_fixed(
                        st.as_mut(),
                        erased as &dyn OdeSystem,
                        problem,
                        dt,
                        opts,
                        label,
                    )
                }
            },
            Scheme::Adaptive { rtol, atol } => {
                let tol = Tolerances::new(rtol, atol, n).map_err(|e| up_front(problem, id, e))?;
                let guard = Guarded::new(sys);
                match (&self.kind, &self.adaptive) {
                    (Kind::Pair(p), _) => {
                        let mut st = EmbeddedRk::from_shared(p.clone(), n);
                        drive_adaptive(&mut st, &guard, &guard, problem, &tol, opts, label)
                    }
                    (_, Some(build)) => {
                        let mut st = build(n).map_err(|e| up_front(problem, id, e))?;
                        let seen: &dyn OdeSystem = &guard;
                        drive_adaptive(st.as_mut(), seen, &guard, problem, &tol, opts, label)
                    }
                    (_, None) => Err(up_front(problem, id, not_adaptive(id))),
                }
            }
        }
    }
}
