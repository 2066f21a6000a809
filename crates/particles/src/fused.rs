//! The common case as one pass: symplectic Euler with forces that are the
//! same affine function of v for every particle (gravity, still or
//! uniformly moving air, uniform wind; [`crate::force::Uniform`]) and the
//! collider response, per particle, over the structure-of-arrays state.
//!
//! The layered step (forces into a buffer, a = M⁻¹F into another, the
//! update, the finiteness check, the collision pass) reads and writes the
//! arrays about eight times; this pass reads x, v once and writes them
//! once, keeps the force, the acceleration and the start position in
//! registers and needs no per-particle workspace. It computes what the
//! layered step computes, in the same order per particle: with gravity and
//! still-air drag the two agree bit for bit (`tests/fused.rs`).

use crate::collide::{ContactEnergy, ContactInput, Start};
use crate::force::{Force, Moments, Uniform};
use crate::system::ParticleSystem;
use crate::v3::{add, scale};

/// What the pass found.
pub(crate) struct Pass {
    /// Velocity moments of the dynamic particles at the end.
    pub moments: Moments,
    /// First particle with a non-finite coordinate, if any.
    pub non_finite: Option<(usize, &'static str)>,
}

/// One symplectic Euler step of the dynamic particles from t to t + dt
/// (`t1`), with the collider response if `colliders` (else the caller runs
/// the hooks). Kinematic and inert particles are left alone.
pub(crate) fn step<F: Force>(
    sys: &ParticleSystem<F>,
    u: &Uniform,
    t1: f64,
    dt: f64,
    x: &mut [f64],
    v: &mut [f64],
    colliders: bool,
) -> Pass {
    let p = sys.particles();
    let frames = if colliders {
        Some(sys.frames(t1))
    } else {
        None
    };
    let cols = sys.colliders();
    let mut moments = Moments::default();
    let mut depth: f64 = 0.0;
    let mut energy = ContactEnergy::default();
    let mut suspect = false;
    p.inv_mass().for_each_run(|r, w| {
        if w == 0.0 {
            return;
        }
        // The layered step computes F = m g + f₀ − k v (forces in list
        // order, gravity's m = 1/w) and then a = w F; so does this.
        let m = 1.0 / w;
        let fa = [0, 1, 2].map(|d| m * u.accel[d] + u.force[d]);
        let press = add(u.accel, scale(w, u.force));
        let k = u.damping;
        let (mut s1, mut s2) = ([0.0; 3], 0.0);
        let (a, b) = (3 * r.start, 3 * r.end);
        let xs = &mut x[a..b];
        let vs = &mut v[a..b];
        for (j, (xi, vi)) in xs
            .chunks_exact_mut(3)
            .zip(vs.chunks_exact_mut(3))
            .enumerate()
        {
            let x0 = [xi[0], xi[1], xi[2]];
            let mut vn = [0.0; 3];
            let mut xn = [0.0; 3];
            for d in 0..3 {
                let f = fa[d] - k * vi[d];
                vn[d] = vi[d] + dt * (w * f);
                xn[d] = x0[d] + dt * vn[d];
            }
            if let Some(fr) = &frames {
                let input = ContactInput {
                    radius: p.radius_of(r.start + j),
                    accel: press,
                    h: dt,
                    start: Start::Exact(x0),
                };
                for (c, [now, then, _]) in cols.iter().zip(fr.iter()) {
                    let o = c.resolve_particle(now, then, &input, &mut xn, &mut vn);
                    depth = depth.max(o.depth);
                    energy.collisions += m * o.energy.collisions;
                    energy.friction += m * o.energy.friction;
                    energy.kinematic_work += m * o.energy.kinematic_work;
                }
            }
            xi.copy_from_slice(&xn);
            vi.copy_from_slice(&vn);
            let s = xn[0] + xn[1] + xn[2] + vn[0] + vn[1] + vn[2];
            // s·0 is 0 for finite s and NaN otherwise; an overflowing sum
            // of finite values only causes the exact scan below.
            suspect |= s * 0.0 != 0.0;
            s1 = add(s1, vn);
            s2 += vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2];
        }
        moments.n += r.len() as f64;
        moments.s1 = add(moments.s1, s1);
        moments.s2 += s2;
    });
    drop(frames);
    if colliders {
        sys.record(depth, energy, t1);
    }
    let non_finite = if suspect {
        first_non_finite(x, v)
    } else {
        None
    };
    Pass {
        moments,
        non_finite,
    }
}

/// The first particle with a non-finite position or velocity.
pub(crate) fn first_non_finite(x: &[f64], v: &[f64]) -> Option<(usize, &'static str)> {
    let px = x.iter().position(|c| !c.is_finite());
    let pv = v.iter().position(|c| !c.is_finite());
    match (px, pv) {
        (Some(a), Some(b)) if b < a => Some((b / 3, "velocity")),
        (Some(a), _) => Some((a / 3, "position")),
        (None, Some(b)) => Some((b / 3, "velocity")),
        (None, None) => None,
    }
}
