//! Fixed-step driver.

use crate::error::{check_dim, check_dt};
use crate::stepper::{StepStats, Stepper};
use crate::{OdeError, OdeSystem};

/// Totals of a fixed-step run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Totals {
    /// Steps taken.
    pub steps: u64,
    /// Summed step statistics.
    pub stats: StepStats,
}

/// Step `y` from `t0` to `t1` with step `dt`, shortening the last step to land
/// on `t1` exactly; `observe(t, y)` is called at t0 and after every step.
pub fn integrate_fixed<S, St>(
    stepper: &mut St,
    sys: &S,
    t0: f64,
    t1: f64,
    dt: f64,
    y: &mut [f64],
    mut observe: impl FnMut(f64, &[f64]),
) -> Result<Totals, OdeError>
where
    S: OdeSystem + ?Sized,
    St: Stepper<S> + ?Sized,
{
    check_dt(dt)?;
    if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
        return Err(OdeError::InvalidInterval { t0, t1 });
    }
    check_dim("y", sys.dim(), y.len())?;
    stepper.reset();
    let mut totals = Totals::default();
    observe(t0, y);
    // Step count from the interval, not by accumulating t += dt, so round-off
    // does not add or drop a sliver step.
    let n_full = ((t1 - t0) / dt).floor() as u64;
    let mut t = t0;
    for k in 0..n_full {
        totals.stats += stepper.step(sys, t, dt, y)?;
        totals.steps += 1;
        t = t0 + (k + 1) as f64 * dt;
        observe(t, y);
    }
    let rest = t1 - t;
    if rest > 1e-12 * dt.max(t1.abs()) {
        totals.stats += stepper.step(sys, t, rest, y)?;
        totals.steps += 1;
        observe(t1, y);
    }
    Ok(totals)
}
