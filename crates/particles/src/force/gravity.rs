//! Gravity (slide "Gravity": F_grav = −mg, "simple ballistic motion").

use serde::{Deserialize, Serialize};

use super::{Energy, Force};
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
        for (fi, &w) in f.chunks_exact_mut(3).zip(p.inv_mass()) {
            if w > 0.0 {
                let m = 1.0 / w;
                fi[0] += m * self.g[0];
                fi[1] += m * self.g[1];
                fi[2] += m * self.g[2];
            }
        }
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
        for (i, &w) in p.inv_mass().iter().enumerate() {
            if w > 0.0 {
                u -= dot(self.g, get(x, i)) / w;
            }
        }
        Energy {
            potential: u,
            spring: 0.0,
        }
    }
}
