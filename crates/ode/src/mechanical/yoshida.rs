//! The fourth-order symplectic composition of Forest–Ruth and Yoshida.

use super::{MechStepper, MechanicalSystem, accel, check_step, constant_method, finish_step};
use crate::OdeError;
use crate::stepper::StepStats;

/// Yoshida's triple-jump weights: w₁ = 1/(2 − 2^{1/3}), w₀ = 1 − 2w₁
/// (Yoshida 1990, Phys. Lett. A 150, eq. (4.9); Forest & Ruth 1990).
fn weights() -> (f64, f64) {
    let w1 = 1.0 / (2.0 - 2f64.cbrt());
    (w1, 1.0 - 2.0 * w1)
}

/// Forest–Ruth / Yoshida fourth-order symplectic integrator: the symmetric
/// composition S(w₁Δt)∘S(w₀Δt)∘S(w₁Δt) of the drift–kick–drift leapfrog S,
/// with w₁ = 1/(2 − 2^{1/3}) ≈ 1.3512, w₀ = 1 − 2w₁ ≈ −1.7024. Written out,
/// four drifts x += cᵢΔt v and three kicks v += dᵢΔt a with
///
/// c₁ = c₄ = w₁/2, c₂ = c₃ = (w₀ + w₁)/2, d₁ = d₃ = w₁, d₂ = w₀.
///
/// Goes beyond the lecture's second-order schemes (slide "Back to our
/// problem...": the multivalued view makes such splittings natural).
/// Order 4; symplectic and time-reversible for velocity-independent forces
/// (three force evaluations per step); on the harmonic oscillator stable for
/// Ω = ωΔt ≤ 1.5734 (measured: bisection on the amplification matrix of
/// [`crate::mechanical::analysis`], confirmed by stepping to 1e-4 in
/// `tests/newmark_stability.rs`).
///
/// With velocity-dependent forces each kick is the flow of v' = a(t, x, v)
/// at frozen (t, x), integrated by one classical RK4 step (twelve force
/// evaluations per step): the composition of the exact split flows is
/// symmetric, and replacing the kick flow by an O(Δt⁵)-accurate
/// approximation keeps global order 4 (measured in `tests/newmark_order.rs`).
///
/// ```
/// use ode::{Method, mechanical::Yoshida4};
/// let m = Yoshida4::new(2);
/// assert_eq!((m.id(), m.order()), ("yoshida4", 4));
/// ```
#[derive(Debug, Clone)]
pub struct Yoshida4 {
    f: Vec<f64>,
    k: [Vec<f64>; 4],
    vt: Vec<f64>,
}

impl Yoshida4 {
    /// Workspace for `dof` degrees of freedom.
    pub fn new(dof: usize) -> Self {
        Yoshida4 {
            f: vec![0.0; dof],
            k: std::array::from_fn(|_| vec![0.0; dof]),
            vt: vec![0.0; dof],
        }
    }

    /// a(t, x, v) into `k[slot]`.
    fn accel<M: MechanicalSystem + ?Sized>(
        &mut self,
        sys: &M,
        t: f64,
        x: &[f64],
        v_from_vt: bool,
        v: &[f64],
        slot: usize,
    ) {
        let vv: &[f64] = if v_from_vt { &self.vt } else { v };
        accel(sys, t, x, vv, &mut self.f, &mut self.k[slot]);
    }

    /// The kick v ← φ_{h}(v) of v' = a(t, x, v) at frozen (t, x).
    fn kick<M: MechanicalSystem + ?Sized>(
        &mut self,
        sys: &M,
        t: f64,
        h: f64,
        x: &[f64],
        v: &mut [f64],
    ) -> u64 {
        if !sys.velocity_dependent() {
            self.accel(sys, t, x, false, v, 0);
            for (vi, ai) in v.iter_mut().zip(&self.k[0]) {
                *vi += h * ai;
            }
            return 1;
        }
        // Classical RK4 in v alone; stage velocities go through `vt`.
        self.accel(sys, t, x, false, v, 0);
        for (stage, c) in [(1usize, 0.5), (2, 0.5), (3, 1.0)] {
            for ((w, vi), k) in self.vt.iter_mut().zip(v.iter()).zip(&self.k[stage - 1]) {
                *w = vi + c * h * k;
            }
            self.accel(sys, t, x, true, v, stage);
        }
        for (i, vi) in v.iter_mut().enumerate() {
            *vi +=
                h / 6.0 * (self.k[0][i] + 2.0 * self.k[1][i] + 2.0 * self.k[2][i] + self.k[3][i]);
        }
        4
    }
}

constant_method!(Yoshida4, "yoshida4", 4, false);

impl<M: MechanicalSystem + ?Sized> MechStepper<M> for Yoshida4 {
    fn step(
        &mut self,
        sys: &M,
        t: f64,
        dt: f64,
        x: &mut [f64],
        v: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        check_step(self.f.len(), sys, dt, x, v)?;
        let (w1, w0) = weights();
        let c = [0.5 * w1, 0.5 * (w0 + w1), 0.5 * (w0 + w1), 0.5 * w1];
        let d = [w1, w0, w1];
        let mut tau = t;
        let mut evals = 0;
        for stage in 0..4 {
            for (xi, vi) in x.iter_mut().zip(v.iter()) {
                *xi += c[stage] * dt * vi;
            }
            if stage == 3 {
                break;
            }
            tau += c[stage] * dt;
            // Kinematic degrees of freedom sit on their path at every stage
            // time, so the kicks see the forces of the prescribed motion.
            sys.prescribe(tau, x, v);
            evals += self.kick(sys, tau, d[stage] * dt, x, v);
        }
        finish_step(sys, t + dt, x, v)?;
        Ok(StepStats {
            rhs_evals: evals,
            ..StepStats::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::weights;

    #[test]
    fn weights_satisfy_the_fourth_order_conditions() {
        // Yoshida's conditions: 2w₁ + w₀ = 1 and 2w₁³ + w₀³ = 0.
        let (w1, w0) = weights();
        assert!((2.0 * w1 + w0 - 1.0).abs() < 1e-15);
        assert!((2.0 * w1.powi(3) + w0.powi(3)).abs() < 1e-14);
    }
}
