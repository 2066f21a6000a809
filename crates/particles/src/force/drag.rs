//! Drag (slide "Drag Force": f_drag = −k_drag v_rel, "linear in velocity",
//! v_rel relative to the fluid the particle is in).

use serde::{Deserialize, Serialize};

use super::field::{Field, sum, sum_dx};
use super::registry::{BuildCtx, ForceEntry, canonical};
use super::{Force, Moments, Power, Uniform};
use crate::error::ParticleError;
use crate::store::Particles;
use crate::v3::{V3, add_to, dot, get, scale, sub};

/// Linear drag F = −k (v − u(x, t)) on dynamic particles, with u the air
/// velocity (sum of `air` fields; empty = still air). ∂F/∂v = −k I (so the
/// lecture's implicit velocity solve stays SPD), ∂F/∂x = k ∂u/∂x.
/// Power: k|v − u|² is dissipated and F·u = −k(v − u)·u is fed in by the
/// moving air (F·v is their difference).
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
#[serde(deny_unknown_fields)]
pub struct Drag {
    /// Drag coefficient k_drag (kg/s), ≥ 0.
    pub k: f64,
    /// Air velocity fields (m/s), summed.
    #[serde(default)]
    pub air: Vec<Field>,
}

impl Drag {
    /// `true` if the air velocity does not depend on x.
    fn uniform_air(&self) -> bool {
        self.air
            .iter()
            .all(|f| matches!(f, Field::Uniform { .. } | Field::Gust { .. }))
    }
}

impl Force for Drag {
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        if self.air.is_empty() {
            // Still air: the hot loop of the room benchmark, kept branch-free.
            p.inv_mass().for_each_run(|r, w| {
                let k = if w > 0.0 { self.k } else { 0.0 };
                let (a, b) = (3 * r.start, 3 * r.end);
                for (fi, vi) in f[a..b].chunks_exact_mut(3).zip(v[a..b].chunks_exact(3)) {
                    fi[0] -= k * vi[0];
                    fi[1] -= k * vi[1];
                    fi[2] -= k * vi[2];
                }
            });
            return;
        }
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    let rel = sub(get(v, i), sum(&self.air, get(x, i), t));
                    add_to(f, i, scale(-self.k, rel));
                }
            }
        });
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
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    let g = sum_dx(&self.air, get(x, i), t, get(dx, i));
                    add_to(out, i, scale(self.k, g));
                }
            }
        });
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
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    add_to(out, i, scale(-self.k, get(dv, i)));
                }
            }
        });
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
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                out[3 * r.start..3 * r.end]
                    .iter_mut()
                    .for_each(|c| *c -= self.k);
            }
        });
        true
    }
    fn velocity_dependent(&self) -> bool {
        self.k != 0.0
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn power(&self, p: &Particles, t: f64, x: &[f64], v: &[f64]) -> Power {
        let (mut drag, mut external) = (0.0, 0.0);
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    let u: V3 = if self.air.is_empty() {
                        [0.0; 3]
                    } else {
                        sum(&self.air, get(x, i), t)
                    };
                    let rel = sub(get(v, i), u);
                    drag += self.k * dot(rel, rel);
                    external -= self.k * dot(rel, u);
                }
            }
        });
        Power {
            drag,
            external,
            ..Power::default()
        }
    }
    fn uniform_power(&self, t: f64, m: &Moments) -> Power {
        // Σ k|v − u|² = k(Σ|v|² − 2u·Σv + n|u|²), Σ −k(v − u)·u likewise.
        let u = sum(&self.air, [0.0; 3], t);
        let uu = dot(u, u);
        Power {
            drag: self.k * (m.s2 - 2.0 * dot(u, m.s1) + m.n * uu),
            external: -self.k * (dot(u, m.s1) - m.n * uu),
            ..Power::default()
        }
    }
    fn uniform(&self, t: f64) -> Uniform {
        if !self.uniform_air() {
            return Uniform {
                damping: self.k,
                ..Uniform::NONE
            };
        }
        Uniform {
            force: scale(self.k, sum(&self.air, [0.0; 3], t)),
            damping: self.k,
            ..Uniform::ZERO
        }
    }
}

fn build(v: &serde_json::Value, ctx: &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError> {
    use crate::validate::{MAX_DAMPING_RATIO, check, check_fields};
    let mut d: Drag = ctx.parse(v)?;
    check(d.k >= 0.0, || ctx.field("k"), d.k, ">= 0")?;
    let ratio = ctx.dt * d.k / ctx.min_mass();
    check(
        ratio.is_nan() || ratio <= MAX_DAMPING_RATIO,
        || ctx.field("k"),
        d.k,
        "<= 1e6 m/dt (dt k/m <= 1e6 for the lightest particle)",
    )?;
    check_fields(&mut d.air, &ctx.field("air"))?;
    Ok(Box::new(d))
}

/// `"drag": { "k": ..., "air": [fields] }`.
pub(crate) const ENTRY: ForceEntry = ForceEntry {
    key: "drag",
    summary: "linear drag F = −k (v − u(x, t)) relative to moving air u",
    build,
    canonical: canonical::<Drag>,
};
