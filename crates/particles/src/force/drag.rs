//! Drag (slide "Drag Force": f_drag = −k_drag v_rel, "linear in velocity",
//! v_rel relative to the fluid the particle is in).

use serde::{Deserialize, Serialize};

use super::Force;
use super::field::{Field, sum, sum_dx};
use crate::store::Particles;
use crate::v3::{add_to, get, scale, sub};

/// Linear drag F = −k (v − u(x, t)) on dynamic particles, with u the air
/// velocity (sum of `air` fields; empty = still air). ∂F/∂v = −k I (so the
/// lecture's implicit velocity solve stays SPD), ∂F/∂x = k ∂u/∂x.
///
/// ```
/// use particles::{Drag, Force, Particles};
/// let mut p = Particles::new();
/// p.push_dynamic(1.0, [0.0; 3], [2.0, 0.0, 0.0]);
/// let mut f = [0.0; 3];
/// Drag { k: 0.5, air: vec![] }.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert_eq!(f, [-1.0, 0.0, 0.0]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Drag {
    /// Drag coefficient k_drag (kg/s), ≥ 0.
    pub k: f64,
    /// Air velocity fields (m/s), summed.
    pub air: Vec<Field>,
}

impl Force for Drag {
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        if self.air.is_empty() {
            // Still air: the hot loop of the room benchmark, kept branch-free.
            for ((fi, vi), &w) in f
                .chunks_exact_mut(3)
                .zip(v.chunks_exact(3))
                .zip(p.inv_mass())
            {
                let k = if w > 0.0 { self.k } else { 0.0 };
                fi[0] -= k * vi[0];
                fi[1] -= k * vi[1];
                fi[2] -= k * vi[2];
            }
            return;
        }
        for (i, &w) in p.inv_mass().iter().enumerate() {
            if w > 0.0 {
                let rel = sub(get(v, i), sum(&self.air, get(x, i), t));
                add_to(f, i, scale(-self.k, rel));
            }
        }
    }
    fn add_dx(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        _v: &[f64],
        dx: &[f64],
        out: &mut [f64],
    ) -> bool {
        if self.air.is_empty() {
            return true;
        }
        for (i, &w) in p.inv_mass().iter().enumerate() {
            if w > 0.0 {
                add_to(
                    out,
                    i,
                    scale(self.k, sum_dx(&self.air, get(x, i), t, get(dx, i))),
                );
            }
        }
        true
    }
    fn add_dv(
        &self,
        p: &Particles,
        _t: f64,
        _x: &[f64],
        _v: &[f64],
        dv: &[f64],
        out: &mut [f64],
    ) -> bool {
        for (i, &w) in p.inv_mass().iter().enumerate() {
            if w > 0.0 {
                add_to(out, i, scale(-self.k, get(dv, i)));
            }
        }
        true
    }
    fn add_dv_diagonal(
        &self,
        p: &Particles,
        _t: f64,
        _x: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> bool {
        for (o, &w) in out.chunks_exact_mut(3).zip(p.inv_mass()) {
            if w > 0.0 {
                o.iter_mut().for_each(|c| *c -= self.k);
            }
        }
        true
    }
    fn velocity_dependent(&self) -> bool {
        self.k != 0.0
    }
    fn linear_in_v(&self) -> bool {
        true
    }
}
