//! Symplectic Euler: kick, then drift.

use super::{MechStepper, MechanicalSystem, accel_from_force, check_step, finish_step};
use crate::OdeError;
use crate::stepper::{Method, StepStats};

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

impl Method for SymplecticEuler {
    fn id(&self) -> &str {
        "symplectic_euler"
    }
    fn order(&self) -> u32 {
        1
    }
    fn is_implicit(&self) -> bool {
        false
    }
}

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
        sys.force(t, x, v, &mut self.f);
        accel_from_force(sys.inv_mass(), &self.f, &mut self.a);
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
