//! Pairwise attraction and repulsion for flocks and schools (slide "Types
//! of Forces": "if each particle is fish, they need attractive forces to
//! school and repulsive forces to avoid collisions").

use std::cell::RefCell;

use serde::{Deserialize, Serialize};

use super::registry::{BuildCtx, ForceEntry, canonical};
use super::{Energy, Force};
use crate::collide::HashGrid;
use crate::error::ParticleError;
use crate::store::Particles;
use crate::v3::{add, add_pair, dot, get, scale, sub};

/// The Morse-type swarm potential of D'Orsogna et al. (Phys. Rev. Lett. 96,
/// 104302, 2006): U(r) = C_r e^{−r/ℓ_r} − C_a e^{−r/ℓ_a} between every pair
/// of dynamic particles closer than `cutoff`, so with d̂ from j to i
/// Fᵢ = −U′(r) d̂ = (C_r/ℓ_r e^{−r/ℓ_r} − C_a/ℓ_a e^{−r/ℓ_a}) d̂:
/// short-range repulsion (ℓ_r < ℓ_a, C_r > C_a) and longer-range
/// attraction.
///
/// Pairs are found with a hashed grid of cell `cutoff`, so a force
/// evaluation is O(n) at fixed density rather than O(n²), and it finds
/// exactly the pairs closer than the cutoff (the grid adds no error). The
/// cutoff itself truncates the force: what is dropped per pair is at most
/// |U′(r_c)| ≤ C_r/ℓ_r e^{−r_c/ℓ_r} + C_a/ℓ_a e^{−r_c/ℓ_a}
/// ([`Pairwise::truncation`]), and the force jumps by that much at r_c
/// (the potential is not shifted, so energy is conserved only up to pairs
/// crossing the cutoff).
#[derive(Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pairwise {
    /// Repulsion strength C_r (J).
    pub repulsion: f64,
    /// Repulsion length ℓ_r (m), > 0.
    pub repulsion_length: f64,
    /// Attraction strength C_a (J).
    pub attraction: f64,
    /// Attraction length ℓ_a (m), > 0.
    pub attraction_length: f64,
    /// Pairs farther apart than this do not interact (m).
    pub cutoff: f64,
    #[serde(skip)]
    grid: RefCell<HashGrid>,
}

impl std::fmt::Debug for Pairwise {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The grid is a buffer, not part of the force.
        f.debug_struct("Pairwise")
            .field("repulsion", &self.repulsion)
            .field("repulsion_length", &self.repulsion_length)
            .field("attraction", &self.attraction)
            .field("attraction_length", &self.attraction_length)
            .field("cutoff", &self.cutoff)
            .finish()
    }
}

impl PartialEq for Pairwise {
    fn eq(&self, o: &Self) -> bool {
        (
            self.repulsion,
            self.repulsion_length,
            self.attraction,
            self.attraction_length,
            self.cutoff,
        ) == (
            o.repulsion,
            o.repulsion_length,
            o.attraction,
            o.attraction_length,
            o.cutoff,
        )
    }
}

impl Pairwise {
    /// The swarm force with these constants.
    pub fn new(
        repulsion: f64,
        repulsion_length: f64,
        attraction: f64,
        attraction_length: f64,
        cutoff: f64,
    ) -> Self {
        Pairwise {
            repulsion,
            repulsion_length,
            attraction,
            attraction_length,
            cutoff,
            grid: RefCell::new(HashGrid::new()),
        }
    }

    /// −U′(r).
    #[inline]
    fn f(&self, r: f64) -> f64 {
        self.repulsion / self.repulsion_length * (-r / self.repulsion_length).exp()
            - self.attraction / self.attraction_length * (-r / self.attraction_length).exp()
    }

    /// −U′(r) and its derivative −U″(r).
    fn f_and_df(&self, r: f64) -> (f64, f64) {
        let er = (-r / self.repulsion_length).exp();
        let ea = (-r / self.attraction_length).exp();
        let f = self.repulsion / self.repulsion_length * er
            - self.attraction / self.attraction_length * ea;
        let df = -self.repulsion / (self.repulsion_length * self.repulsion_length) * er
            + self.attraction / (self.attraction_length * self.attraction_length) * ea;
        (f, df)
    }

    /// Bound on the force a pair just beyond the cutoff would have felt (N).
    pub fn truncation(&self) -> f64 {
        let r = self.cutoff;
        self.repulsion.abs() / self.repulsion_length * (-r / self.repulsion_length).exp()
            + self.attraction.abs() / self.attraction_length * (-r / self.attraction_length).exp()
    }

    fn for_pairs(
        &self,
        p: &Particles,
        x: &[f64],
        mut each: impl FnMut(usize, usize, [f64; 3], f64),
    ) {
        let mut grid = self.grid.borrow_mut();
        grid.build(x, self.cutoff);
        let c2 = self.cutoff * self.cutoff;
        // With one inverse mass for everyone (a flock), no per-pair lookup.
        let all_dynamic = p.inv_mass().runs() == 1 && p.inv_mass_of(0) > 0.0;
        for k in 0..grid.sorted().len() {
            let i = grid.sorted()[k] as usize;
            if !all_dynamic && p.inv_mass_of(i) == 0.0 {
                continue;
            }
            let xi = get(x, i);
            grid.for_each_neighbour(xi, |j| {
                if j <= i {
                    return;
                }
                let d = sub(xi, get(x, j));
                let r2 = dot(d, d);
                if r2 > 0.0 && r2 < c2 && (all_dynamic || p.inv_mass_of(j) != 0.0) {
                    each(i, j, d, r2.sqrt());
                }
            });
        }
    }
}

impl Force for Pairwise {
    fn accumulate(&self, p: &Particles, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) {
        self.for_pairs(p, x, |i, j, d, r| {
            let fi = scale(self.f(r) / r, d);
            add_pair(f, i, j, fi);
        });
    }
    fn add_dx(
        &self,
        p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        dx: &[f64],
        out: &mut [f64],
    ) -> bool {
        // ∂Fᵢ/∂d = f′(r) n nᵀ + f(r)/r (I − n nᵀ).
        self.for_pairs(p, x, |i, j, d, r| {
            let n = scale(1.0 / r, d);
            let e = sub(get(dx, i), get(dx, j));
            let (f, df) = self.f_and_df(r);
            let en = dot(e, n);
            let g = add(scale(df * en, n), scale(f / r, sub(e, scale(en, n))));
            add_pair(out, i, j, g);
        });
        true
    }
    fn energy(&self, p: &Particles, _t: f64, x: &[f64]) -> Energy {
        let mut u = 0.0;
        self.for_pairs(p, x, |_, _, _, r| {
            u += self.repulsion * (-r / self.repulsion_length).exp()
                - self.attraction * (-r / self.attraction_length).exp();
        });
        Energy {
            potential: u,
            spring: 0.0,
        }
    }
}

fn build(v: &serde_json::Value, ctx: &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError> {
    use crate::validate::{FINITE, check};
    let fl: Pairwise = ctx.parse(v)?;
    for (name, val) in [("repulsion", fl.repulsion), ("attraction", fl.attraction)] {
        check(true, || ctx.field(name), val, FINITE)?;
    }
    for (name, val) in [
        ("repulsion_length", fl.repulsion_length),
        ("attraction_length", fl.attraction_length),
        ("cutoff", fl.cutoff),
    ] {
        check(val > 0.0, || ctx.field(name), val, "> 0")?;
    }
    Ok(Box::new(fl))
}

/// `"flock": { "repulsion", "repulsion_length", "attraction", "attraction_length", "cutoff" }`.
pub(crate) const ENTRY: ForceEntry = ForceEntry {
    key: "flock",
    summary: "Morse swarm attraction/repulsion between dynamic particles within a cutoff",
    build,
    canonical: canonical::<Pairwise>,
};
