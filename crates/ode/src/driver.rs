//! Fixed-step driver (lecture slide "Time discretization": start at t⁰ with
//! y⁰ and recursively compute the next step from the current one).
//!
//! The driver steps on the grid tₖ = t₀ + kΔt, shortens a step where it
//! would jump over a requested output time (so the state is computed *at*
//! that time, not interpolated) and shortens the last step to land on t₁
//! exactly. The stepper never sees anything but (t, Δt, y); the driver
//! reports through callbacks and never stores a trajectory.

use crate::error::{check_dim, check_dt, check_finite};
use crate::stepper::{StepStats, Stepper};
use crate::{OdeError, OdeSystem};

/// Totals of a fixed-step run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Totals {
    /// Steps taken (shortened steps included).
    pub steps: u64,
    /// Summed step statistics.
    pub stats: StepStats,
}

impl Totals {
    /// Right-hand-side evaluations over the run (`stats.rhs_evals`).
    pub fn rhs_evals(&self) -> u64 {
        self.stats.rhs_evals
    }
}

/// Step `y` from `t0` to `t1` with step `dt`, shortening the last step to land
/// on `t1` exactly; `observe(t, y)` is called at t0 and after every step.
///
/// Errors: [`OdeError::InvalidStep`] (Δt ≤ 0 or not finite),
/// [`OdeError::InvalidInterval`] (t₁ < t₀ or not finite),
/// [`OdeError::DimensionMismatch`] (`y` does not match the system),
/// [`OdeError::NonFinite`] (y₀ or a later state not finite, with the time
/// and component), and whatever the stepper reports.
pub fn integrate_fixed<S, St>(
    stepper: &mut St,
    sys: &S,
    t0: f64,
    t1: f64,
    dt: f64,
    y: &mut [f64],
    observe: impl FnMut(f64, &[f64]),
) -> Result<Totals, OdeError>
where
    S: OdeSystem + ?Sized,
    St: Stepper<S> + ?Sized,
{
    integrate_fixed_output(
        stepper,
        sys,
        FixedSpan { t0, t1, dt },
        y,
        &[],
        |_, _, _| {},
        observe,
    )
}

/// The interval and step size of a fixed-step run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedSpan {
    /// Start time t₀.
    pub t0: f64,
    /// End time t₁ ≥ t₀.
    pub t1: f64,
    /// Step size Δt > 0 (the grid is t₀ + kΔt).
    pub dt: f64,
}

/// Like [`integrate_fixed`], and in addition calls `output(k, times[k], y)`
/// with the state at each requested output time, computed by stepping onto
/// that time: a step that would pass `times[k]` is shortened to end on it,
/// and the next step continues to the next grid point t₀ + jΔt. Output times
/// within 10⁻¹² Δt (relative) of a grid point snap to it, so no sliver steps
/// are taken.
///
/// `times` must be non-decreasing (equal times are reported once each) and
/// inside [t₀, t₁]; otherwise [`OdeError::UnsortedOutputTimes`] or
/// [`OdeError::OutputTimeOutOfRange`]. `observe(t, y)` still sees t₀ and
/// every step.
///
/// ```
/// use ode::{OdeSystem, ExplicitRk};
/// use ode::driver::{FixedSpan, integrate_fixed_output};
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
/// }
/// let mut rk4 = ExplicitRk::rk4(1);
/// let mut y = [1.0];
/// let mut seen = Vec::new();
/// let span = FixedSpan { t0: 0.0, t1: 1.0, dt: 0.3 };
/// let totals = integrate_fixed_output(&mut rk4, &Decay, span, &mut y, &[0.5],
///     |k, t, y| seen.push((k, t, y[0])), |_, _| {}).unwrap();
/// // Grid 0, 0.3, 0.5 (output), 0.6, 0.9, 1.0 (end): 5 steps of RK4.
/// assert_eq!((totals.steps, totals.rhs_evals()), (5, 20));
/// assert_eq!((seen[0].0, seen[0].1), (0, 0.5));
/// assert!((seen[0].2 - (-0.5f64).exp()).abs() < 1e-4);
/// ```
pub fn integrate_fixed_output<S, St>(
    stepper: &mut St,
    sys: &S,
    span: FixedSpan,
    y: &mut [f64],
    times: &[f64],
    mut output: impl FnMut(usize, f64, &[f64]),
    mut observe: impl FnMut(f64, &[f64]),
) -> Result<Totals, OdeError>
where
    S: OdeSystem + ?Sized,
    St: Stepper<S> + ?Sized,
{
    let FixedSpan { t0, t1, dt } = span;
    check_dt(dt)?;
    if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
        return Err(OdeError::InvalidInterval { t0, t1 });
    }
    check_dim("y", sys.dim(), y.len())?;
    check_finite(t0, y)?;
    for (index, &t) in times.iter().enumerate() {
        if !(t >= t0 && t <= t1) {
            return Err(OdeError::OutputTimeOutOfRange { index, t, t0, t1 });
        }
        if index > 0 && t < times[index - 1] {
            return Err(OdeError::UnsortedOutputTimes {
                index,
                previous: times[index - 1],
                t,
            });
        }
    }
    stepper.reset();
    let mut totals = Totals::default();
    // Round-off scale of the time axis: targets closer than this coincide.
    let eps = 1e-12 * dt.max(t0.abs()).max(t1.abs());
    // Grid points from the interval, not by accumulating t += dt, so
    // round-off does not add or drop a sliver step.
    let n_grid = ((t1 - t0) / dt).floor() as u64;
    let mut k = 0u64;
    let mut t = t0;
    let mut next = 0;
    observe(t0, y);
    while next < times.len() && times[next] <= t0 + eps {
        output(next, times[next], y);
        next += 1;
    }
    loop {
        let grid = if k < n_grid {
            t0 + (k + 1) as f64 * dt
        } else {
            t1
        };
        // The last grid point may differ from t1 by round-off only.
        let grid = if (t1 - grid).abs() <= eps { t1 } else { grid };
        if k >= n_grid && t1 - t <= eps {
            break;
        }
        let (target, on_grid) = match times.get(next) {
            Some(&to) if to < grid - eps => (to, false),
            // An output time within eps of the grid point replaces it.
            Some(&to) if to <= grid + eps => (to, true),
            _ => (grid, true),
        };
        totals.stats += stepper.step(sys, t, target - t, y)?;
        totals.steps += 1;
        t = target;
        if on_grid {
            k += 1;
        }
        observe(t, y);
        while next < times.len() && times[next] <= t + eps {
            output(next, times[next], y);
            next += 1;
        }
    }
    Ok(totals)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ExplicitRk;

    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -y[0];
        }
    }

    /// Records the (t, Δt) of every step; y' = 0.
    struct Recorder;
    impl OdeSystem for Recorder {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, _y: &[f64], d: &mut [f64]) {
            d[0] = 0.0;
        }
    }

    fn step_times(span: FixedSpan, times: &[f64]) -> (Vec<f64>, Vec<(usize, f64)>) {
        let mut fe = ExplicitRk::forward_euler(1);
        let mut y = [0.0];
        let (mut obs, mut out) = (Vec::new(), Vec::new());
        integrate_fixed_output(
            &mut fe,
            &Recorder,
            span,
            &mut y,
            times,
            |k, t, _| out.push((k, t)),
            |t, _| obs.push(t),
        )
        .unwrap();
        (obs, out)
    }

    #[test]
    fn output_times_split_steps_and_grid_resumes() {
        let span = FixedSpan {
            t0: 0.0,
            t1: 1.0,
            dt: 0.25,
        };
        let (obs, out) = step_times(span, &[0.0, 0.1, 0.5, 0.6, 0.6, 1.0]);
        // 0.5 and 1.0 are grid points; 0.1 and 0.6 split steps.
        assert_eq!(obs, vec![0.0, 0.1, 0.25, 0.5, 0.6, 0.75, 1.0]);
        assert_eq!(
            out,
            vec![(0, 0.0), (1, 0.1), (2, 0.5), (3, 0.6), (4, 0.6), (5, 1.0)]
        );
    }

    #[test]
    fn round_off_never_adds_a_sliver_step() {
        // 0.1 is not representable: 10 steps of 0.1 must still be 10 steps.
        let span = FixedSpan {
            t0: 0.0,
            t1: 1.0,
            dt: 0.1,
        };
        let (obs, out) = step_times(span, &[0.3, 0.7]);
        assert_eq!(obs.len(), 11);
        assert_eq!(*obs.last().unwrap(), 1.0);
        assert_eq!(out, vec![(0, 0.3), (1, 0.7)]);
        // Uneven end: the last step is shortened to land on t1.
        let (obs, _) = step_times(
            FixedSpan {
                t0: 1.0,
                t1: 2.0,
                dt: 0.3,
            },
            &[],
        );
        assert_eq!(obs.len(), 5);
        assert_eq!(*obs.last().unwrap(), 2.0);
    }

    #[test]
    fn zero_length_interval_takes_no_step() {
        let mut fe = ExplicitRk::forward_euler(1);
        let mut y = [1.0];
        let tot = integrate_fixed(&mut fe, &Decay, 2.0, 2.0, 0.1, &mut y, |_, _| {}).unwrap();
        assert_eq!(tot.steps, 0);
        assert_eq!(y[0], 1.0);
    }

    #[test]
    fn bad_output_times_are_errors() {
        let mut fe = ExplicitRk::forward_euler(1);
        let mut y = [1.0];
        let span = FixedSpan {
            t0: 0.0,
            t1: 1.0,
            dt: 0.1,
        };
        let mut run = |times: &[f64]| {
            integrate_fixed_output(
                &mut fe,
                &Decay,
                span,
                &mut y,
                times,
                |_, _, _| {},
                |_, _| {},
            )
        };
        assert_eq!(
            run(&[0.5, 0.2]),
            Err(OdeError::UnsortedOutputTimes {
                index: 1,
                previous: 0.5,
                t: 0.2
            })
        );
        assert!(matches!(
            run(&[0.5, 1.5]),
            Err(OdeError::OutputTimeOutOfRange { index: 1, .. })
        ));
        assert!(matches!(
            run(&[-0.1]),
            Err(OdeError::OutputTimeOutOfRange { index: 0, .. })
        ));
        assert!(matches!(
            run(&[f64::NAN]),
            Err(OdeError::OutputTimeOutOfRange { index: 0, .. })
        ));
    }
}
