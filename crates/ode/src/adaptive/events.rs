//! Event location on the dense output (zero crossings of g(t, y)).
//!
//! After every accepted step the event functions are sampled on the step's
//! continuous extension at `samples` equally spaced points, so that two sign
//! changes inside one step (g returning to its sign before the step ends)
//! are still seen as long as they are separated by more than Δt/`samples`.
//! Each bracketed crossing is then located by the Illinois variant of
//! regula falsi on t ↦ g(t, y(t)), y(t) the dense output, until the
//! bracket is shorter than `event_tol · max(1, |t|)`. The reported time is
//! the bracket's end on the far side of the crossing, so after a reset the
//! same root is not found again.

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
/// continues from the event time.
///
/// ```
/// use ode::adaptive::{Direction, Event};
/// // A ball at height y[0] hitting the floor, bouncing with restitution 0.9.
/// let bounce = Event::new(|_t, y: &[f64]| y[0])
///     .direction(Direction::Falling)
///     .reset(|_t, y: &mut [f64]| y[1] = -0.9 * y[1]);
/// assert!(!bounce.is_terminal());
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

/// Preallocated state of event detection across steps.
#[derive(Debug)]
pub(crate) struct EventScanner {
    g_left: Vec<f64>,
    g_p: Vec<f64>,
    g_q: Vec<f64>,
    y_q: Vec<f64>,
    /// State at the last located event.
    pub(crate) y_event: Vec<f64>,
    samples: usize,
    tol: f64,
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
        Ok(EventScanner {
            g_left: vec![0.0; n_events],
            g_p: vec![0.0; n_events],
            g_q: vec![0.0; n_events],
            // No events, no state buffers: a plain solve allocates less.
            y_q: vec![0.0; if n_events > 0 { n } else { 0 }],
            y_event: vec![0.0; if n_events > 0 { n } else { 0 }],
            samples,
            tol,
        })
    }

    /// g at the start of the next step.
    pub(crate) fn init(&mut self, events: &[Event<'_>], t: f64, y: &[f64]) {
        for (g, e) in self.g_left.iter_mut().zip(events) {
            *g = e.value(t, y);
        }
    }

    /// Scan the accepted step [ta, tb] with interpolant `interp`. Records
    /// every located event; returns `Some((t, index))` at the first event that
    /// is terminal or resets (its state is in `y_event`), else `None`.
    pub(crate) fn scan(
        &mut self,
        events: &[Event<'_>],
        ta: f64,
        tb: f64,
        interp: &mut impl FnMut(f64, &mut [f64]),
        records: &mut Vec<EventRecord>,
    ) -> Option<(f64, usize)> {
        if events.is_empty() {
            return None;
        }
        let mut p = ta;
        self.g_p.copy_from_slice(&self.g_left);
        for j in 1..=self.samples {
            let q = if j == self.samples {
                tb
            } else {
                ta + (tb - ta) * (j as f64 / self.samples as f64)
            };
            interp(q, &mut self.y_q);
            for (g, e) in self.g_q.iter_mut().zip(events) {
                *g = e.value(q, &self.y_q);
            }
            loop {
                let mut best: Option<(f64, usize)> = None;
                for (i, e) in events.iter().enumerate() {
                    if e.direction.crosses(self.g_p[i], self.g_q[i]) {
                        let root = self.locate(e, p, self.g_p[i], q, self.g_q[i], interp);
                        if best.is_none_or(|(bt, _)| root < bt) {
                            best = Some((root, i));
                        }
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
                    return Some((t_ev, i));
                }
                p = t_ev;
                for (g, e) in self.g_p.iter_mut().zip(events) {
                    *g = e.value(t_ev, &self.y_event);
                }
            }
            p = q;
            self.g_p.copy_from_slice(&self.g_q);
        }
        self.g_left.copy_from_slice(&self.g_p);
        None
    }

    /// Illinois regula falsi on [a, b] with g(a), g(b) on opposite sides (or
    /// g(b) = 0); returns the end of the final bracket on b's side.
    fn locate(
        &mut self,
        e: &Event<'_>,
        mut a: f64,
        mut ga: f64,
        mut b: f64,
        mut gb: f64,
        interp: &mut impl FnMut(f64, &mut [f64]),
    ) -> f64 {
        if gb == 0.0 {
            return b;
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
            interp(c, &mut self.y_q);
            let gc = e.value(c, &self.y_q);
            if gc == 0.0 {
                return c;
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
        b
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
        sc.init(&ev, 0.0, &[0.0]);
        let mut recs = Vec::new();
        let mut interp = |t: f64, out: &mut [f64]| out[0] = t;
        assert!(sc.scan(&ev, 0.0, 1.0, &mut interp, &mut recs).is_none());
        assert_eq!(recs.len(), 2);
        assert!((recs[0].t - 0.4).abs() < 1e-13 && (recs[1].t - 0.6).abs() < 1e-13);
    }
}
