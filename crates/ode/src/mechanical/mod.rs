//! Second-order mechanical systems x'' = a(t, x, v) = M⁻¹F(t, x, v)
//! (lecture slides "Newton's Second Law" and "Back to our problem...").
//!
//! The lecture rewrites F = ma as ẋ = v, v̇ = F/m and then argues that
//! "treating it as a standard system is overkill": the schemes here step x and
//! v as a multivalued method. Degrees of freedom with zero inverse mass are
//! kinematic ("infinite mass", slide "Particle Motion"): no force moves them,
//! and the system prescribes their path through
//! [`MechanicalSystem::prescribe`].

/// Where in a step a velocity hook runs (the lecture's "A Newmark Method"
/// steps 2 and 5: "Modify v in some cases, e.g. collisions").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityHook {
    /// After the half-step velocity vₙ₊½ is known, before x is advanced
    /// (step 2 of the lecture's scheme).
    HalfStep,
    /// After the step is complete (step 5; the only hook for other schemes).
    EndOfStep,
}

/// A mechanical system x'' = M⁻¹F(t, x, v) with a diagonal mass per degree
/// of freedom.
///
/// ```
/// use ode::mechanical::MechanicalSystem;
/// /// Unit-mass spring: F = -x.
/// struct Spring;
/// impl MechanicalSystem for Spring {
///     fn dof(&self) -> usize { 1 }
///     fn inv_mass(&self) -> &[f64] { &[1.0] }
///     fn force(&self, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) { f[0] = -x[0]; }
///     fn velocity_dependent(&self) -> bool { false }
/// }
/// let mut f = [0.0];
/// Spring.force(0.0, &[2.0], &[0.0], &mut f);
/// assert_eq!(f[0], -2.0);
/// ```
pub trait MechanicalSystem {
    /// Number of degrees of freedom (length of x and of v).
    fn dof(&self) -> usize;

    /// Inverse mass per degree of freedom; 0 marks a kinematic degree of
    /// freedom that integrators leave on its prescribed path.
    fn inv_mass(&self) -> &[f64];

    /// Write the total force F(t, x, v) into `f` (overwriting it).
    fn force(&self, t: f64, x: &[f64], v: &[f64], f: &mut [f64]);

    /// `false` if F does not depend on v (then β = 0 Newmark is explicit).
    fn velocity_dependent(&self) -> bool {
        true
    }

    /// Overwrite the kinematic degrees of freedom (inverse mass 0) of `x` and
    /// `v` with their prescribed state at time `t`. The default leaves them
    /// as they are, which with zero acceleration means uniform motion, and a
    /// kinematic degree of freedom at rest stays static.
    fn prescribe(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        let _ = (t, x, v);
    }

    /// `out = (∂F/∂x)·dx` at (t, x, v); return `false` (the default) if the
    /// system does not provide it.
    fn force_dx(&self, t: f64, x: &[f64], v: &[f64], dx: &[f64], out: &mut [f64]) -> bool {
        let _ = (t, x, v, dx, out);
        false
    }

    /// `out = (∂F/∂v)·dv` at (t, x, v); return `false` (the default) if the
    /// system does not provide it.
    fn force_dv(&self, t: f64, x: &[f64], v: &[f64], dv: &[f64], out: &mut [f64]) -> bool {
        let _ = (t, x, v, dv, out);
        false
    }

    /// Called by steppers at the points named by [`VelocityHook`]; a
    /// particle system applies collision response here (it may also project
    /// positions back to surfaces). The default does nothing.
    fn modify_velocity(&self, hook: VelocityHook, t: f64, x: &mut [f64], v: &mut [f64]) {
        let _ = (hook, t, x, v);
    }
}

/// A mechanical system seen as the first-order system y = (x, v),
/// y' = (v, M⁻¹F(t, x, v)) (slide "Newton's Second Law": "rewriting them as a
/// system of first order equations"), so every first-order stepper can run
/// it. Kinematic degrees of freedom get zero acceleration here; a driver that
/// must keep them on a prescribed path calls
/// [`MechanicalSystem::prescribe`] after each step.
#[derive(Debug, Clone, Copy)]
pub struct FirstOrder<M>(pub M);

impl<M: MechanicalSystem> crate::OdeSystem for FirstOrder<M> {
    fn dim(&self) -> usize {
        2 * self.0.dof()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.0.dof();
        let (x, v) = y.split_at(n);
        let (dx, dv) = dydt.split_at_mut(n);
        dx.copy_from_slice(v);
        self.0.force(t, x, v, dv);
        for (a, w) in dv.iter_mut().zip(self.0.inv_mass()) {
            // A kinematic DOF has zero acceleration whatever force acts on it;
            // multiplying would turn an infinite force into 0·∞ = NaN.
            *a = if *w == 0.0 { 0.0 } else { *a * w };
        }
    }
}
