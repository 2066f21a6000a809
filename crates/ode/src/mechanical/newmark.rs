//! The Newmark β/γ family (slides "Newmark Methods"), with the α-weights of
//! HHT-α, WBZ-α and generalized-α ([`super::alpha`]).

use super::alpha::AlphaParams;
use super::solve::{ImplicitOptions, ImplicitSolver, MechResidual};
use super::{MechStepper, MechanicalSystem, accel, check_step, finish_step};
use crate::OdeError;
use crate::error::check_dim;
use crate::stepper::{Method, StepStats};

/// Options of the implicit Newmark solve (Newton on aₙ₊₁, CG increments).
pub type NewmarkOptions = ImplicitOptions;

/// Newmark's method (slides "Newmark Methods"):
///
/// xₙ₊₁ = xₙ + Δt vₙ + (Δt²/2)[(1 − 2β)aₙ + 2βaₙ₊₁],
/// vₙ₊₁ = vₙ + Δt[(1 − γ)aₙ + γaₙ₊₁],  aₙ₊₁ = M⁻¹F(tₙ₊₁, xₙ₊₁, vₙ₊₁).
///
/// Second order iff γ = ½ (first order otherwise). On x'' = −ω²x it is
/// unconditionally stable iff 2β ≥ γ ≥ ½; for γ ≥ ½ and β < γ/2 it is stable
/// for Ω = ωΔt ≤ Ω_c = 1/√(γ/2 − β) (undamped, γ = ½: central difference 2,
/// Fox–Goodwin √6, linear acceleration 2√3). γ > ½ damps high frequencies
/// (algorithmically), at the cost of first order.
///
/// A multivalue method: the stepper keeps aₙ from the previous step and
/// reuses it when the next step starts from the very state (t, x, v) it
/// returned; any other start (first step, [`MechStepper::reset`], a state
/// changed by the caller or by a velocity hook) recomputes aₙ = M⁻¹F(tₙ, xₙ, vₙ).
///
/// Explicit (one force evaluation per step) when β = 0 and F does not depend
/// on v, or β = γ = 0. Otherwise aₙ₊₁ solves M a = F(tₙ₊₁, x̃ + βΔt²a,
/// ṽ + γΔt a) with the predictors x̃, ṽ, by Newton with
/// J = M − βΔt² ∂F/∂x − γΔt ∂F/∂v and CG increments (analytic operators
/// when the system provides them, finite differences of F otherwise).
///
/// The same stepper runs the α-methods ([`super::alpha`]: HHT-α, WBZ-α,
/// generalized-α, built by [`Newmark::hht_alpha`], [`Newmark::wbz_alpha`],
/// [`Newmark::generalized_alpha`] or [`Newmark::with_params`]): the
/// equation of motion is then M[(1 − αm)aₙ₊₁ + αm aₙ] = F at the state
/// weighted by αf, one [`MechResidual`] on the same Newton. Their kept aₙ is
/// not M⁻¹F(tₙ, xₙ, vₙ), so it is real memory: exposed through
/// [`MechStepper::carried`] and [`MechStepper::set_carried`], and analysed
/// as a 3×3 map of (x, v, a) per degree of freedom.
///
/// ```
/// use ode::{Method, mechanical::{MechStepper, MechanicalSystem, Newmark}};
/// struct Spring;
/// impl MechanicalSystem for Spring {
///     fn dof(&self) -> usize { 1 }
///     fn inv_mass(&self) -> &[f64] { &[1.0] }
///     fn force(&self, _t: f64, x: &[f64], _v: &[f64], f: &mut [f64]) { f[0] = -x[0]; }
///     fn velocity_dependent(&self) -> bool { false }
/// }
/// // Average acceleration (trapezoidal rule) conserves the spring's energy.
/// let mut s = Newmark::average_acceleration(1);
/// assert_eq!((s.id(), s.order()), ("average_acceleration", 2));
/// let (mut x, mut v) = ([1.0], [0.0]);
/// for _ in 0..100 {
///     s.step(&Spring, 0.0, 0.5, &mut x, &mut v).unwrap();
/// }
/// assert!((x[0] * x[0] + v[0] * v[0] - 1.0).abs() < 1e-9);
/// ```
#[derive(Debug)]
pub struct Newmark {
    id: &'static str,
    params: AlphaParams,
    a: Vec<f64>,
    a_new: Vec<f64>,
    f: Vec<f64>,
    // The state at which an α-scheme evaluates F (weighted by αf) and the
    // ψ = −αm aₙ/(1 − αm) of its residual; empty for plain Newmark.
    xw: Vec<f64>,
    vw: Vec<f64>,
    psi: Vec<f64>,
    // The state aₙ belongs to, to tell a continued run from a new start.
    kept_t: f64,
    kept_x: Vec<f64>,
    kept_v: Vec<f64>,
    kept: bool,
    // aₙ was written by `set_carried`: the next step uses it as it is.
    given: bool,
    solver: ImplicitSolver,
}

impl Newmark {
    /// Newmark(β, γ) for `dof` degrees of freedom, id `newmark`, default
    /// options. Errors: [`OdeError::InvalidOption`] unless β ≥ 0 and γ ≥ 0
    /// are finite.
    pub fn new(beta: f64, gamma: f64, dof: usize) -> Result<Self, OdeError> {
        Self::with_options(beta, gamma, dof, NewmarkOptions::default())
    }

    /// Newmark(β, γ) with explicit solver options.
    pub fn with_options(
        beta: f64,
        gamma: f64,
        dof: usize,
        opts: NewmarkOptions,
    ) -> Result<Self, OdeError> {
        Self::with_params(AlphaParams::newmark(beta, gamma)?, dof, opts)
    }

    /// Any scheme of the family (Newmark, HHT-α, WBZ-α, generalized-α or
    /// custom α-weights; [`AlphaParams`]) with explicit solver options; the
    /// id is the family's ([`AlphaParams::id`]). Errors:
    /// [`OdeError::InvalidOption`] for invalid solver options.
    ///
    /// ```
    /// use ode::{Method, mechanical::{AlphaParams, Newmark}};
    /// let p = AlphaParams::new(0.2, 0.3, 0.3025, 0.6).unwrap();
    /// let s = Newmark::with_params(p, 4, Default::default()).unwrap();
    /// assert_eq!((s.id(), s.order()), ("alpha_family", 2));
    /// ```
    pub fn with_params(
        params: AlphaParams,
        dof: usize,
        opts: NewmarkOptions,
    ) -> Result<Self, OdeError> {
        opts.validate()?;
        Ok(Self::build(params.id(), params, dof, opts))
    }

    fn preset(id: &'static str, beta: f64, gamma: f64, dof: usize) -> Self {
        let params = AlphaParams::newmark(beta, gamma).expect("valid preset");
        Self::build(id, params, dof, Default::default())
    }

    fn build(id: &'static str, params: AlphaParams, dof: usize, opts: NewmarkOptions) -> Self {
        let weighted = params.alpha_m() != 0.0 || params.alpha_f() != 0.0;
        let w = if weighted { dof } else { 0 };
        Newmark {
            id,
            params,
            a: vec![0.0; dof],
            a_new: vec![0.0; dof],
            f: vec![0.0; dof],
            xw: vec![0.0; w],
            vw: vec![0.0; w],
            psi: vec![0.0; w],
            kept_t: f64::NAN,
            kept_x: vec![0.0; dof],
            kept_v: vec![0.0; dof],
            kept: false,
            given: false,
            solver: ImplicitSolver::new(dof, opts),
        }
    }

    /// The constant-acceleration equations, β = γ = 0 (slide "Back to our
    /// problem..."): piecewise-quadratic x, piecewise-linear v. Explicit,
    /// order 1; the energy of an undamped oscillator grows every step
    /// (spectral radius > 1 for every Ω > 0).
    pub fn constant_acceleration(dof: usize) -> Self {
        Self::preset("constant_acceleration", 0.0, 0.0, dof)
    }

    /// Central difference / velocity Verlet, β = 0, γ = ½. Order 2,
    /// explicit for velocity-independent forces, stable for Ω ≤ 2.
    pub fn central_difference(dof: usize) -> Self {
        Self::preset("central_difference", 0.0, 0.5, dof)
    }

    /// Average acceleration, β = ¼, γ = ½: the trapezoidal rule (slide
    /// "Newmark Methods": "Trapezoidal Rule when β = 1/4"). Order 2,
    /// unconditionally stable, no algorithmic damping.
    pub fn average_acceleration(dof: usize) -> Self {
        Self::preset("average_acceleration", 0.25, 0.5, dof)
    }

    /// Linear acceleration, β = 1/6, γ = ½. Order 2, stable for Ω ≤ 2√3.
    pub fn linear_acceleration(dof: usize) -> Self {
        Self::preset("linear_acceleration", 1.0 / 6.0, 0.5, dof)
    }

    /// Fox–Goodwin, β = 1/12, γ = ½. Order 2 (fourth-order period error),
    /// stable for Ω ≤ √6.
    pub fn fox_goodwin(dof: usize) -> Self {
        Self::preset("fox_goodwin", 1.0 / 12.0, 0.5, dof)
    }

    /// Dissipative Newmark, γ = 0.6, β = (γ + ½)²/4 = 0.3025. Order 1,
    /// unconditionally stable, with algorithmic damping growing with Ω.
    pub fn newmark_dissipative(dof: usize) -> Self {
        Self::preset("newmark_dissipative", 0.3025, 0.6, dof)
    }

    /// Solve Newton's equations with sparse LU on J = M − βΔt²∂F/∂x −
    /// γΔt∂F/∂v assembled from the system's sparse Jacobians
    /// ([`MechanicalSystem::force_jacobian_pattern`]) instead of matrix-free
    /// CG: for Newton matrices that are not SPD (negative stiffness,
    /// non-symmetric forces). Errors: [`OdeError::Unsupported`] if `sys` has
    /// no pattern, [`OdeError::DimensionMismatch`] if its size differs.
    ///
    /// ```
    /// use ode::mechanical::{MechStepper, Newmark, systems::DampedOscillator};
    /// let osc = DampedOscillator::new(3.0, 0.1, 2.0);
    /// let mut s = Newmark::average_acceleration(1).use_sparse_lu(&osc).unwrap();
    /// let (mut x, mut v) = ([1.0], [0.0]);
    /// let st = s.step(&osc, 0.0, 0.1, &mut x, &mut v).unwrap();
    /// assert!(st.factorizations >= 1 && st.cg_iters == 0);
    /// ```
    pub fn use_sparse_lu<M: MechanicalSystem + ?Sized>(
        mut self,
        sys: &M,
    ) -> Result<Self, OdeError> {
        crate::error::check_dim("system dof", self.a.len(), sys.dof())?;
        self.solver = ImplicitSolver::with_sparse_lu(sys, self.solver.opts, self.id)?;
        Ok(self)
    }

    /// β.
    pub fn beta(&self) -> f64 {
        self.params.beta()
    }

    /// γ.
    pub fn gamma(&self) -> f64 {
        self.params.gamma()
    }

    /// All four parameters (αm, αf, β, γ) and the family.
    pub fn params(&self) -> AlphaParams {
        self.params
    }

    /// Whether a step solves equations for this system.
    fn needs_solve<M: MechanicalSystem + ?Sized>(&self, sys: &M) -> bool {
        self.params.beta() != 0.0 || (self.params.gamma() != 0.0 && sys.velocity_dependent())
    }
}

impl Method for Newmark {
    fn id(&self) -> &str {
        self.id
    }
    /// 2 iff γ = ½ − αm + αf (γ = ½ for Newmark), else 1.
    fn order(&self) -> u32 {
        self.params.order()
    }
    /// `true` when β ≠ 0; with β = 0, γ ≠ 0 a step also solves (linearly in
    /// aₙ₊₁) for velocity-dependent forces.
    fn is_implicit(&self) -> bool {
        self.params.beta() != 0.0
    }
}

impl<M: MechanicalSystem + ?Sized> MechStepper<M> for Newmark {
    fn step(
        &mut self,
        sys: &M,
        t: f64,
        dt: f64,
        x: &mut [f64],
        v: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        check_step(self.a.len(), sys, dt, x, v)?;
        // Time within round-off: drivers compute tₙ = t₀ + nΔt, not t + Δt.
        let same_t = (t - self.kept_t).abs() <= 1e-12 * t.abs().max(1.0);
        let continued = self.given
            || (self.kept && same_t && same_bits(x, &self.kept_x) && same_bits(v, &self.kept_v));
        self.kept = false;
        self.given = false;
        let mut stats = StepStats::default();
        if !continued {
            accel(sys, t, x, v, &mut self.f, &mut self.a);
            stats.rhs_evals += 1;
        }
        if !self.xw.is_empty() {
            return self.step_weighted(sys, t, dt, x, v, stats);
        }
        let (b, g) = (self.params.beta(), self.params.gamma());
        // The predictors x̃, ṽ overwrite x, v: xₙ, vₙ are not needed again.
        let (cx0, cv0) = (dt * dt * (0.5 - b), dt * (1.0 - g));
        for ((xi, vi), ai) in x.iter_mut().zip(v.iter_mut()).zip(&self.a) {
            *xi += dt * *vi + cx0 * ai;
            *vi += cv0 * ai;
        }
        let t1 = t + dt;
        sys.prescribe(t1, x, v);
        if self.needs_solve(sys) {
            // aₙ is the Newton guess: the acceleration changes by O(Δt).
            self.a_new.copy_from_slice(&self.a);
            let linear = b == 0.0 && sys.linear_in_v();
            stats +=
                self.solver
                    .solve(sys, t1, x, v, b * dt * dt, g * dt, linear, &mut self.a_new)?;
        } else {
            sys.force(t1, x, v, &mut self.f);
            stats.rhs_evals += 1;
            // Explicit: aₙ₊₁ = M⁻¹F, fused with the update (β = 0 here).
            let w = sys.inv_mass();
            let cv1 = g * dt;
            for (i, (xi, vi)) in x.iter().zip(v.iter_mut()).enumerate() {
                let a = if w[i] == 0.0 { 0.0 } else { w[i] * self.f[i] };
                self.a[i] = a;
                *vi += cv1 * a;
                self.kept_x[i] = *xi;
                self.kept_v[i] = *vi;
            }
            self.kept_t = t1;
            finish_step(sys, t1, x, v)?;
            self.kept = true;
            return Ok(stats);
        }
        // Snapshot before the hook: if it changes v (a collision), the next
        // step sees a different state and recomputes aₙ, since F may depend on v.
        let (cx1, cv1) = (b * dt * dt, g * dt);
        for ((((xi, vi), ai), kx), kv) in x
            .iter_mut()
            .zip(v.iter_mut())
            .zip(&self.a_new)
            .zip(self.kept_x.iter_mut())
            .zip(self.kept_v.iter_mut())
        {
            *xi += cx1 * ai;
            *vi += cv1 * ai;
            *kx = *xi;
            *kv = *vi;
        }
        std::mem::swap(&mut self.a, &mut self.a_new);
        self.kept_t = t1;
        finish_step(sys, t1, x, v)?;
        self.kept = true;
        Ok(stats)
    }

    fn reset(&mut self) {
        self.kept = false;
        self.given = false;
        self.solver.reset();
    }

    /// aₙ, one value per degree of freedom.
    fn carried_len(&self) -> usize {
        self.a.len()
    }

    fn carried(&self) -> Option<&[f64]> {
        (self.kept || self.given).then_some(&self.a[..])
    }

    fn set_carried(&mut self, values: &[f64]) -> Result<(), OdeError> {
        check_dim("carried values", self.a.len(), values.len())?;
        self.a.copy_from_slice(values);
        self.given = true;
        Ok(())
    }
}

impl Newmark {
    /// One step of an α-scheme (αm or αf ≠ 0) after aₙ is known: the
    /// predictors, the weighted state at tₙ₊₁ − αfΔt, then
    /// M[(1 − αm)aₙ₊₁ + αm aₙ] = F(weighted state) as the residual
    /// s·M(u − ψ) = F with s = 1 − αm, ψ = −αm aₙ/s, cₓ = (1 − αf)βΔt²,
    /// c_v = (1 − αf)γΔt ([`MechResidual`]).
    fn step_weighted<M: MechanicalSystem + ?Sized>(
        &mut self,
        sys: &M,
        t: f64,
        dt: f64,
        x: &mut [f64],
        v: &mut [f64],
        mut stats: StepStats,
    ) -> Result<StepStats, OdeError> {
        let p = self.params;
        let (b, g, am, af) = (p.beta(), p.gamma(), p.alpha_m(), p.alpha_f());
        let (cx0, cv0) = (dt * dt * (0.5 - b), dt * (1.0 - g));
        let wf = 1.0 - af;
        for i in 0..x.len() {
            let (dx, dv) = (dt * v[i] + cx0 * self.a[i], cv0 * self.a[i]);
            self.xw[i] = x[i] + wf * dx;
            self.vw[i] = v[i] + wf * dv;
            x[i] += dx;
            v[i] += dv;
        }
        let t1 = t + dt;
        let tw = t1 - af * dt;
        sys.prescribe(t1, x, v);
        // Kinematic degrees of freedom sit on their path at the time F is
        // evaluated, not at a blend of two path points.
        sys.prescribe(tw, &mut self.xw, &mut self.vw);
        let sm = 1.0 - am;
        for (ps, a) in self.psi.iter_mut().zip(&self.a) {
            *ps = -am / sm * a;
        }
        // aₙ is the Newton guess: the acceleration changes by O(Δt).
        self.a_new.copy_from_slice(&self.a);
        if self.needs_solve(sys) {
            let r = MechResidual {
                t: tw,
                x0: &self.xw,
                v0: &self.vw,
                cx: wf * b * dt * dt,
                cv: wf * g * dt,
                psi: (am != 0.0).then_some(&self.psi[..]),
                mass_scale: sm,
                force_scale: 1.0,
            };
            let linear = b == 0.0 && sys.linear_in_v();
            stats += self
                .solver
                .solve_residual(sys, &r, linear, &mut self.a_new)?;
        } else {
            // β = 0 and F independent of v (or γ = 0): the weighted state is
            // known, aₙ₊₁ = M⁻¹F/s + ψ is explicit.
            sys.force(tw, &self.xw, &self.vw, &mut self.f);
            stats.rhs_evals += 1;
            let w = sys.inv_mass();
            for (((an, &wi), fi), ps) in self.a_new.iter_mut().zip(w).zip(&self.f).zip(&self.psi) {
                *an = if wi == 0.0 { 0.0 } else { wi * fi / sm + ps };
            }
        }
        let (cx1, cv1) = (b * dt * dt, g * dt);
        for ((((xi, vi), ai), kx), kv) in x
            .iter_mut()
            .zip(v.iter_mut())
            .zip(&self.a_new)
            .zip(self.kept_x.iter_mut())
            .zip(self.kept_v.iter_mut())
        {
            *xi += cx1 * ai;
            *vi += cv1 * ai;
            *kx = *xi;
            *kv = *vi;
        }
        std::mem::swap(&mut self.a, &mut self.a_new);
        self.kept_t = t1;
        finish_step(sys, t1, x, v)?;
        self.kept = true;
        Ok(stats)
    }
}

/// Bitwise equality, branch-free so it vectorises: "the very state the kept
/// aₙ belongs to" (NaN equals itself here, −0 differs from +0).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .fold(0u64, |acc, (x, y)| acc | (x.to_bits() ^ y.to_bits()))
            == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanical::systems::DampedOscillator;

    #[test]
    fn one_step_by_hand_and_kept_acceleration() {
        let osc = DampedOscillator::new(1.0, 0.0, 1.0);
        let h = 0.1;
        // Constant acceleration: x₁ = x₀ + h v₀ + h²/2 a₀, v₁ = v₀ + h a₀.
        let mut s = Newmark::constant_acceleration(1);
        let (mut x, mut v) = ([1.0], [0.0]);
        let st = s.step(&osc, 0.0, h, &mut x, &mut v).unwrap();
        assert_eq!((x[0], v[0], st.rhs_evals), (1.0 - 0.005, -0.1, 2));
        // The next step reuses a₁: one force evaluation.
        let st = s.step(&osc, h, h, &mut x, &mut v).unwrap();
        assert_eq!(st.rhs_evals, 1);
        // Average acceleration: x₁(1 + h²/4) = 1 − h²/4, v₁ = −(h/2)(1 + x₁).
        let mut s = Newmark::average_acceleration(1);
        let (mut x, mut v) = ([1.0], [0.0]);
        s.step(&osc, 0.0, h, &mut x, &mut v).unwrap();
        let x1 = (1.0 - 0.0025) / 1.0025;
        assert!((x[0] - x1).abs() < 1e-15 && (v[0] + 0.05 * (1.0 + x1)).abs() < 1e-15);
    }

    #[test]
    fn order_and_ids_follow_gamma() {
        assert_eq!(Newmark::new(0.3, 0.5, 1).unwrap().order(), 2);
        assert_eq!(Newmark::new(0.3, 0.6, 1).unwrap().order(), 1);
        assert_eq!(Newmark::new(0.25, 0.5, 1).unwrap().id(), "newmark");
        assert!(Newmark::fox_goodwin(1).is_implicit());
        assert!(!Newmark::central_difference(1).is_implicit());
    }
}
