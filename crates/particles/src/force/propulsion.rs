//! Self-propulsion of active particles (birds, fish): the Rayleigh
//! friction term of D'Orsogna et al.'s swarm model.

use serde::{Deserialize, Serialize};

use super::registry::{BuildCtx, ForceEntry, canonical};
use super::{Force, Power};
use crate::error::ParticleError;
use crate::store::Particles;
use crate::v3::{add_to, dot, get, scale};

/// F = (α − β|v|²) v on every dynamic particle (D'Orsogna, Chuang,
/// Bertozzi & Chayes, Phys. Rev. Lett. 96, 104302, 2006, eq. 1): slow
/// particles are pushed forward, fast ones braked, so every particle tends
/// to the cruising speed √(α/β) while the swarm force ([`super::Pairwise`])
/// keeps the flock together. ∂F/∂v = (α − β|v|²)I − 2β v vᵀ. Its power
/// F·v = (α − β|v|²)|v|² is fed in (metabolism) when positive; the ledger
/// books it, signed, as external work.
///
/// ```
/// use particles::{Force, Particles, Propulsion};
/// let mut p = Particles::new();
/// p.push_dynamic(1.0, [0.0; 3], [2.0, 0.0, 0.0]);
/// let mut f = [0.0; 3];
/// Propulsion { alpha: 1.0, beta: 0.25 }.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert_eq!(f, [0.0; 3]); // at the cruising speed √(α/β) = 2
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Propulsion {
    /// Propulsion α (kg/s), ≥ 0.
    pub alpha: f64,
    /// Braking β (kg s/m²), > 0.
    pub beta: f64,
}

impl Propulsion {
    fn gain(&self, v: [f64; 3]) -> f64 {
        self.alpha - self.beta * dot(v, v)
    }
}

impl Force for Propulsion {
    fn accumulate(&self, p: &Particles, _t: f64, _x: &[f64], v: &[f64], f: &mut [f64]) {
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    let vi = get(v, i);
                    add_to(f, i, scale(self.gain(vi), vi));
                }
            }
        });
    }
    fn add_dx(
        &self,
        _: &Particles,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> bool {
        true
    }
    fn add_dv(
        &self,
        p: &Particles,
        _t: f64,
        _x: &[f64],
        v: &[f64],
        dv: &[f64],
        out: &mut [f64],
    ) -> bool {
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    let (vi, di) = (get(v, i), get(dv, i));
                    let g = self.gain(vi);
                    let c = -2.0 * self.beta * dot(vi, di);
                    add_to(
                        out,
                        i,
                        [
                            g * di[0] + c * vi[0],
                            g * di[1] + c * vi[1],
                            g * di[2] + c * vi[2],
                        ],
                    );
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
        v: &[f64],
        out: &mut [f64],
    ) -> bool {
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    let vi = get(v, i);
                    let g = self.gain(vi);
                    add_to(
                        out,
                        i,
                        [0, 1, 2].map(|d| g - 2.0 * self.beta * vi[d] * vi[d]),
                    );
                }
            }
        });
        true
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
    fn linear_in_v(&self) -> bool {
        self.beta == 0.0
    }
    fn power(&self, p: &Particles, _t: f64, _x: &[f64], v: &[f64]) -> Power {
        let mut external = 0.0;
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    let vi = get(v, i);
                    external += self.gain(vi) * dot(vi, vi);
                }
            }
        });
        Power {
            external,
            ..Power::default()
        }
    }
}

fn build(v: &serde_json::Value, ctx: &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError> {
    use crate::validate::check;
    let s: Propulsion = ctx.parse(v)?;
    check(s.alpha >= 0.0, || ctx.field("alpha"), s.alpha, ">= 0")?;
    check(s.beta > 0.0, || ctx.field("beta"), s.beta, "> 0")?;
    Ok(Box::new(s))
}

/// `"propulsion": { "alpha", "beta" }`.
pub(crate) const ENTRY: ForceEntry = ForceEntry {
    key: "propulsion",
    summary: "self-propulsion F = (α − β|v|²) v towards the cruising speed √(α/β)",
    build,
    canonical: canonical::<Propulsion>,
};
