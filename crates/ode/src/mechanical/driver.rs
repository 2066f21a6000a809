//! Fixed-step driver for mechanical steppers.

use super::{MechStepper, MechanicalSystem};
use crate::OdeError;
use crate::driver::Totals;
use crate::error::{check_dim, check_dt};

/// Step (x, v) from `t0` to `t1` with step `dt` (the last step shortened to
/// land on `t1`); `observe(t, x, v)` runs at t0 and after every step. Resets
/// the stepper first, so a kept acceleration from another run is not reused.
///
/// ```
/// use ode::mechanical::{integrate_mechanical, Newmark, systems::DampedOscillator};
/// let osc = DampedOscillator::new(1.0, 0.0, 1.0);
/// let (mut x, mut v) = ([1.0], [0.0]);
/// let mut s = Newmark::central_difference(1);
/// let tot = integrate_mechanical(&mut s, &osc, 0.0, 1.0, 0.01, &mut x, &mut v, |_, _, _| {}).unwrap();
/// assert_eq!(tot.steps, 100);
/// assert!((x[0] - 1f64.cos()).abs() < 1e-5);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn integrate_mechanical<M, St>(
    stepper: &mut St,
    sys: &M,
    t0: f64,
    t1: f64,
    dt: f64,
    x: &mut [f64],
    v: &mut [f64],
    mut observe: impl FnMut(f64, &[f64], &[f64]),
) -> Result<Totals, OdeError>
where
    M: MechanicalSystem + ?Sized,
    St: MechStepper<M> + ?Sized,
{
    check_dt(dt)?;
    if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
        return Err(OdeError::InvalidInterval { t0, t1 });
    }
    check_dim("x", sys.dof(), x.len())?;
    check_dim("v", sys.dof(), v.len())?;
    stepper.reset();
    let mut totals = Totals::default();
    observe(t0, x, v);
    // Times from the step count, not by accumulation (see crate::driver).
    let n_full = ((t1 - t0) / dt).floor() as u64;
    let mut t = t0;
    for k in 0..n_full {
        totals.stats += stepper.step(sys, t, dt, x, v)?;
        totals.steps += 1;
        t = t0 + (k + 1) as f64 * dt;
        observe(t, x, v);
    }
    let rest = t1 - t;
    if rest > 1e-12 * dt.max(t1.abs()) {
        totals.stats += stepper.step(sys, t, rest, x, v)?;
        totals.steps += 1;
        observe(t1, x, v);
    }
    Ok(totals)
}
