//! Range checks shared by the scene loader and the force registry (and
//! meant for any crate that reads scene-like JSON on top of this one):
//! every rejected value is a [`ParticleError::OutOfRange`] with its JSON
//! path and the allowed range.

use crate::error::ParticleError;
use crate::force::Field;
use crate::path::Path;
use crate::v3::{V3, norm, scale};

/// Largest magnitude accepted for a dimensional input (positions,
/// velocities, lengths, accelerations, masses, charges): 10¹⁰⁰, so that the
/// squares and triple products the formulas form (|d|², r³, m v²) stay
/// finite; beyond it a result could overflow to ∞ while every input is
/// finite.
pub const MAX_ABS: f64 = 1e100;

/// [`MAX_ABS`] as an allowed-range message.
pub const FINITE: &str = "finite, |value| <= 1e100";

/// The error for `field` = `value`, which must be `allowed`.
pub fn bad(
    field: impl Into<String>,
    value: impl std::fmt::Display,
    allowed: &'static str,
) -> ParticleError {
    ParticleError::OutOfRange {
        field: field.into(),
        value: value.to_string(),
        allowed,
    }
}

/// `Ok` if `ok` holds and `value` is finite and at most [`MAX_ABS`] in
/// size; otherwise [`bad`] with the field's path (built only on failure).
pub fn check(
    ok: bool,
    field: impl FnOnce() -> String,
    value: f64,
    allowed: &'static str,
) -> Result<(), ParticleError> {
    if ok && value.is_finite() && value.abs() <= MAX_ABS {
        Ok(())
    } else {
        Err(bad(field(), value, allowed))
    }
}

/// Every coordinate finite and at most [`MAX_ABS`] in size (errors name
/// `field[d]`).
pub fn check_v3(v: V3, field: impl Fn() -> String) -> Result<(), ParticleError> {
    for (d, c) in v.iter().enumerate() {
        check(true, || format!("{}[{d}]", field()), *c, FINITE)?;
    }
    Ok(())
}

/// `v` normalised, or an error ("a non-zero vector") if it is zero.
pub fn unit(v: V3, field: impl FnOnce() -> String) -> Result<V3, ParticleError> {
    let l = norm(v);
    if l > 0.0 && l.is_finite() {
        Ok(scale(1.0 / l, v))
    } else {
        Err(bad(field(), format!("{v:?}"), "a non-zero vector"))
    }
}

/// Validate (and normalise) a path given at JSON path `at`.
pub fn check_path(p: &mut Path, at: &str) -> Result<(), ParticleError> {
    match p {
        Path::Keyframes { times, points } => {
            if times.is_empty() || times.len() != points.len() {
                return Err(bad(
                    format!("{at}.keyframes.times"),
                    times.len(),
                    "non-empty, one time per point",
                ));
            }
            for k in 1..times.len() {
                check(
                    times[k] > times[k - 1],
                    || format!("{at}.keyframes.times[{k}]"),
                    times[k],
                    "strictly increasing",
                )?;
            }
            for (k, q) in points.iter().enumerate() {
                check_v3(*q, || format!("{at}.keyframes.points[{k}]"))?;
            }
        }
        Path::Circle { e1, e2, .. } => {
            *e1 = unit(*e1, || format!("{at}.circle.e1"))?;
            *e2 = unit(*e2, || format!("{at}.circle.e2"))?;
        }
        Path::Static { at: q } => check_v3(*q, || format!("{at}.static.at"))?,
        Path::Line { start, velocity } => {
            check_v3(*start, || format!("{at}.line.start"))?;
            check_v3(*velocity, || format!("{at}.line.velocity"))?;
        }
        Path::Oscillate { .. } => {}
    }
    Ok(())
}

/// Validate (and normalise) a list of vector fields given at `at`.
pub fn check_fields(fields: &mut [Field], at: &str) -> Result<(), ParticleError> {
    for (k, f) in fields.iter_mut().enumerate() {
        match f {
            Field::Gust { period, .. } => check(
                *period > 0.0,
                || format!("{at}[{k}].gust.period"),
                *period,
                "> 0",
            )?,
            Field::Vortex { axis, core, .. } => {
                *axis = unit(*axis, || format!("{at}[{k}].vortex.axis"))?;
                check(
                    *core > 0.0,
                    || format!("{at}[{k}].vortex.core"),
                    *core,
                    "> 0",
                )?;
            }
            Field::Uniform { value } => check_v3(*value, || format!("{at}[{k}].uniform.value"))?,
        }
    }
    Ok(())
}

/// Largest Δt·k_d/m accepted for a damper k_d acting on a particle of mass
/// m (springs, cloth, drag): past it the damping time m/k_d is below 10⁻⁶Δt
/// (motion along the damper is frozen within a step) and the implicit
/// velocity solve M − (Δt/2)∂F/∂v of `lecture_newmark` grows
/// ill-conditioned. Measured on the shipped cloth (15 × 15, `tests/limits.rs`):
/// CG needs 15 iterations per step at its own Δt k_d/m = 0.05, 456 at 10⁶,
/// 1256 at 10⁸, 5008 at 3·10⁹, and fails (10⁴ iterations) at 10¹⁰; the
/// issue's k_d = 1.8·10¹⁹ kg/s is 1.8·10¹⁸.
pub const MAX_DAMPING_RATIO: f64 = 1e6;

/// Largest Δt²·k/m accepted for a spring k on a particle of mass m
/// (Ω = Δt√(k/m) ≤ 100, fifty times past any explicit scheme's limit of 2
/// to 2.8). Measured on the shipped cloth with `average_acceleration`: CG
/// needs 9 iterations per step at its own 0.05, 286 at 10², 879 at 10⁴, and
/// at 10⁶ the Newton matrix of the buckling sheet stops being positive
/// definite after 3700 iterations per step.
pub const MAX_STIFFNESS_RATIO: f64 = 1e4;
