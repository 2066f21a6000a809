//! The velocity and position phases of the contact step (see the module
//! documentation of [`crate::contact`] for the formulas).

use particles::Collider;

use super::{ContactParams, ContactPoint, ContactStats, Detector, Other};
use crate::body::{Body, L, P, X, add_v3, quat, set_quat, set_v3, v3};
use crate::math::{
    M3, V3, add, axpy, cross, dot, mv, norm, qexp, qmul, qnormalize, rotation, scale, sub, tangents,
};

/// One constraint direction d of a contact (the normal or a tangent),
/// with its angular Jacobians precomputed once per step: the velocity along
/// d is u_d = d·(v_a − v_b) + (r_a × d)·ω_a − (r_b × d)·ω_b − d·w (w the
/// wall's velocity), and an impulse λ d changes v_a by λ d/m_a and ω_a by
/// λ I_a⁻¹(r_a × d) (b the opposite). So a Gauss–Seidel update costs a few
/// dot products and no matrix product.
#[derive(Debug, Clone, Copy, Default)]
struct Dir {
    d: V3,
    /// r_a × d and r_b × d.
    aa: V3,
    ab: V3,
    /// I_a⁻¹(r_a × d) and I_b⁻¹(r_b × d) (zero for an infinite mass).
    ia: V3,
    ib: V3,
    /// d·w, the wall's velocity along d (zero against a body).
    wall: f64,
}

impl Dir {
    fn new(d: V3, ra: V3, rb: V3, ka: &Kin, kb: &Kin, wall: V3) -> Self {
        let (aa, ab) = (cross(ra, d), cross(rb, d));
        Dir {
            d,
            aa,
            ab,
            ia: mv(&ka.inv_i, aa),
            ib: mv(&kb.inv_i, ab),
            wall: dot(d, wall),
        }
    }

    /// Relative velocity along d.
    #[inline]
    fn velocity(&self, ka: &Kin, kb: &Kin) -> f64 {
        dot(self.d, sub(ka.v, kb.v)) + dot(self.aa, ka.w) - dot(self.ab, kb.w) - self.wall
    }

    /// Effective inverse mass K(d, e) = d·e (1/m_a + 1/m_b)
    /// + (r_a × d)·I_a⁻¹(r_a × e) + (r_b × d)·I_b⁻¹(r_b × e).
    fn k(&self, e: &Dir, inv_m: f64) -> f64 {
        inv_m * dot(self.d, e.d) + dot(self.aa, e.ia) + dot(self.ab, e.ib)
    }
}

/// Apply impulse λ d of direction `d` to the working velocities of a and b.
#[inline]
fn push(kin: &mut [Kin], a: usize, b: usize, d: &Dir, lam: f64) {
    let ka = &mut kin[a];
    ka.v = axpy(ka.v, lam * ka.inv_m, d.d);
    ka.w = axpy(ka.w, lam, d.ia);
    let kb = &mut kin[b];
    kb.v = axpy(kb.v, -lam * kb.inv_m, d.d);
    kb.w = axpy(kb.w, -lam, d.ib);
}

/// Apply λ₁ d₁ + λ₂ d₂ (the two tangents) in one update.
#[inline]
fn push2(kin: &mut [Kin], a: usize, b: usize, d1: &Dir, l1: f64, d2: &Dir, l2: f64) {
    let j = axpy(scale(l1, d1.d), l2, d2.d);
    let ka = &mut kin[a];
    ka.v = axpy(ka.v, ka.inv_m, j);
    ka.w = axpy(axpy(ka.w, l1, d1.ia), l2, d2.ia);
    let kb = &mut kin[b];
    kb.v = axpy(kb.v, -kb.inv_m, j);
    kb.w = axpy(axpy(kb.w, -l1, d1.ib), -l2, d2.ib);
}

/// m ← max(m, x) by one compare: `f64::max`'s NaN rule costs instructions
/// in the innermost loop, and a NaN here is left out either way.
#[inline]
fn raise(m: &mut f64, x: f64) {
    if x > *m {
        *m = x;
    }
}

/// A contact prepared for the solver: arms, directions, effective masses
/// and accumulated impulses.
#[derive(Debug, Clone, Copy)]
struct Row {
    c: ContactPoint,
    /// Index of b's working velocities: the body, or the static slot (zero
    /// velocity, infinite mass) for a collider.
    kb: usize,
    ra: V3,
    rb: V3,
    /// Anchor on a in a's body frame; on b in b's frame (or b's world point).
    /// A sphere's anchor is its centre offset by its radius along the
    /// normal instead (the touching point does not turn with the ball).
    la: V3,
    lb: V3,
    round_a: f64,
    round_b: f64,
    /// Normal, first and second tangent.
    dirs: [Dir; 3],
    /// 1/K_nn, the normal's effective mass: a multiply instead of a divide
    /// on the Gauss–Seidel chain, where each update waits for the last.
    inv_kn: f64,
    /// Inverse of the tangential 2×2 block (K₁₁, K₁₂, K₂₂), as
    /// (K₂₂, −K₁₂, K₁₁)/det; zero if the block is singular (no friction).
    kt_inv: [f64; 3],
    lam_n: f64,
    lam_t: [f64; 2],
    target: f64,
    impacted: bool,
}

/// A contact's impulses kept for the next step, with what identifies it
/// there: the pair, the anchor on a and the normal.
#[derive(Debug, Clone, Copy)]
struct Warm {
    pair: (usize, u64),
    anchor: V3,
    n: V3,
    lam_n: f64,
    friction: V3,
    taken: bool,
}

fn pair(c: &ContactPoint) -> (usize, u64) {
    let b = match c.b {
        Other::Body(j) => j as u64,
        Other::Collider(k) => (1 << 63) | k as u64,
    };
    (c.a, b)
}

/// Where a contact sits on body a, for recognising it in the next step:
/// the anchor in a's body frame for a polytope (a vertex or a clipped
/// point of a face turns with the body), the world arm for a sphere (its
/// touching point stays at −r n however the ball spins).
fn anchor(r: &Row) -> V3 {
    if r.round_a >= 0.0 { r.ra } else { r.la }
}

/// Normals of the same contact in consecutive steps agree to within
/// arccos(0.98) ≈ 11°; a corner touching two walls has two contacts with
/// the same anchor and perpendicular normals.
const SAME_NORMAL: f64 = 0.98;

/// Per-body quantities during a contact step.
#[derive(Debug, Clone, Copy)]
struct Kin {
    rot: M3,
    inv_i: M3,
    v: V3,
    w: V3,
    inv_m: f64,
}

/// The contact solver: detection, impacts, projected Gauss–Seidel and
/// projection, with all buffers kept between steps.
#[derive(Debug)]
pub struct Solver {
    /// Detection and its contact points.
    pub detector: Detector,
    rows: Vec<Row>,
    kin: Vec<Kin>,
    offsets: Vec<V3>,
    warm: Vec<Warm>,
    /// Work and residuals of the last step.
    pub stats: ContactStats,
}

impl Solver {
    /// A solver for these bodies and colliders.
    pub fn new(bodies: &[Body], colliders: &[Collider]) -> Self {
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let cap = super::detect::capacity(bodies, colliders.len());
        Solver {
            detector: Detector::new(bodies, colliders),
            rows: Vec::with_capacity(cap),
            kin: vec![
                Kin {
                    rot: id,
                    inv_i: [[0.0; 3]; 3],
                    v: [0.0; 3],
                    w: [0.0; 3],
                    inv_m: 0.0,
                };
                // The bodies, then one static slot for colliders.
                bodies.len() + 1
            ],
            offsets: vec![[0.0; 3]; colliders.len()],
            warm: Vec::with_capacity(cap),
            stats: ContactStats::default(),
        }
    }

    fn load(&mut self, bodies: &[Body], t: f64, y: &[f64]) {
        for (i, b) in bodies.iter().enumerate() {
            let k = &mut self.kin[i];
            match b.prescribed(t) {
                Some((_, q, v, w)) => {
                    k.rot = rotation(q);
                    k.inv_i = [[0.0; 3]; 3];
                    k.v = v;
                    k.w = w;
                    k.inv_m = 0.0;
                }
                None => {
                    k.rot = rotation(quat(y, i));
                    k.inv_i = b.inv_inertia_world(&k.rot);
                    k.v = scale(b.inv_mass, v3(y, i, P));
                    k.w = mv(&k.inv_i, v3(y, i, L));
                    k.inv_m = b.inv_mass;
                }
            }
        }
        let fixed = &mut self.kin[bodies.len()];
        fixed.v = [0.0; 3];
        fixed.w = [0.0; 3];
    }

    #[inline]
    fn rel_velocity(&self, r: &Row) -> V3 {
        let ka = &self.kin[r.c.a];
        let va = add(ka.v, cross(ka.w, r.ra));
        let vb = match r.c.b {
            Other::Body(j) => {
                let kb = &self.kin[j];
                add(kb.v, cross(kb.w, r.rb))
            }
            Other::Collider(_) => r.c.wall_velocity,
        };
        sub(va, vb)
    }

    /// Apply impulse `j` (world) at the row's point: +j to a, −j to b,
    /// updating momenta in `y` and the working velocities.
    #[inline]
    fn apply(kin: &mut [Kin], y: &mut [f64], r: &Row, j: V3) {
        let a = r.c.a;
        if kin[a].inv_m > 0.0 {
            let ta = cross(r.ra, j);
            add_v3(y, a, P, j);
            add_v3(y, a, L, ta);
            let k = &mut kin[a];
            k.v = axpy(k.v, k.inv_m, j);
            k.w = add(k.w, mv(&k.inv_i, ta));
        }
        if let Other::Body(b) = r.c.b
            && kin[b].inv_m > 0.0
        {
            let nj = scale(-1.0, j);
            let tb = cross(r.rb, nj);
            add_v3(y, b, P, nj);
            add_v3(y, b, L, tb);
            let k = &mut kin[b];
            k.v = axpy(k.v, k.inv_m, nj);
            k.w = add(k.w, mv(&k.inv_i, tb));
        }
    }

    /// Apply impulse `j` (world) at the row's point to the momenta in `y`
    /// only: +j to a, −j to b if b is a dynamic body.
    fn apply_momenta(bodies: &[Body], y: &mut [f64], r: &Row, j: V3) {
        add_v3(y, r.c.a, P, j);
        add_v3(y, r.c.a, L, cross(r.ra, j));
        if let Other::Body(b) = r.c.b
            && bodies[b].is_dynamic()
        {
            let nj = scale(-1.0, j);
            add_v3(y, b, P, nj);
            add_v3(y, b, L, cross(r.rb, nj));
        }
    }

    /// Forget the warm-start impulses (a new run).
    pub fn forget(&mut self) {
        self.warm.clear();
        self.stats = ContactStats::default();
    }

    /// Detect contacts in state `y` at time `t` for a step of `dt` (step 1).
    pub fn detect(
        &mut self,
        bodies: &[Body],
        colliders: &[Collider],
        t: f64,
        dt: f64,
        y: &[f64],
        p: &ContactParams,
    ) {
        self.detector.detect(bodies, colliders, t, y, p.margin, dt);
    }

    /// Steps 2 and 3 on the detected contact points: impacts, then resting
    /// contact by projected Gauss–Seidel; changes P and L in `y`.
    pub fn solve_velocities(
        &mut self,
        bodies: &[Body],
        colliders: &[Collider],
        t: f64,
        dt: f64,
        y: &mut [f64],
        p: &ContactParams,
    ) {
        self.load(bodies, t, y);
        for (k, c) in colliders.iter().enumerate() {
            self.offsets[k] = c.offset(t).0;
        }
        self.rows.clear();
        let fixed = bodies.len();
        let mut penetration: f64 = 0.0;
        for idx in 0..self.detector.points.len() {
            let c = self.detector.points[idx];
            // Impulses act at a's surface point: one point for both bodies,
            // so the angular momentum about any centre is conserved.
            let pm = c.pa;
            let xa = v3(y, c.a, X);
            let ra = sub(pm, xa);
            let (kb, rb, lb, wall) = match c.b {
                Other::Body(j) => {
                    let rb = sub(pm, v3(y, j, X));
                    (
                        j,
                        rb,
                        crate::math::mtv(&self.kin[j].rot, sub(c.pb, v3(y, j, X))),
                        [0.0; 3],
                    )
                }
                Other::Collider(_) => (fixed, [0.0; 3], c.pb, c.wall_velocity),
            };
            let la = crate::math::mtv(&self.kin[c.a].rot, sub(c.pa, xa));
            let round = |i: usize| match bodies[i].shape {
                crate::body::BodyShape::Sphere { radius }
                | crate::body::BodyShape::Point { radius } => radius,
                _ => -1.0,
            };
            let round_a = round(c.a);
            let round_b = match c.b {
                Other::Body(j) => round(j),
                Other::Collider(_) => -1.0,
            };
            let (t1, t2) = tangents(c.n);
            let (ka, kbk) = (&self.kin[c.a], &self.kin[kb]);
            let dirs = [c.n, t1, t2].map(|d| Dir::new(d, ra, rb, ka, kbk, wall));
            let inv_m = ka.inv_m + kbk.inv_m;
            let kn = dirs[0].k(&dirs[0], inv_m);
            if kn <= 0.0 {
                continue;
            }
            let kt = [
                dirs[1].k(&dirs[1], inv_m),
                dirs[1].k(&dirs[2], inv_m),
                dirs[2].k(&dirs[2], inv_m),
            ];
            let det = kt[0] * kt[2] - kt[1] * kt[1];
            let kt_inv = if det > 0.0 {
                [kt[2] / det, -kt[1] / det, kt[0] / det]
            } else {
                [0.0; 3]
            };
            penetration = penetration.max(-c.sep);
            self.rows.push(Row {
                c,
                kb,
                ra,
                rb,
                la,
                lb,
                round_a,
                round_b,
                dirs,
                inv_kn: 1.0 / kn,
                kt_inv,
                lam_n: 0.0,
                lam_t: [0.0; 2],
                target: if c.sep > 0.0 { -c.sep / dt } else { 0.0 },
                impacted: false,
            });
        }
        let mut stats = ContactStats {
            contacts: self.rows.len(),
            penetration,
            ..ContactStats::default()
        };
        let resting = p.resting_speed;
        // Impacts: the lecture's sequential impulse, pass after pass, applied
        // to the momenta in y at once (they are few).
        for _ in 0..p.impact_passes {
            let mut any = false;
            for ri in 0..self.rows.len() {
                let r = &self.rows[ri];
                let u = self.rel_velocity(r);
                let un = dot(u, r.c.n);
                if un >= -resting || r.c.sep + un * dt > 0.0 {
                    continue;
                }
                any = true;
                stats.impacts += 1;
                let jn = -(1.0 + r.c.restitution) * un * r.inv_kn;
                Self::apply(&mut self.kin, y, r, scale(jn, r.c.n));
                let u = self.rel_velocity(r);
                let ut = axpy(u, -dot(u, r.c.n), r.c.n);
                let speed = norm(ut);
                if speed > 0.0 {
                    let th = scale(1.0 / speed, ut);
                    let (ka, kb) = (&self.kin[r.c.a], &self.kin[r.kb]);
                    let dir = Dir::new(th, r.ra, r.rb, ka, kb, [0.0; 3]);
                    let kt = dir.k(&dir, ka.inv_m + kb.inv_m);
                    let stick = speed / kt;
                    let jt = if stick <= r.c.static_friction * jn {
                        stick
                    } else {
                        (r.c.kinetic_friction * jn).min(stick)
                    };
                    Self::apply(&mut self.kin, y, r, scale(-jt, th));
                }
                self.rows[ri].impacted = true;
            }
            if !any {
                break;
            }
        }
        // The resting phase works on the velocities alone; its accumulated
        // impulses (warm start included) reach the momenta in y once, at the
        // end, each as one impulse at its contact point.
        let (rows, kin) = (&mut self.rows, &mut self.kin);
        // Warm start from last step's impulses of the same contacts (not
        // for contacts that just had an impact: they got their impulse).
        if p.warm_start {
            for r in rows.iter_mut() {
                if r.impacted {
                    continue;
                }
                // The same contact last step: same pair, normal within
                // SAME_NORMAL, nearest anchor within the margin. Matching by
                // place rather than by parry's feature ids: for coincident
                // faces the clipped points' ids flip between the two boxes'
                // vertices from one step to the next.
                let pr = pair(&r.c);
                let at = anchor(r);
                let from = self.warm.partition_point(|w| w.pair < pr);
                let mut best = None;
                let mut best_d = p.margin * p.margin;
                for (wi, w) in self.warm[from..].iter().enumerate() {
                    if w.pair != pr {
                        break;
                    }
                    let e = sub(w.anchor, at);
                    let d = dot(e, e);
                    if !w.taken && d <= best_d && dot(w.n, r.c.n) >= SAME_NORMAL {
                        best_d = d;
                        best = Some(from + wi);
                    }
                }
                if let Some(wi) = best {
                    let w = &mut self.warm[wi];
                    w.taken = true;
                    let lt = [dot(w.friction, r.dirs[1].d), dot(w.friction, r.dirs[2].d)];
                    push(kin, r.c.a, r.kb, &r.dirs[0], w.lam_n);
                    push(kin, r.c.a, r.kb, &r.dirs[1], lt[0]);
                    push(kin, r.c.a, r.kb, &r.dirs[2], lt[1]);
                    r.lam_n = w.lam_n;
                    r.lam_t = lt;
                    stats.warm += 1;
                }
            }
        }
        // Resting contact: projected Gauss–Seidel with c_R = 0.
        for sweep in 0..p.iterations {
            let mut change: f64 = 0.0;
            let mut biggest: f64 = 0.0;
            for r in rows.iter_mut() {
                let (a, b) = (r.c.a, r.kb);
                // Friction first (normal last, so non-penetration has the
                // final word in each sweep).
                if r.kt_inv[0] > 0.0 && r.lam_n > 0.0 {
                    let u1 = r.dirs[1].velocity(&kin[a], &kin[b]);
                    let u2 = r.dirs[2].velocity(&kin[a], &kin[b]);
                    let d1 = -(r.kt_inv[0] * u1 + r.kt_inv[1] * u2);
                    let d2 = -(r.kt_inv[1] * u1 + r.kt_inv[2] * u2);
                    let mut l1 = r.lam_t[0] + d1;
                    let mut l2 = r.lam_t[1] + d2;
                    // The square root only for a contact that slips.
                    let len2 = l1 * l1 + l2 * l2;
                    let cone = r.c.static_friction * r.lam_n;
                    if len2 > cone * cone {
                        let s = r.c.kinetic_friction * r.lam_n / len2.sqrt();
                        l1 *= s;
                        l2 *= s;
                    }
                    let (e1, e2) = (l1 - r.lam_t[0], l2 - r.lam_t[1]);
                    push2(kin, a, b, &r.dirs[1], e1, &r.dirs[2], e2);
                    r.lam_t = [l1, l2];
                    raise(&mut change, e1.abs());
                    raise(&mut change, e2.abs());
                }
                let un = r.dirs[0].velocity(&kin[a], &kin[b]);
                let ln = (r.lam_n - (un - r.target) * r.inv_kn).max(0.0);
                let dn = ln - r.lam_n;
                push(kin, a, b, &r.dirs[0], dn);
                r.lam_n = ln;
                raise(&mut change, dn.abs());
                raise(&mut biggest, ln);
            }
            stats.sweeps = sweep + 1;
            stats.residual = if biggest > 0.0 { change / biggest } else { 0.0 };
            if change <= p.tolerance * biggest {
                break;
            }
        }
        self.warm.clear();
        for r in rows.iter() {
            let j = add(
                scale(r.lam_n, r.dirs[0].d),
                add(
                    scale(r.lam_t[0], r.dirs[1].d),
                    scale(r.lam_t[1], r.dirs[2].d),
                ),
            );
            Self::apply_momenta(bodies, y, r, j);
            self.warm.push(Warm {
                pair: pair(&r.c),
                anchor: anchor(r),
                n: r.c.n,
                lam_n: r.lam_n,
                friction: add(
                    scale(r.lam_t[0], r.dirs[1].d),
                    scale(r.lam_t[1], r.dirs[2].d),
                ),
                taken: false,
            });
        }
        // Unstable (in place, no buffer) but deterministic.
        self.warm.sort_unstable_by_key(|w| w.pair);
        self.stats = stats;
    }

    /// Step 4: after the positions moved to time `t`, push penetrating pairs
    /// apart (positions and orientations only).
    pub fn project(
        &mut self,
        bodies: &[Body],
        colliders: &[Collider],
        t: f64,
        y: &mut [f64],
        p: &ContactParams,
    ) {
        if self.rows.is_empty() || p.position_iterations == 0 {
            return;
        }
        for i in 0..bodies.len() {
            self.kin[i].rot = rotation(quat(y, i));
        }
        for _ in 0..p.position_iterations {
            let mut worst: f64 = 0.0;
            for ri in 0..self.rows.len() {
                let r = self.rows[ri];
                let a = r.c.a;
                let ra = if r.round_a >= 0.0 {
                    scale(-r.round_a, r.c.n)
                } else {
                    mv(&self.kin[a].rot, r.la)
                };
                let pa = add(v3(y, a, X), ra);
                let (pb, rb) = match r.c.b {
                    Other::Body(j) => {
                        let rb = if r.round_b >= 0.0 {
                            scale(r.round_b, r.c.n)
                        } else {
                            mv(&self.kin[j].rot, r.lb)
                        };
                        (add(v3(y, j, X), rb), rb)
                    }
                    Other::Collider(k) => {
                        let o = colliders[k].offset(t).0;
                        (add(r.lb, sub(o, self.offsets[k])), [0.0; 3])
                    }
                };
                let depth = -(dot(sub(pa, pb), r.c.n) + p.slop);
                if depth <= 0.0 {
                    continue;
                }
                worst = worst.max(depth);
                let mag = p.projection * depth * r.inv_kn;
                let j = scale(mag, r.c.n);
                self.nudge(bodies, y, a, ra, j);
                if let Other::Body(b) = r.c.b {
                    self.nudge(bodies, y, b, rb, scale(-1.0, j));
                }
            }
            if worst == 0.0 {
                break;
            }
        }
    }

    /// Move body i by a positional impulse j at arm r: Δx = j/m,
    /// Δθ = I⁻¹(r × j).
    fn nudge(&mut self, bodies: &[Body], y: &mut [f64], i: usize, r: V3, j: V3) {
        let k = &mut self.kin[i];
        if k.inv_m == 0.0 || !bodies[i].is_dynamic() {
            return;
        }
        let x = v3(y, i, X);
        set_v3(y, i, X, axpy(x, k.inv_m, j));
        let theta = mv(&k.inv_i, cross(r, j));
        let q = qnormalize(qmul(qexp(theta), quat(y, i)));
        set_quat(y, i, q);
        k.rot = rotation(q);
    }
}
