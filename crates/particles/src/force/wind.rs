//! Wind (slide "Wind": f_wind = f(x, t), a position and time dependent force).

use serde::{Deserialize, Serialize};

use super::field::{Field, sum, sum_dx};
use super::registry::{BuildCtx, ForceEntry, canonical};
use super::{Force, Moments, Power, Uniform};
use crate::error::ParticleError;
use crate::store::Particles;
use crate::v3::{add_to, dot, get};

/// Wind as a force field: every dynamic particle feels F = f(x, t), the sum
/// of `fields` (in newtons, independent of the particle's mass: light leaves
/// accelerate more). Not velocity dependent; ∂F/∂x from the fields. In the
/// energy ledger its power F·v is work fed in from outside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wind {
    /// Force fields, summed (N).
    pub fields: Vec<Field>,
}

impl Force for Wind {
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) {
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    add_to(f, i, sum(&self.fields, get(x, i), t));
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
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    add_to(out, i, sum_dx(&self.fields, get(x, i), t, get(dx, i)));
                }
            }
        });
        true
    }
    fn power(&self, p: &Particles, t: f64, x: &[f64], v: &[f64]) -> Power {
        let mut external = 0.0;
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                for i in r {
                    external += dot(sum(&self.fields, get(x, i), t), get(v, i));
                }
            }
        });
        Power {
            external,
            ..Power::default()
        }
    }
    fn uniform_power(&self, t: f64, m: &Moments) -> Power {
        Power {
            external: dot(sum(&self.fields, [0.0; 3], t), m.s1),
            ..Power::default()
        }
    }
    fn uniform(&self, t: f64) -> Uniform {
        if self
            .fields
            .iter()
            .all(|f| matches!(f, Field::Uniform { .. } | Field::Gust { .. }))
        {
            Uniform {
                force: sum(&self.fields, [0.0; 3], t),
                ..Uniform::ZERO
            }
        } else {
            Uniform::NONE
        }
    }
}

fn build(v: &serde_json::Value, ctx: &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError> {
    let mut fields: Vec<Field> = ctx.parse(v)?;
    crate::validate::check_fields(&mut fields, &ctx.at)?;
    Ok(Box::new(Wind { fields }))
}

/// `"wind": [fields]` (N).
pub(crate) const ENTRY: ForceEntry = ForceEntry {
    key: "wind",
    summary: "a force field F = f(x, t) on every dynamic particle (N), a list of fields summed",
    build,
    canonical: canonical::<Vec<Field>>,
};
