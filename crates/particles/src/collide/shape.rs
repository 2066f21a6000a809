//! Collider shapes (slides "Example: Plane", "Example: Box", "Example:
//! Sphere"), possibly moving on a prescribed path.

use serde::{Deserialize, Serialize};

use super::{Material, respond};
use crate::path::Path;
use crate::v3::{V3, add, dot, norm, scale, sub};

/// Geometry of a collider, in its own frame (translated by its path).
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
    /// Axis-aligned box as six planes with outward normals.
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

/// A collider: shape, side, material and an optional path the shape is
/// translated along (a kinematic collider). Velocities are taken relative
/// to the collider's velocity w(t): V = v − w.
#[derive(Debug, Clone, PartialEq)]
pub struct Collider {
    /// Geometry at zero offset.
    pub shape: Shape,
    /// Which side particles stay on.
    pub side: Side,
    /// Restitution and friction.
    pub material: Material,
    /// Translation o(t) of the shape; `None` = static.
    pub motion: Option<Path>,
}

impl Collider {
    /// A static collider.
    pub fn new(shape: Shape, side: Side, material: Material) -> Self {
        Collider {
            shape,
            side,
            material,
            motion: None,
        }
    }

    /// Translation and velocity of the shape at time t.
    #[inline]
    pub fn offset(&self, t: f64) -> (V3, V3) {
        match &self.motion {
            None => ([0.0; 3], [0.0; 3]),
            Some(p) => p.eval(t),
        }
    }

    /// Call `each(s, N)` for every surface a sphere of radius `r` at `q`
    /// (shape frame) is inside of (s ≤ 0, touching counts so that a particle
    /// projected onto the surface keeps its contact), with N the unit normal
    /// pointing to the allowed side and s the signed distance of the sphere's
    /// surface.
    #[inline]
    pub fn contacts(&self, q: V3, r: f64, mut each: impl FnMut(f64, V3)) {
        match (&self.shape, self.side) {
            (Shape::Plane { point, normal }, side) => {
                let s = dot(sub(q, *point), *normal);
                match side {
                    Side::Outside if s - r <= 0.0 => each(s - r, *normal),
                    Side::Inside if -s - r <= 0.0 => each(-s - r, scale(-1.0, *normal)),
                    _ => {}
                }
            }
            (Shape::Box { min, max }, Side::Inside) => {
                for k in 0..3 {
                    let lo = q[k] - r - min[k];
                    if lo <= 0.0 {
                        let mut n = [0.0; 3];
                        n[k] = 1.0;
                        each(lo, n);
                    }
                    let hi = max[k] - q[k] - r;
                    if hi <= 0.0 {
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
                if best.0 <= 0.0 {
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
                    Side::Outside if l - radius - r <= 0.0 => each(l - radius - r, n),
                    Side::Inside if radius - l - r <= 0.0 => each(radius - l - r, scale(-1.0, n)),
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
                if best.0 <= 0.0 {
                    each(best.0, best.1);
                }
            }
            (Shape::Polyhedron { planes }, Side::Inside) => {
                for (p, n) in planes {
                    let s = -dot(sub(q, *p), *n) - r;
                    if s <= 0.0 {
                        each(s, scale(-1.0, *n));
                    }
                }
            }
        }
    }

    /// Detect and respond for one particle at time `t`: for each contact,
    /// if approaching, v ← w + respond(v − w); then project x to the surface.
    /// Returns the largest depth −s found (0 if none).
    #[inline]
    pub fn resolve(&self, t: f64, r: f64, x: &mut V3, v: &mut V3) -> f64 {
        let (o, w) = self.offset(t);
        self.resolve_at(o, w, r, x, v)
    }

    /// [`Collider::resolve`] with the shape's offset `o` and velocity `w`
    /// already evaluated (once per step rather than once per particle).
    #[inline]
    pub fn resolve_at(&self, o: V3, w: V3, r: f64, x: &mut V3, v: &mut V3) -> f64 {
        if let (Shape::Box { min, max }, Side::Inside) = (&self.shape, self.side) {
            // The room's hot path, written without the callback: passing
            // the state through a closure's captured references spilled it
            // to the stack and stalled store-to-load forwarding (half of the
            // room step in a profile).
            let (mut xi, mut vi) = (*x, *v);
            let mut depth: f64 = 0.0;
            // Axis by axis with constant indices, so that the normal and the
            // state stay in registers (an array written at a variable index
            // and read back whole also stalled store forwarding).
            self.wall::<0>(o, w, r, min, max, &mut xi, &mut vi, &mut depth);
            self.wall::<1>(o, w, r, min, max, &mut xi, &mut vi, &mut depth);
            self.wall::<2>(o, w, r, min, max, &mut xi, &mut vi, &mut depth);
            *x = xi;
            *v = vi;
            return depth;
        }
        let mut depth: f64 = 0.0;
        let q = sub(*x, o);
        let mut dx = [0.0; 3];
        self.contacts(q, r, |s, n| {
            depth = depth.max(-s);
            let rel = sub(*v, w);
            *v = add(w, respond(rel, n, &self.material));
            dx = add(dx, scale(-s, n));
        });
        *x = add(*x, dx);
        depth
    }

    /// The two walls of a container box normal to axis `K`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn wall<const K: usize>(
        &self,
        o: V3,
        w: V3,
        r: f64,
        min: &V3,
        max: &V3,
        x: &mut V3,
        v: &mut V3,
        depth: &mut f64,
    ) {
        let axis = |sign: f64| {
            let mut n = [0.0; 3];
            n[K] = sign;
            n
        };
        let lo = x[K] - o[K] - r - min[K];
        if lo <= 0.0 {
            *depth = depth.max(-lo);
            *v = add(w, respond(sub(*v, w), axis(1.0), &self.material));
            x[K] -= lo;
        }
        let hi = max[K] + o[K] - x[K] - r;
        if hi <= 0.0 {
            *depth = depth.max(-hi);
            *v = add(w, respond(sub(*v, w), axis(-1.0), &self.material));
            x[K] += hi;
        }
    }

    /// Largest depth −s of a sphere of radius `r` at `x` (0 if outside).
    pub fn depth(&self, t: f64, r: f64, x: V3) -> f64 {
        let q = sub(x, self.offset(t).0);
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
}
