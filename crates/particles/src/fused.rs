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
//!
//! In a static container box (the room), particles go through in blocks of
//! [`BLOCK`]: the update, the test "might touch a wall", the velocity
//! moments and the finiteness check are straight-line loops over the
//! block's 3·[`BLOCK`] coordinates (which the compiler vectorises), and only
//! a block with a particle near a wall takes the per-particle response.

use crate::collide::{Collider, ContactEnergy, ContactInput, Frame, Shape, Side, Start};
use crate::force::{Force, Moments, Uniform};
use crate::system::ParticleSystem;
use crate::v3::{V3, add, scale};

/// Particles per block of the container fast path.
pub const BLOCK: usize = 8;
const BC: usize = 3 * BLOCK;

/// What the pass found.
pub(crate) struct Pass {
    /// Velocity moments of the dynamic particles at the end.
    pub moments: Moments,
    /// First particle with a non-finite coordinate, if any.
    pub non_finite: Option<(usize, &'static str)>,
}

/// Running totals of a pass.
#[derive(Default)]
struct Acc {
    depth: f64,
    energy: ContactEnergy,
    s1: V3,
    s2: f64,
    n: f64,
    suspect: bool,
}

/// What every particle of one run of equal inverse mass shares.
struct RunConst<'a> {
    w: f64,
    m: f64,
    /// m·accel + force per coordinate.
    fa: V3,
    k: f64,
    dt: f64,
    press: V3,
    cols: &'a [Collider],
    frames: Option<&'a [[Frame; 3]]>,
}

impl RunConst<'_> {
    /// One particle: the update, then every collider's response.
    #[inline(always)]
    fn particle(&self, xi: &mut [f64], vi: &mut [f64], radius: f64, acc: &mut Acc) {
        let x0 = [xi[0], xi[1], xi[2]];
        let mut vn = [0.0; 3];
        let mut xn = [0.0; 3];
        for d in 0..3 {
            let f = self.fa[d] - self.k * vi[d];
            vn[d] = vi[d] + self.dt * (self.w * f);
            xn[d] = x0[d] + self.dt * vn[d];
        }
        if let Some(fr) = self.frames {
            self.respond(x0, &mut xn, &mut vn, radius, fr, acc);
        }
        xi.copy_from_slice(&xn);
        vi.copy_from_slice(&vn);
        let s = xn[0] + xn[1] + xn[2] + vn[0] + vn[1] + vn[2];
        // s·0 is 0 for finite s and NaN otherwise; an overflowing sum of
        // finite values only causes the exact scan afterwards.
        acc.suspect |= s * 0.0 != 0.0;
        acc.s1 = add(acc.s1, vn);
        acc.s2 += vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2];
    }

    #[inline(always)]
    fn respond(
        &self,
        x0: V3,
        xn: &mut V3,
        vn: &mut V3,
        radius: f64,
        fr: &[[Frame; 3]],
        acc: &mut Acc,
    ) {
        let input = ContactInput {
            radius,
            accel: self.press,
            h: self.dt,
            start: Start::Exact(x0),
        };
        for (c, [now, then, _]) in self.cols.iter().zip(fr.iter()) {
            let o = c.resolve_particle(now, then, &input, xn, vn);
            acc.depth = acc.depth.max(o.depth);
            acc.energy.collisions += self.m * o.energy.collisions;
            acc.energy.friction += self.m * o.energy.friction;
            acc.energy.kinematic_work += self.m * o.energy.kinematic_work;
        }
    }
}

/// The static container box of the fast path: (min + r, max − r) per
/// coordinate, if the colliders are exactly one static inside box.
fn container(cols: &[Collider], r: f64) -> Option<(V3, V3)> {
    match cols {
        [c] if c.is_static() && c.side == Side::Inside => match &c.shape {
            Shape::Box { min, max } => {
                Some(([0, 1, 2].map(|d| min[d] + r), [0, 1, 2].map(|d| max[d] - r)))
            }
            _ => None,
        },
        _ => None,
    }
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
    // A single radius for everyone lets the block path use one bound.
    let uniform_r = match p.radius() {
        None => Some(0.0),
        Some(r) if r.runs() == 1 => Some(r.get(0)),
        Some(_) => None,
    };
    let mut acc = Acc::default();
    p.inv_mass().for_each_run(|r, w| {
        if w == 0.0 {
            return;
        }
        // The layered step computes F = m g + f₀ − k v (forces in list
        // order, gravity's m = 1/w) and then a = w F; so does this.
        let m = 1.0 / w;
        let rc = RunConst {
            w,
            m,
            fa: [0, 1, 2].map(|d| m * u.accel[d] + u.force[d]),
            k: u.damping,
            dt,
            press: add(u.accel, scale(w, u.force)),
            cols,
            frames: frames.as_deref().map(|f| &f[..]),
        };
        let (a, b) = (3 * r.start, 3 * r.end);
        let (xs, vs) = (&mut x[a..b], &mut v[a..b]);
        acc.n += r.len() as f64;
        let bounds = match (colliders, uniform_r) {
            (true, Some(rad)) => container(cols, rad).map(|bd| (bd, rad)),
            (false, _) => None,
            _ => None,
        };
        match bounds {
            Some(((lo, hi), rad)) => blocks_dispatch(&rc, xs, vs, lo, hi, rad, &mut acc),
            None => {
                for (j, (xi, vi)) in xs
                    .chunks_exact_mut(3)
                    .zip(vs.chunks_exact_mut(3))
                    .enumerate()
                {
                    let radius = uniform_r.unwrap_or_else(|| p.radius_of(r.start + j));
                    rc.particle(xi, vi, radius, &mut acc);
                }
            }
        }
    });
    drop(frames);
    if colliders {
        sys.record(acc.depth, acc.energy, t1);
    }
    let non_finite = if acc.suspect {
        first_non_finite(x, v)
    } else {
        None
    };
    Pass {
        moments: Moments {
            n: acc.n,
            s1: acc.s1,
            s2: acc.s2,
        },
        non_finite,
    }
}

/// [`blocks`] compiled for AVX2 when the processor has it (checked once):
/// the block loops then run four coordinates per instruction instead of
/// two, which is what makes the pass memory-bound (measured: 2.4 against
/// 4.7 ns per particle in cache). No FMA: the results stay bit for bit
/// those of the layered step.
#[allow(clippy::too_many_arguments)]
fn blocks_dispatch(
    rc: &RunConst,
    xs: &mut [f64],
    vs: &mut [f64],
    lo: V3,
    hi: V3,
    radius: f64,
    acc: &mut Acc,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked just above).
            unsafe { blocks_avx2(rc, xs, vs, lo, hi, radius, acc) };
            return;
        }
    }
    blocks(rc, xs, vs, lo, hi, radius, acc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn blocks_avx2(
    rc: &RunConst,
    xs: &mut [f64],
    vs: &mut [f64],
    lo: V3,
    hi: V3,
    radius: f64,
    acc: &mut Acc,
) {
    blocks(rc, xs, vs, lo, hi, radius, acc)
}

/// The container fast path over blocks of [`BLOCK`] particles.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn blocks(
    rc: &RunConst,
    xs: &mut [f64],
    vs: &mut [f64],
    lo: V3,
    hi: V3,
    radius: f64,
    acc: &mut Acc,
) {
    // Per-coordinate constants of a block (the pattern x, y, z repeated).
    let pat = |a: V3| -> [f64; BC] { std::array::from_fn(|j| a[j % 3]) };
    let (fa, lo_p, hi_p) = (pat(rc.fa), pat(lo), pat(hi));
    // "Might touch": within a margin far above the response's own skin
    // (10⁻¹² relative), so no contact the per-particle response would find
    // is missed; a false alarm only costs the exact test.
    let scale_ = lo.iter().chain(&hi).fold(1.0, |s: f64, c| s.max(c.abs())) + radius;
    let margin = 1e-9 * scale_;
    let (k, w, dt) = (rc.k, rc.w, rc.dt);
    let mut s1 = [0.0; BC];
    let mut s2 = [0.0; BC];
    let mut sx = [0.0; BC];
    let mut xb = xs.chunks_exact_mut(BC);
    let mut vb = vs.chunks_exact_mut(BC);
    for (xc, vc) in (&mut xb).zip(&mut vb) {
        // In place, keeping only the start positions (the sticking
        // correction needs them).
        let x0: [f64; BC] = (&*xc).try_into().unwrap();
        // A boolean "or" over the block vectorises; a running minimum
        // would be a serial chain of 3·BLOCK dependent operations.
        let mut near = false;
        for j in 0..BC {
            let f = fa[j] - k * vc[j];
            vc[j] += dt * (w * f);
            xc[j] = x0[j] + dt * vc[j];
            near |= (xc[j] - lo_p[j] <= margin) | (hi_p[j] - xc[j] <= margin);
        }
        if near {
            let fr = rc.frames.unwrap_or(&[]);
            for q in 0..BLOCK {
                let (i, e) = (3 * q, 3 * q + 3);
                let mut xq = [xc[i], xc[i + 1], xc[i + 2]];
                let s = (0..3).fold(f64::INFINITY, |s, d| {
                    s.min(xq[d] - lo[d]).min(hi[d] - xq[d])
                });
                if s <= margin {
                    let mut vq = [vc[i], vc[i + 1], vc[i + 2]];
                    rc.respond(
                        [x0[i], x0[i + 1], x0[i + 2]],
                        &mut xq,
                        &mut vq,
                        radius,
                        fr,
                        acc,
                    );
                    xc[i..e].copy_from_slice(&xq);
                    vc[i..e].copy_from_slice(&vq);
                }
            }
        }
        // Σv, Σ|v|² (the ledger's drag power) and Σx: a non-finite
        // coordinate makes Σx or Σ|v|² non-finite (an overflowing sum of
        // finite values only costs the exact scan).
        for j in 0..BC {
            s1[j] += vc[j];
            s2[j] += vc[j] * vc[j];
            sx[j] += xc[j];
        }
    }
    for j in 0..BC {
        acc.s1[j % 3] += s1[j];
        acc.s2 += s2[j];
        acc.suspect |= (sx[j] + s2[j]) * 0.0 != 0.0;
    }
    for (xi, vi) in xb
        .into_remainder()
        .chunks_exact_mut(3)
        .zip(vb.into_remainder().chunks_exact_mut(3))
    {
        rc.particle(xi, vi, radius, acc);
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
