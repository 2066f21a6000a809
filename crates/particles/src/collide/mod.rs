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
//!
//! Two additions make resting and sliding contact behave
//! ([`respond_contact`]):
//! - **Resting contact.** An approach speed no larger than what the applied
//!   acceleration adds over two steps ([`resting_speed`]: 2h·max(0, −a·N))
//!   is a resting contact: it does not
//!   bounce (c_R is taken as 0), so |j_n|/m is exactly the speed gravity
//!   pressed in with, static friction holds up to tan θ = μ_s at every c_R,
//!   and a ball whose bounces decay comes to rest with v = 0.
//! - **Sticking.** When static friction holds a resting contact and the
//!   particle's position at the start of the step is known, the step's
//!   displacement relative to the collider is undone, so a held particle
//!   does not creep by the gΔt² its integrator moved it before the
//!   end-of-step hook.
//!
//! Fast particles are swept ([`Collider::resolve_particle`]): a bounded
//! obstacle is tested against the segment a particle travelled in the step
//! when it moved further than its radius plus half the obstacle's thinnest
//! extent, so it cannot tunnel. Colliders may translate along a
//! [`Path`](crate::Path) and spin with a constant angular velocity
//! ([`Spin`]); velocities are relative to the surface's material point,
//! V = v − (w + ω × r).

mod contact;
mod frame;
mod grid;
mod shape;
mod sweep;

pub use contact::{BallContacts, ContactStats, Pressing, two_body};
pub use frame::{Frame, Spin};
pub use grid::HashGrid;
pub use shape::{Collider, ContactInput, Outcome, Shape, Side, Start};

use serde::{Deserialize, Serialize};

use crate::error::ParticleError;
use crate::v3::{V3, dot, norm, scale, sub};

/// Surface properties of a collider or of ball–ball contacts.
///
/// Ranges (checked by [`Material::validate`] and the scene loader):
/// c_R ∈ [0, 1], μ_k ≥ 0 and μ_s ≥ μ_k (static friction is the larger one
/// in the lecture's rule "first apply with the (typically larger) static
/// coefficient"; a smaller μ_s would let kinetic friction clamp what static
/// friction let slide).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Coefficient of restitution c_R in [0, 1] (0 inelastic, 1 elastic).
    pub restitution: f64,
    /// Static friction coefficient μ_s ≥ μ_k (tried first).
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

impl Material {
    /// Check the ranges; `at` is the JSON path the fields are reported under
    /// (e.g. `colliders[0]`).
    ///
    /// ```
    /// use particles::Material;
    /// let m = Material { restitution: 0.5, static_friction: 0.2, kinetic_friction: 0.3 };
    /// let e = m.validate("colliders[0]").unwrap_err().to_string();
    /// assert!(e.contains("colliders[0].static_friction"), "{e}");
    /// ```
    pub fn validate(&self, at: &str) -> Result<(), ParticleError> {
        let field = |f: &str| {
            if at.is_empty() {
                f.to_string()
            } else {
                format!("{at}.{f}")
            }
        };
        let bad = |f: &str, v: f64, allowed: &'static str| ParticleError::OutOfRange {
            field: field(f),
            value: v.to_string(),
            allowed,
        };
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(bad("restitution", self.restitution, "in [0, 1]"));
        }
        if !(self.kinetic_friction >= 0.0 && self.kinetic_friction.is_finite()) {
            return Err(bad("kinetic_friction", self.kinetic_friction, ">= 0"));
        }
        if !(self.static_friction >= 0.0 && self.static_friction.is_finite()) {
            return Err(bad("static_friction", self.static_friction, ">= 0"));
        }
        if self.static_friction < self.kinetic_friction {
            return Err(bad(
                "static_friction",
                self.static_friction,
                ">= kinetic_friction (static friction is tried first and is the larger)",
            ));
        }
        Ok(())
    }
}

/// The resting speed: an approach no faster than this is a resting
/// contact, 2·h·max(0, a_n) for a particle pressed onto the surface with
/// normal acceleration a_n = −a·N and steps of length h.
///
/// A particle lying on the surface gains at most a_n h between two
/// responses (gΔt cos θ on a slope; half of it between the half-step and
/// end-of-step hooks of `lecture_newmark`). The second step absorbs the
/// resolution of detection: positions change once per step, so a bounce
/// shorter than the step comes back late.
/// For an exact integrator a ball leaving at u ∈ (gh/2, gh) is found one
/// step late with approach 2gh − u, so restitution c_R would keep it
/// bouncing for ever at u* = 2c_R gh/(1 + c_R), approach 2gh/(1 + c_R) > gh;
/// with two intervals it comes to rest. Impacts faster than 2a_n h (a drop
/// from more than 2a_n h², two steps of fall) keep the lecture's formula.
#[inline]
pub fn resting_speed(h: f64, a_n: f64) -> f64 {
    2.0 * h * a_n.max(0.0)
}

/// The outcome of one response, per unit mass of the particle (or per unit
/// reduced mass of a pair).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response {
    /// The new relative velocity V'.
    pub v: V3,
    /// Resting contact: the approach speed was at most the resting speed,
    /// so there was no bounce.
    pub resting: bool,
    /// Static friction held: V'_T = 0 with μ_s > 0.
    pub stuck: bool,
    /// Kinetic energy per unit mass lost in the normal direction,
    /// ½(|V_N|² − |V'_N|²) = ½(1 − c_R²)|V_N|² (J/kg).
    pub normal_loss: f64,
    /// Kinetic energy per unit mass lost to friction, ½(|V_T|² − |V'_T|²) (J/kg).
    pub friction_loss: f64,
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
/// This is [`respond_contact`] with a resting speed of zero.
///
/// ```
/// use particles::{Material, respond};
/// let m = Material { restitution: 0.5, static_friction: 0.0, kinetic_friction: 0.0 };
/// assert_eq!(respond([1.0, -2.0, 0.0], [0.0, 1.0, 0.0], &m), [1.0, 1.0, 0.0]);
/// ```
pub fn respond(v: V3, n: V3, m: &Material) -> V3 {
    respond_contact(v, n, m, 0.0).v
}

/// [`respond`] with resting-contact detection: if the approach speed −V·N is
/// at most `resting_speed` ([`resting_speed`]: what the applied
/// acceleration adds over two steps), the contact is resting and does
/// not bounce: c_R is taken as 0, so |j_n|/m = |V·N| and
/// V' = max(0, 1 − μ|V·N|/|V_T|) V_T. Static friction then holds a particle
/// on a slope exactly while |V_T| ≤ μ_s|V·N|, i.e. tan θ ≤ μ_s, whatever c_R
/// is; an impact (approach faster than that) keeps the lecture's formula.
///
/// ```
/// use particles::{Material, collide::respond_contact};
/// let m = Material { restitution: 0.8, static_friction: 0.5, kinetic_friction: 0.3 };
/// // Gravity pressed in with 0.0098 m/s along the normal and 0.0049 along
/// // the slope (tan θ = 0.5 = μ_s): held, no bounce.
/// let r = respond_contact([0.0049, -0.0098, 0.0], [0.0, 1.0, 0.0], &m, 2.0 * 0.0098);
/// assert!(r.resting && r.stuck);
/// assert_eq!(r.v, [0.0; 3]);
/// ```
pub fn respond_contact(v: V3, n: V3, m: &Material, resting_speed: f64) -> Response {
    let vn = dot(v, n);
    if vn >= 0.0 {
        return Response {
            v,
            ..Response::default()
        };
    }
    let resting = -vn <= resting_speed;
    let c_r = if resting { 0.0 } else { m.restitution };
    let v_n = scale(vn, n);
    let v_t = sub(v, v_n);
    let vt = norm(v_t);
    let jn = (1.0 + c_r) * (-vn);
    let mut stuck = false;
    let factor = if vt > 0.0 {
        let stat = 1.0 - m.static_friction * jn / vt;
        if stat <= 0.0 {
            stuck = true;
            0.0
        } else {
            (1.0 - m.kinetic_friction * jn / vt).max(0.0)
        }
    } else {
        stuck = m.static_friction > 0.0;
        0.0
    };
    Response {
        v: [
            factor * v_t[0] - c_r * v_n[0],
            factor * v_t[1] - c_r * v_n[1],
            factor * v_t[2] - c_r * v_n[2],
        ],
        resting,
        stuck,
        normal_loss: 0.5 * (1.0 - c_r * c_r) * vn * vn,
        friction_loss: 0.5 * (1.0 - factor * factor) * vt * vt,
    }
}

/// Energy bookkeeping of collision responses (J), summed over responses;
/// see [`crate::ledger`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ContactEnergy {
    /// Kinetic energy lost in the normal direction (restitution < 1),
    /// measured in the frame of the surface (collider) or of the pair's
    /// centre of mass.
    pub collisions: f64,
    /// Kinetic energy lost to friction, in the same frame.
    pub friction: f64,
    /// Work done on dynamic particles by kinematic bodies (moving or
    /// spinning colliders, kinematic particles): the change of their kinetic
    /// energy in the world frame plus what was lost in the surface's frame,
    /// m w·(V' − V) for a surface point moving at w.
    pub kinematic_work: f64,
}

impl std::ops::AddAssign for ContactEnergy {
    fn add_assign(&mut self, o: Self) {
        self.collisions += o.collisions;
        self.friction += o.friction;
        self.kinematic_work += o.kinematic_work;
    }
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

    #[test]
    fn losses_are_the_kinetic_energy_difference() {
        let m = Material {
            restitution: 0.6,
            static_friction: 0.3,
            kinetic_friction: 0.2,
        };
        let v = [3.0, -2.0, 1.0];
        let r = respond_contact(v, [0.0, 1.0, 0.0], &m, 0.0);
        let k = |a: V3| 0.5 * dot(a, a);
        assert!((k(v) - k(r.v) - r.normal_loss - r.friction_loss).abs() < 1e-14);
        assert!((r.normal_loss - 0.5 * (1.0 - 0.36) * 4.0).abs() < 1e-15);
    }
}
