//! Event location on the dense output (zero crossings of g(t, y)).
//!
//! After every accepted step each event function is followed along the
//! step's continuous extension y(t) as G(t) = g(t, y(t)), at `samples`
//! equally spaced points and, at each of them, through its slope G'(t) (a
//! one-sided difference of G over √ε of the step). A crossing is bracketed
//! either by a sign change of G between two samples, or by a sign change of
//! G' there: an extremum inside the interval, which is located (bisection
//! on the sign of G') far enough to see whether G reaches the other side.
//! So a g that dips through zero and back between two samples (a ball's
//! whole flight inside one step) is not missed; only two extrema closer than
//! Δt/`samples` can hide a pair of zeros.
//!
//! Each bracketed crossing is located by the Illinois variant of regula
//! falsi on G until the bracket is shorter than `event_tol · max(1, |t|)`.
//! The reported time is the bracket's end on the far side of the crossing,
//! so after a reset the same root is not found again.
//!
//! **Definitions.** A zero of g at the start of the integration (or at the
//! state an event's reset leaves) is not an event there: crossings are
//! counted from the sign g takes just after it. An event function that
//! returns NaN ends the solve with [`OdeError::EventNotFinite`].
//!
//! **Accumulating events (Zeno).** When two successive resets of the same
//! event are closer than [`ZENO_RESOLUTIONS`] times the location resolution
//! `event_tol · max(1, |t|)`, the events can no longer be told apart (a
//! bouncing ball coming to rest makes infinitely many bounces before a
//! finite time); the solve stops there with
//! [`Status::Zeno`](crate::Status::Zeno) instead of stepping past an
//! unresolved accumulation point.

use crate::OdeError;

/// Which zero crossings of g count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Direction {
    /// g goes from negative to ≥ 0.
    Rising,
    /// g goes from positive to ≤ 0.
    Falling,
    /// Either.
    Both,
}

impl Direction {
    #[inline]
    fn crosses(self, ga: f64, gb: f64) -> bool {
        let rising = ga < 0.0 && gb >= 0.0;
        let falling = ga > 0.0 && gb <= 0.0;
        match self {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Both => rising || falling,
        }
    }
}

/// Event function g(t, y).
pub type EventFn<'a> = Box<dyn Fn(f64, &[f64]) -> f64 + 'a>;
/// State reset applied at an event: y ← r(t, y).
pub type ResetFn<'a> = Box<dyn Fn(f64, &mut [f64]) + 'a>;

/// An event: a zero crossing of g(t, y) in a direction, optionally terminal,
/// optionally resetting the state (a bounce, a switch) before integration
/// continues from the event time (with step-size selection restarted as at
/// t₀, since the state jumped).
///
/// A ball dropped from 1 m bounces with restitution 0.9 (the lecture's
/// point–plane response v' = −c_R v, slide "Collision Response"); its
/// bounces accumulate before t ≈ 8.58 s, where the solve stops with
/// [`Status::Zeno`](crate::Status::Zeno) instead of letting the ball
/// fall through the floor (`tests/regress_bouncing_ball.rs` checks the
/// first 20 bounce times against the closed form):
///
/// ```
/// use ode::{Direction, Event, Ivp, Output, Scheme, SolveOptions, Status};
/// let g = 9.81;
/// let ball = ode::from_fn(2, |_t, y: &[f64], d: &mut [f64]| { d[0] = y[1]; d[1] = -g; });
/// let bounce = Event::new(|_t, y: &[f64]| y[0])
///     .direction(Direction::Falling)
///     .reset(|_t, y: &mut [f64]| y[1] = -0.9 * y[1]);
/// let opts = SolveOptions { events: vec![bounce], output: Output::Final, ..Default::default() };
/// let sol = ode::solve(&Ivp::new(&ball, (0.0, 10.0), &[1.0, 0.0]), "dopri5",
///                      Scheme::adaptive(1e-9, 1e-9), &opts).unwrap();
/// let first = (2.0 / g).sqrt();
/// assert!((sol.events[0].t - first).abs() < 1e-9);
/// assert_eq!(sol.status, Status::Zeno { event: 0 });
/// let rest = first * (1.0 + 2.0 * 0.9 / (1.0 - 0.9)); // t₁ + Σ 2 eᵏ V/g
/// assert!((sol.t_end - rest).abs() < 1e-6 && sol.y_end[0] > -1e-9);
/// ```
pub struct Event<'a> {
    g: EventFn<'a>,
    direction: Direction,
    terminal: bool,
    reset: Option<ResetFn<'a>>,
}

impl std::fmt::Debug for Event<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .field("reset", &self.reset.is_some())
            .finish()
    }
}

impl<'a> Event<'a> {
    /// An event on the zeros of `g`, both directions, not terminal, no reset.
    pub fn new(g: impl Fn(f64, &[f64]) -> f64 + 'a) -> Self {
        Event {
            g: Box::new(g),
            direction: Direction::Both,
            terminal: false,
            reset: None,
        }
    }
    /// Count only crossings in this direction.
    pub fn direction(mut self, d: Direction) -> Self {
        self.direction = d;
        self
    }
    /// Stop the solve at this event.
    pub fn terminal(mut self) -> Self {
        self.terminal = true;
        self
    }
    /// Apply `r` to the state at the event and continue from there.
    pub fn reset(mut self, r: impl Fn(f64, &mut [f64]) + 'a) -> Self {
        self.reset = Some(Box::new(r));
        self
    }
    /// `true` if the solve stops here.
    pub fn is_terminal(&self) -> bool {
        self.terminal
    }
    /// g(t, y).
    #[inline]
    pub fn value(&self, t: f64, y: &[f64]) -> f64 {
        (self.g)(t, y)
    }
    /// Apply the reset, if any; `true` if there was one.
    pub fn apply_reset(&self, t: f64, y: &mut [f64]) -> bool {
        match &self.reset {
            Some(r) => {
                r(t, y);
                true
            }
            None => false,
        }
    }
    fn cuts(&self) -> bool {
        self.terminal || self.reset.is_some()
    }
}

/// One located event.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EventRecord {
    /// Index of the event in the options' list.
    pub index: usize,
    /// Event time (within the stated tolerance).
    pub t: f64,
    /// State at the event, before any reset.
    pub y: Vec<f64>,
}

/// Successive resets of one event closer than this many location
/// resolutions (`event_tol · max(1, |t|)`) mean the events accumulate.
pub const ZENO_RESOLUTIONS: f64 = 1e3;

/// Preallocated state of event detection across steps.
#[derive(Debug)]
pub(crate) struct EventScanner {
    /// G at the start of the next step.
    g_left: Vec<f64>,
    g_p: Vec<f64>,
    d_p: Vec<f64>,
    /// G just after p (the probe of the slope), used when G(p) = 0.
    g_p_after: Vec<f64>,
    g_q: Vec<f64>,
    d_q: Vec<f64>,
    y_q: Vec<f64>,
    /// State at the last located event.
    pub(crate) y_event: Vec<f64>,
    /// Time of the last reset (or terminal stop) of each event.
    last_cut: Vec<f64>,
    samples: usize,
    tol: f64,
    /// The slope's difference step on the current step, √ε (tb − ta).
    delta: f64,
}

/// G(t) = g(t, y(t)) on the dense output, NaN an error.
fn eval_g(
    e: &Event<'_>,
    index: usize,
    t: f64,
    y: &mut [f64],
    interp: &mut impl FnMut(f64, &mut [f64]),
) -> Result<f64, OdeError> {
    interp(t, y);
    checked(e, index, t, y)
}

#[inline]
fn checked(e: &Event<'_>, index: usize, t: f64, y: &[f64]) -> Result<f64, OdeError> {
    let g = e.value(t, y);
    if g.is_nan() {
        return Err(OdeError::EventNotFinite { index, t, value: g });
    }
    Ok(g)
}

/// −1, 0 or 1.
#[inline]
fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl EventScanner {
    pub(crate) fn new(
        n_events: usize,
        n: usize,
        samples: usize,
        tol: f64,
    ) -> Result<Self, OdeError> {
        if samples == 0 {
            return Err(OdeError::InvalidOption {
                name: "event_samples",
                value: "0".into(),
                allowed: "≥ 1",
            });
        }
        if !(tol.is_finite() && tol > 0.0) {
            return Err(OdeError::InvalidOption {
                name: "event_tol",
                value: format!("{tol}"),
                allowed: "finite and > 0",
            });
        }
        // No events, no buffers: a plain solve pays nothing here.
        if n_events == 0 {
            return Ok(EventScanner {
                g_left: Vec::new(),
                g_p: Vec::new(),
                d_p: Vec::new(),
                g_p_after: Vec::new(),
                g_q: Vec::new(),
                d_q: Vec::new(),
                y_q: Vec::new(),
                y_event: Vec::new(),
                last_cut: Vec::new(),
                samples,
                tol,
                delta: 0.0,
            });
        }
        let (e, m) = (n_events, n);
        let v = |len: usize, x: f64| vec![x; len];
        Ok(EventScanner {
            g_left: v(e, 0.0),
            g_p: v(e, 0.0),
            d_p: v(e, 0.0),
            g_p_after: v(e, 0.0),
            g_q: v(e, 0.0),
            d_q: v(e, 0.0),
            y_q: v(m, 0.0),
            y_event: v(m, 0.0),
            last_cut: v(e, f64::NAN),
            samples,
            tol,
            delta: 0.0,
        })
    }

    /// G at the start of the next step (the integration's start, or the
    /// state a reset left).
    pub(crate) fn init(&mut self, events: &[Event<'_>], t: f64, y: &[f64]) -> Result<(), OdeError> {
        for (i, (g, e)) in self.g_left.iter_mut().zip(events).enumerate() {
            *g = checked(e, i, t, y)?;
        }
        Ok(())
    }

    /// Record a reset (or terminal stop) of event `i` at `t`; `true` if it
    /// follows the previous one of the same event by less than
    /// [`ZENO_RESOLUTIONS`] location resolutions.
    pub(crate) fn accumulates(&mut self, i: usize, t: f64) -> bool {
        let prev = std::mem::replace(&mut self.last_cut[i], t);
        prev.is_finite() && t - prev <= ZENO_RESOLUTIONS * self.tol * t.abs().max(1.0)
    }

    /// The slopes G' of every event at `x` in [ta, tb] from the values
    /// already in `g_p` (`at_p`) or `g_q`: a one-sided difference over
    /// √ε (tb − ta), inside the step so the dense output is valid there,
    /// one interpolation for all events. At p it also keeps G just after x.
    fn slopes(
        &mut self,
        events: &[Event<'_>],
        x: f64,
        ta: f64,
        tb: f64,
        at_p: bool,
        interp: &mut impl FnMut(f64, &mut [f64]),
    ) -> Result<(), OdeError> {
        let delta = 1.5e-8 * (tb - ta);
        self.delta = delta;
        let forward = x + delta <= tb;
        let xs = if forward { x + delta } else { x - delta };
        if delta > 0.0 {
            interp(xs, &mut self.y_q);
        }
        for (i, e) in events.iter().enumerate() {
            let g = if at_p { self.g_p[i] } else { self.g_q[i] };
            let (d, after) = if delta > 0.0 {
                let gs = checked(e, i, xs, &self.y_q)?;
                if forward {
                    ((gs - g) / delta, gs)
                } else {
                    ((g - gs) / delta, g)
                }
            } else {
                (0.0, g)
            };
            if at_p {
                self.d_p[i] = d;
                self.g_p_after[i] = after;
            } else {
                self.d_q[i] = d;
            }
        }
        Ok(())
    }

    /// Scan the accepted step [ta, tb] with interpolant `interp`. Records
    /// every located event; returns `Some((t, index))` at the first event
    /// that is terminal or resets (its state is in `y_event`), else `None`.
    pub(crate) fn scan(
        &mut self,
        events: &[Event<'_>],
        ta: f64,
        tb: f64,
        interp: &mut impl FnMut(f64, &mut [f64]),
        records: &mut Vec<EventRecord>,
    ) -> Result<Option<(f64, usize)>, OdeError> {
        if events.is_empty() {
            return Ok(None);
        }
        let mut p = ta;
        self.g_p.copy_from_slice(&self.g_left);
        self.slopes(events, ta, ta, tb, true, interp)?;
        for j in 1..=self.samples {
            let q = if j == self.samples {
                tb
            } else {
                ta + (tb - ta) * (j as f64 / self.samples as f64)
            };
            interp(q, &mut self.y_q);
            for (i, e) in events.iter().enumerate() {
                self.g_q[i] = checked(e, i, q, &self.y_q)?;
            }
            self.slopes(events, q, ta, tb, false, interp)?;
            loop {
                let mut best: Option<(f64, usize)> = None;
                for (i, e) in events.iter().enumerate() {
                    if let Some(root) = self.first_root(e, i, p, q, interp)?
                        && best.is_none_or(|(bt, _)| root < bt)
                    {
                        best = Some((root, i));
                    }
                }
                let Some((t_ev, i)) = best else { break };
                interp(t_ev, &mut self.y_event);
                records.push(EventRecord {
                    index: i,
                    t: t_ev,
                    y: self.y_event.clone(),
                });
                if events[i].cuts() {
                    return Ok(Some((t_ev, i)));
                }
                // Continue from the event: every function restarts there.
                p = t_ev;
                for (k, e) in events.iter().enumerate() {
                    self.g_p[k] = checked(e, k, t_ev, &self.y_event)?;
                }
                self.slopes(events, t_ev, ta, tb, true, interp)?;
            }
            p = q;
            self.g_p.copy_from_slice(&self.g_q);
            self.d_p.copy_from_slice(&self.d_q);
            // G just after a sample only matters where G vanishes there.
            self.g_p_after.copy_from_slice(&self.g_q);
        }
        self.g_left.copy_from_slice(&self.g_p);
        Ok(None)
    }

    /// The first zero of event `i` in (p, q] in its direction, if any, with
    /// at most one extremum of G inside.
    fn first_root(
        &mut self,
        e: &Event<'_>,
        i: usize,
        p: f64,
        q: f64,
        interp: &mut impl FnMut(f64, &mut [f64]),
    ) -> Result<Option<f64>, OdeError> {
        let (gp, dp, gq, dq) = (self.g_p[i], self.d_p[i], self.g_q[i], self.d_q[i]);
        if q <= p {
            return Ok(None);
        }
        // G = 0 at p (the start, or a reset): the sign it takes just after.
        let (mut a, mut ga) = (p, gp);
        if gp == 0.0 {
            ga = self.g_p_after[i];
            a = p + self.delta;
            if ga == 0.0 || a >= q {
                return Ok(None);
            }
        }
        let s = sign(ga);
        if e.direction.crosses(ga, gq) {
            return Ok(Some(self.locate(e, i, a, ga, q, gq, interp)?));
        }
        if sign(gq) == -s {
            // A crossing the direction does not count (one extremum at most).
            return Ok(None);
        }
        // Same sign at both ends: a pair of zeros needs an extremum of the
        // opposite kind (a minimum of a positive G, a maximum of a negative).
        if !(sign(dp) == -s && sign(dq) == s) {
            return Ok(None);
        }
        let Some((m, gm)) = self.beyond_extremum(e, i, a, q, s, interp)? else {
            return Ok(None);
        };
        if e.direction.crosses(ga, gm) {
            return Ok(Some(self.locate(e, i, a, ga, m, gm, interp)?));
        }
        if e.direction.crosses(gm, gq) {
            return Ok(Some(self.locate(e, i, m, gm, q, gq, interp)?));
        }
        Ok(None)
    }

    /// A point of (a, b) where G has the sign −s, found by bisection on the
    /// sign of G' towards the extremum; `None` if the extremum stays on the
    /// side s to within the location resolution.
    fn beyond_extremum(
        &mut self,
        e: &Event<'_>,
        i: usize,
        mut a: f64,
        mut b: f64,
        s: f64,
        interp: &mut impl FnMut(f64, &mut [f64]),
    ) -> Result<Option<(f64, f64)>, OdeError> {
        let width = b - a;
        for _ in 0..100 {
            if b - a <= self.tol * b.abs().max(1.0) {
                break;
            }
            let m = 0.5 * (a + b);
            let gm = eval_g(e, i, m, &mut self.y_q, interp)?;
            if sign(gm) == -s {
                return Ok(Some((m, gm)));
            }
            let delta = (1.5e-8 * width).min(0.25 * (b - a));
            let gd = eval_g(e, i, m + delta, &mut self.y_q, interp)?;
            // G moves towards the other side while its slope has sign −s.
            if sign(gd - gm) == -s {
                a = m;
            } else {
                b = m;
            }
        }
        Ok(None)
    }

    /// Illinois regula falsi on [a, b] with g(a), g(b) on opposite sides (or
    /// g(b) = 0); returns the end of the final bracket on b's side.
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &mut self,
        e: &Event<'_>,
        i: usize,
        mut a: f64,
        mut ga: f64,
        mut b: f64,
        mut gb: f64,
        interp: &mut impl FnMut(f64, &mut [f64]),
    ) -> Result<f64, OdeError> {
        if gb == 0.0 {
            return Ok(b);
        }
        let after_positive = gb > 0.0;
        let mut side = 0i8;
        for it in 0..200 {
            if b - a <= self.tol * b.abs().max(1.0) {
                break;
            }
            let mut c = (a * gb - b * ga) / (gb - ga);
            // Bisect if the secant leaves the bracket or stalls (Illinois
            // converges superlinearly; this only guards the worst case).
            if !(c > a && c < b) || it >= 60 {
                c = 0.5 * (a + b);
            }
            let gc = eval_g(e, i, c, &mut self.y_q, interp)?;
            if gc == 0.0 {
                return Ok(c);
            }
            if (gc > 0.0) == after_positive {
                b = c;
                gb = gc;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            }
        }
        Ok(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions() {
        assert!(Direction::Rising.crosses(-1.0, 0.0));
        assert!(!Direction::Rising.crosses(0.0, 1.0));
        assert!(Direction::Falling.crosses(1.0, -1.0));
        assert!(!Direction::Falling.crosses(-1.0, 1.0));
        assert!(Direction::Both.crosses(1.0, -1.0) && Direction::Both.crosses(-1.0, 1.0));
    }

    #[test]
    fn finds_both_roots_inside_one_interval() {
        // y(t) = t on [0, 1], g = (y − 0.4)(y − 0.6): positive at both ends.
        let ev = [Event::new(|_t, y: &[f64]| (y[0] - 0.4) * (y[0] - 0.6))];
        let mut sc = EventScanner::new(1, 1, 8, 1e-14).unwrap();
        sc.init(&ev, 0.0, &[0.0]).unwrap();
        let mut recs = Vec::new();
        let mut interp = |t: f64, out: &mut [f64]| out[0] = t;
        assert!(
            sc.scan(&ev, 0.0, 1.0, &mut interp, &mut recs)
                .unwrap()
                .is_none()
        );
        assert_eq!(recs.len(), 2);
        assert!((recs[0].t - 0.4).abs() < 1e-13 && (recs[1].t - 0.6).abs() < 1e-13);
    }

    /// G(t) = 1 − 100 (t − ½)² + … : a narrow dip below zero strictly
    /// between two of the 8 samples (at 0.5 ± 0.0125 around the minimum
    /// at 0.53), found from the slope's sign change.
    #[test]
    fn a_dip_between_two_samples_is_bracketed_by_the_slope() {
        // y(t) = t; g = (y − 0.53)² − 1e-4 < 0 only on (0.52, 0.54),
        // inside the sample interval (0.5, 0.625).
        let ev = [Event::new(|_t, y: &[f64]| (y[0] - 0.53).powi(2) - 1e-4)];
        for samples in [8, 1] {
            let mut sc = EventScanner::new(1, 1, samples, 1e-14).unwrap();
            sc.init(&ev, 0.0, &[0.0]).unwrap();
            let mut recs = Vec::new();
            let mut interp = |t: f64, out: &mut [f64]| out[0] = t;
            sc.scan(&ev, 0.0, 1.0, &mut interp, &mut recs).unwrap();
            assert_eq!(recs.len(), 2, "{samples} samples: {recs:?}");
            assert!((recs[0].t - 0.52).abs() < 1e-12 && (recs[1].t - 0.54).abs() < 1e-12);
        }
    }

    #[test]
    fn nan_from_an_event_function_is_an_error() {
        let ev = [Event::new(
            |t, _y: &[f64]| if t > 0.3 { f64::NAN } else { 1.0 },
        )];
        let mut sc = EventScanner::new(1, 1, 8, 1e-14).unwrap();
        sc.init(&ev, 0.0, &[0.0]).unwrap();
        let mut interp = |t: f64, out: &mut [f64]| out[0] = t;
        let r = sc.scan(&ev, 0.0, 1.0, &mut interp, &mut Vec::new());
        assert!(
            matches!(r, Err(OdeError::EventNotFinite { index: 0, t, .. }) if t > 0.3 && t <= 0.375),
            "{r:?}"
        );
    }

    #[test]
    fn a_zero_at_the_start_is_not_an_event() {
        // G(t) = t(0.5 − t): zero at t = 0, positive after, falls through
        // zero at 0.5; only that falling crossing is an event.
        for dir in [Direction::Falling, Direction::Both] {
            let ev = [Event::new(|_t, y: &[f64]| y[0] * (0.5 - y[0])).direction(dir)];
            let mut sc = EventScanner::new(1, 1, 8, 1e-14).unwrap();
            sc.init(&ev, 0.0, &[0.0]).unwrap();
            let mut recs = Vec::new();
            let mut interp = |t: f64, out: &mut [f64]| out[0] = t;
            sc.scan(&ev, 0.0, 1.0, &mut interp, &mut recs).unwrap();
            assert_eq!(recs.len(), 1, "{dir:?}: {recs:?}");
            assert!((recs[0].t - 0.5).abs() < 1e-12);
        }
    }
}
