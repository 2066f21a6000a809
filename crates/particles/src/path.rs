//! Prescribed paths of kinematic particles and moving colliders (slide
//! "Particle Motion": an "infinite mass" particle "can move along a
//! prescribed path or animated curve directed by an artist"; static is a
//! kinematic particle with zero velocity).

use serde::{Deserialize, Serialize};

use crate::v3::{V3, add, scale, sub};

/// A path p(t) with its velocity p'(t), evaluated exactly (no integration),
/// so a kinematic particle is exactly where its path says at every step.
///
/// ```
/// use particles::Path;
/// let p = Path::Keyframes { times: vec![0.0, 1.0], points: vec![[0.0; 3], [2.0, 0.0, 0.0]] };
/// let (x, v) = p.eval(0.5);
/// assert_eq!(x, [1.0, 0.0, 0.0]);
/// assert_eq!(v, [2.0, 0.0, 0.0]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Path {
    /// At rest at `at` (a static particle / collider).
    Static {
        /// Position (m).
        at: V3,
    },
    /// Uniform motion p(t) = start + velocity·t.
    Line {
        /// Position at t = 0 (m).
        start: V3,
        /// Constant velocity (m/s).
        velocity: V3,
    },
    /// Piecewise-linear interpolation between keyframes (times strictly
    /// increasing); held at the end points outside [t₀, t_last]. The velocity
    /// is the slope of the current segment (zero outside).
    Keyframes {
        /// Keyframe times (s), strictly increasing.
        times: Vec<f64>,
        /// Keyframe positions (m), one per time.
        points: Vec<V3>,
    },
    /// Circle p(t) = center + radius(cos(ωt + φ) e₁ + sin(ωt + φ) e₂).
    Circle {
        /// Centre (m).
        center: V3,
        /// Radius (m).
        radius: f64,
        /// Angular velocity ω (rad/s).
        omega: f64,
        /// Phase φ (rad).
        #[serde(default)]
        phase: f64,
        /// First in-plane unit direction e₁.
        e1: V3,
        /// Second in-plane unit direction e₂.
        e2: V3,
    },
    /// Harmonic oscillation p(t) = center + amplitude·sin(ωt + φ).
    Oscillate {
        /// Mean position (m).
        center: V3,
        /// Amplitude vector (m).
        amplitude: V3,
        /// Angular frequency ω (rad/s).
        omega: f64,
        /// Phase φ (rad).
        #[serde(default)]
        phase: f64,
    },
}

impl Path {
    /// Position and velocity at time `t`.
    pub fn eval(&self, t: f64) -> (V3, V3) {
        match self {
            Path::Static { at } => (*at, [0.0; 3]),
            Path::Line { start, velocity } => (add(*start, scale(t, *velocity)), *velocity),
            Path::Keyframes { times, points } => keyframes(times, points, t),
            Path::Circle {
                center,
                radius,
                omega,
                phase,
                e1,
                e2,
            } => {
                let (s, c) = (omega * t + phase).sin_cos();
                let x = add(*center, add(scale(radius * c, *e1), scale(radius * s, *e2)));
                let v = add(
                    scale(-radius * omega * s, *e1),
                    scale(radius * omega * c, *e2),
                );
                (x, v)
            }
            Path::Oscillate {
                center,
                amplitude,
                omega,
                phase,
            } => {
                let (s, c) = (omega * t + phase).sin_cos();
                (
                    add(*center, scale(s, *amplitude)),
                    scale(omega * c, *amplitude),
                )
            }
        }
    }

    /// Position at t = 0.
    pub fn start(&self) -> V3 {
        self.eval(0.0).0
    }
}

fn keyframes(times: &[f64], points: &[V3], t: f64) -> (V3, V3) {
    let n = times.len().min(points.len());
    if n == 0 {
        return ([0.0; 3], [0.0; 3]);
    }
    if n == 1 || t <= times[0] {
        return (points[0], [0.0; 3]);
    }
    if t >= times[n - 1] {
        return (points[n - 1], [0.0; 3]);
    }
    // Segment k with times[k] <= t < times[k+1]; keyframe lists are short and
    // binary search keeps long ones cheap.
    let k = times[..n].partition_point(|&tk| tk <= t) - 1;
    let h = times[k + 1] - times[k];
    let v = scale(1.0 / h, sub(points[k + 1], points[k]));
    (add(points[k], scale(t - times[k], v)), v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_velocity_is_derivative() {
        let p = Path::Circle {
            center: [1.0, 2.0, 3.0],
            radius: 0.5,
            omega: 3.0,
            phase: 0.2,
            e1: [1.0, 0.0, 0.0],
            e2: [0.0, 0.0, 1.0],
        };
        let h = 1e-6;
        let (xp, _) = p.eval(0.7 + h);
        let (xm, _) = p.eval(0.7 - h);
        let (_, v) = p.eval(0.7);
        for d in 0..3 {
            assert!(((xp[d] - xm[d]) / (2.0 * h) - v[d]).abs() < 1e-8);
        }
    }

    #[test]
    fn keyframes_hold_outside_and_interpolate_inside() {
        let p = Path::Keyframes {
            times: vec![0.0, 1.0, 3.0],
            points: vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 4.0, 0.0]],
        };
        assert_eq!(p.eval(-1.0), ([0.0; 3], [0.0; 3]));
        assert_eq!(p.eval(2.0), ([1.0, 2.0, 0.0], [0.0, 2.0, 0.0]));
        assert_eq!(p.eval(5.0), ([1.0, 4.0, 0.0], [0.0; 3]));
    }
}
