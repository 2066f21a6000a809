//! Nonlinear test problems: a manufactured non-autonomous problem with an
//! exact solution, Van der Pol, Lorenz, Kepler and Robertson.

use super::{Invariant, Problem};
use crate::OdeSystem;

/// A smooth non-autonomous nonlinear problem with a manufactured exact
/// solution:
///
/// y' = −y² + g(t),  g(t) = y_e'(t) + y_e(t)²,  y_e(t) = 1 + ½ sin 2t,
///
/// so g(t) = cos 2t + (1 + ½ sin 2t)² and y = y_e exactly, with y(0) = 1.
/// The forcing varies as fast as the solution, so a method that evaluates
/// f at wrong stage times loses order here (on an autonomous problem such
/// as y' = −y the stage times never enter). ∂f/∂y = −2y ∈ [−3, −1]: mildly
/// contractive, non-stiff. Name `riccati_manufactured`, span [0, 3].
///
/// ```
/// use ode::{OdeSystem, problems::{Problem, RiccatiManufactured}};
/// let p = RiccatiManufactured;
/// let (mut y, mut f) = ([0.0], [0.0]);
/// p.exact(0.0, &mut y);
/// p.rhs(0.0, &y, &mut f);
/// assert!((f[0] - 1.0).abs() < 1e-15); // y_e'(0) = cos 0 = 1
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RiccatiManufactured;

impl RiccatiManufactured {
    /// The manufactured solution y_e(t) = 1 + ½ sin 2t.
    pub fn solution(t: f64) -> f64 {
        1.0 + 0.5 * (2.0 * t).sin()
    }
    /// The forcing g(t) = cos 2t + y_e(t)².
    pub fn forcing(t: f64) -> f64 {
        let ye = Self::solution(t);
        (2.0 * t).cos() + ye * ye
    }
}

impl OdeSystem for RiccatiManufactured {
    #[inline]
    fn dim(&self) -> usize {
        1
    }
    #[inline]
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -y[0] * y[0] + Self::forcing(t);
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = -2.0 * y[0];
        true
    }
    fn jvp(&self, _t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        out[0] = -2.0 * y[0] * v[0];
        true
    }
}

impl Problem for RiccatiManufactured {
    fn name(&self) -> &str {
        "riccati_manufactured"
    }
    fn y0(&self) -> Vec<f64> {
        vec![Self::solution(0.0)]
    }
    fn t1(&self) -> f64 {
        3.0
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        out[0] = Self::solution(t);
        true
    }
}

/// Van der Pol oscillator in its unscaled form (Hairer–Nørsett–Wanner I,
/// §I.16):
///
/// y₁' = y₂,  y₂' = μ(1 − y₁²)y₂ − y₁,
///
/// with y(0) = (2, 0). Scaling: time is *not* rescaled (Hairer–Wanner II
/// §IV.1 uses t ↦ t/μ and ε = 1/μ², which turns the period ≈ (3 − 2 ln 2)μ
/// for large μ into O(1)); here the limit cycle has period ≈ 6.663 at μ = 1
/// and ≈ (3 − 2 ln 2)μ ≈ 1.614μ for large μ, and the default span
/// [0, max(20, 2·(3 − 2 ln 2)μ)] covers about two periods. Along the slow
/// branches ∂f₂/∂y₂ = μ(1 − y₁²) ≈ −3μ: stiff for μ ≥ 100. No closed-form
/// solution. Name `van_der_pol` unless renamed with [`named`](Self::named).
#[derive(Debug, Clone, PartialEq)]
pub struct VanDerPol {
    /// The nonlinearity/damping parameter μ ≥ 0.
    pub mu: f64,
    name: &'static str,
}

impl VanDerPol {
    /// Van der Pol with parameter μ.
    pub fn new(mu: f64) -> Self {
        VanDerPol {
            mu,
            name: "van_der_pol",
        }
    }
    /// The same problem under another stable name (for catalog variants).
    pub fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }
}

impl OdeSystem for VanDerPol {
    #[inline]
    fn dim(&self) -> usize {
        2
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = 0.0;
        j[1] = -2.0 * self.mu * y[0] * y[1] - 1.0;
        j[2] = 1.0;
        j[3] = self.mu * (1.0 - y[0] * y[0]);
        true
    }
    fn jvp(&self, _t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        out[0] = v[1];
        out[1] = (-2.0 * self.mu * y[0] * y[1] - 1.0) * v[0] + self.mu * (1.0 - y[0] * y[0]) * v[1];
        true
    }
}

impl Problem for VanDerPol {
    fn name(&self) -> &str {
        self.name
    }
    fn y0(&self) -> Vec<f64> {
        vec![2.0, 0.0]
    }
    fn t1(&self) -> f64 {
        (2.0 * (3.0 - 2.0 * std::f64::consts::LN_2) * self.mu).max(20.0)
    }
    fn is_stiff(&self) -> bool {
        self.mu >= 100.0
    }
}

/// The Lorenz system (Lorenz 1963; Hairer–Nørsett–Wanner I, §I.16):
///
/// x' = σ(y − x),  y' = x(ρ − z) − y,  z' = xy − βz,
///
/// with the classical σ = 10, ρ = 28, β = 8/3 (chaotic), y(0) = (1, 1, 1).
/// No closed form; nearby trajectories separate at the leading Lyapunov
/// exponent ≈ 0.9, so pointwise accuracy is lost after t ≈ 30 in double
/// precision. Name `lorenz`, span [0, 20].
#[derive(Debug, Clone, PartialEq)]
pub struct Lorenz {
    /// σ (Prandtl number).
    pub sigma: f64,
    /// ρ (Rayleigh number).
    pub rho: f64,
    /// β (geometric factor).
    pub beta: f64,
}

impl Lorenz {
    /// σ = 10, ρ = 28, β = 8/3.
    pub fn standard() -> Self {
        Lorenz {
            sigma: 10.0,
            rho: 28.0,
            beta: 8.0 / 3.0,
        }
    }
}

impl OdeSystem for Lorenz {
    #[inline]
    fn dim(&self) -> usize {
        3
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = self.sigma * (y[1] - y[0]);
        d[1] = y[0] * (self.rho - y[2]) - y[1];
        d[2] = y[0] * y[1] - self.beta * y[2];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        // Column-major: column 0 = ∂f/∂x, 1 = ∂f/∂y, 2 = ∂f/∂z.
        j.copy_from_slice(&[
            -self.sigma,
            self.rho - y[2],
            y[1],
            self.sigma,
            -1.0,
            y[0],
            0.0,
            -y[0],
            -self.beta,
        ]);
        true
    }
}

impl Problem for Lorenz {
    fn name(&self) -> &str {
        "lorenz"
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0, 1.0, 1.0]
    }
    fn t1(&self) -> f64 {
        20.0
    }
}

/// The Kepler two-body problem in the plane (Hairer–Lubich–Wanner,
/// *Geometric Numerical Integration*, §I.2), y = (q₁, q₂, p₁, p₂):
///
/// q' = p,  p' = −q/|q|³,  H = ½|p|² − 1/|q|,  L = q₁p₂ − q₂p₁.
///
/// With eccentricity e ∈ [0, 1): q(0) = (1 − e, 0), p(0) = (0,
/// √((1+e)/(1−e))), an ellipse of semi-major axis 1 and period 2π, H = −½
/// and L = √(1 − e²). The exact solution comes from Kepler's equation
/// E − e sin E = t (solved by Newton to round-off): q = (cos E − e,
/// √(1−e²) sin E), p = (−sin E, √(1−e²) cos E)/(1 − e cos E). Invariants
/// `energy` and `angular_momentum`. Name `kepler`, span [0, 10π] (5 orbits).
///
/// ```
/// use ode::problems::{Kepler, Problem};
/// let k = Kepler::new(0.6);
/// let inv = k.invariants(0.0, &k.y0());
/// assert!((inv[0].value + 0.5).abs() < 1e-14);          // H = −1/2
/// assert!((inv[1].value - 0.8).abs() < 1e-14);          // L = √(1 − 0.36)
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Kepler {
    /// Eccentricity e ∈ [0, 1).
    pub eccentricity: f64,
}

impl Kepler {
    /// Orbit of eccentricity e ∈ [0, 1).
    pub fn new(eccentricity: f64) -> Self {
        Kepler { eccentricity }
    }

    /// Eccentric anomaly E solving E − e sin E = M by Newton's method.
    pub fn eccentric_anomaly(&self, mean_anomaly: f64) -> f64 {
        let e = self.eccentricity;
        let two_pi = 2.0 * std::f64::consts::PI;
        // Solve for the reduced anomaly m ∈ [−π, π], then add the orbits back.
        let k = (mean_anomaly / two_pi).round();
        let m = mean_anomaly - k * two_pi;
        // Starting at ±π for high eccentricity keeps Newton from overshooting.
        let mut ea = if e > 0.8 {
            std::f64::consts::PI.copysign(m)
        } else {
            m
        };
        for _ in 0..100 {
            let step = (ea - e * ea.sin() - m) / (1.0 - e * ea.cos());
            ea -= step;
            if step.abs() <= 1e-16 * (1.0 + ea.abs()) {
                break;
            }
        }
        ea + k * two_pi
    }
}

impl OdeSystem for Kepler {
    #[inline]
    fn dim(&self) -> usize {
        4
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        d[0] = y[2];
        d[1] = y[3];
        d[2] = -y[0] / r3;
        d[3] = -y[1] / r3;
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let (q1, q2) = (y[0], y[1]);
        let r2 = q1 * q1 + q2 * q2;
        let r = r2.sqrt();
        let r3 = r2 * r;
        let r5 = r3 * r2;
        // ∂(−q_i/r³)/∂q_j = −δ_ij/r³ + 3 q_i q_j / r⁵.
        let a11 = -1.0 / r3 + 3.0 * q1 * q1 / r5;
        let a12 = 3.0 * q1 * q2 / r5;
        let a22 = -1.0 / r3 + 3.0 * q2 * q2 / r5;
        j.fill(0.0);
        // Column 0 (∂/∂q₁), column 1 (∂/∂q₂).
        j[2] = a11;
        j[3] = a12;
        j[4 + 2] = a12;
        j[4 + 3] = a22;
        // q' = p: ∂q₁'/∂p₁ (row 0, col 2) and ∂q₂'/∂p₂ (row 1, col 3).
        j[8] = 1.0;
        j[12 + 1] = 1.0;
        true
    }
}

impl Problem for Kepler {
    fn name(&self) -> &str {
        "kepler"
    }
    fn y0(&self) -> Vec<f64> {
        let e = self.eccentricity;
        vec![1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()]
    }
    fn t1(&self) -> f64 {
        10.0 * std::f64::consts::PI
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        let e = self.eccentricity;
        let ea = self.eccentric_anomaly(t);
        let (s, c) = ea.sin_cos();
        let w = (1.0 - e * e).sqrt();
        let den = 1.0 - e * c;
        out[0] = c - e;
        out[1] = w * s;
        out[2] = -s / den;
        out[3] = w * c / den;
        true
    }
    fn invariants(&self, _t: f64, y: &[f64]) -> Vec<Invariant> {
        let r = (y[0] * y[0] + y[1] * y[1]).sqrt();
        vec![
            Invariant {
                name: "energy",
                value: 0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / r,
            },
            Invariant {
                name: "angular_momentum",
                value: y[0] * y[3] - y[1] * y[2],
            },
        ]
    }
}

/// Robertson's chemical kinetics (Robertson 1966; Hairer–Wanner II,
/// §IV.1, eq. (1.3)):
///
/// y₁' = −k₁y₁ + k₃y₂y₃,  y₂' = k₁y₁ − k₃y₂y₃ − k₂y₂²,  y₃' = k₂y₂²,
///
/// k₁ = 0.04, k₂ = 3·10⁷, k₃ = 10⁴, y(0) = (1, 0, 0). Very stiff (Jacobian
/// eigenvalues down to ≈ −10⁴ after the initial transient); no closed form.
/// Invariant: total `mass` y₁ + y₂ + y₃ = 1, which every Runge–Kutta method
/// preserves (it is linear). Name `robertson`, span [0, 40].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Robertson;

impl Robertson {
    /// k₁.
    pub const K1: f64 = 0.04;
    /// k₂.
    pub const K2: f64 = 3.0e7;
    /// k₃.
    pub const K3: f64 = 1.0e4;
}

impl OdeSystem for Robertson {
    #[inline]
    fn dim(&self) -> usize {
        3
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let a = Self::K1 * y[0];
        let b = Self::K3 * y[1] * y[2];
        let c = Self::K2 * y[1] * y[1];
        d[0] = -a + b;
        d[1] = a - b - c;
        d[2] = c;
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let (k1, k2, k3) = (Self::K1, Self::K2, Self::K3);
        j.copy_from_slice(&[
            -k1,
            k1,
            0.0,
            k3 * y[2],
            -k3 * y[2] - 2.0 * k2 * y[1],
            2.0 * k2 * y[1],
            k3 * y[1],
            -k3 * y[1],
            0.0,
        ]);
        true
    }
}

impl Problem for Robertson {
    fn name(&self) -> &str {
        "robertson"
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0, 0.0, 0.0]
    }
    fn t1(&self) -> f64 {
        40.0
    }
    fn is_stiff(&self) -> bool {
        true
    }
    fn invariants(&self, _t: f64, y: &[f64]) -> Vec<Invariant> {
        vec![Invariant {
            name: "mass",
            value: y[0] + y[1] + y[2],
        }]
    }
}
