//! Swept (continuous) detection: where the segment q(τ) = q₀ + τ(q₁ − q₀),
//! τ ∈ [0, 1], a particle of radius r travelled in one step first enters a
//! bounded obstacle inflated by r (shape coordinates). Used for particles
//! that move further in a step than their radius plus half the obstacle's
//! thinnest extent, where the end-of-step test can miss the obstacle or
//! pick its far face.

use crate::v3::{V3, add, dot, scale, sub};

/// First entry of the segment from `q0` to `q1` into the convex region
/// ∩ₖ {(q − pₖ)·nₖ ≤ r} (a polyhedron inflated by r; a box is six planes).
/// Cyrus–Beck clipping: each plane bounds τ from below (entering, d·n < 0)
/// or above (leaving). Returns (τ, entry normal) if the segment starts
/// outside and enters within it.
pub(crate) fn polyhedron(
    q0: V3,
    q1: V3,
    r: f64,
    planes: impl Iterator<Item = (V3, V3)>,
) -> Option<(f64, V3)> {
    let d = sub(q1, q0);
    let (mut t_in, mut t_out) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut normal = [0.0; 3];
    let mut outside = false;
    for (p, n) in planes {
        let num = dot(sub(q0, p), n) - r;
        let den = dot(d, n);
        outside |= num > 0.0;
        if den == 0.0 {
            if num > 0.0 {
                return None;
            }
            continue;
        }
        let t = -num / den;
        if den < 0.0 {
            if t > t_in {
                t_in = t;
                normal = n;
            }
        } else {
            t_out = t_out.min(t);
        }
    }
    (outside && t_in <= t_out && (0.0..=1.0).contains(&t_in)).then_some((t_in, normal))
}

/// The six faces of an axis-aligned box as (point, outward normal).
pub(crate) fn box_planes(min: V3, max: V3) -> impl Iterator<Item = (V3, V3)> {
    (0..6).map(move |f| {
        let k = f / 2;
        let mut n = [0.0; 3];
        if f % 2 == 0 {
            n[k] = -1.0;
            (min, n)
        } else {
            n[k] = 1.0;
            (max, n)
        }
    })
}

/// First entry of the segment into the sphere |q − c| ≤ R + r: the smaller
/// root of |q₀ + τd − c|² = (R + r)².
pub(crate) fn sphere(q0: V3, q1: V3, r: f64, c: V3, radius: f64) -> Option<(f64, V3)> {
    let d = sub(q1, q0);
    let e = sub(q0, c);
    let rr = radius + r;
    let a = dot(d, d);
    let b = dot(d, e);
    let cc = dot(e, e) - rr * rr;
    if cc <= 0.0 || a == 0.0 {
        return None;
    }
    let disc = b * b - a * cc;
    if disc < 0.0 {
        return None;
    }
    // τ = (−b − √disc)/a; written to avoid cancellation when b < 0.
    let t = cc / (-b + disc.sqrt());
    if !(0.0..=1.0).contains(&t) || b >= 0.0 {
        return None;
    }
    let hit = add(e, scale(t, d));
    Some((t, scale(1.0 / rr, hit)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_through_a_thin_box_enters_its_near_face() {
        let (t, n) = polyhedron(
            [0.0; 3],
            [1.0, 0.0, 0.0],
            0.0,
            box_planes([0.5, -1.0, -1.0], [0.51, 1.0, 1.0]),
        )
        .unwrap();
        assert_eq!((t, n), (0.5, [-1.0, 0.0, 0.0]));
        // Passing beside it: no hit.
        assert!(
            polyhedron(
                [0.0, 2.0, 0.0],
                [1.0, 2.0, 0.0],
                0.0,
                box_planes([0.5, -1.0, -1.0], [0.51, 1.0, 1.0])
            )
            .is_none()
        );
    }

    #[test]
    fn sphere_entry_is_the_near_root() {
        let (t, n) = sphere([0.0; 3], [4.0, 0.0, 0.0], 0.5, [2.0, 0.0, 0.0], 0.5).unwrap();
        assert!((t - 0.25).abs() < 1e-15);
        assert_eq!(n, [-1.0, 0.0, 0.0]);
        // Moving away, or stopping short: none.
        assert!(sphere([0.0; 3], [-4.0, 0.0, 0.0], 0.5, [2.0, 0.0, 0.0], 0.5).is_none());
        assert!(sphere([0.0; 3], [0.5, 0.0, 0.0], 0.0, [2.0, 0.0, 0.0], 0.5).is_none());
    }
}
