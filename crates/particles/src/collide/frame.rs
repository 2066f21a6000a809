//! Where a collider is at one time: the rigid motion x = o + R q from its
//! own (shape) coordinates q to the world, with the velocity field of its
//! material points (a kinematic rigid body, slide "Particle Motion":
//! "an infinite mass particle can move along a prescribed path").

use serde::{Deserialize, Serialize};

use crate::v3::{IDENTITY, M3, V3, add, cross, mul, mul_t, rotation, scale, sub};

/// A constant rotation of a collider about a pivot: at time t the shape is
/// turned by the angle |ω|t about the axis ω/|ω| through `pivot` (shape
/// coordinates, carried along by the collider's path), starting from the
/// shape as written at t = 0. Surface points move at w + ω × (x − c), c the
/// pivot in the world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spin {
    /// The fixed point of the rotation, in shape coordinates (m).
    #[serde(default)]
    pub pivot: V3,
    /// Angular velocity ω (rad/s); its direction is the axis.
    pub omega: V3,
}

/// A rigid placement of a shape with its velocity field: world point
/// x = origin + R·q for shape point q, and a material point at x moves at
/// `velocity` + ω × (x − origin).
///
/// This is the whole interface between a collider's motion and the
/// response: [`crate::Collider::resolve_particle`] takes the frames at the
/// start and the end of the step, so a caller that moves a collider by
/// other means (a rigid body) builds its frames directly.
///
/// ```
/// use particles::Frame;
/// // Turning about the z axis at 2 rad/s, origin at rest at (1, 0, 0).
/// let f = Frame::new([1.0, 0.0, 0.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///                    [0.0; 3], [0.0, 0.0, 2.0]);
/// assert_eq!(f.point_velocity([1.0, 1.0, 0.0]), [-2.0, 0.0, 0.0]); // ω × (0, 1, 0)
/// assert_eq!(f.to_world(f.to_local([3.0, 4.0, 5.0])), [3.0, 4.0, 5.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// World position of the shape's origin (m).
    pub origin: V3,
    /// Rotation from shape to world axes.
    pub rotation: M3,
    /// Velocity of the material point at `origin` (m/s).
    pub velocity: V3,
    /// Angular velocity ω (rad/s).
    pub omega: V3,
    /// `rotation` is the identity and ω = 0 (a translating or static shape);
    /// lets the response skip the rotations.
    pub translation_only: bool,
}

impl Default for Frame {
    fn default() -> Self {
        Frame::at_rest([0.0; 3])
    }
}

impl Frame {
    /// A frame from its parts.
    pub fn new(origin: V3, rotation: M3, velocity: V3, omega: V3) -> Frame {
        Frame {
            origin,
            rotation,
            velocity,
            omega,
            translation_only: rotation == IDENTITY && omega == [0.0; 3],
        }
    }

    /// A shape translated to `origin`, at rest.
    pub fn at_rest(origin: V3) -> Frame {
        Frame::translated(origin, [0.0; 3])
    }

    /// A shape translated to `origin`, moving at `velocity` without turning.
    pub fn translated(origin: V3, velocity: V3) -> Frame {
        Frame {
            origin,
            rotation: IDENTITY,
            velocity,
            omega: [0.0; 3],
            translation_only: true,
        }
    }

    /// The frame of a shape on a translation (o, w) at time t, spinning by
    /// `spin` since t = 0: x = o + c + R(q − c), R = rot(ωt).
    pub fn of(translation: (V3, V3), spin: Option<&Spin>, t: f64) -> Frame {
        let (o, w) = translation;
        match spin {
            None => Frame::translated(o, w),
            Some(s) => {
                let r = rotation(scale(t, s.omega));
                // origin = o + c − R c, moving at w + ω × (origin − (o + c)).
                let rc = mul(&r, s.pivot);
                let origin = add(o, sub(s.pivot, rc));
                let velocity = add(w, cross(s.omega, scale(-1.0, rc)));
                Frame::new(origin, r, velocity, s.omega)
            }
        }
    }

    /// Shape coordinates of world point x: q = Rᵀ(x − origin).
    #[inline]
    pub fn to_local(&self, x: V3) -> V3 {
        let d = sub(x, self.origin);
        if self.translation_only {
            d
        } else {
            mul_t(&self.rotation, d)
        }
    }

    /// World position of shape point q.
    #[inline]
    pub fn to_world(&self, q: V3) -> V3 {
        if self.translation_only {
            add(self.origin, q)
        } else {
            add(self.origin, mul(&self.rotation, q))
        }
    }

    /// A shape-frame direction in world axes.
    #[inline]
    pub fn dir_to_world(&self, d: V3) -> V3 {
        if self.translation_only {
            d
        } else {
            mul(&self.rotation, d)
        }
    }

    /// A world direction in shape axes.
    #[inline]
    pub fn dir_to_local(&self, d: V3) -> V3 {
        if self.translation_only {
            d
        } else {
            mul_t(&self.rotation, d)
        }
    }

    /// Velocity of the material point at world position x:
    /// velocity + ω × (x − origin).
    #[inline]
    pub fn point_velocity(&self, x: V3) -> V3 {
        if self.translation_only {
            self.velocity
        } else {
            add(self.velocity, cross(self.omega, sub(x, self.origin)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spinning_frame_velocity_is_the_time_derivative_of_material_points() {
        let spin = Spin {
            pivot: [0.3, -0.2, 0.1],
            omega: [0.4, -1.1, 2.0],
        };
        let path = |t: f64| ([0.5 * t, 1.0, -t * t], [0.5, 0.0, -2.0 * t]);
        let q = [1.0, 2.0, -0.5];
        let (t, h) = (0.7, 1e-6);
        let x = |t: f64| Frame::of(path(t), Some(&spin), t).to_world(q);
        let f = Frame::of(path(t), Some(&spin), t);
        let v = f.point_velocity(x(t));
        let (xp, xm) = (x(t + h), x(t - h));
        for (d, vd) in v.iter().enumerate() {
            let fd = (xp[d] - xm[d]) / (2.0 * h);
            assert!((fd - vd).abs() < 1e-8, "{d}: {fd} vs {vd}");
        }
        // The pivot stays on the path.
        let c = f.to_world(spin.pivot);
        let o = path(t).0;
        for d in 0..3 {
            assert!((c[d] - (o[d] + spin.pivot[d])).abs() < 1e-14);
        }
    }
}
