//! Spatially and temporally varying vector fields for wind and moving air
//! (slide "Wind": "position and time dependent force, f_wind = f(x, t)").

use serde::{Deserialize, Serialize};

use crate::v3::{V3, add, cross, dot, norm, scale, sub};

/// A vector field u(x, t), used as a force (wind) or as the air velocity a
/// drag force is relative to. A list of fields is summed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Field {
    /// Constant u = value.
    Uniform {
        /// The value.
        value: V3,
    },
    /// A uniform gust in time: u(t) = base + amplitude·sin²(πt/period)
    /// (a pulse that rises and falls once per period, never reversing).
    Gust {
        /// Steady part.
        base: V3,
        /// Peak extra value.
        amplitude: V3,
        /// Period of the gust (s), > 0.
        period: f64,
    },
    /// A vortex about the line through `center` along the unit `axis`:
    /// u(x) = (Γ/2π)·(a × r)/(|r⊥|² + r_c²), with r = x − c and r⊥ its part
    /// normal to the axis. The core radius r_c > 0 keeps the field bounded
    /// (a point vortex is singular at its axis).
    Vortex {
        /// A point on the axis.
        center: V3,
        /// Unit axis direction.
        axis: V3,
        /// Circulation Γ (units of the field × m).
        strength: f64,
        /// Core radius r_c (m), > 0.
        core: f64,
    },
}

impl Field {
    /// u(x, t).
    pub fn value(&self, x: V3, t: f64) -> V3 {
        match self {
            Field::Uniform { value } => *value,
            Field::Gust {
                base,
                amplitude,
                period,
            } => {
                let s = (std::f64::consts::PI * t / period).sin();
                add(*base, scale(s * s, *amplitude))
            }
            Field::Vortex {
                center,
                axis,
                strength,
                core,
            } => {
                let r = sub(x, *center);
                let rp = sub(r, scale(dot(r, *axis), *axis));
                let d = dot(rp, rp) + core * core;
                scale(strength / (2.0 * std::f64::consts::PI * d), cross(*axis, r))
            }
        }
    }

    /// (∂u/∂x)·dx at (x, t).
    pub fn dx(&self, x: V3, _t: f64, dx: V3) -> V3 {
        match self {
            Field::Uniform { .. } | Field::Gust { .. } => [0.0; 3],
            Field::Vortex {
                center,
                axis,
                strength,
                core,
            } => {
                // u = k w / D with w = a × r, D = |r⊥|² + r_c²:
                // du = k (a × dr)/D − k w (2 r⊥·dr)/D².
                let k = strength / (2.0 * std::f64::consts::PI);
                let r = sub(x, *center);
                let rp = sub(r, scale(dot(r, *axis), *axis));
                let d = dot(rp, rp) + core * core;
                let w = cross(*axis, r);
                sub(
                    scale(k / d, cross(*axis, dx)),
                    scale(2.0 * k * dot(rp, dx) / (d * d), w),
                )
            }
        }
    }

    /// Largest |u| the field can take (for validation messages and plots).
    pub fn scale_hint(&self) -> f64 {
        match self {
            Field::Uniform { value } => norm(*value),
            Field::Gust {
                base, amplitude, ..
            } => norm(*base) + norm(*amplitude),
            Field::Vortex { strength, core, .. } => {
                strength.abs() / (4.0 * std::f64::consts::PI * core)
            }
        }
    }
}

/// Sum of a list of fields at (x, t).
pub(crate) fn sum(fields: &[Field], x: V3, t: f64) -> V3 {
    fields.iter().fold([0.0; 3], |a, f| add(a, f.value(x, t)))
}

/// Sum of (∂u/∂x)·dx over a list of fields.
pub(crate) fn sum_dx(fields: &[Field], x: V3, t: f64, dx: V3) -> V3 {
    fields.iter().fold([0.0; 3], |a, f| add(a, f.dx(x, t, dx)))
}
