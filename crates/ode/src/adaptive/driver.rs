//! The solve loops behind [`crate::solve()`]: adaptive (controller, rejected
//! steps retried, dense output) and fixed-step (Hermite dense output for
//! events and output times). Both record into the same [`Solution`], and
//! both return what they computed when they fail ([`SolveError`]).
//!
//! Both loops are generic over the system and the stepper, so a solve with
//! concrete types is compiled as one unit and the right-hand side inlines
//! into the stage loop; a boxed stepper runs the same code through dynamic
//! dispatch.

use std::borrow::Cow;
use std::cell::Cell;

use super::{AdaptiveStepper, EventScanner, PiController, Tolerances, hermite_cubic, initial_step};
use crate::error::{check_dim, check_dt, check_finite};
use crate::explicit::kernels::{all_finite, zeroed};
use crate::solution::{DenseOutput, Solution, SolveError, SolveStats, Status};
use crate::solve::{Ivp, Output, SolveOptions};
use crate::stepper::{StepStats, Stepper};
use crate::{OdeError, OdeSystem};

/// The system as the adaptive driver hands it to a stepper: every call is
/// forwarded unchanged. After an attempt fails on a non-finite value the
/// driver arms it, and until a step is accepted again it records the
/// earliest derivative f(t, y) that comes out non-finite from a finite y,
/// so a solve
/// that cannot get past a NaN or ∞ in f ends with [`OdeError::NonFinite`]
/// naming that t and component, not with a step-size underflow. Unarmed,
/// it costs one predictable branch per evaluation.
#[derive(Debug)]
pub struct Guarded<'s, S: ?Sized> {
    inner: &'s S,
    armed: Cell<bool>,
    hit: Cell<Option<(f64, usize, f64)>>,
}

impl<'s, S: OdeSystem + ?Sized> Guarded<'s, S> {
    /// Wrap `inner`, unarmed.
    pub fn new(inner: &'s S) -> Self {
        Guarded {
            inner,
            armed: Cell::new(false),
            hit: Cell::new(None),
        }
    }

    fn arm(&self) {
        self.armed.set(true);
    }

    fn disarm(&self) {
        self.armed.set(false);
        self.hit.set(None);
    }

    /// The first non-finite derivative seen since arming, as the error.
    fn failure(&self) -> Option<OdeError> {
        self.hit
            .get()
            .map(|(t, index, value)| OdeError::NonFinite { t, index, value })
    }

    /// Keep the earliest non-finite derivative since arming: the retries
    /// shrink towards the step's start, so it is the nearest to where f
    /// stops being finite.
    #[cold]
    fn check(&self, t: f64, y: &[f64], d: &[f64]) {
        let earlier = self.hit.get().is_none_or(|(th, ..)| t < th);
        if earlier && !all_finite(d) && all_finite(y) {
            let i = d.iter().position(|v| !v.is_finite()).unwrap_or(0);
            self.hit.set(Some((t, i, d[i])));
        }
    }
}

impl<S: OdeSystem + ?Sized> OdeSystem for Guarded<'_, S> {
    #[inline(always)]
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.inner.rhs(t, y, dydt);
        if self.armed.get() {
            self.check(t, y, dydt);
        }
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        self.inner.jacobian(t, y, jac)
    }
    fn jvp(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.inner.jvp(t, y, v, out)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.inner.jacobian_pattern()
    }
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], values: &mut [f64]) -> bool {
        self.inner.jacobian_sparse_values(t, y, values)
    }
    fn is_linear(&self) -> bool {
        self.inner.is_linear()
    }
    #[inline]
    fn rhs_axpy(
        &self,
        t: f64,
        x: &[f64],
        base: &[f64],
        a: f64,
        out: &mut [f64],
        dydt: Option<&mut [f64]>,
    ) -> bool {
        if self.armed.get() {
            // A fused override never hands f out; armed, every derivative
            // must pass `check`, so f goes through `rhs` (the default's two
            // passes, the same bits by the override's contract).
            return crate::system::two_pass_axpy(self, t, x, base, a, out, dydt);
        }
        self.inner.rhs_axpy(t, x, base, a, out, dydt)
    }
}

/// Collects output states; allocation happens only in `new` (for
/// [`Output::Times`] and [`Output::Final`]) or when [`Output::Steps`] grows.
struct Recorder<'o> {
    mode: &'o Output,
    next: usize,
    t: Vec<f64>,
    y: Vec<f64>,
}

impl<'o> Recorder<'o> {
    fn new(mode: &'o Output, n: usize) -> Self {
        Self::reserving(mode, n, 64)
    }

    /// A recorder whose [`Output::Steps`] reserves room for `steps` states
    /// (a fixed-step solve knows its step count), so storing every step
    /// never copies the states already stored.
    fn reserving(mode: &'o Output, n: usize, steps: usize) -> Self {
        let cap = match mode {
            Output::Steps => steps,
            Output::Times(v) => v.len(),
            Output::Final => 1,
        };
        Recorder {
            mode,
            next: 0,
            t: Vec::with_capacity(cap),
            y: Vec::with_capacity(cap * n),
        }
    }

    /// [`Recorder::finish`] for [`Output::Final`] writing the state into
    /// `spare`, an n-sized buffer the solve no longer needs (the fixed-step
    /// driver's other state), instead of a fresh one: at large n a fresh
    /// block costs a page fault per 4 KiB on top of the copy.
    fn finish_into(&mut self, t: f64, y: &[f64], mut spare: Vec<f64>) {
        if matches!(self.mode, Output::Final) {
            self.t.push(t);
            spare.clear();
            spare.extend_from_slice(y);
            self.y = spare;
        }
    }

    #[inline]
    fn push(&mut self, t: f64, y: &[f64]) {
        self.t.push(t);
        self.y.extend_from_slice(y);
    }

    fn start(&mut self, t0: f64, y0: &[f64]) {
        match self.mode {
            Output::Steps => self.push(t0, y0),
            Output::Times(v) => {
                while self.next < v.len() && v[self.next] <= t0 {
                    self.push(v[self.next], y0);
                    self.next += 1;
                }
            }
            Output::Final => {}
        }
    }

    #[inline]
    fn wants_dense(&self, tb: f64) -> bool {
        matches!(self.mode, Output::Times(v) if self.next < v.len() && v[self.next] < tb)
    }

    /// Output for the accepted (part of a) step ending at `tb` with state `yb`.
    #[inline]
    fn step(
        &mut self,
        tb: f64,
        yb: &[f64],
        interp: &mut impl FnMut(f64, &mut [f64]),
        buf: &mut [f64],
    ) {
        match self.mode {
            Output::Steps => self.push(tb, yb),
            Output::Times(v) => {
                while self.next < v.len() && v[self.next] <= tb {
                    let ti = v[self.next];
                    if ti == tb {
                        self.push(ti, yb);
                    } else {
                        interp(ti, buf);
                        self.push(ti, buf);
                    }
                    self.next += 1;
                }
            }
            Output::Final => {}
        }
    }

    fn finish(&mut self, t: f64, y: &[f64]) {
        if matches!(self.mode, Output::Final) {
            self.push(t, y);
        }
    }
}

/// `StepStats` addition, inlined into the step loops.
#[inline(always)]
fn add(total: &mut StepStats, s: &StepStats) {
    total.rhs_evals += s.rhs_evals;
    total.jac_evals += s.jac_evals;
    total.factorizations += s.factorizations;
    total.linear_solves += s.linear_solves;
    total.newton_iters += s.newton_iters;
    total.cg_iters += s.cg_iters;
}

fn invalid(name: &'static str, value: f64, allowed: &'static str) -> OdeError {
    OdeError::InvalidOption {
        name,
        value: format!("{value}"),
        allowed,
    }
}

/// The checks every solve makes before its first step.
fn validate_common(
    opts: &SolveOptions<'_>,
    n: usize,
    sys_dim: usize,
    t0: f64,
    t1: f64,
    y0: &[f64],
) -> Result<(), OdeError> {
    if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
        return Err(OdeError::InvalidInterval { t0, t1 });
    }
    check_dim("system", n, sys_dim)?;
    check_dim("y0", n, y0.len())?;
    check_finite(t0, y0)?;
    if opts.max_steps == 0 {
        return Err(invalid("max_steps", 0.0, "≥ 1"));
    }
    if let Output::Times(v) = &opts.output {
        if let Some(bad) = v
            .iter()
            .find(|t| !(t.is_finite() && **t >= t0 && **t <= t1))
        {
            return Err(invalid("output times", *bad, "finite and inside [t0, t1]"));
        }
        if let Some(w) = v.windows(2).find(|w| w[1] < w[0]) {
            return Err(invalid("output times", w[1], "non-decreasing"));
        }
    }
    Ok(())
}

/// A failure before the first step: the solution is the initial state.
pub(crate) fn up_front<S: OdeSystem + ?Sized>(
    problem: &Ivp<'_, S>,
    method: &str,
    error: OdeError,
) -> SolveError {
    SolveError {
        error,
        solution: Box::new(Solution {
            method: Cow::Owned(method.to_string()),
            n: problem.y0.len(),
            t: Vec::new(),
            y: Vec::new(),
            events: Vec::new(),
            status: Status::Failed,
            t_end: problem.t0,
            y_end: problem.y0.to_vec(),
            stats: SolveStats::default(),
            dense: None,
        }),
    }
}

/// Adaptive solve with a given stepper (monomorphised when `S` and `A` are
/// concrete). Steps are attempted with the PI controller's Δt; rejected
/// attempts are retried with a smaller Δt; output times, events and the
/// kept dense output use the stepper's continuous extension. After an
/// event's reset, step-size selection restarts as at t₀ (fresh derivative,
/// Hairer's initial step, fresh controller), since the state jumped.
///
/// The stepper sees the system through [`Guarded`]. Errors (with the
/// solution so far): [`OdeError::InvalidInterval`],
/// [`OdeError::DimensionMismatch`], [`OdeError::InvalidOption`] (h0, h_max,
/// max_steps, output times, controller, event settings),
/// [`OdeError::NonFinite`] when f is NaN or ∞ at a state the solve reached
/// or in every attempt down to the smallest step,
/// [`OdeError::StepSizeUnderflow`] when Δt < 10 ε |t| otherwise,
/// [`OdeError::TooManySteps`] when the budget is spent,
/// [`OdeError::EventNotFinite`], and any error of the stepper.
///
/// ```
/// use ode::adaptive::{EmbeddedRk, Tolerances};
/// use ode::{Ivp, SolveOptions, solve_adaptive};
/// let decay = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
/// let mut m = EmbeddedRk::dop853(1);
/// let tol = Tolerances::new(1e-10, 1e-12, 1).unwrap();
/// let sol = solve_adaptive(&mut m, &Ivp::new(&decay, (0.0, 1.0), &[1.0]), &tol,
///                          &SolveOptions::default()).unwrap();
/// assert!((sol.y_end[0] - (-1.0f64).exp()).abs() < 1e-10);
/// ```
pub fn solve_adaptive<'s, S, A>(
    stepper: &mut A,
    problem: &Ivp<'s, S>,
    tol: &Tolerances,
    opts: &SolveOptions<'_>,
) -> Result<Solution, SolveError>
where
    S: OdeSystem + ?Sized,
    A: AdaptiveStepper<Guarded<'s, S>> + ?Sized,
{
    let guard = Guarded::new(problem.system);
    let id = Cow::Owned(stepper.id().to_string());
    drive_adaptive(stepper, &guard, &guard, problem, tol, opts, id)
}

/// The adaptive loop. `sys` is what the stepper sees: `guard` itself, or
/// `guard` behind `dyn OdeSystem` for a boxed stepper.
pub(crate) fn drive_adaptive<T, A, U>(
    stepper: &mut A,
    sys: &T,
    guard: &Guarded<'_, U>,
    problem: &Ivp<'_, U>,
    tol: &Tolerances,
    opts: &SolveOptions<'_>,
    method: Cow<'static, str>,
) -> Result<Solution, SolveError>
where
    T: OdeSystem + ?Sized,
    A: AdaptiveStepper<T> + ?Sized,
    U: OdeSystem + ?Sized,
{
    let (t0, t1, y0) = (problem.t0, problem.t1, problem.y0);
    let n = stepper.dim();
    let setup = || -> Result<(PiController, EventScanner), OdeError> {
        validate_common(opts, n, sys.dim(), t0, t1, y0)?;
        check_dim("tolerances", n, tol.dim())?;
        if let Some(h0) = opts.h0
            && !(h0.is_finite() && h0 > 0.0)
        {
            return Err(invalid("h0", h0, "finite and > 0"));
        }
        let h_max = opts.h_max.unwrap_or(f64::INFINITY);
        if h_max.is_nan() || h_max <= 0.0 {
            return Err(invalid("h_max", h_max, "> 0"));
        }
        let cfg = opts
            .controller
            .unwrap_or_else(|| stepper.default_controller());
        cfg.validate()?;
        let scanner = EventScanner::new(opts.events.len(), n, opts.event_samples, opts.event_tol)?;
        Ok((PiController::new(cfg, stepper.error_order()), scanner))
    };
    let (mut ctrl, mut scanner) = match setup() {
        Ok(s) => s,
        Err(e) => return Err(up_front(problem, &method, e)),
    };
    let h_max = opts.h_max.unwrap_or(f64::INFINITY);
    let cfg = opts
        .controller
        .unwrap_or_else(|| stepper.default_controller());
    let k = stepper.error_order();

    let mut stats = SolveStats::default();
    let mut rec = Recorder::new(&opts.output, n);
    let mut events = Vec::new();
    let mut dense = opts
        .dense
        .then(|| DenseOutput::new(n, stepper.dense_degree()));
    // Only the final state: nothing to record per step.
    let records_steps = !matches!(opts.output, Output::Final);
    // The state, the candidate, f at the step start, the initial-step
    // scratch and the output buffer share one block, which becomes the
    // returned final state: a solve allocates little besides its result
    // (an allocation costs as much as a step of a small system), and
    // accepting a step swaps two slices instead of copying.
    let mut scratch = zeroed(6 * n);
    let mut swapped = false;
    let (mut y, rest) = scratch.split_at_mut(n);
    for (a, b) in y.iter_mut().zip(y0) {
        *a = *b;
    }
    let (mut y_new, rest) = rest.split_at_mut(n);
    let (f0, rest) = rest.split_at_mut(n);
    let (work, buf) = rest.split_at_mut(2 * n);

    AdaptiveStepper::reset(stepper);
    rec.start(t0, y);
    let mut t = t0;
    let outcome = (|| -> Result<Status, OdeError> {
        scanner.init(&opts.events, t0, y)?;
        if t1 <= t0 {
            return Ok(Status::Completed);
        }
        // Step-size selection from scratch at (t, y): at t₀ and after a
        // reset. Returns the first step.
        let restart = |t: f64,
                       y: &[f64],
                       f0: &mut [f64],
                       work: &mut [f64],
                       stepper: &mut A,
                       stats: &mut SolveStats|
         -> Result<f64, OdeError> {
            sys.rhs(t, y, f0);
            stats.work.rhs_evals += 1;
            if !f0.iter().all(|v| v.is_finite()) {
                check_finite(t, f0)?;
            }
            stepper.seed_derivative(t, y, f0);
            Ok(match opts.h0 {
                Some(h) => h,
                None => {
                    stats.work.rhs_evals += 1;
                    initial_step(sys, t, y, f0, stepper.initial_step_order(), tol, work)
                }
            })
        };
        let mut h = restart(t, y, f0, work, stepper, &mut stats)?;
        // Δt of the last attempt if it came out non-finite.
        let mut last_nonfinite: Option<f64> = None;
        loop {
            // A remainder at the level of t's rounding is the end, not a step.
            if t1 - t <= 10.0 * f64::EPSILON * t1.abs() {
                t = t1;
                return Ok(Status::Completed);
            }
            if stats.accepted + stats.rejected >= opts.max_steps {
                return Err(OdeError::TooManySteps {
                    t,
                    max_steps: opts.max_steps as usize,
                });
            }
            let mut dt = h.min(h_max);
            // Stretch the step by up to 1 % rather than leave a sliver.
            let last = t + 1.01 * dt >= t1;
            if last {
                dt = t1 - t;
            }
            if dt.is_nan() || dt < 10.0 * f64::EPSILON * t.abs() || dt < f64::MIN_POSITIVE {
                // Failing non-finitely down to the smallest step: f itself
                // is not finite ahead, which no step size can cure. The
                // last attempt may have run before the guard was armed:
                // repeat it watched to name the culprit.
                if guard.failure().is_none()
                    && let Some(d) = last_nonfinite
                {
                    guard.arm();
                    let a = stepper.attempt(sys, t, d, y, y_new, tol)?;
                    add(&mut stats.work, &a.stats);
                }
                return Err(guard
                    .failure()
                    .unwrap_or(OdeError::StepSizeUnderflow { t, dt }));
            }
            let a = stepper.attempt(sys, t, dt, y, y_new, tol)?;
            add(&mut stats.work, &a.stats);
            last_nonfinite = (!a.err.is_finite()).then_some(dt);
            if !a.err.is_finite() && !guard.armed.get() {
                // A non-finite attempt: f at the step's start must be
                // finite (a state the solve reached), else no step can
                // pass. Whatever the stepper carried (an FSAL stage, a
                // Jacobian) may hold the non-finite values: it starts the
                // retries from the state alone, and f is watched.
                sys.rhs(t, y, f0);
                stats.work.rhs_evals += 1;
                check_finite(t, f0)?;
                AdaptiveStepper::reset(stepper);
                stepper.seed_derivative(t, y, f0);
                guard.arm();
            }
            let (ok, fac) = ctrl.propose(a.err);
            h = dt * fac;
            if !ok {
                stats.rejected += 1;
                if let Some(hp) = stepper.proposed_step() {
                    h = hp;
                }
                continue;
            }
            if guard.armed.get() {
                guard.disarm();
            }
            stats.accepted += 1;
            stepper.accept();
            if let Some(hp) = stepper.proposed_step() {
                h = hp;
            }
            let t_new = if last { t1 } else { t + dt };
            if !opts.events.is_empty() || dense.is_some() || rec.wants_dense(t_new) {
                stats.work += stepper.prepare_dense(sys);
            }
            let st: &A = stepper;
            let mut interp = |tt: f64, out: &mut [f64]| st.dense((tt - t) / dt, out);
            let cut = if opts.events.is_empty() {
                None
            } else {
                scanner.scan(&opts.events, t, t_new, &mut interp, &mut events)?
            };
            match cut {
                None => {
                    if records_steps {
                        rec.step(t_new, y_new, &mut interp, buf);
                    }
                    if let Some(d) = dense.as_mut() {
                        d.push(t, y, t_new, y_new, &mut interp);
                    }
                    std::mem::swap(&mut y, &mut y_new);
                    swapped = !swapped;
                    t = t_new;
                    if last {
                        return Ok(Status::Completed);
                    }
                }
                Some((t_ev, i)) => {
                    rec.step(t_ev, &scanner.y_event, &mut interp, buf);
                    if let Some(d) = dense.as_mut() {
                        d.push(t, y, t_ev, &scanner.y_event, &mut interp);
                    }
                    y.copy_from_slice(&scanner.y_event);
                    let ev = &opts.events[i];
                    ev.apply_reset(t_ev, y);
                    check_finite(t_ev, y)?;
                    t = t_ev;
                    if ev.is_terminal() {
                        return Ok(Status::Terminated { event: i });
                    }
                    if scanner.accumulates(i, t_ev) {
                        return Ok(Status::Zeno { event: i });
                    }
                    // The state jumped: the stepper forgets what it carried
                    // and the step size is chosen anew, as at t₀.
                    AdaptiveStepper::reset(stepper);
                    ctrl = PiController::new(cfg, k);
                    h = restart(t, y, f0, work, stepper, &mut stats)?;
                    scanner.init(&opts.events, t, y)?;
                }
            }
        }
    })();
    let (status, error) = match outcome {
        Ok(s) => (s, None),
        Err(e) => (Status::Failed, Some(e)),
    };
    rec.finish(t, y);
    if swapped {
        scratch.copy_within(n..2 * n, 0);
    }
    scratch.truncate(n);
    // Small blocks keep their spare capacity (a few KiB at most) rather
    // than pay a reallocation; large ones give it back.
    if n > 64 {
        scratch.shrink_to_fit();
    }
    let sol = Solution {
        method,
        n,
        t: rec.t,
        y: rec.y,
        events,
        status,
        t_end: t,
        y_end: scratch,
        stats,
        dense,
    };
    match error {
        None => Ok(sol),
        Some(error) => Err(SolveError {
            error,
            solution: Box::new(sol),
        }),
    }
}

/// Fixed-step solve with a given stepper: steps tₖ = t_a + kΔt from the
/// start (or the last event reset) t_a, the last one shortened to land on
/// t1. Output times, events and the kept dense output use the cubic
/// Hermite interpolant of (yₙ, f(tₙ, yₙ), yₙ₊₁, f(tₙ₊₁, yₙ₊₁)), whose
/// derivative evaluations (one per step, reused across steps) are counted
/// in the statistics; without them nothing extra is evaluated. The state
/// alternates between two buffers ([`Stepper::step_into`]), so a failed
/// step leaves the last good state in the solution.
///
/// ```
/// use ode::{ExplicitRk, Ivp, Output, SolveOptions, solve_fixed};
/// let decay = ode::from_fn(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
/// let mut rk4 = ExplicitRk::rk4(1);
/// let opts = SolveOptions { output: Output::Final, ..Default::default() };
/// let sol = solve_fixed(&mut rk4, &Ivp::new(&decay, (0.0, 1.0), &[1.0]), 0.01, &opts).unwrap();
/// assert_eq!(sol.stats.accepted, 100);
/// assert!((sol.y_end[0] - (-1.0f64).exp()).abs() < 1e-9);
/// ```
pub fn solve_fixed<S, St>(
    stepper: &mut St,
    problem: &Ivp<'_, S>,
    dt: f64,
    opts: &SolveOptions<'_>,
) -> Result<Solution, SolveError>
where
    S: OdeSystem + ?Sized,
    St: Stepper<S> + ?Sized,
{
    let id = Cow::Owned(stepper.id().to_string());
    drive_fixed(stepper, problem.system, problem, dt, opts, id)
}

/// The fixed-step loop; `sys` is the system the stepper sees.
pub(crate) fn drive_fixed<T, St, U>(
    stepper: &mut St,
    sys: &T,
    problem: &Ivp<'_, U>,
    dt: f64,
    opts: &SolveOptions<'_>,
    method: Cow<'static, str>,
) -> Result<Solution, SolveError>
where
    T: OdeSystem + ?Sized,
    St: Stepper<T> + ?Sized,
    U: OdeSystem + ?Sized,
{
    let (t0, t1, y0) = (problem.t0, problem.t1, problem.y0);
    let n = sys.dim();
    let setup = || -> Result<EventScanner, OdeError> {
        check_dt(dt)?;
        validate_common(opts, n, sys.dim(), t0, t1, y0)?;
        EventScanner::new(opts.events.len(), n, opts.event_samples, opts.event_tol)
    };
    let mut scanner = match setup() {
        Ok(s) => s,
        Err(e) => return Err(up_front(problem, &method, e)),
    };
    let mut dense = opts.dense.then(|| DenseOutput::new(n, 3));
    let need_interp =
        !opts.events.is_empty() || matches!(opts.output, Output::Times(_)) || dense.is_some();
    // Without interpolation the output is every step or only the end:
    // decided once here, not by matching the mode on every step.
    let every_step = matches!(opts.output, Output::Steps);

    let mut stats = SolveStats::default();
    // t0, the grid points and the output times: at most this many states.
    let times = match &opts.output {
        Output::Times(v) => v.len(),
        _ => 0,
    };
    // Reserved up front only while that is modest (256 MiB); a larger
    // output grows as it is stored, as an adaptive one does.
    let grid = ((t1 - t0) / dt).ceil() + 2.0 + times as f64;
    let states = if grid.is_finite() && grid * (n.max(1) as f64) * 8.0 <= (256u64 << 20) as f64 {
        grid as usize
    } else {
        64
    };
    // Output::Final keeps the state in the spare buffer at the end
    // (`finish_into`), so it reserves no state of its own.
    let width = if matches!(opts.output, Output::Final) {
        0
    } else {
        n
    };
    let mut rec = Recorder::reserving(&opts.output, width, states);
    let mut events = Vec::new();
    let mut y = y0.to_vec();
    // The interpolation buffers exist only when something needs them: a
    // plain solve allocates just its two states and its output.
    let mut y_new = zeroed(n);
    let m = if need_interp { n } else { 0 };
    let mut f_old = zeroed(m);
    let mut f_new = zeroed(m);
    let mut buf = zeroed(m);

    stepper.reset();
    rec.start(t0, &y);
    let mut t = t0;
    let outcome = (|| -> Result<Status, OdeError> {
        scanner.init(&opts.events, t0, &y)?;
        if need_interp && t1 > t0 {
            sys.rhs(t0, &y, &mut f_old);
            stats.work.rhs_evals += 1;
        }
        let (mut anchor, mut k) = (t0, 0u64);
        while t1 - t > 1e-12 * dt.max(t1.abs()) {
            if stats.accepted >= opts.max_steps {
                return Err(OdeError::TooManySteps {
                    t,
                    max_steps: opts.max_steps as usize,
                });
            }
            // Times from the anchor, not by accumulating t += Δt, so
            // round-off neither adds nor drops a sliver step.
            let mut t_new = anchor + (k + 1) as f64 * dt;
            if t_new > t1 - 1e-12 * dt.max(t1.abs()) {
                t_new = t1;
            }
            let h = t_new - t;
            let st = stepper.step_into(sys, t, h, &y, &mut y_new)?;
            add(&mut stats.work, &st);
            stats.accepted += 1;
            k += 1;
            if !need_interp {
                std::mem::swap(&mut y, &mut y_new);
                if every_step {
                    rec.push(t_new, &y);
                }
                t = t_new;
                continue;
            }
            sys.rhs(t_new, &y_new, &mut f_new);
            stats.work.rhs_evals += 1;
            let (ya, fa, yb, fb) = (&y, &f_old, &y_new, &f_new);
            let mut interp =
                |tt: f64, out: &mut [f64]| hermite_cubic((tt - t) / h, h, ya, fa, yb, fb, out);
            let cut = scanner.scan(&opts.events, t, t_new, &mut interp, &mut events)?;
            match cut {
                None => {
                    rec.step(t_new, yb, &mut interp, &mut buf);
                    if let Some(d) = dense.as_mut() {
                        d.push(t, ya, t_new, yb, &mut interp);
                    }
                    std::mem::swap(&mut f_old, &mut f_new);
                    std::mem::swap(&mut y, &mut y_new);
                    t = t_new;
                }
                Some((t_ev, i)) => {
                    rec.step(t_ev, &scanner.y_event, &mut interp, &mut buf);
                    if let Some(d) = dense.as_mut() {
                        d.push(t, ya, t_ev, &scanner.y_event, &mut interp);
                    }
                    y.copy_from_slice(&scanner.y_event);
                    let ev = &opts.events[i];
                    ev.apply_reset(t_ev, &mut y);
                    check_finite(t_ev, &y)?;
                    t = t_ev;
                    if ev.is_terminal() {
                        return Ok(Status::Terminated { event: i });
                    }
                    if scanner.accumulates(i, t_ev) {
                        return Ok(Status::Zeno { event: i });
                    }
                    // The state jumped: the grid restarts at the event and
                    // the stepper forgets anything carried from the old state.
                    anchor = t_ev;
                    k = 0;
                    stepper.reset();
                    sys.rhs(t, &y, &mut f_old);
                    stats.work.rhs_evals += 1;
                    scanner.init(&opts.events, t, &y)?;
                }
            }
        }
        t = t1;
        Ok(Status::Completed)
    })();
    let (status, error) = match outcome {
        Ok(s) => (s, None),
        Err(e) => (Status::Failed, Some(e)),
    };
    rec.finish_into(t, &y, y_new);
    let sol = Solution {
        method,
        n,
        t: rec.t,
        y: rec.y,
        events,
        status,
        t_end: t,
        y_end: y,
        stats,
        dense,
    };
    match error {
        None => Ok(sol),
        Some(error) => Err(SolveError {
            error,
            solution: Box::new(sol),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f = (y₀, 1/(1 − t)): ∞ at t = 1 from a finite y, with a fused
    /// update that never materialises f.
    struct Pole;
    impl OdeSystem for Pole {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[0];
            d[1] = 1.0 / (1.0 - t);
        }
        fn rhs_axpy(
            &self,
            t: f64,
            x: &[f64],
            base: &[f64],
            a: f64,
            out: &mut [f64],
            dydt: Option<&mut [f64]>,
        ) -> bool {
            let f = [x[0], 1.0 / (1.0 - t)];
            if let Some(d) = dydt {
                d.copy_from_slice(&f);
            }
            out[0] = base[0] + a * f[0];
            out[1] = base[1] + a * f[1];
            out.iter().all(|v| v.is_finite())
        }
    }

    #[test]
    fn an_armed_guard_sees_the_derivative_of_a_fused_update() {
        let y = [1.0, 0.0];
        let mut out = [0.0; 2];
        let g = Guarded::new(&Pole);
        // Unarmed: the override runs and nothing is recorded.
        assert!(!g.rhs_axpy(1.0, &y, &y, 0.1, &mut out, None));
        assert!(g.failure().is_none());
        for dydt in [None, Some(&mut [0.0; 2][..])] {
            g.disarm();
            g.arm();
            let ok = g.rhs_axpy(1.0, &y, &y, 0.1, &mut out, dydt);
            assert!(!ok);
            // The same bits as the override: out = y + 0.1·(1, ∞).
            assert_eq!(out, [1.1, f64::INFINITY]);
            match g.failure() {
                Some(OdeError::NonFinite { t, index, value }) => {
                    assert_eq!((t, index), (1.0, 1));
                    assert_eq!(value, f64::INFINITY);
                }
                other => panic!("expected NonFinite at t = 1, got {other:?}"),
            }
        }
    }
}
