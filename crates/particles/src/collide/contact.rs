//! Particle–particle collisions between spheres (slides "Collision Response
//! (Formulas)", "If one object is infinitely heavy..." and "Higher Spatial
//! Dimensions": the 1-D formulas applied to the velocity components along
//! the contact normal, tangential components unchanged).

use std::cell::{Cell, RefCell};

use serde::Serialize;

use super::grid::HashGrid;
use crate::store::Particles;
use crate::v3::{V3, dot, get, set};

/// Counters of the last contact pass (for benchmarks and diagnostics).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ContactStats {
    /// Pairs whose distance was computed (broadphase output).
    pub candidates: u64,
    /// Overlapping pairs.
    pub overlaps: u64,
    /// Overlapping and approaching pairs, i.e. impulses applied.
    pub impulses: u64,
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
/// N = (x_a − x_b)/|x_a − x_b|, the normal velocity components go through
/// [`two_body`]; overlapping pairs are pushed apart along N in inverse-mass
/// proportion, which keeps their centre of mass in place. Kinematic
/// particles take part with infinite mass and are never moved.
///
/// The grid buffers live inside (interior mutability, because collision
/// hooks get `&self`); they are reused, so a pass allocates nothing once the
/// particle count has been seen.
#[derive(Debug)]
pub struct BallContacts {
    /// Coefficient of restitution c_R in [0, 1].
    pub restitution: f64,
    cell: f64,
    grid: RefCell<HashGrid>,
    stats: Cell<ContactStats>,
}

impl Clone for BallContacts {
    fn clone(&self) -> Self {
        BallContacts {
            restitution: self.restitution,
            cell: self.cell,
            grid: RefCell::new(HashGrid::new()),
            stats: Cell::new(ContactStats::default()),
        }
    }
}

impl BallContacts {
    /// Contacts among the particles of `p` with positive radius.
    pub fn new(p: &Particles, restitution: f64) -> Self {
        let rmax = p
            .radius()
            .map(|r| r.iter().cloned().fold(0.0, f64::max))
            .unwrap_or(0.0);
        BallContacts {
            restitution,
            cell: 2.0 * rmax,
            grid: RefCell::new(HashGrid::new()),
            stats: Cell::new(ContactStats::default()),
        }
    }

    /// Counters of the last [`BallContacts::resolve`].
    pub fn stats(&self) -> ContactStats {
        self.stats.get()
    }

    /// Broadphase only: rebuild the grid and count candidate pairs (what
    /// the broadphase-growth benchmark times).
    pub fn count_candidates(&self, p: &Particles, x: &[f64]) -> u64 {
        let Some(r) = p.radius() else { return 0 };
        let mut grid = self.grid.borrow_mut();
        grid.build(x, self.cell);
        let mut count = 0;
        for &i in grid.sorted() {
            let i = i as usize;
            let xi = get(x, i);
            grid.for_each_neighbour(xi, |j| {
                if j > i {
                    let d = crate::v3::sub(xi, get(x, j));
                    let rr = r[i] + r[j];
                    count += u64::from(dot(d, d) < rr * rr);
                }
            });
        }
        count
    }

    /// Detect and resolve all sphere contacts; returns the largest overlap
    /// found before resolution (m).
    pub fn resolve(&self, p: &Particles, x: &mut [f64], v: &mut [f64]) -> f64 {
        let Some(r) = p.radius() else { return 0.0 };
        if self.cell <= 0.0 {
            return 0.0;
        }
        let w = p.inv_mass();
        let mut grid = self.grid.borrow_mut();
        grid.build(x, self.cell);
        let mut st = ContactStats::default();
        let mut depth: f64 = 0.0;
        let c_r = self.restitution;
        for k in 0..grid.sorted().len() {
            let i = grid.sorted()[k] as usize;
            let mut xi = get(x, i);
            grid.for_each_neighbour(xi, |j| {
                if j <= i {
                    return;
                }
                st.candidates += 1;
                let xj = get(x, j);
                let d: V3 = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                let rr = r[i] + r[j];
                let d2 = dot(d, d);
                if d2 >= rr * rr || w[i] + w[j] == 0.0 {
                    return;
                }
                st.overlaps += 1;
                let dist = d2.sqrt();
                // Coincident centres: any direction separates them.
                let n = if dist > 0.0 {
                    [d[0] / dist, d[1] / dist, d[2] / dist]
                } else {
                    [0.0, 1.0, 0.0]
                };
                depth = depth.max(rr - dist);
                let (vi, vj) = (get(v, i), get(v, j));
                let (ua, ub) = (dot(vi, n), dot(vj, n));
                if ua - ub < 0.0 {
                    st.impulses += 1;
                    let (va, vb) = two_body(w[i], w[j], ua, ub, c_r);
                    let (da, db) = (va - ua, vb - ub);
                    set(
                        v,
                        i,
                        [vi[0] + da * n[0], vi[1] + da * n[1], vi[2] + da * n[2]],
                    );
                    set(
                        v,
                        j,
                        [vj[0] + db * n[0], vj[1] + db * n[1], vj[2] + db * n[2]],
                    );
                }
                let push = (rr - dist) / (w[i] + w[j]);
                let (pa, pb) = (push * w[i], push * w[j]);
                xi = [xi[0] + pa * n[0], xi[1] + pa * n[1], xi[2] + pa * n[2]];
                set(x, i, xi);
                set(
                    x,
                    j,
                    [xj[0] - pb * n[0], xj[1] - pb * n[1], xj[2] - pb * n[2]],
                );
            });
        }
        self.stats.set(st);
        depth
    }
}
