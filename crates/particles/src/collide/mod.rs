//! Collision detection against objects and the lecture's collision response
//! (slides "Collision Detection" to "Friction").
//!
//! Detection gives a signed distance s (outside if s > 0, inside if s < 0)
//! and a normal N; response happens only "inside and approaching"
//! (V·N < 0, slide "More Collision Detection"), splits V = V_N + V_T
//! (slide "Point-Plane Collision Response") and applies
//! V' = max(0, 1 − μ|j_n|/(m|V_T|)) V_T − c_R V_N (slide "Friction"),
//! trying the static coefficient first. The position is then projected to
//! the surface (slide "Collision Response").

mod contact;
mod grid;
mod shape;

pub use contact::{BallContacts, ContactStats, two_body};
pub use grid::HashGrid;
pub use shape::{Collider, Shape, Side};

use serde::{Deserialize, Serialize};

use crate::v3::{V3, dot, norm, scale, sub};

/// Surface properties of a collider.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Coefficient of restitution c_R in [0, 1] (0 inelastic, 1 elastic).
    pub restitution: f64,
    /// Static friction coefficient μ_s ≥ 0 (tried first).
    #[serde(default)]
    pub static_friction: f64,
    /// Kinetic friction coefficient μ_k ≥ 0.
    #[serde(default)]
    pub kinetic_friction: f64,
}

impl Default for Material {
    /// Elastic and frictionless.
    fn default() -> Self {
        Material {
            restitution: 1.0,
            static_friction: 0.0,
            kinetic_friction: 0.0,
        }
    }
}

/// The lecture's response of a velocity V (relative to the surface) hitting a
/// surface with unit normal N, against an infinitely heavy object (slide "If
/// one object is infinitely heavy...": v_a = u_b − c_R(u_a − u_b) in the
/// normal direction).
///
/// If V·N ≥ 0 (separating) V is returned unchanged. Otherwise, with
/// V_N = (V·N)N, V_T = V − V_N and the normal impulse per unit mass
/// |j_n|/m = (1 + c_R)|V·N|:
/// V' = max(0, 1 − μ|j_n|/(m|V_T|)) V_T − c_R V_N,
/// first with μ = μ_s; if that factor is not clamped to 0 (static friction
/// did not stop the particle) it is recomputed with μ = μ_k.
///
/// ```
/// use particles::{Material, respond};
/// let m = Material { restitution: 0.5, static_friction: 0.0, kinetic_friction: 0.0 };
/// assert_eq!(respond([1.0, -2.0, 0.0], [0.0, 1.0, 0.0], &m), [1.0, 1.0, 0.0]);
/// ```
pub fn respond(v: V3, n: V3, m: &Material) -> V3 {
    let vn = dot(v, n);
    if vn >= 0.0 {
        return v;
    }
    let v_n = scale(vn, n);
    let v_t = sub(v, v_n);
    let vt = norm(v_t);
    let jn = (1.0 + m.restitution) * (-vn);
    let factor = if vt > 0.0 {
        let stat = 1.0 - m.static_friction * jn / vt;
        if stat <= 0.0 {
            0.0
        } else {
            (1.0 - m.kinetic_friction * jn / vt).max(0.0)
        }
    } else {
        0.0
    };
    [
        factor * v_t[0] - m.restitution * v_n[0],
        factor * v_t[1] - m.restitution * v_n[1],
        factor * v_t[2] - m.restitution * v_n[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separating_velocity_is_untouched() {
        let m = Material::default();
        assert_eq!(
            respond([1.0, 2.0, 3.0], [0.0, 1.0, 0.0], &m),
            [1.0, 2.0, 3.0]
        );
    }

    #[test]
    fn static_friction_stops_slow_tangential_motion() {
        // |j_n|/m = 1·1 = 1; μ_s = 0.5 ≥ |V_T| = 0.4 → stuck.
        let m = Material {
            restitution: 0.0,
            static_friction: 0.5,
            kinetic_friction: 0.1,
        };
        assert_eq!(
            respond([0.4, -1.0, 0.0], [0.0, 1.0, 0.0], &m),
            [0.0, 0.0, 0.0]
        );
        // |V_T| = 1 > μ_s·1: kinetic, factor 1 − 0.1/1 = 0.9.
        let r = respond([1.0, -1.0, 0.0], [0.0, 1.0, 0.0], &m);
        assert!((r[0] - 0.9).abs() < 1e-15 && r[1] == 0.0);
    }
}
