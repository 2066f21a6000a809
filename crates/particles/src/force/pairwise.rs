//! Pairwise attraction and repulsion for flocks and schools (slide "Types
//! of Forces": "if each particle is fish, they need attractive forces to
//! school and repulsive forces to avoid collisions").

use serde::{Deserialize, Serialize};

use super::{Energy, Force};
use crate::store::Particles;
use crate::v3::{add, add_pair, dot, get, norm, scale, sub};

/// The Morse-type swarm potential of D'Orsogna et al. (Phys. Rev. Lett. 96,
/// 104302, 2006): U(r) = C_r e^{−r/ℓ_r} − C_a e^{−r/ℓ_a} between every pair
/// of dynamic particles closer than `cutoff`, so with d̂ from j to i
/// Fᵢ = −U′(r) d̂ = (C_r/ℓ_r e^{−r/ℓ_r} − C_a/ℓ_a e^{−r/ℓ_a}) d̂:
/// short-range repulsion (ℓ_r < ℓ_a, C_r > C_a) and longer-range
/// attraction. O(n²); meant for flocks of hundreds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
}

impl Pairwise {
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

    fn for_pairs(
        &self,
        p: &Particles,
        x: &[f64],
        mut each: impl FnMut(usize, usize, [f64; 3], f64),
    ) {
        let w = p.inv_mass();
        for i in 0..w.len() {
            if w[i] == 0.0 {
                continue;
            }
            for (j, &wj) in w.iter().enumerate().skip(i + 1) {
                if wj == 0.0 {
                    continue;
                }
                let d = sub(get(x, i), get(x, j));
                let r = norm(d);
                if r > 0.0 && r < self.cutoff {
                    each(i, j, d, r);
                }
            }
        }
    }
}

impl Force for Pairwise {
    fn accumulate(&self, p: &Particles, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) {
        self.for_pairs(p, x, |i, j, d, r| {
            let fi = scale(self.f_and_df(r).0 / r, d);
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
