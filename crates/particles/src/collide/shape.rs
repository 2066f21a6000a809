//! Collider shapes (slides "Example: Plane", "Example: Box", "Example:
//! Sphere"), possibly moving on a prescribed path and spinning.

use serde::{Deserialize, Serialize};

use super::frame::{Frame, Spin};
use super::{ContactEnergy, Material, respond_contact, resting_speed, sweep};
use crate::path::Path;
use crate::v3::{V3, add, dot, max_abs, norm, scale, sub};

/// Geometry of a collider, in its own frame (placed by its path and spin).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// Plane through `point` with unit `normal`: s = (x − p)·n.
    Plane {
        /// A point on the plane.
        point: V3,
        /// Unit normal (outside is where it points).
        normal: V3,
    },
    /// Axis-aligned box (in shape coordinates) as six planes with outward
    /// normals.
    Box {
        /// Lower corner.
        min: V3,
        /// Upper corner.
        max: V3,
    },
    /// Sphere: s = |q − c| − r, normal (q − c)/|q − c|.
    Sphere {
        /// Centre.
        center: V3,
        /// Radius (m), > 0.
        radius: f64,
    },
    /// Convex polyhedron: intersection of the half-spaces (x − pₖ)·nₖ ≤ 0
    /// (unit outward normals nₖ).
    Polyhedron {
        /// Faces as (point, unit outward normal).
        planes: Vec<(V3, V3)>,
    },
}

impl Shape {
    /// Thinnest extent of a bounded shape (m): the smallest box edge, the
    /// sphere's diameter; 0 for a polyhedron (so any particle that moves
    /// further than its radius in a step is swept against it) and ∞ for a
    /// plane (a half-space cannot be crossed unseen).
    pub fn thinnest(&self) -> f64 {
        match self {
            Shape::Plane { .. } => f64::INFINITY,
            Shape::Box { min, max } => (0..3)
                .map(|k| max[k] - min[k])
                .fold(f64::INFINITY, f64::min),
            Shape::Sphere { radius, .. } => 2.0 * radius,
            Shape::Polyhedron { .. } => 0.0,
        }
    }

    /// Corners of a box or polyhedron (shape coordinates): the points where
    /// three face planes meet and that lie in every half-space (within
    /// 10⁻⁹ m), without duplicates; empty for a plane, a sphere, or an
    /// unbounded polyhedron's missing corners. O(P³) in the number of faces,
    /// meant for drawing.
    pub fn vertices(&self) -> Vec<V3> {
        let planes: Vec<(V3, V3)> = match self {
            Shape::Box { min, max } => sweep::box_planes(*min, *max).collect(),
            Shape::Polyhedron { planes } => planes.clone(),
            _ => return Vec::new(),
        };
        let mut out: Vec<V3> = Vec::new();
        let np = planes.len();
        for a in 0..np {
            for b in a + 1..np {
                for c in b + 1..np {
                    let (na, nb, nc) = (planes[a].1, planes[b].1, planes[c].1);
                    let det = dot(na, crate::v3::cross(nb, nc));
                    if det.abs() < 1e-12 {
                        continue;
                    }
                    let (da, db, dc) = (
                        dot(na, planes[a].0),
                        dot(nb, planes[b].0),
                        dot(nc, planes[c].0),
                    );
                    // x = (d_a (n_b × n_c) + d_b (n_c × n_a) + d_c (n_a × n_b)) / det.
                    let x = scale(
                        1.0 / det,
                        add(
                            add(
                                scale(da, crate::v3::cross(nb, nc)),
                                scale(db, crate::v3::cross(nc, na)),
                            ),
                            scale(dc, crate::v3::cross(na, nb)),
                        ),
                    );
                    let inside = planes.iter().all(|(p, n)| dot(sub(x, *p), *n) <= 1e-9);
                    if inside && !out.iter().any(|y| norm(sub(*y, x)) < 1e-9) {
                        out.push(x);
                    }
                }
            }
        }
        out
    }
}

/// Which side of the surface particles must stay on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The shape is a solid obstacle: particles stay outside (s ≥ 0).
    #[default]
    Outside,
    /// The shape is a container (a room): particles stay inside. Each face of
    /// a box or polyhedron is then a separate wall with inward normal.
    Inside,
}

/// What a particle's position at the start of the step is known as.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Start {
    /// Unknown, or the particle has not moved since (a half-step hook): no
    /// sweep, no sticking correction.
    #[default]
    Unknown,
    /// Known exactly (world): used for the swept test and to undo the
    /// step's displacement of a particle held by static friction.
    Exact(V3),
    /// Estimated as x − Δt v (world): good enough to sweep a fast
    /// particle, not to correct a held one.
    Estimate(V3),
    /// The particle has not moved since the step began (the half-step hook
    /// of `lecture_newmark`), and the step ends at frame `end` after `dt`:
    /// the surface velocity the response uses is the secant of its contact
    /// point's path over the step (where the drift must take a particle to
    /// keep it on that point), so a held particle stays on a rotating
    /// surface, and the friction budget pays for that turn: held as long as
    /// ω²r ≤ μ_s g, as in a one-hook scheme.
    Drift {
        /// The collider's frame at the end of the step.
        end: Frame,
        /// Step length (s).
        dt: f64,
    },
}

/// One particle's side of a collision response besides its state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactInput {
    /// Particle radius (m).
    pub radius: f64,
    /// The applied acceleration that presses a resting particle onto a
    /// surface (m/s², world; gravity plus uniform forces over the mass).
    pub accel: V3,
    /// Step length (s); the resting speed is
    /// [`super::resting_speed`]`(h, −a·N)`. 0 disables resting detection
    /// (the lecture's bare formula).
    pub h: f64,
    /// Position at the start of the step.
    pub start: Start,
}

/// What one collider's response did to one particle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outcome {
    /// Largest penetration −s found (m), 0 if none.
    pub depth: f64,
    /// Energies per unit mass of the particle (J/kg): multiply by m.
    pub energy: ContactEnergy,
    /// The segment test found the entry (a fast particle).
    pub swept: bool,
}

/// A collider: shape, side, material and optionally a path the shape is
/// translated along and a constant spin (a kinematic rigid body). Velocities
/// are taken relative to the surface's material point at the contact,
/// V = v − (w + ω × r).
///
/// ```
/// use particles::{Collider, Material, Shape, Side, Spin};
/// // A floor turning about the z axis through the origin at 1 rad/s.
/// let c = Collider::new(
///     Shape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] },
///     Side::Outside,
///     Material { restitution: 0.0, static_friction: 0.0, kinetic_friction: 0.0 },
/// )
/// .spinning(Spin { pivot: [0.0; 3], omega: [0.0, 0.0, 1.0] });
/// // A quarter turn later the floor is the plane x = 0 with normal (−1, 0, 0).
/// let f = c.frame(std::f64::consts::FRAC_PI_2);
/// let n = f.dir_to_world([0.0, 1.0, 0.0]);
/// assert!((n[0] + 1.0).abs() < 1e-15 && n[1].abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Collider {
    /// Geometry in shape coordinates.
    pub shape: Shape,
    /// Which side particles stay on.
    pub side: Side,
    /// Restitution and friction.
    pub material: Material,
    /// Translation o(t) of the shape; `None` = static.
    pub motion: Option<Path>,
    /// Constant rotation about a pivot; `None` = no rotation.
    pub spin: Option<Spin>,
}

/// Contact skin (relative to the coordinates' size): a particle projected
/// onto a surface sits at s = ±ulp; it counts as touching so that a step
/// that does not move it (forward Euler from rest) still responds.
const SKIN: f64 = 1e-12;

/// Running totals of one particle's responses at one collider.
#[derive(Default)]
struct Acc {
    depth: f64,
    energy: ContactEnergy,
    stuck: bool,
}

impl Collider {
    /// A static collider.
    pub fn new(shape: Shape, side: Side, material: Material) -> Self {
        Collider {
            shape,
            side,
            material,
            motion: None,
            spin: None,
        }
    }

    /// The same collider translated along `path`.
    pub fn moving(mut self, path: Path) -> Self {
        self.motion = Some(path);
        self
    }

    /// The same collider spinning.
    pub fn spinning(mut self, spin: Spin) -> Self {
        self.spin = Some(spin);
        self
    }

    /// `true` if it neither moves nor spins.
    pub fn is_static(&self) -> bool {
        self.motion.is_none() && self.spin.is_none()
    }

    /// Translation and velocity of the path at time t (zero if static).
    #[inline]
    pub fn offset(&self, t: f64) -> (V3, V3) {
        match &self.motion {
            None => ([0.0; 3], [0.0; 3]),
            Some(p) => p.eval(t),
        }
    }

    /// The placement of the shape at time t.
    #[inline]
    pub fn frame(&self, t: f64) -> Frame {
        if self.is_static() {
            return Frame::default();
        }
        Frame::of(self.offset(t), self.spin.as_ref(), t)
    }

    /// Call `each(s, N)` for every surface a sphere of radius `r` at `q`
    /// (shape coordinates) touches or is inside of (s ≤ a skin of 10⁻¹²
    /// relative to the coordinates, so that a particle projected onto the
    /// surface keeps its contact), with N the unit normal (shape axes)
    /// pointing to the allowed side and s the signed distance of the
    /// sphere's surface.
    #[inline]
    pub fn contacts(&self, q: V3, r: f64, mut each: impl FnMut(f64, V3)) {
        let skin = SKIN * (1.0 + max_abs(q) + r);
        match (&self.shape, self.side) {
            (Shape::Plane { point, normal }, side) => {
                let s = dot(sub(q, *point), *normal);
                match side {
                    Side::Outside if s - r <= skin => each(s - r, *normal),
                    Side::Inside if -s - r <= skin => each(-s - r, scale(-1.0, *normal)),
                    _ => {}
                }
            }
            (Shape::Box { min, max }, Side::Inside) => {
                for k in 0..3 {
                    let lo = q[k] - r - min[k];
                    if lo <= skin {
                        let mut n = [0.0; 3];
                        n[k] = 1.0;
                        each(lo, n);
                    }
                    let hi = max[k] - q[k] - r;
                    if hi <= skin {
                        let mut n = [0.0; 3];
                        n[k] = -1.0;
                        each(hi, n);
                    }
                }
            }
            (Shape::Box { min, max }, Side::Outside) => {
                // Inside all six faces: the face with s closest to zero gives
                // the normal (slide "Example: Box").
                let mut best = (f64::NEG_INFINITY, [0.0; 3]);
                for k in 0..3 {
                    let mut n = [0.0; 3];
                    n[k] = -1.0;
                    let s_lo = min[k] - q[k] - r;
                    if s_lo > best.0 {
                        best = (s_lo, n);
                    }
                    n[k] = 1.0;
                    let s_hi = q[k] - max[k] - r;
                    if s_hi > best.0 {
                        best = (s_hi, n);
                    }
                }
                if best.0 <= skin {
                    each(best.0, best.1);
                }
            }
            (Shape::Sphere { center, radius }, side) => {
                let d = sub(q, *center);
                let l = norm(d);
                // At the exact centre the normal is undefined; any unit vector
                // is a valid choice.
                let n = if l > 0.0 {
                    scale(1.0 / l, d)
                } else {
                    [0.0, 1.0, 0.0]
                };
                match side {
                    Side::Outside if l - radius - r <= skin => each(l - radius - r, n),
                    Side::Inside if radius - l - r <= skin => each(radius - l - r, scale(-1.0, n)),
                    _ => {}
                }
            }
            (Shape::Polyhedron { planes }, Side::Outside) => {
                let mut best = (f64::NEG_INFINITY, [0.0; 3]);
                for (p, n) in planes {
                    let s = dot(sub(q, *p), *n) - r;
                    if s > best.0 {
                        best = (s, *n);
                    }
                }
                if best.0 <= skin {
                    each(best.0, best.1);
                }
            }
            (Shape::Polyhedron { planes }, Side::Inside) => {
                for (p, n) in planes {
                    let s = -dot(sub(q, *p), *n) - r;
                    if s <= skin {
                        each(s, scale(-1.0, *n));
                    }
                }
            }
        }
    }

    /// The lecture's response for one particle at time `t` with its bare
    /// formula (no resting detection, no sweep): for each contact, if
    /// approaching, v ← w + respond(v − w); then project x to the surface.
    /// Returns the largest depth −s found (0 if none).
    #[inline]
    pub fn resolve(&self, t: f64, r: f64, x: &mut V3, v: &mut V3) -> f64 {
        let f = self.frame(t);
        let input = ContactInput {
            radius: r,
            ..ContactInput::default()
        };
        self.resolve_particle(&f, &f, &input, x, v).depth
    }

    /// Detect and respond for one particle, the collider placed at `now`
    /// (end of the step) and `start` (start of the step):
    ///
    /// 1. A bounded obstacle ([`Side::Outside`] box, sphere or polyhedron)
    ///    is swept when the particle moved further than its radius plus half
    ///    the obstacle's thinnest extent (relative to the obstacle) in the
    ///    step: if the segment enters, the particle is put at the entry
    ///    point and responds with the entry face's normal.
    /// 2. Otherwise every surface it touches responds with
    ///    [`respond_contact`] (velocities relative to the surface's material
    ///    point at the contact) and x is projected onto the surfaces.
    /// 3. If static friction held a resting contact and the start position
    ///    is [`Start::Exact`], the particle is put back where it was at the
    ///    start of the step relative to the collider (the displacement the
    ///    integrator gave it before the hook is undone; no creep); with
    ///    [`Start::Drift`] it leaves on the secant of its contact point.
    #[inline]
    pub fn resolve_particle(
        &self,
        now: &Frame,
        start: &Frame,
        input: &ContactInput,
        x: &mut V3,
        v: &mut V3,
    ) -> Outcome {
        if now.translation_only
            && let (Shape::Box { min, max }, Side::Inside) = (&self.shape, self.side)
        {
            return self.room(now, start, input, min, max, x, v);
        }
        let r = input.radius;
        let q = now.to_local(*x);
        if self.side == Side::Outside
            && !matches!(self.shape, Shape::Plane { .. })
            && let Start::Exact(s) | Start::Estimate(s) = input.start
        {
            let q0 = start.to_local(s);
            let moved = norm(sub(q, q0));
            if moved > r + 0.5 * self.shape.thinnest() {
                let hit = match &self.shape {
                    Shape::Box { min, max } => {
                        sweep::polyhedron(q0, q, r, sweep::box_planes(*min, *max))
                    }
                    Shape::Polyhedron { planes } => {
                        sweep::polyhedron(q0, q, r, planes.iter().copied())
                    }
                    Shape::Sphere { center, radius } => sweep::sphere(q0, q, r, *center, *radius),
                    Shape::Plane { .. } => None,
                };
                if let Some((tau, n)) = hit {
                    let qh = add(q0, scale(tau, sub(q, q0)));
                    let mut acc = Acc::default();
                    // The contact point is r behind the centre along −N.
                    let cp = now.to_world(sub(qh, scale(r, n)));
                    self.hit(now, start, n, cp, input, v, &mut acc);
                    *x = now.to_world(qh);
                    return Outcome {
                        depth: acc.depth.max(dot(sub(qh, q), n)),
                        energy: acc.energy,
                        swept: true,
                    };
                }
            }
        }
        let mut acc = Acc::default();
        let mut dq = [0.0; 3];
        self.contacts(q, r, |s, n| {
            acc.depth = acc.depth.max(-s);
            let cp = now.to_world(sub(q, scale(s + r, n)));
            self.hit(now, start, n, cp, input, v, &mut acc);
            if s < 0.0 {
                dq = add(dq, scale(-s, n));
            }
        });
        *x = match (acc.stuck, input.start) {
            (true, Start::Exact(s)) => now.to_world(start.to_local(s)),
            _ => now.to_world(add(q, dq)),
        };
        Outcome {
            depth: acc.depth,
            energy: acc.energy,
            swept: false,
        }
    }

    /// One response at a contact with shape normal `n` and world contact
    /// point `cp`. The surface moves at its material point's velocity, or,
    /// before a drift ([`Start::Drift`]), at the secant velocity that point
    /// has over the step: the velocity a particle must leave with to stay
    /// on it.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn hit(
        &self,
        now: &Frame,
        start: &Frame,
        n: V3,
        cp: V3,
        input: &ContactInput,
        v: &mut V3,
        acc: &mut Acc,
    ) {
        let nw = now.dir_to_world(n);
        let w = match input.start {
            Start::Drift { end, dt } => scale(1.0 / dt, sub(end.to_world(start.to_local(cp)), cp)),
            _ => now.point_velocity(cp),
        };
        let rel = sub(*v, w);
        let rest = resting_speed(input.h, -dot(input.accel, nw));
        let resp = respond_contact(rel, nw, &self.material, rest);
        acc.energy.collisions += resp.normal_loss;
        acc.energy.friction += resp.friction_loss;
        acc.energy.kinematic_work += dot(w, sub(resp.v, rel));
        acc.stuck |= resp.resting && resp.stuck;
        *v = add(w, resp.v);
    }

    /// The room's hot path: a translating (usually static) container box,
    /// written without the callback: passing the state through a closure's
    /// captured references spilled it to the stack and stalled
    /// store-to-load forwarding (half of the room step in a profile).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn room(
        &self,
        now: &Frame,
        start: &Frame,
        input: &ContactInput,
        min: &V3,
        max: &V3,
        x: &mut V3,
        v: &mut V3,
    ) -> Outcome {
        let (mut q, mut vi) = (sub(*x, now.origin), *v);
        let skin = SKIN * (1.0 + max_abs(q) + input.radius);
        let mut acc = Acc::default();
        // The whole box moves as one: one surface velocity.
        let w = match input.start {
            Start::Drift { end, dt } => scale(1.0 / dt, sub(end.origin, start.origin)),
            _ => now.velocity,
        };
        // Axis by axis with constant indices, so that the normal and the
        // state stay in registers (an array written at a variable index
        // and read back whole also stalled store forwarding).
        self.wall::<0>(w, input, skin, min, max, &mut q, &mut vi, &mut acc);
        self.wall::<1>(w, input, skin, min, max, &mut q, &mut vi, &mut acc);
        self.wall::<2>(w, input, skin, min, max, &mut q, &mut vi, &mut acc);
        *x = match (acc.stuck, input.start) {
            (true, Start::Exact(s)) => add(now.origin, start.to_local(s)),
            _ => add(now.origin, q),
        };
        *v = vi;
        Outcome {
            depth: acc.depth,
            energy: acc.energy,
            swept: false,
        }
    }

    /// The two walls of a container box normal to axis `K`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn wall<const K: usize>(
        &self,
        w: V3,
        input: &ContactInput,
        skin: f64,
        min: &V3,
        max: &V3,
        q: &mut V3,
        v: &mut V3,
        acc: &mut Acc,
    ) {
        let r = input.radius;
        let lo = q[K] - r - min[K];
        if lo <= skin {
            acc.depth = acc.depth.max(-lo);
            self.hit_axis::<K>(1.0, w, input, v, acc);
            if lo < 0.0 {
                q[K] -= lo;
            }
        }
        let hi = max[K] - q[K] - r;
        if hi <= skin {
            acc.depth = acc.depth.max(-hi);
            self.hit_axis::<K>(-1.0, w, input, v, acc);
            if hi < 0.0 {
                q[K] += hi;
            }
        }
    }

    /// [`Collider::hit`] for the axis normal `sign`·e_K of a box wall,
    /// without the general normal's dot products: the same formula
    /// ([`respond_contact`]) with V·N = sign·V_K and V_T the other two
    /// components.
    #[inline(always)]
    fn hit_axis<const K: usize>(
        &self,
        sign: f64,
        w: V3,
        input: &ContactInput,
        v: &mut V3,
        acc: &mut Acc,
    ) {
        let rel = sub(*v, w);
        let vn = sign * rel[K];
        if vn >= 0.0 {
            return;
        }
        let m = &self.material;
        let rest = resting_speed(input.h, -sign * input.accel[K]);
        let resting = -vn <= rest;
        let c = if resting { 0.0 } else { m.restitution };
        let (e, f) = ((K + 1) % 3, (K + 2) % 3);
        let vt = (rel[e] * rel[e] + rel[f] * rel[f]).sqrt();
        let jn = (1.0 + c) * -vn;
        let mut stuck = false;
        let factor = if vt > 0.0 {
            if 1.0 - m.static_friction * jn / vt <= 0.0 {
                stuck = true;
                0.0
            } else {
                (1.0 - m.kinetic_friction * jn / vt).max(0.0)
            }
        } else {
            stuck = m.static_friction > 0.0;
            0.0
        };
        let mut out = rel;
        out[e] = factor * rel[e];
        out[f] = factor * rel[f];
        out[K] = -c * rel[K];
        acc.energy.collisions += 0.5 * (1.0 - c * c) * vn * vn;
        acc.energy.friction += 0.5 * (1.0 - factor * factor) * vt * vt;
        acc.energy.kinematic_work += dot(w, sub(out, rel));
        acc.stuck |= resting && stuck;
        *v = add(w, out);
    }

    /// Largest depth −s of a sphere of radius `r` at `x` (0 if outside).
    pub fn depth(&self, t: f64, r: f64, x: V3) -> f64 {
        let q = self.frame(t).to_local(x);
        let mut depth: f64 = 0.0;
        self.contacts(q, r, |s, _| depth = depth.max(-s));
        depth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_obstacle_uses_face_closest_to_zero() {
        let c = Collider::new(
            Shape::Box {
                min: [0.0; 3],
                max: [1.0; 3],
            },
            Side::Outside,
            Material::default(),
        );
        let mut got = Vec::new();
        c.contacts([0.5, 0.9, 0.5], 0.0, |s, n| got.push((s, n)));
        assert_eq!(got.len(), 1);
        assert!((got[0].0 + 0.1).abs() < 1e-12);
        assert_eq!(got[0].1, [0.0, 1.0, 0.0]);
    }

    #[test]
    fn sphere_sign_convention() {
        let c = Collider::new(
            Shape::Sphere {
                center: [0.0; 3],
                radius: 1.0,
            },
            Side::Outside,
            Material::default(),
        );
        assert_eq!(c.depth(0.0, 0.0, [0.0, 2.0, 0.0]), 0.0);
        assert!((c.depth(0.0, 0.0, [0.0, 0.25, 0.0]) - 0.75).abs() < 1e-15);
    }

    #[test]
    fn box_and_polyhedron_have_their_eight_corners() {
        let b = Shape::Box {
            min: [0.0; 3],
            max: [1.0, 2.0, 3.0],
        };
        let v = b.vertices();
        assert_eq!(v.len(), 8);
        assert!(v.contains(&[1.0, 2.0, 3.0]) && v.contains(&[0.0, 2.0, 0.0]));
        // A tetrahedron.
        let s = 1.0 / 3f64.sqrt();
        let t = Shape::Polyhedron {
            planes: vec![
                ([0.0; 3], [-1.0, 0.0, 0.0]),
                ([0.0; 3], [0.0, -1.0, 0.0]),
                ([0.0; 3], [0.0, 0.0, -1.0]),
                ([1.0, 0.0, 0.0], [s, s, s]),
            ],
        };
        assert_eq!(t.vertices().len(), 4);
    }
}
