//! Magnetic monopoles (slide "Magnetism": |f| = μq₁q₂/(4πr²), "like poles
//! repel and unlike poles attract").

use serde::Serialize;

use super::{Energy, Force};
use crate::store::Particles;
use crate::v3::{V3, add_pair, dot, get, scale, sub};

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
/// Cost O(m²) in the number m of charged particles.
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Magnets {
    /// The constant μ.
    pub mu: f64,
    /// Softening radius ε (m), ≥ 0 (0 only if poles never meet).
    pub softening: f64,
    members: Vec<usize>,
    charges: Vec<f64>,
}

impl Magnets {
    /// Monopole forces among the charged particles of `p` (none if `p` has no
    /// charge attribute).
    pub fn new(p: &Particles, mu: f64, softening: f64) -> Self {
        let (members, charges) = match p.charge() {
            Some(q) => q
                .iter()
                .enumerate()
                .filter(|(_, q)| **q != 0.0)
                .map(|(i, q)| (i, *q))
                .unzip(),
            None => (Vec::new(), Vec::new()),
        };
        Magnets {
            mu,
            softening,
            members,
            charges,
        }
    }

    fn pairs(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let c = self.mu / (4.0 * std::f64::consts::PI);
        let n = self.members.len();
        (0..n).flat_map(move |a| {
            ((a + 1)..n).map(move |b| {
                (
                    self.members[a],
                    self.members[b],
                    c * self.charges[a] * self.charges[b],
                )
            })
        })
    }
}

impl Force for Magnets {
    fn accumulate(&self, _p: &Particles, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) {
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
        let potential = self
            .pairs()
            .map(|(i, j, c)| {
                let d: V3 = sub(get(x, i), get(x, j));
                c / (dot(d, d) + e2).sqrt()
            })
            .sum();
        Energy {
            potential,
            spring: 0.0,
        }
    }
}
