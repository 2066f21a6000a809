//! What a solve returns: the states at the output times, the events, how
//! the solve ended, the work it did, and (on request) the method's dense
//! output over the whole interval; and, for a solve that failed, the same
//! solution up to where it stopped together with the error.

use std::borrow::Cow;

use serde::Serialize;

use crate::OdeError;
use crate::adaptive::EventRecord;
use crate::stepper::StepStats;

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
    /// Stopped where resets of one event accumulate (Zeno behaviour: a
    /// bouncing ball coming to rest bounces infinitely often before a
    /// finite time). Two successive resets were closer than the event
    /// location can resolve (see [`crate::adaptive::ZENO_RESOLUTIONS`]);
    /// the solution is valid up to `t_end`, the last reset, and says
    /// nothing beyond it.
    Zeno {
        /// Index of the event.
        event: usize,
    },
    /// Stopped by an error; the solution holds what was computed before
    /// it ([`SolveError`]).
    Failed,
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
///
/// ```
/// use ode::{Ivp, Scheme, SolveOptions, Status};
/// // y' = −y, y(0) = 1, keeping the dense output.
/// let decay = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
/// let opts = SolveOptions { dense: true, ..Default::default() };
/// let sol = ode::solve(&Ivp::new(&decay, (0.0, 2.0), &[1.0]), "dopri5",
///                      Scheme::adaptive(1e-10, 1e-12), &opts).unwrap();
/// assert_eq!(sol.status, Status::Completed);
/// // Between the steps, through the method's continuous extension:
/// let y = sol.at(1.234).unwrap();
/// assert!((y[0] - (-1.234f64).exp()).abs() < 1e-9);
/// // One component as a series over the output times:
/// let s = sol.component(0);
/// assert_eq!(s.len(), sol.t.len());
/// assert_eq!(s[0], 1.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solution {
    /// Method id (the catalog id the solve was asked for; borrowed from the
    /// catalog when it is the process-wide one, so a solve does not
    /// allocate for it).
    pub method: Cow<'static, str>,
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
    /// Final time (t1, a terminal or accumulating event's time, or where a
    /// failed solve stopped).
    pub t_end: f64,
    /// Final state (after a terminal event's reset, if it has one).
    pub y_end: Vec<f64>,
    /// Work statistics.
    pub stats: SolveStats,
    /// The continuous extension over [t0, t_end], if it was kept
    /// ([`crate::SolveOptions::dense`]); read it with [`Solution::at`].
    #[serde(skip)]
    pub dense: Option<DenseOutput>,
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

    /// Component `i` at every output time (parallel to [`Solution::t`]).
    /// Panics if `i` ≥ n, as slice indexing does.
    #[track_caller]
    pub fn component(&self, i: usize) -> Vec<f64> {
        assert!(
            i < self.n,
            "component {i} of a solution of dimension {}",
            self.n
        );
        self.y.iter().skip(i).step_by(self.n).copied().collect()
    }

    /// y(t) for any t in [t0, t_end], from the method's dense output after
    /// the solve: exactly what the method's continuous extension gives on
    /// the step containing t (at an event with a reset, the state after the
    /// reset). Errors: [`OdeError::NoDenseOutput`] if the solve did not
    /// keep it, [`OdeError::TimeOutOfRange`] outside [t0, t_end].
    pub fn at(&self, t: f64) -> Result<Vec<f64>, OdeError> {
        let mut out = vec![0.0; self.n];
        self.at_into(t, &mut out)?;
        Ok(out)
    }

    /// [`Solution::at`] into a caller's buffer (no allocation).
    pub fn at_into(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        crate::error::check_dim("out", self.n, out.len())?;
        match &self.dense {
            Some(d) => d.eval(t, out),
            None => Err(OdeError::NoDenseOutput),
        }
    }
}

/// A solve that failed, with what it computed before the error.
///
/// ```
/// use ode::{Ivp, Scheme, SolveOptions, Status, OdeError};
/// // y' = y², y(0) = 1 blows up at t = 1.
/// let blowup = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]);
/// let err = ode::solve(&Ivp::new(&blowup, (0.0, 2.0), &[1.0]), "dopri5",
///                      Scheme::adaptive(1e-8, 1e-8), &SolveOptions::default()).unwrap_err();
/// assert!(matches!(err.error, OdeError::StepSizeUnderflow { .. }));
/// let sol = &err.solution;
/// assert_eq!(sol.status, Status::Failed);
/// // Everything up to the singularity is kept: y = 1/(1 − t).
/// assert!((sol.t_end - 1.0).abs() < 1e-6 && sol.y_end[0] > 1e10);
/// let k = sol.t.iter().rposition(|&t| t <= 0.9).unwrap();
/// assert!((sol.state(k)[0] - 1.0 / (1.0 - sol.t[k])).abs() < 1e-6 * sol.state(k)[0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SolveError {
    /// Why the solve stopped.
    pub error: OdeError,
    /// The solution up to the last accepted step (status
    /// [`Status::Failed`]); empty if the inputs were rejected up front.
    pub solution: Box<Solution>,
}

impl std::fmt::Display for SolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.error.fmt(f)
    }
}

impl std::error::Error for SolveError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        std::error::Error::source(&self.error)
    }
}

impl From<SolveError> for OdeError {
    fn from(e: SolveError) -> Self {
        e.error
    }
}

/// The continuous extension of a solve: on each step (or piece of a step
/// cut by an event) the method's dense output sampled at degree + 1
/// Chebyshev–Lobatto points θⱼ = (1 − cos(jπ/d))/2, which determines that
/// polynomial exactly; [`DenseOutput::eval`] evaluates it by the
/// barycentric formula (stable for any degree). Endpoint samples are the
/// step's own states, so `at` reproduces every step's result bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseOutput {
    n: usize,
    degree: usize,
    /// Start and end of each piece (contiguous, in time order).
    starts: Vec<f64>,
    ends: Vec<f64>,
    /// Samples, piece-major: (degree + 1) states per piece.
    values: Vec<f64>,
}

impl DenseOutput {
    pub(crate) fn new(n: usize, degree: u32) -> Self {
        DenseOutput {
            n,
            degree: degree.max(1) as usize,
            starts: Vec::new(),
            ends: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Node j of the degree's Chebyshev–Lobatto points on [0, 1].
    #[inline]
    fn node(&self, j: usize) -> f64 {
        0.5 * (1.0 - (std::f64::consts::PI * j as f64 / self.degree as f64).cos())
    }

    /// Append the piece [ta, tb] from its end states and the interpolant
    /// `interp(t, out)` of the step it lies in.
    pub(crate) fn push(
        &mut self,
        ta: f64,
        ya: &[f64],
        tb: f64,
        yb: &[f64],
        interp: &mut impl FnMut(f64, &mut [f64]),
    ) {
        // Also false for a NaN end: nothing to add.
        if tb.partial_cmp(&ta) != Some(std::cmp::Ordering::Greater) {
            return;
        }
        let (d, n) = (self.degree, self.n);
        self.values.extend_from_slice(ya);
        let start = self.values.len();
        self.values.resize(start + (d - 1) * n, 0.0);
        for j in 1..d {
            let t = ta + (tb - ta) * self.node(j);
            let o = start + (j - 1) * n;
            interp(t, &mut self.values[o..o + n]);
        }
        self.values.extend_from_slice(yb);
        self.starts.push(ta);
        self.ends.push(tb);
    }

    /// Number of pieces (steps, and steps cut by an event).
    pub fn pieces(&self) -> usize {
        self.starts.len()
    }

    /// The interval covered.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((*self.starts.first()?, *self.ends.last()?))
    }

    /// y(t) into `out`; [`OdeError::TimeOutOfRange`] outside the span. At a
    /// time shared by two pieces (a step's end, an event with a reset) the
    /// later piece answers.
    pub fn eval(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        let Some((t0, t_end)) = self.span() else {
            return Err(OdeError::NoDenseOutput);
        };
        if !(t >= t0 && t <= t_end) {
            return Err(OdeError::TimeOutOfRange { t, t0, t_end });
        }
        // Last piece whose start is ≤ t.
        let k = self.starts.partition_point(|&s| s <= t).saturating_sub(1);
        let (ta, tb) = (self.starts[k], self.ends[k]);
        let (d, n) = (self.degree, self.n);
        let vals = &self.values[k * (d + 1) * n..(k + 1) * (d + 1) * n];
        let theta = ((t - ta) / (tb - ta)).min(1.0);
        // Barycentric weights of Chebyshev–Lobatto points: (−1)ʲ δⱼ with
        // δ = ½ at both ends (Berrut & Trefethen, SIAM Review 46 (2004)).
        let mut den = 0.0;
        out.fill(0.0);
        for j in 0..=d {
            let dx = theta - self.node(j);
            let v = &vals[j * n..(j + 1) * n];
            if dx == 0.0 {
                out.copy_from_slice(v);
                return Ok(());
            }
            let mut w = if j % 2 == 0 { 1.0 } else { -1.0 };
            if j == 0 || j == d {
                w *= 0.5;
            }
            let c = w / dx;
            den += c;
            for (o, vi) in out.iter_mut().zip(v) {
                *o += c * vi;
            }
        }
        for o in out.iter_mut() {
            *o /= den;
        }
        Ok(())
    }
}
