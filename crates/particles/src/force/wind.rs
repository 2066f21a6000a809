//! Wind (slide "Wind": f_wind = f(x, t), a position and time dependent force).

use serde::{Deserialize, Serialize};

use super::Force;
use super::field::{Field, sum, sum_dx};
use crate::store::Particles;
use crate::v3::{add_to, get};

/// Wind as a force field: every dynamic particle feels F = f(x, t), the sum
/// of `fields` (in newtons, independent of the particle's mass: light leaves
/// accelerate more). Not velocity dependent; ∂F/∂x from the fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wind {
    /// Force fields, summed (N).
    pub fields: Vec<Field>,
}

impl Force for Wind {
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) {
        for (i, &w) in p.inv_mass().iter().enumerate() {
            if w > 0.0 {
                add_to(f, i, sum(&self.fields, get(x, i), t));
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
        for (i, &w) in p.inv_mass().iter().enumerate() {
            if w > 0.0 {
                add_to(out, i, sum_dx(&self.fields, get(x, i), t, get(dx, i)));
            }
        }
        true
    }
}
