//! Damped springs (slides "Spring Force (no damping)" and "Spring Force
//! (with damping)": F = −kx − k_d ẋ, applied along the spring).

use serde::{Deserialize, Serialize};

use super::{Energy, Force};
use crate::store::Particles;
use crate::v3::{V3, add, add_pair, add_to, dot, get, norm, scale, sub};

/// One spring between particles `a` and `b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// First particle.
    pub a: usize,
    /// Second particle.
    pub b: usize,
    /// Stiffness k (N/m), ≥ 0.
    pub k: f64,
    /// Damping k_d (kg/s), ≥ 0.
    #[serde(default)]
    pub kd: f64,
    /// Rest length L (m), ≥ 0.
    pub rest: f64,
}

/// A set of damped springs. With d = x_a − x_b, d̂ = d/|d|:
/// F_a = −k(|d| − L)d̂ − k_d((v_a − v_b)·d̂)d̂ and F_b = −F_a
/// (Hooke's law along the spring plus damping of the stretching rate).
/// Elastic energy ½k(|d| − L)². Both Jacobian products are exact,
/// including the damping term's dependence on x; ∂F/∂v is symmetric
/// negative semidefinite, so the lecture's velocity solve is SPD.
///
/// ```
/// use particles::{Force, Particles, Spring, Springs};
/// let mut p = Particles::new();
/// p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
/// p.push_dynamic(1.0, [2.0, 0.0, 0.0], [0.0; 3]);
/// let s = Springs(vec![Spring { a: 0, b: 1, k: 3.0, kd: 0.0, rest: 1.0 }]);
/// let mut f = [0.0; 6];
/// s.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert_eq!(f[0], 3.0); // stretched by 1: a pulled towards b
/// assert_eq!(s.energy(&p, 0.0, p.x0()).spring, 1.5);
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Springs(pub Vec<Spring>);

#[inline]
fn unit(d: V3) -> (V3, f64) {
    let l = norm(d);
    if l > 0.0 {
        (scale(1.0 / l, d), l)
    } else {
        // Coincident ends: no direction; the force is zero there.
        ([0.0; 3], 0.0)
    }
}

impl Force for Springs {
    fn accumulate(&self, _p: &Particles, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        for s in &self.0 {
            let (n, l) = unit(sub(get(x, s.a), get(x, s.b)));
            let w = sub(get(v, s.a), get(v, s.b));
            let fa = scale(-s.k * (l - s.rest) - s.kd * dot(w, n), n);
            add_pair(f, s.a, s.b, fa);
        }
    }
    fn add_dx(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        v: &[f64],
        dx: &[f64],
        out: &mut [f64],
    ) -> bool {
        for s in &self.0 {
            let (n, l) = unit(sub(get(x, s.a), get(x, s.b)));
            if l == 0.0 {
                continue;
            }
            let e = sub(get(dx, s.a), get(dx, s.b));
            let w = sub(get(v, s.a), get(v, s.b));
            // Elastic: −k[(1 − L/l)(I − n nᵀ) + n nᵀ] e.
            let en = dot(e, n);
            let ep = sub(e, scale(en, n));
            let el = add(scale(1.0 - s.rest / l, ep), scale(en, n));
            // Damping: −k_d/l [(w·n) P e + n (w·P e)], P = I − n nᵀ.
            let dmp = add(scale(dot(w, n), ep), scale(dot(w, ep), n));
            let g = add(scale(-s.k, el), scale(-s.kd / l, dmp));
            add_pair(out, s.a, s.b, g);
        }
        true
    }
    fn add_dv(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        dv: &[f64],
        out: &mut [f64],
    ) -> bool {
        for s in &self.0 {
            if s.kd == 0.0 {
                continue;
            }
            let (n, _) = unit(sub(get(x, s.a), get(x, s.b)));
            let g = scale(-s.kd * dot(sub(get(dv, s.a), get(dv, s.b)), n), n);
            add_pair(out, s.a, s.b, g);
        }
        true
    }
    fn add_dv_diagonal(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> bool {
        // ∂F_a/∂v_a = ∂F_b/∂v_b = −k_d n nᵀ: diagonal −k_d n_d².
        for s in &self.0 {
            if s.kd == 0.0 {
                continue;
            }
            let (n, _) = unit(sub(get(x, s.a), get(x, s.b)));
            let g = [
                -s.kd * n[0] * n[0],
                -s.kd * n[1] * n[1],
                -s.kd * n[2] * n[2],
            ];
            add_to(out, s.a, g);
            add_to(out, s.b, g);
        }
        true
    }
    fn velocity_dependent(&self) -> bool {
        self.0.iter().any(|s| s.kd != 0.0)
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn energy(&self, _p: &Particles, _t: f64, x: &[f64]) -> Energy {
        let spring = self
            .0
            .iter()
            .map(|s| {
                let l = norm(sub(get(x, s.a), get(x, s.b)));
                0.5 * s.k * (l - s.rest) * (l - s.rest)
            })
            .sum();
        Energy {
            potential: 0.0,
            spring,
        }
    }
}
