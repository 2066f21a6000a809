//! Particle–particle collisions between spheres (slides "Collision Response
//! (Formulas)", "If one object is infinitely heavy..." and "Higher Spatial
//! Dimensions": the 1-D formulas applied to the velocity components along
//! the contact normal, tangential components unchanged).

use std::cell::{Cell, RefCell};

use serde::Serialize;

use super::grid::HashGrid;
use super::{ContactEnergy, Material, respond_contact, resting_speed};
use crate::store::Particles;
use crate::v3::{V3, add, dot, get, scale, set, sub};

/// Counters of the last contact pass (for benchmarks and diagnostics).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ContactStats {
    /// Pairs whose distance was computed (broadphase output).
    pub candidates: u64,
    /// Overlapping pairs.
    pub overlaps: u64,
    /// Overlapping and approaching pairs, i.e. impulses applied.
    pub impulses: u64,
    /// Energy lost and work done by kinematic particles in the pass (J).
    pub energy: ContactEnergy,
}

/// The two-body collision along one direction, in inverse-mass form so that
/// an infinitely heavy body (w = 0) is covered:
/// v_a = u_a − (1 + c_R)(u_a − u_b)·w_a/(w_a + w_b),
/// v_b = u_b + (1 + c_R)(u_a − u_b)·w_b/(w_a + w_b).
/// With w = 1/m this is the lecture's
/// v_a = (m_a u_a + m_b u_b − m_b c_R(u_a − u_b))/(m_a + m_b); with w_b = 0
/// it is v_a = u_b − c_R(u_a − u_b), v_b = u_b. Momentum m_a u_a + m_b u_b is
/// conserved and v_b − v_a = −c_R(u_b − u_a) (the definition of c_R).
/// Both kinematic (w_a = w_b = 0): returned unchanged.
///
/// ```
/// use particles::two_body;
/// // Equal masses, elastic: velocities swap.
/// assert_eq!(two_body(1.0, 1.0, 2.0, -1.0, 1.0), (-1.0, 2.0));
/// // Against an infinitely heavy body moving at u_b = 1.
/// assert_eq!(two_body(1.0, 0.0, -2.0, 1.0, 0.5), (2.5, 1.0));
/// ```
pub fn two_body(wa: f64, wb: f64, ua: f64, ub: f64, c_r: f64) -> (f64, f64) {
    let w = wa + wb;
    if w == 0.0 {
        return (ua, ub);
    }
    let j = (1.0 + c_r) * (ua - ub) / w;
    (ua - wa * j, ub + wb * j)
}

/// Sphere–sphere collisions among the particles with a radius, found with a
/// hashed uniform grid (cell = the largest contact distance 2·r_max) and
/// resolved pair by pair: if overlapping and approaching along
/// N = (x_a − x_b)/|x_a − x_b|, the relative velocity V = v_a − v_b goes
/// through the lecture's response ([`respond_contact`], restitution, then
/// static and kinetic friction on the relative tangential velocity with
/// |j_n|/μ = (1 + c_R)|V·N|, μ = 1/(w_a + w_b) the reduced mass) and the
/// change V' − V is shared in inverse-mass proportion,
/// Δv_a = w_a/(w_a + w_b)(V' − V), Δv_b = −w_b/(w_a + w_b)(V' − V), which
/// conserves momentum; along N this is [`two_body`]. Overlapping pairs are
/// pushed apart along N in inverse-mass proportion, which keeps their
/// centre of mass in place. Kinematic particles take part with infinite
/// mass and are never moved.
///
/// A pair approaching no faster than the resting speed of either ball along
/// N ([`super::resting_speed`]) is resting (a ball on a ball on the floor)
/// and does not bounce.
///
/// The grid buffers live inside (interior mutability, because collision
/// hooks get `&self`); they are reused, so a pass allocates nothing once the
/// particle count has been seen.
#[derive(Debug)]
pub struct BallContacts {
    /// Restitution and friction of every pair.
    pub material: Material,
    cell: f64,
    grid: RefCell<HashGrid>,
    stats: Cell<ContactStats>,
}

impl Clone for BallContacts {
    fn clone(&self) -> Self {
        BallContacts {
            material: self.material,
            cell: self.cell,
            grid: RefCell::new(HashGrid::new()),
            stats: Cell::new(ContactStats::default()),
        }
    }
}

/// The applied acceleration of particle i, for resting detection:
/// `accel` + w_i·`force` (gravity plus uniform forces over the mass), and
/// the step length `h`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pressing {
    /// Uniform acceleration (m/s²).
    pub accel: V3,
    /// Uniform force (N), divided by each particle's mass.
    pub force: V3,
    /// Step length (s); 0 disables resting detection.
    pub h: f64,
}

impl Pressing {
    /// The acceleration of a particle of inverse mass w.
    #[inline]
    pub fn of(&self, w: f64) -> V3 {
        add(self.accel, scale(w, self.force))
    }
}

impl BallContacts {
    /// Contacts among the particles of `p` with positive radius, with
    /// restitution `restitution` and no friction.
    pub fn new(p: &Particles, restitution: f64) -> Self {
        Self::with_material(
            p,
            Material {
                restitution,
                static_friction: 0.0,
                kinetic_friction: 0.0,
            },
        )
    }

    /// Contacts with restitution and friction.
    pub fn with_material(p: &Particles, material: Material) -> Self {
        BallContacts {
            material,
            cell: 2.0 * p.max_radius(),
            grid: RefCell::new(HashGrid::new()),
            stats: Cell::new(ContactStats::default()),
        }
    }

    /// Coefficient of restitution c_R.
    pub fn restitution(&self) -> f64 {
        self.material.restitution
    }

    /// Counters of the last [`BallContacts::resolve`].
    pub fn stats(&self) -> ContactStats {
        self.stats.get()
    }

    /// Broadphase only: rebuild the grid and count candidate pairs (what
    /// the broadphase-growth benchmark times).
    pub fn count_candidates(&self, p: &Particles, x: &[f64]) -> u64 {
        if !p.has_radius() || self.cell <= 0.0 {
            return 0;
        }
        let mut grid = self.grid.borrow_mut();
        grid.build(x, self.cell);
        let mut count = 0;
        for &i in grid.sorted() {
            let i = i as usize;
            let xi = get(x, i);
            let ri = p.radius_of(i);
            grid.for_each_neighbour(xi, |j| {
                if j > i {
                    let d = sub(xi, get(x, j));
                    let rr = ri + p.radius_of(j);
                    count += u64::from(dot(d, d) < rr * rr);
                }
            });
        }
        count
    }

    /// Detect and resolve all sphere contacts with the lecture's bare
    /// formulas (no resting detection); returns the largest overlap found
    /// before resolution (m).
    pub fn resolve(&self, p: &Particles, x: &mut [f64], v: &mut [f64]) -> f64 {
        self.resolve_pressed(p, x, v, &Pressing::default(), None)
    }

    /// [`BallContacts::resolve`] with resting detection from `press` and,
    /// if the positions at the start of the step are given, the sticking
    /// correction: a resting pair held by static friction gets back the
    /// tangential part of its relative position at the start of the step
    /// (shared in inverse-mass proportion, so the centre of mass stays), so
    /// a ball held on another does not creep.
    pub fn resolve_pressed(
        &self,
        p: &Particles,
        x: &mut [f64],
        v: &mut [f64],
        press: &Pressing,
        start: Option<&[f64]>,
    ) -> f64 {
        if !p.has_radius() || self.cell <= 0.0 {
            return 0.0;
        }
        let mut grid = self.grid.borrow_mut();
        grid.build(x, self.cell);
        let mut st = ContactStats::default();
        let mut depth: f64 = 0.0;
        let mat = self.material;
        for k in 0..grid.sorted().len() {
            let i = grid.sorted()[k] as usize;
            let mut xi = get(x, i);
            let (wi, ri) = (p.inv_mass_of(i), p.radius_of(i));
            grid.for_each_neighbour(xi, |j| {
                if j <= i {
                    return;
                }
                st.candidates += 1;
                let xj = get(x, j);
                let d: V3 = sub(xi, xj);
                let rr = ri + p.radius_of(j);
                let d2 = dot(d, d);
                let wj = p.inv_mass_of(j);
                // Touching within a relative skin of 10⁻¹² counts (a pair
                // pushed apart sits at rr ± ulps).
                let rs = rr * (1.0 + 1e-12);
                if d2 >= rs * rs || wi + wj == 0.0 {
                    return;
                }
                // Inert particles (unborn or dead, neither dynamic nor on a
                // path) take no part.
                if (wi == 0.0 && !p.is_kinematic(i)) || (wj == 0.0 && !p.is_kinematic(j)) {
                    return;
                }
                st.overlaps += 1;
                let dist = d2.sqrt();
                // Coincident centres: any direction separates them.
                let n = if dist > 0.0 {
                    scale(1.0 / dist, d)
                } else {
                    [0.0, 1.0, 0.0]
                };
                depth = depth.max(rr - dist);
                let push = (rr - dist).max(0.0) / (wi + wj);
                let (vi, vj) = (get(v, i), get(v, j));
                let rel = sub(vi, vj);
                let mut stuck = false;
                if dot(rel, n) < 0.0 {
                    st.impulses += 1;
                    let rest = resting_speed(
                        press.h,
                        dot(press.of(wi), n).abs().max(dot(press.of(wj), n).abs()),
                    );
                    let resp = respond_contact(rel, n, &mat, rest);
                    stuck = resp.resting && resp.stuck;
                    let dv = sub(resp.v, rel);
                    let w = wi + wj;
                    set(v, i, add(vi, scale(wi / w, dv)));
                    set(v, j, sub(vj, scale(wj / w, dv)));
                    let mu = 1.0 / w;
                    st.energy.collisions += mu * resp.normal_loss;
                    st.energy.friction += mu * resp.friction_loss;
                    // A kinematic partner (infinite mass) does work
                    // m v_b·(V' − V) on the other, as a moving collider does.
                    if wj == 0.0 {
                        st.energy.kinematic_work += dot(vj, dv) / wi;
                    } else if wi == 0.0 {
                        st.energy.kinematic_work -= dot(vi, dv) / wj;
                    }
                }
                let mut corr = scale(push, n);
                if stuck && let Some(xs) = start {
                    // Relative tangential displacement of the step, undone.
                    let e = sub(d, sub(get(xs, i), get(xs, j)));
                    corr = sub(corr, scale(1.0 / (wi + wj), sub(e, scale(dot(e, n), n))));
                }
                xi = add(xi, scale(wi, corr));
                set(x, i, xi);
                set(x, j, sub(xj, scale(wj, corr)));
            });
        }
        self.stats.set(st);
        depth
    }
}
