//! Second-order mechanical systems x'' = a(t, x, v) = M⁻¹F(t, x, v)
//! (lecture slides "Newton's Second Law" and "Back to our problem...").
//!
//! The lecture rewrites F = ma as ẋ = v, v̇ = F/m and then argues that
//! "treating it as a standard system is overkill": the schemes here step x and
//! v as a multivalued method. Degrees of freedom with zero inverse mass are
//! kinematic ("infinite mass", slide "Particle Motion"): no force moves them,
//! and the system prescribes their path through
//! [`MechanicalSystem::prescribe`].
//!
//! The schemes, all [`MechStepper`]s listed by [`MechCatalog::standard`]
//! (and [`catalog()`]; ids in brackets):
//! - [`Newmark`] (slides "Newmark Methods"): the constant-acceleration
//!   equations (`constant_acceleration`, β = γ = 0), central difference
//!   (`central_difference`, 0, ½), average acceleration
//!   (`average_acceleration`, ¼, ½), linear acceleration
//!   (`linear_acceleration`, 1/6, ½), Fox–Goodwin (`fox_goodwin`, 1/12, ½),
//!   `newmark_dissipative` (0.3025, 0.6), and any β, γ (`newmark`);
//! - the α-methods on the same stepper ([`alpha`]): HHT-α (`hht_alpha`,
//!   α = −0.1), WBZ-α (`wbz_alpha`, α = −0.1) and Chung–Hulbert's
//!   generalized-α (`generalized_alpha`, ρ∞ = 0.8), any parameter through
//!   [`Newmark::hht_alpha`], [`Newmark::wbz_alpha`],
//!   [`Newmark::generalized_alpha`];
//! - [`SymplecticEuler`] (`symplectic_euler`) and [`Yoshida4`] (`yoshida4`);
//! - [`LectureNewmark`] (`lecture_newmark`, slides "A Newmark Method..." and
//!   "Implicit Solve"): implicit velocity half-steps solved by CG, with the
//!   velocity hooks of its steps 2 and 5.
//!
//! [`analysis`] gives each scheme's amplification matrix on
//! x'' = −ω²x − 2ζωx' over its whole state (x, v and the values it carries
//! between steps, [`MechStepper::carried`]), its spectral radius, critical
//! Ω = ωΔt, period error and algorithmic damping; [`properties`](mod@properties) the
//! limit ρ∞ and the small-Ω leading terms beside theory. [`systems`] has the
//! damped oscillator and a stiff 2-D mass–spring grid.
//!
//! ```
//! use ode::mechanical::{catalog, MechanicalSystem, systems::DampedOscillator};
//! let osc = DampedOscillator::new(1.0, 0.05, 1.0);
//! for e in catalog() {
//!     let mut s = (e.build)(1).unwrap();
//!     let (mut x, mut v) = ([1.0], [0.0]);
//!     for k in 0..10 {
//!         s.step(&osc as &dyn MechanicalSystem, k as f64 * 0.1, 0.1, &mut x, &mut v).unwrap();
//!     }
//!     let (xe, _) = osc.exact(1.0, 1.0, 0.0);
//!     assert!((x[0] - xe).abs() < 0.05, "{}", e.id);
//! }
//! ```

pub mod alpha;
pub mod analysis;
pub mod catalog;
pub mod driver;
pub mod lecture;
pub mod newmark;
pub mod properties;
pub mod solve;
pub mod symplectic_euler;
pub mod systems;
pub mod yoshida;

pub use alpha::{AlphaFamily, AlphaParams};
pub use analysis::{
    Amplification, SchemeAnalysis, amplification, analyse, critical_omega,
    full_amplification_matrix, spectral_radius,
};
pub use catalog::{MechCatalog, MechEntry, catalog};
pub use driver::integrate_mechanical;
pub use lecture::LectureNewmark;
pub use newmark::{Newmark, NewmarkOptions};
pub use properties::{LeadingTerm, SchemeProperties, properties, rho_infinity, small_omega_fit};
pub use solve::{ImplicitOptions, ImplicitSolver, MechResidual};
pub use symplectic_euler::SymplecticEuler;
pub use yoshida::Yoshida4;

use crate::OdeError;
use crate::error::{check_dim, check_dt, check_finite};
use crate::stepper::{Method, StepStats};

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

    /// Write diag(∂F/∂x) at (t, x, v) into `out` and return `true`, or return
    /// `false` (the default). Implicit schemes use it for the Jacobi
    /// preconditioner of their CG solves.
    fn force_dx_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        let _ = (t, x, v, out);
        false
    }

    /// Write diag(∂F/∂v) at (t, x, v) into `out` and return `true`, or return
    /// `false` (the default); see [`force_dx_diagonal`](Self::force_dx_diagonal).
    fn force_dv_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        let _ = (t, x, v, out);
        false
    }

    /// The sparsity pattern shared by the assembled ∂F/∂x and ∂F/∂v, as
    /// (row, column) pairs (duplicates are summed), if the system can
    /// assemble them; `None` (the default) otherwise. Called once, when an
    /// implicit stepper with a sparse direct solver is built.
    fn force_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    /// Write the values of ∂F/∂x at (t, x, v) in the order of
    /// [`force_jacobian_pattern`](Self::force_jacobian_pattern) and return
    /// `true`, or return `false` (the default).
    fn force_dx_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        let _ = (t, x, v, values);
        false
    }

    /// Write the values of ∂F/∂v, like
    /// [`force_dx_values`](Self::force_dx_values).
    fn force_dv_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        let _ = (t, x, v, values);
        false
    }

    /// `true` if F(t, x, v) is affine in v (springs plus linear damping):
    /// then each implicit velocity solve of `lecture_newmark` (and of β = 0
    /// Newmark) is one linear system and needs no Newton check. The default
    /// `false` is always safe: Newton then verifies convergence with one more
    /// force evaluation.
    fn linear_in_v(&self) -> bool {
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

impl<M: MechanicalSystem + ?Sized> MechanicalSystem for &M {
    fn dof(&self) -> usize {
        (**self).dof()
    }
    fn inv_mass(&self) -> &[f64] {
        (**self).inv_mass()
    }
    fn force(&self, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        (**self).force(t, x, v, f)
    }
    fn velocity_dependent(&self) -> bool {
        (**self).velocity_dependent()
    }
    fn prescribe(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        (**self).prescribe(t, x, v)
    }
    fn force_dx(&self, t: f64, x: &[f64], v: &[f64], dx: &[f64], out: &mut [f64]) -> bool {
        (**self).force_dx(t, x, v, dx, out)
    }
    fn force_dv(&self, t: f64, x: &[f64], v: &[f64], dv: &[f64], out: &mut [f64]) -> bool {
        (**self).force_dv(t, x, v, dv, out)
    }
    fn force_dx_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        (**self).force_dx_diagonal(t, x, v, out)
    }
    fn force_dv_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        (**self).force_dv_diagonal(t, x, v, out)
    }
    fn force_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        (**self).force_jacobian_pattern()
    }
    fn force_dx_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        (**self).force_dx_values(t, x, v, values)
    }
    fn force_dv_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        (**self).force_dv_values(t, x, v, values)
    }
    fn linear_in_v(&self) -> bool {
        (**self).linear_in_v()
    }
    fn modify_velocity(&self, hook: VelocityHook, t: f64, x: &mut [f64], v: &mut [f64]) {
        (**self).modify_velocity(hook, t, x, v)
    }
}

/// A one-step (multivalue) method for x'' = M⁻¹F(t, x, v) that advances x
/// and v together (slide "Back to our problem...": "a multivalued method"
/// instead of a generic first-order system).
///
/// Generic over the system so concrete systems are monomorphised; with
/// `M = dyn MechanicalSystem` it is the object-safe form
/// ([`DynMechStepper`]) that [`catalog()`] hands out. Every implementation:
/// - owns its workspace, sized in its constructor for `dof` degrees of
///   freedom, and does not allocate in [`step`](Self::step);
/// - keeps kinematic degrees of freedom (inverse mass 0) on their path: zero
///   acceleration, and [`MechanicalSystem::prescribe`] at the new time as the
///   last act of the step;
/// - calls [`MechanicalSystem::modify_velocity`] with
///   [`VelocityHook::EndOfStep`] once the new state is known (the lecture's
///   scheme also calls [`VelocityHook::HalfStep`] after its step 2).
///
/// ```
/// use ode::mechanical::{MechStepper, MechanicalSystem, SymplecticEuler};
/// struct Spring;
/// impl MechanicalSystem for Spring {
///     fn dof(&self) -> usize { 1 }
///     fn inv_mass(&self) -> &[f64] { &[1.0] }
///     fn force(&self, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) { f[0] = -x[0]; }
///     fn velocity_dependent(&self) -> bool { false }
/// }
/// let mut s = SymplecticEuler::new(1);
/// let (mut x, mut v) = ([1.0], [0.0]);
/// s.step(&Spring, 0.0, 0.1, &mut x, &mut v).unwrap();
/// // v₁ = v₀ − Δt x₀, x₁ = x₀ + Δt v₁
/// assert_eq!((x[0], v[0]), (1.0 - 0.01, -0.1));
/// ```
pub trait MechStepper<M: MechanicalSystem + ?Sized>: Method {
    /// Advance (x, v) in place from `t` to `t + dt`.
    ///
    /// Errors: [`OdeError::InvalidStep`] for a bad Δt,
    /// [`OdeError::DimensionMismatch`] when x, v, the inverse masses or the
    /// system do not match the workspace, [`OdeError::NonFinite`] when the
    /// new state is not finite, and Newton/linear-solver errors for implicit
    /// schemes.
    fn step(
        &mut self,
        sys: &M,
        t: f64,
        dt: f64,
        x: &mut [f64],
        v: &mut [f64],
    ) -> Result<StepStats, OdeError>;

    /// Forget the values carried between steps (the kept acceleration aₙ):
    /// the next step starts fresh, as the first one does.
    fn reset(&mut self) {}

    /// How many values the scheme carries from one step to the next besides
    /// x and v (its memory): 0 for a one-step map of (x, v) (the default;
    /// symplectic Euler, Yoshida, the lecture's scheme), `dof` for the
    /// Newmark family and the α-methods, which carry aₙ.
    ///
    /// One step is then a linear map of (x, v, carried) on a linear system,
    /// and its amplification matrix is (2·dof + `carried_len`)-square:
    /// [`analysis::amplification`] builds it by writing unit vectors with
    /// [`set_carried`](Self::set_carried) and reading the result back with
    /// [`carried`](Self::carried). A scheme whose memory is hidden from this
    /// analysis would be analysed wrongly (issue 16: HHT-α at Ω = 100 showed
    /// ρ = 0.924 from a 2×2 matrix where stepping decays at 0.818).
    fn carried_len(&self) -> usize {
        0
    }

    /// The values the next step would use if it continues from the state
    /// the last step returned (for the Newmark family: aₙ, per degree of
    /// freedom). `None` when the stepper holds none: before the first step,
    /// after [`reset`](Self::reset), or after a step whose end-of-step hook
    /// changed the state (the next step then recomputes them). The default,
    /// for schemes without memory, is `Some(&[])`.
    fn carried(&self) -> Option<&[f64]> {
        Some(&[])
    }

    /// Make the next step use `values` as its carried state, whatever
    /// (t, x, v) it starts from (for the Newmark family: aₙ, so the step
    /// does not recompute aₙ = M⁻¹F(tₙ, xₙ, vₙ)). Errors:
    /// [`OdeError::DimensionMismatch`] unless `values.len()` is
    /// [`carried_len`](Self::carried_len).
    fn set_carried(&mut self, values: &[f64]) -> Result<(), OdeError> {
        check_dim("carried values", self.carried_len(), values.len())
    }
}

/// A boxed mechanical stepper over any mechanical system, as
/// [`catalog()`] builds it. The system behind `dyn MechanicalSystem` is
/// `'static` (it owns its data); a generic caller writes
/// `&(dyn MechanicalSystem + 'static)`.
pub type DynMechStepper = Box<dyn MechStepper<dyn MechanicalSystem>>;

/// Argument checks shared by every mechanical stepper.
fn check_step<M: MechanicalSystem + ?Sized>(
    n: usize,
    sys: &M,
    dt: f64,
    x: &[f64],
    v: &[f64],
) -> Result<(), OdeError> {
    check_dt(dt)?;
    check_dim("system dof", n, sys.dof())?;
    check_dim("inverse masses", n, sys.inv_mass().len())?;
    check_dim("x", n, x.len())?;
    check_dim("v", n, v.len())
}

/// Finiteness of the new state, x first.
fn check_state(t: f64, x: &[f64], v: &[f64]) -> Result<(), OdeError> {
    check_finite(t, x)?;
    check_finite(t, v)
}

/// a = M⁻¹F(t, x, v), the force left in `f`, with exact zeros on kinematic
/// degrees of freedom (a NaN or infinite force on an infinite mass must not
/// leak in as 0·∞).
fn accel<M: MechanicalSystem + ?Sized>(
    sys: &M,
    t: f64,
    x: &[f64],
    v: &[f64],
    f: &mut [f64],
    a: &mut [f64],
) {
    sys.force(t, x, v, f);
    for ((a, &w), &f) in a.iter_mut().zip(sys.inv_mass()).zip(f.iter()) {
        *a = if w == 0.0 { 0.0 } else { w * f };
    }
}

/// [`Method`] for a scheme whose id, order and implicitness are constants.
macro_rules! constant_method {
    ($ty:ty, $id:literal, $order:literal, $implicit:literal) => {
        impl $crate::stepper::Method for $ty {
            fn id(&self) -> &str {
                $id
            }
            fn order(&self) -> u32 {
                $order
            }
            fn is_implicit(&self) -> bool {
                $implicit
            }
        }
    };
}
use constant_method;

/// Finish a step: the end-of-step hook, then the prescribed path (last, so
/// no hook can move a kinematic degree of freedom), then the finiteness check.
fn finish_step<M: MechanicalSystem + ?Sized>(
    sys: &M,
    t1: f64,
    x: &mut [f64],
    v: &mut [f64],
) -> Result<(), OdeError> {
    sys.modify_velocity(VelocityHook::EndOfStep, t1, x, v);
    sys.prescribe(t1, x, v);
    check_state(t1, x, v)
}
