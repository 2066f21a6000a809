//! The one entry point: solve y' = f(t, y) from t0 to t1 with any catalog
//! method, fixed-step or adaptive, with output times, events and statistics
//! (lecture slide "Time discretization": "Δt can be either fixed or
//! adaptively varied").
//!
//! Fixed-step and adaptive solves return the same [`Solution`], so a study
//! can put `rk4` at Δt = 10⁻³ and `dopri5` at rtol = 10⁻⁸ in one table.
//!
//! ```
//! use ode::solve::{solve, Output, Scheme, SolveOptions};
//! use ode::{Catalog, OdeSystem};
//! struct Decay;
//! impl OdeSystem for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
//! }
//! let cat = Catalog::standard();
//! let opts = SolveOptions { output: Output::Times(vec![0.5, 1.0]), ..Default::default() };
//! for scheme in [Scheme::fixed(0.01), Scheme::adaptive(1e-8, 1e-10)] {
//!     let id = if matches!(scheme, Scheme::Fixed { .. }) { "rk4" } else { "dopri5" };
//!     let sol = solve(&cat, id, &scheme, &Decay, 0.0, 1.0, &[1.0], &opts).unwrap();
//!     assert_eq!(sol.t, vec![0.5, 1.0]);
//!     assert!((sol.state(1)[0] - (-1.0f64).exp()).abs() < 1e-7);
//!     assert!(sol.stats.work.rhs_evals > 0);
//! }
//! ```

use serde::Serialize;

use crate::adaptive::{ControllerConfig, Event, EventRecord, Tol, Tolerances};
use crate::stepper::StepStats;
use crate::{Catalog, OdeError, OdeSystem};

pub use crate::adaptive::driver::{solve_adaptive, solve_fixed};

/// How Δt is chosen.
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
#[derive(Debug)]
pub struct SolveOptions<'a> {
    /// Output selection (default [`Output::Steps`]).
    pub output: Output,
    /// Budget of attempted steps (accepted + rejected; default 100 000).
    pub max_steps: u64,
    /// First adaptive step (default: Hairer's automatic choice).
    pub h0: Option<f64>,
    /// Largest adaptive step (default: unbounded).
    pub h_max: Option<f64>,
    /// Step-size controller (default: [`ControllerConfig::default`] for
    /// explicit methods, [`ControllerConfig::implicit`] for implicit ones).
    pub controller: Option<ControllerConfig>,
    /// Event functions (default none).
    pub events: Vec<Event<'a>>,
    /// Samples of each event function per step (default 8): two sign
    /// changes closer than Δt/`event_samples` can be missed.
    pub event_samples: usize,
    /// Event times are located to `event_tol · max(1, |t|)` (default 1e-12).
    pub event_tol: f64,
}

impl Default for SolveOptions<'_> {
    fn default() -> Self {
        SolveOptions {
            output: Output::Steps,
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

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Status {
    /// Reached t1.
    Completed,
    /// Stopped at a terminal event.
    Terminated {
        /// Index of the event.
        event: usize,
    },
}

/// Work statistics of a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct SolveStats {
    /// Accepted steps (all steps of a fixed-step solve).
    pub accepted: u64,
    /// Rejected adaptive steps (0 for fixed steps).
    pub rejected: u64,
    /// RHS and Jacobian evaluations, factorizations, linear solves and
    /// Newton iterations, including the driver's own (initial step, dense
    /// output stages, Hermite derivatives for fixed-step events).
    pub work: StepStats,
}

/// The result of a solve: states at the output times, events and work.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solution {
    /// Method id.
    pub method: String,
    /// System dimension.
    pub n: usize,
    /// Output times.
    pub t: Vec<f64>,
    /// Output states, row-major (`y[i*n..(i+1)*n]` at `t[i]`).
    pub y: Vec<f64>,
    /// Located events in time order.
    pub events: Vec<EventRecord>,
    /// How the solve ended.
    pub status: Status,
    /// Final time (t1, or a terminal event's time).
    pub t_end: f64,
    /// Final state (after a terminal event's reset, if it has one).
    pub y_end: Vec<f64>,
    /// Work statistics.
    pub stats: SolveStats,
}

impl Solution {
    /// Number of output times.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` if there is no output.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// State at output `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.y[i * self.n..(i + 1) * self.n]
    }
}

/// Solve with method `id` from `catalog`: [`Scheme::Fixed`] runs any method
/// ([`Catalog::build`]); [`Scheme::Adaptive`] runs the methods with an error
/// estimate ([`Catalog::build_adaptive`]) and is
/// [`OdeError::Unsupported`] for the others.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    catalog: &Catalog,
    id: &str,
    scheme: &Scheme,
    sys: &(dyn OdeSystem + 'static),
    t0: f64,
    t1: f64,
    y0: &[f64],
    opts: &SolveOptions<'_>,
) -> Result<Solution, OdeError> {
    let n = sys.dim();
    match scheme {
        Scheme::Fixed { dt } => {
            let mut st = catalog.build(id, n)?;
            solve_fixed(st.as_mut(), sys, t0, t1, *dt, y0, opts)
        }
        Scheme::Adaptive { rtol, atol } => {
            let tol = Tolerances::new(rtol.clone(), atol.clone(), n)?;
            if !catalog.is_adaptive(id) {
                if catalog.ids().any(|i| i == id) {
                    return Err(OdeError::Unsupported {
                        method: id.to_string(),
                        reason: "it has no embedded error estimate; use Scheme::Fixed".into(),
                    });
                }
                return Err(OdeError::UnknownMethod { id: id.to_string() });
            }
            let mut st = catalog.build_adaptive(id, n)?;
            solve_adaptive(st.as_mut(), sys, t0, t1, y0, &tol, opts)
        }
    }
}
