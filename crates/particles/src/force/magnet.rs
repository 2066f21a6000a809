//! Magnetic monopoles (slide "Magnetism": |f| = μq₁q₂/(4πr²), "like poles
//! repel and unlike poles attract"), summed directly (O(m²)) or with a
//! Barnes–Hut octree (O(m log m)).

use std::cell::RefCell;

use serde::{Deserialize, Serialize};

use super::registry::{BuildCtx, ForceEntry, canonical};
use super::{Energy, Force, Power};
use crate::error::ParticleError;
use crate::store::Particles;
use crate::v3::{V3, add, add_pair, add_to, dot, get, scale, sub};

/// Pairwise monopole forces between the particles with non-zero charge q.
///
/// On particle i from j, with d = xᵢ − xⱼ and r = |d|:
/// Fᵢ = μqᵢqⱼ/(4π) · d/(r² + ε²)^{3/2},
/// so |F| = μqᵢqⱼ/(4π(r² + ε²)) · r/√(r² + ε²) → μqᵢqⱼ/(4πr²) for r ≫ ε, and
/// like charges (qᵢqⱼ > 0) push i away from j. The softening radius ε > 0 is
/// what keeps the problem well posed (slide "Well-Posed vs. Ill-Posed ODEs"):
/// the bare 1/r² force has an unbounded Jacobian as r → 0, so two attracting
/// poles would reach infinite speed in finite time and any Δt would be
/// unstable; with ε the force is bounded by ≈ 0.385·μ|qᵢqⱼ|/(4πε²) and its
/// Jacobian by μ|qᵢqⱼ|/(4πε³). Potential U = μqᵢqⱼ/(4π√(r² + ε²)).
///
/// With `theta` = 0 the sum is direct, O(m²) in the number m of charged
/// particles, exact and momentum-conserving. With 0 < θ ≤ 1 it is
/// Barnes–Hut (Barnes & Hut, Nature 324, 446, 1986): an octree over the
/// charges; a cell of edge ℓ at distance d from the target is opened when
/// ℓ ≥ θd, otherwise it acts through its monopole Q = Σq and dipole
/// D = Σq(x − c) about its centre c,
/// F = c_μ q_t [Q r/s³ − D/s³ + 3(D·r) r/s⁵] with r = x_t − c,
/// s = √(|r|² + ε²) and c_μ = μ/(4π). The truncation error is the quadrupole
/// term, O(θ²) relative to the cell's field (charges of both signs make the
/// dipole term necessary). Measured in `tests/far_field.rs` on 2000
/// charges of both signs: the RMS relative force error is below 0.3 % at
/// θ = 0.3 and 1.5 % at θ = 0.6; the tree forces are not exactly equal and
/// opposite, so momentum drifts by that order. The Jacobian products are
/// given for the direct sum only (the tree version reports none, and the
/// implicit steppers fall back to finite differences).
///
/// ```
/// use particles::{Force, Magnets, Particles};
/// let mut p = Particles::new();
/// let a = p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
/// let b = p.push_dynamic(1.0, [2.0, 0.0, 0.0], [0.0; 3]);
/// p.set_charge(a, 1.0);
/// p.set_charge(b, 1.0);
/// let m = Magnets::new(&p, 4.0 * std::f64::consts::PI, 0.0);
/// let mut f = [0.0; 6];
/// m.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert!((f[0] + 0.25).abs() < 1e-15); // repelled towards −x with |f| = 1/r²
/// ```
#[derive(Clone)]
pub struct Magnets {
    /// The constant μ.
    pub mu: f64,
    /// Softening radius ε (m), ≥ 0 (0 only if poles never meet).
    pub softening: f64,
    /// Barnes–Hut opening angle θ (0 = direct sum).
    pub theta: f64,
    members: Vec<u32>,
    charges: Vec<f64>,
    tree: RefCell<Tree>,
}

impl std::fmt::Debug for Magnets {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The tree is a buffer, not part of the force.
        f.debug_struct("Magnets")
            .field("mu", &self.mu)
            .field("softening", &self.softening)
            .field("theta", &self.theta)
            .field("charged", &self.members.len())
            .finish()
    }
}

/// The JSON spec of `forces.magnets`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    /// μ.
    pub mu: f64,
    /// Softening radius ε (m), > 0.
    pub softening: f64,
    /// Barnes–Hut opening angle θ in [0, 1]; 0 sums every pair.
    #[serde(default)]
    pub theta: f64,
}

impl Magnets {
    /// Direct-sum monopole forces among the charged particles of `p` (none
    /// if `p` has no charge attribute).
    pub fn new(p: &Particles, mu: f64, softening: f64) -> Self {
        let (members, charges) = match p.charge() {
            Some(q) => q
                .iter()
                .enumerate()
                .filter(|(_, q)| *q != 0.0)
                .map(|(i, q)| (i as u32, q))
                .unzip(),
            None => (Vec::new(), Vec::new()),
        };
        Magnets {
            mu,
            softening,
            theta: 0.0,
            members,
            charges,
            tree: RefCell::new(Tree::default()),
        }
    }

    /// The same with Barnes–Hut at opening angle θ (0 < θ ≤ 1).
    pub fn with_theta(mut self, theta: f64) -> Self {
        self.theta = theta;
        self
    }

    fn c(&self) -> f64 {
        self.mu / (4.0 * std::f64::consts::PI)
    }

    fn pairs(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let c = self.c();
        let n = self.members.len();
        (0..n).flat_map(move |a| {
            ((a + 1)..n).map(move |b| {
                (
                    self.members[a] as usize,
                    self.members[b] as usize,
                    c * self.charges[a] * self.charges[b],
                )
            })
        })
    }

    /// Force on member `a` (index into members) from the tree.
    fn tree_force(&self, tree: &Tree, a: usize, x: &[f64]) -> V3 {
        let xt = get(x, self.members[a] as usize);
        let e2 = self.softening * self.softening;
        let mut f = [0.0; 3];
        tree.walk(xt, self.theta, |item| match item {
            Visit::Cell(node) => {
                // One square root and one division per interaction.
                let r = sub(xt, node.center);
                let inv = 1.0 / (dot(r, r) + e2).sqrt();
                let inv2 = inv * inv;
                let inv3 = inv2 * inv;
                let dr = dot(node.dipole, r);
                f = add(
                    f,
                    add(
                        scale((node.charge + 3.0 * dr * inv2) * inv3, r),
                        scale(-inv3, node.dipole),
                    ),
                );
            }
            Visit::Member(b) => {
                if b != a {
                    let d = sub(xt, get(x, self.members[b] as usize));
                    let inv = 1.0 / (dot(d, d) + e2).sqrt();
                    f = add(f, scale(self.charges[b] * inv * inv * inv, d));
                }
            }
        });
        scale(self.c() * self.charges[a], f)
    }

    fn build_tree(&self, x: &[f64]) -> std::cell::RefMut<'_, Tree> {
        let mut t = self.tree.borrow_mut();
        t.build(&self.members, &self.charges, x);
        t
    }
}

impl Force for Magnets {
    fn accumulate(&self, _p: &Particles, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) {
        if self.theta > 0.0 {
            let tree = self.build_tree(x);
            for a in 0..self.members.len() {
                add_to(f, self.members[a] as usize, self.tree_force(&tree, a, x));
            }
            return;
        }
        let e2 = self.softening * self.softening;
        for (i, j, c) in self.pairs() {
            let d = sub(get(x, i), get(x, j));
            let s = dot(d, d) + e2;
            let fi = scale(c / (s * s.sqrt()), d);
            add_pair(f, i, j, fi);
        }
    }
    fn add_dx(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        dx: &[f64],
        out: &mut [f64],
    ) -> bool {
        if self.theta > 0.0 {
            return false;
        }
        // ∂Fᵢ/∂d = c [I/s^{3/2} − 3 d dᵀ/s^{5/2}], s = r² + ε².
        let e2 = self.softening * self.softening;
        for (i, j, c) in self.pairs() {
            let d = sub(get(x, i), get(x, j));
            let dd = sub(get(dx, i), get(dx, j));
            let s = dot(d, d) + e2;
            let s32 = s * s.sqrt();
            let g = sub(
                scale(c / s32, dd),
                scale(3.0 * c * dot(d, dd) / (s32 * s), d),
            );
            add_pair(out, i, j, g);
        }
        true
    }
    fn energy(&self, _p: &Particles, _t: f64, x: &[f64]) -> Energy {
        let e2 = self.softening * self.softening;
        let potential = if self.theta > 0.0 {
            // ½ Σᵢ qᵢ φ(xᵢ), φ from the tree (each pair counted twice).
            let tree = self.build_tree(x);
            let mut u = 0.0;
            for a in 0..self.members.len() {
                let xt = get(x, self.members[a] as usize);
                let mut phi = 0.0;
                tree.walk(xt, self.theta, |item| match item {
                    Visit::Cell(node) => {
                        let r = sub(xt, node.center);
                        let s2 = dot(r, r) + e2;
                        let s = s2.sqrt();
                        phi += node.charge / s + dot(node.dipole, r) / (s2 * s);
                    }
                    Visit::Member(b) => {
                        if b != a {
                            let d = sub(xt, get(x, self.members[b] as usize));
                            phi += self.charges[b] / (dot(d, d) + e2).sqrt();
                        }
                    }
                });
                u += 0.5 * self.c() * self.charges[a] * phi;
            }
            u
        } else {
            self.pairs()
                .map(|(i, j, c)| {
                    let d: V3 = sub(get(x, i), get(x, j));
                    c / (dot(d, d) + e2).sqrt()
                })
                .sum()
        };
        Energy {
            potential,
            spring: 0.0,
        }
    }
    fn power(&self, p: &Particles, _t: f64, x: &[f64], v: &[f64]) -> Power {
        // Charged kinematic particles on paths feed energy in: −F_k·v_k.
        let mut kinematic = 0.0;
        let e2 = self.softening * self.softening;
        for (a, &i) in self.members.iter().enumerate() {
            let i = i as usize;
            let vi = get(v, i);
            if p.inv_mass_of(i) != 0.0 || vi == [0.0; 3] {
                continue;
            }
            let mut f = [0.0; 3];
            for (b, &j) in self.members.iter().enumerate() {
                if b != a {
                    let d = sub(get(x, i), get(x, j as usize));
                    let s = dot(d, d) + e2;
                    f = add(f, scale(self.charges[b] / (s * s.sqrt()), d));
                }
            }
            kinematic -= self.c() * self.charges[a] * dot(f, vi);
        }
        Power {
            kinematic,
            ..Power::default()
        }
    }
}

/// One octree cell: its bounding cube, the charges inside (a range of
/// `order`), their monopole and dipole about the cube's centre, and its
/// first child (children are consecutive; 0 = leaf).
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    center: V3,
    half: f64,
    start: u32,
    end: u32,
    child: u32,
    children: u8,
    charge: f64,
    dipole: V3,
}

/// A Barnes–Hut octree; its buffers are kept between builds.
#[derive(Debug, Clone, Default)]
struct Tree {
    nodes: Vec<Node>,
    order: Vec<u32>,
    scratch: Vec<u32>,
}

enum Visit<'a> {
    Cell(&'a Node),
    Member(usize),
}

/// Charges per leaf, and the deepest level (coincident charges end there).
const LEAF: usize = 16;
const MAX_DEPTH: usize = 48;

impl Tree {
    fn build(&mut self, members: &[u32], charges: &[f64], x: &[f64]) {
        let m = members.len();
        self.order.clear();
        self.order.extend(0..m as u32);
        self.scratch.resize(m, 0);
        self.nodes.clear();
        // A cell per charge is more than any tree of leaves of 16 needs
        // short of pathological clustering, so later builds do not grow it.
        self.nodes.reserve(m + 64);
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in members {
            let p = get(x, i as usize);
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        if m == 0 {
            return;
        }
        let center = scale(0.5, add(lo, hi));
        let half =
            (0..3).map(|d| 0.5 * (hi[d] - lo[d])).fold(0.0, f64::max) * (1.0 + 1e-12) + 1e-300;
        self.nodes.push(Node {
            center,
            half,
            start: 0,
            end: m as u32,
            ..Node::default()
        });
        // Breadth-first: nodes[k] is split after all earlier ones.
        let mut k = 0;
        let mut depth_end = 1;
        let mut depth = 0;
        while k < self.nodes.len() {
            if k == depth_end {
                depth += 1;
                depth_end = self.nodes.len();
            }
            let node = self.nodes[k];
            let (s, e) = (node.start as usize, node.end as usize);
            // Moments about the centre.
            let (mut q, mut dp) = (0.0, [0.0; 3]);
            for &a in &self.order[s..e] {
                let a = a as usize;
                let r = sub(get(x, members[a] as usize), node.center);
                q += charges[a];
                dp = add(dp, scale(charges[a], r));
            }
            self.nodes[k].charge = q;
            self.nodes[k].dipole = dp;
            if e - s > LEAF && depth < MAX_DEPTH {
                // Counting sort of the cell's charges by octant.
                let oct = |a: u32| -> usize {
                    let p = get(x, members[a as usize] as usize);
                    (0..3).fold(0, |o, d| o | (usize::from(p[d] >= node.center[d]) << d))
                };
                let mut count = [0usize; 8];
                for &a in &self.order[s..e] {
                    count[oct(a)] += 1;
                }
                let mut at = [0usize; 8];
                let mut acc = s;
                for o in 0..8 {
                    at[o] = acc;
                    acc += count[o];
                }
                for idx in s..e {
                    let a = self.order[idx];
                    let o = oct(a);
                    self.scratch[at[o]] = a;
                    at[o] += 1;
                }
                self.order[s..e].copy_from_slice(&self.scratch[s..e]);
                let first = self.nodes.len() as u32;
                let mut start = s;
                let mut made = 0u8;
                for (o, &c) in count.iter().enumerate() {
                    if c == 0 {
                        continue;
                    }
                    let h = 0.5 * node.half;
                    let off = [0, 1, 2].map(|d| if o >> d & 1 == 1 { h } else { -h });
                    self.nodes.push(Node {
                        center: add(node.center, off),
                        half: h,
                        start: start as u32,
                        end: (start + c) as u32,
                        ..Node::default()
                    });
                    start += c;
                    made += 1;
                }
                self.nodes[k].child = first;
                self.nodes[k].children = made;
            }
            k += 1;
        }
    }

    /// Visit what target `xt` sees: far cells (size 2h < θ·distance) as a
    /// whole, the members of near leaves one by one.
    fn walk(&self, xt: V3, theta: f64, mut visit: impl FnMut(Visit)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 8 * MAX_DEPTH + 8];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            let r = sub(xt, node.center);
            let d2 = dot(r, r);
            let size = 2.0 * node.half;
            if size * size < theta * theta * d2 {
                visit(Visit::Cell(node));
            } else if node.children == 0 {
                for &a in &self.order[node.start as usize..node.end as usize] {
                    visit(Visit::Member(a as usize));
                }
            } else {
                for c in 0..node.children as u32 {
                    stack[top] = node.child + c;
                    top += 1;
                }
            }
        }
    }
}

fn build(v: &serde_json::Value, ctx: &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError> {
    use crate::validate::check;
    let m: MagnetSpec = ctx.parse(v)?;
    check(true, || ctx.field("mu"), m.mu, crate::validate::FINITE)?;
    check(
        m.softening > 0.0,
        || ctx.field("softening"),
        m.softening,
        "> 0",
    )?;
    check(
        (0.0..=1.0).contains(&m.theta),
        || ctx.field("theta"),
        m.theta,
        "in [0, 1]",
    )?;
    Ok(Box::new(
        Magnets::new(ctx.particles, m.mu, m.softening).with_theta(m.theta),
    ))
}

/// `"magnets": { "mu", "softening", "theta" }`.
pub(crate) const ENTRY: ForceEntry = ForceEntry {
    key: "magnets",
    summary: "softened magnetic monopoles among charged particles, direct or Barnes–Hut",
    build,
    canonical: canonical::<MagnetSpec>,
};
