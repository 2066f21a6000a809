//! The tableau-driven diagonally implicit Runge–Kutta stepper.

use num_complex::Complex64;

use super::tableaus;
use crate::error::{check_dim, check_dt, check_finite};
use crate::nonlinear::{LinearChoice, Newton, NewtonParams};
use crate::stepper::{Method, StabilityProperties, StepStats, Stepper};
use crate::tableau::Tableau;
use crate::{OdeError, OdeSystem};

/// Configuration of an implicit stepper: the Newton iteration and the linear
/// solver behind it (lecture slide "Backward Euler": "linearize, solve").
///
/// ```
/// use ode::implicit::{Dirk, ImplicitConfig};
/// use ode::nonlinear::{LinearChoice, NewtonMode, NewtonParams};
/// use ode::linear::CgParams;
/// let cfg = ImplicitConfig {
///     newton: NewtonParams { linear: LinearChoice::Cg(CgParams::default()), ..NewtonParams::default() },
/// };
/// let be = Dirk::backward_euler_with(100, cfg).unwrap();
/// assert_eq!(be.linear_solver_name(), "cg");
/// let ros = ImplicitConfig {
///     newton: NewtonParams { mode: NewtonMode::Linearized, ..NewtonParams::default() },
/// };
/// assert!(Dirk::backward_euler_with(3, ros).is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImplicitConfig {
    /// Newton iteration and linear-solver choice; default: modified Newton,
    /// dense LU, rtol 1e-10.
    pub newton: NewtonParams,
}

/// A diagonally implicit Runge–Kutta stepper driven by a [`Tableau`]
/// (lecture slides "Backward Euler" and "Trapezoidal Rule": "equation is
/// implicit in yⁿ⁺¹ ... Newton iteration").
///
/// Stage i solves Zᵢ = yₙ + Δt Σ_{j<i} aᵢⱼkⱼ + Δt aᵢᵢ f(tₙ + cᵢΔt, Zᵢ) by
/// Newton (a stage with aᵢᵢ = 0 is explicit), and kᵢ = (Zᵢ − ψᵢ)/(Δt aᵢᵢ) is
/// recovered from the solved stage without another f evaluation (which would
/// amplify the Newton error by the stiffness Δt‖J‖). Then
/// yₙ₊₁ = yₙ + Δt Σ bᵢkᵢ, or yₙ₊₁ = Z_s directly when the method is stiffly
/// accurate (b equals the last row of A).
///
/// Order, R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙 and the A/L-stability flags come from
/// the tableau and its constructor (module table in [`crate::implicit`]).
/// Stage predictor: Zᵢ⁰ = ψᵢ. The workspace (stages, Newton storage, dense
/// LU) is allocated in the constructor; with dense LU a step does not
/// allocate.
///
/// ```
/// use ode::{OdeSystem, Stepper, Method};
/// use ode::implicit::Dirk;
/// struct Stiff;
/// impl OdeSystem for Stiff {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -1e6 * y[0]; }
///     fn is_linear(&self) -> bool { true }
/// }
/// let mut be = Dirk::backward_euler(1);
/// let mut y = [1.0];
/// be.step(&Stiff, 0.0, 1.0, &mut y).unwrap();
/// assert!((y[0] - 1.0 / (1.0 + 1e6)).abs() < 1e-12); // R(z) = 1/(1 − z)
/// ```
#[derive(Debug)]
pub struct Dirk {
    tableau: Tableau,
    props: StabilityProperties,
    n: usize,
    stiffly_accurate: bool,
    newton: Newton,
    /// Stage derivatives, stage-major.
    k: Vec<f64>,
    psi: Vec<f64>,
    z: Vec<f64>,
}

impl Dirk {
    /// A stepper for dimension n from a diagonally implicit tableau with its
    /// claimed stability properties; [`OdeError::InvalidTableau`] if A has
    /// entries above the diagonal, [`OdeError::InvalidOption`] for bad
    /// Newton parameters.
    pub fn new(
        tableau: Tableau,
        props: StabilityProperties,
        n: usize,
        config: ImplicitConfig,
    ) -> Result<Self, OdeError> {
        if !tableau.is_diagonally_implicit() {
            return Err(OdeError::InvalidTableau {
                id: tableau.id().to_string(),
                reason: "A has entries above the diagonal: not a DIRK method".into(),
            });
        }
        let s = tableau.stages();
        let stiffly_accurate = (0..s).all(|j| tableau.a(s - 1, j) == tableau.b()[j]);
        Ok(Dirk {
            newton: Newton::new(n, config.newton)?,
            props,
            n,
            stiffly_accurate,
            k: vec![0.0; s * n],
            psi: vec![0.0; n],
            z: vec![0.0; n],
            tableau,
        })
    }

    /// Build one of the ids of [`super::IDS`].
    pub fn by_id(id: &str, n: usize, config: ImplicitConfig) -> Result<Self, OdeError> {
        let (t, p) = match id {
            "backward_euler" => tableaus::backward_euler(),
            "trapezoidal" => tableaus::trapezoidal(),
            "implicit_midpoint" => tableaus::implicit_midpoint(),
            "sdirk2" => tableaus::sdirk2(),
            "sdirk3" => tableaus::sdirk3(),
            _ => return Err(OdeError::UnknownMethod { id: id.to_string() }),
        };
        Self::new(t, p, n, config)
    }

    /// Backward Euler (slide "Backward Euler"), default configuration.
    /// Order 1, A- and L-stable.
    pub fn backward_euler(n: usize) -> Self {
        Self::backward_euler_with(n, ImplicitConfig::default()).expect("default config is valid")
    }
    /// Backward Euler with a configuration.
    pub fn backward_euler_with(n: usize, config: ImplicitConfig) -> Result<Self, OdeError> {
        Self::by_id("backward_euler", n, config)
    }
    /// Trapezoidal rule (slide "Trapezoidal Rule"), default configuration.
    /// Order 2, A-stable, R(−∞) = −1.
    pub fn trapezoidal(n: usize) -> Self {
        Self::trapezoidal_with(n, ImplicitConfig::default()).expect("default config is valid")
    }
    /// Trapezoidal rule with a configuration.
    pub fn trapezoidal_with(n: usize, config: ImplicitConfig) -> Result<Self, OdeError> {
        Self::by_id("trapezoidal", n, config)
    }
    /// Implicit midpoint rule, default configuration. Order 2, A-stable.
    pub fn implicit_midpoint(n: usize) -> Self {
        Self::by_id("implicit_midpoint", n, ImplicitConfig::default())
            .expect("default config is valid")
    }
    /// Alexander's SDIRK2 (γ = 1 − 1/√2), default configuration. Order 2,
    /// L-stable.
    pub fn sdirk2(n: usize) -> Self {
        Self::by_id("sdirk2", n, ImplicitConfig::default()).expect("default config is valid")
    }
    /// Alexander's SDIRK3 (γ ≈ 0.4358665215), default configuration. Order
    /// 3, L-stable.
    pub fn sdirk3(n: usize) -> Self {
        Self::by_id("sdirk3", n, ImplicitConfig::default()).expect("default config is valid")
    }

    /// The tableau.
    pub fn tableau(&self) -> &Tableau {
        &self.tableau
    }

    /// Name of the linear solver ("dense_lu", "sparse_lu", "cg").
    pub fn linear_solver_name(&self) -> &'static str {
        self.newton.linear_solver_name()
    }

    /// The linear-solver choice.
    pub fn linear_choice(&self) -> LinearChoice {
        self.newton.params().linear
    }
}

impl Method for Dirk {
    fn id(&self) -> &str {
        self.tableau.id()
    }
    fn order(&self) -> u32 {
        self.tableau.order()
    }
    fn is_implicit(&self) -> bool {
        true
    }
    fn stability(&self, z: Complex64) -> Option<Complex64> {
        self.tableau.stability(z)
    }
    fn stability_properties(&self) -> Option<StabilityProperties> {
        Some(self.props)
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for Dirk {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        check_dt(dt)?;
        let n = self.n;
        check_dim("y", n, y.len())?;
        check_dim("system", n, sys.dim())?;
        let mut stats = StepStats::default();
        self.newton.begin_step();
        let s = self.tableau.stages();
        for i in 0..s {
            self.psi.copy_from_slice(y);
            for j in 0..i {
                let a = self.tableau.a(i, j);
                if a != 0.0 {
                    let kj = &self.k[j * n..(j + 1) * n];
                    for (p, kv) in self.psi.iter_mut().zip(kj) {
                        *p += dt * a * kv;
                    }
                }
            }
            let tau = t + self.tableau.c()[i] * dt;
            let aii = self.tableau.a(i, i);
            let ki = &mut self.k[i * n..(i + 1) * n];
            if aii == 0.0 {
                sys.rhs(tau, &self.psi, ki);
                stats.rhs_evals += 1;
                self.z.copy_from_slice(&self.psi);
                continue;
            }
            let c = dt * aii;
            self.z.copy_from_slice(&self.psi);
            self.newton
                .solve(sys, t, tau, c, &self.psi, &mut self.z, &mut stats)?;
            for ((kv, zv), pv) in ki.iter_mut().zip(&self.z).zip(&self.psi) {
                *kv = (zv - pv) / c;
            }
        }
        if self.stiffly_accurate {
            y.copy_from_slice(&self.z);
        } else {
            for (i, &b) in self.tableau.b().iter().enumerate() {
                if b != 0.0 {
                    let ki = &self.k[i * n..(i + 1) * n];
                    for (yv, kv) in y.iter_mut().zip(ki) {
                        *yv += dt * b * kv;
                    }
                }
            }
        }
        check_finite(t + dt, y)?;
        Ok(stats)
    }

    fn reset(&mut self) {
        self.newton.reset();
    }
}
