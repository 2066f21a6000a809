//! Gravity (slide "Gravity": F_grav = −mg, "simple ballistic motion").

use serde::{Deserialize, Serialize};

use super::registry::{BuildCtx, ForceEntry, canonical};
use super::{Energy, Force, Uniform};
use crate::error::ParticleError;
use crate::store::Particles;
use crate::v3::{V3, dot, get};

/// Uniform gravity F = m·g on every dynamic particle (g is a vector, e.g.
/// (0, −9.8, 0) m/s²). Potential U = −Σ m g·x (zero at the origin).
/// Constant in x and v, so both Jacobian products are zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gravity {
    /// Acceleration of gravity (m/s²).
    pub g: V3,
}

impl Gravity {
    /// Gravity with acceleration vector `g`.
    pub fn new(g: V3) -> Self {
        Gravity { g }
    }
}

impl Force for Gravity {
    fn accumulate(&self, p: &Particles, _t: f64, _x: &[f64], _v: &[f64], f: &mut [f64]) {
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                let m = 1.0 / w;
                let mg = [m * self.g[0], m * self.g[1], m * self.g[2]];
                for fi in f[3 * r.start..3 * r.end].chunks_exact_mut(3) {
                    fi[0] += mg[0];
                    fi[1] += mg[1];
                    fi[2] += mg[2];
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
    fn energy(&self, p: &Particles, _t: f64, x: &[f64]) -> Energy {
        let mut u = 0.0;
        p.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                let mut s = 0.0;
                for i in r {
                    s += dot(self.g, get(x, i));
                }
                u -= s / w;
            }
        });
        Energy {
            potential: u,
            spring: 0.0,
        }
    }
    fn uniform(&self, _t: f64) -> Uniform {
        Uniform {
            accel: self.g,
            ..Uniform::ZERO
        }
    }
}

fn build(v: &serde_json::Value, ctx: &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError> {
    let g: V3 = ctx.parse(v)?;
    crate::validate::check_v3(g, || ctx.at.clone())?;
    Ok(Box::new(Gravity::new(g)))
}

/// `"gravity": [gx, gy, gz]` (m/s²).
pub(crate) const ENTRY: ForceEntry = ForceEntry {
    key: "gravity",
    summary: "uniform gravity F = m g; the value is the vector g (m/s²)",
    build,
    canonical: canonical::<V3>,
};
