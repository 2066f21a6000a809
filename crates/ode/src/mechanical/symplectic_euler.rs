//! Symplectic Euler: kick, then drift.

use super::{MechStepper, MechanicalSystem, accel, check_step, constant_method, finish_step};
use crate::OdeError;
use crate::stepper::StepStats;

/// Symplectic Euler (kick–drift), the lecture's forward Euler made
/// multivalued (slide "Back to our problem..."):
///
/// vₙ₊₁ = vₙ + Δt a(tₙ, xₙ, vₙ),  xₙ₊₁ = xₙ + Δt vₙ₊₁.
///
/// Order 1 in x and v. Symplectic for velocity-independent forces, so on the
/// harmonic oscillator the energy oscillates boundedly instead of drifting;
/// the amplification matrix has determinant 1 and trace 2 − Ω², stable for
/// Ω = ωΔt ≤ 2. One force evaluation per step.
///
/// ```
/// use ode::{Method, mechanical::SymplecticEuler};
/// let m = SymplecticEuler::new(4);
/// assert_eq!((m.id(), m.order(), m.is_implicit()), ("symplectic_euler", 1, false));
/// ```
#[derive(Debug, Clone)]
pub struct SymplecticEuler {
    f: Vec<f64>,
    a: Vec<f64>,
}

impl SymplecticEuler {
    /// Workspace for `dof` degrees of freedom.
    pub fn new(dof: usize) -> Self {
        SymplecticEuler {
            f: vec![0.0; dof],
            a: vec![0.0; dof],
        }
    }
}

constant_method!(SymplecticEuler, "symplectic_euler", 1, false);

impl<M: MechanicalSystem + ?Sized> MechStepper<M> for SymplecticEuler {
    fn step(
        &mut self,
        sys: &M,
        t: f64,
        dt: f64,
        x: &mut [f64],
        v: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        check_step(self.f.len(), sys, dt, x, v)?;
        accel(sys, t, x, v, &mut self.f, &mut self.a);
        for ((xi, vi), ai) in x.iter_mut().zip(v.iter_mut()).zip(&self.a) {
            *vi += dt * ai;
            *xi += dt * *vi;
        }
        finish_step(sys, t + dt, x, v)?;
        Ok(StepStats {
            rhs_evals: 1,
            ..StepStats::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanical::systems::DampedOscillator;

    #[test]
    fn amplification_has_unit_determinant() {
        // x'' = −x: A = [[1 − h², h], [−h, 1]], det 1 (area preserving).
        let osc = DampedOscillator::new(1.0, 0.0, 1.0);
        let h = 0.3;
        let mut s = SymplecticEuler::new(1);
        let (mut x1, mut v1) = ([1.0], [0.0]);
        s.step(&osc, 0.0, h, &mut x1, &mut v1).unwrap();
        let (mut x2, mut v2) = ([0.0], [1.0]);
        s.step(&osc, 0.0, h, &mut x2, &mut v2).unwrap();
        assert_eq!((x1[0], v1[0]), (1.0 - h * h, -h));
        assert_eq!((x2[0], v2[0]), (h, 1.0));
        assert!((x1[0] * v2[0] - x2[0] * v1[0] - 1.0).abs() < 1e-15);
    }
}
