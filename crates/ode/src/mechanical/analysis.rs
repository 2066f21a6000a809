//! Linear stability and accuracy of the mechanical schemes on the model
//! problem x'' = −ω²x − 2ζωx' (slides "Newmark Methods"; the lecture's
//! "Forward Euler: Stability" argument carried over to second order).
//!
//! Every scheme here is linear on this problem, so one step is a 2×2
//! amplification matrix A(Ω, ζ) with (xₙ₊₁, vₙ₊₁) = A (xₙ, vₙ), Ω = ωΔt.
//! [`amplification`] obtains A generically, by applying one step of the
//! actual stepper to the unit states (1, 0) and (0, 1) of the oscillator
//! with ω = 1 and Δt = Ω; [`newmark_closed_form`] writes A for Newmark(β, γ)
//! from its formulas, as an independent cross-check. From the eigenvalues
//! λ = ρe^{±iθ}: the spectral radius ρ, the relative period error
//! T̄/T − 1 = Ω√(1 − ζ²)/θ − 1, the numerical damping ratio ξ̄ = −ln ρ/θ
//! (Hilber–Hughes–Taylor's definition λ = e^{Ω̄(−ξ̄ ± i)}), and the
//! algorithmic part ξ̄ − ζ/√(1 − ζ²) (the exact solution's own ξ̄).

use serde::Serialize;

use super::catalog::MechEntry;
use super::systems::DampedOscillator;
use super::{MechStepper, MechanicalSystem};
use crate::OdeError;

/// One step of a scheme on the model problem at Ω = ωΔt and damping ζ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Amplification {
    /// Ω = ωΔt.
    pub omega_dt: f64,
    /// Physical damping ratio ζ.
    pub zeta: f64,
    /// A, row-major: (x₁, v₁) = A (x₀, v₀) with ω = 1.
    pub matrix: [[f64; 2]; 2],
    /// The two eigenvalues as (re, im).
    pub eigenvalues: [(f64, f64); 2],
    /// ρ(A) = max |λ|.
    pub spectral_radius: f64,
    /// T̄/T_d − 1 (T_d the exact damped period); `None` when the
    /// eigenvalues are real (the numerical solution does not oscillate).
    pub relative_period_error: Option<f64>,
    /// ξ̄ = −ln ρ/θ; `None` for real eigenvalues.
    pub damping_ratio: Option<f64>,
    /// ξ̄ − ζ/√(1 − ζ²): damping added (> 0) or removed (< 0) by the scheme.
    pub algorithmic_damping: Option<f64>,
}

impl Amplification {
    /// Eigen-analysis of a given amplification matrix.
    ///
    /// ```
    /// use ode::mechanical::Amplification;
    /// // The exact flow of x'' = −x over Δt = 0.1 is a rotation by 0.1.
    /// let (s, c) = 0.1f64.sin_cos();
    /// let a = Amplification::from_matrix(0.1, 0.0, [[c, s], [-s, c]]);
    /// assert!((a.spectral_radius - 1.0).abs() < 1e-15);
    /// assert!(a.relative_period_error.unwrap().abs() < 1e-13);
    /// ```
    pub fn from_matrix(omega_dt: f64, zeta: f64, m: [[f64; 2]; 2]) -> Self {
        let tr = m[0][0] + m[1][1];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let half = 0.5 * tr;
        let disc = half * half - det;
        let exact_xi = zeta / (1.0 - zeta * zeta).sqrt();
        if disc < 0.0 {
            let im = (-disc).sqrt();
            let rho = det.max(0.0).sqrt();
            let theta = im.atan2(half);
            let xi = -rho.ln() / theta;
            Amplification {
                omega_dt,
                zeta,
                matrix: m,
                eigenvalues: [(half, im), (half, -im)],
                spectral_radius: rho,
                relative_period_error: Some(omega_dt * (1.0 - zeta * zeta).sqrt() / theta - 1.0),
                damping_ratio: Some(xi),
                algorithmic_damping: Some(xi - exact_xi),
            }
        } else {
            let s = disc.sqrt();
            let (l1, l2) = (half + s, half - s);
            Amplification {
                omega_dt,
                zeta,
                matrix: m,
                eigenvalues: [(l1, 0.0), (l2, 0.0)],
                spectral_radius: l1.abs().max(l2.abs()),
                relative_period_error: None,
                damping_ratio: None,
                algorithmic_damping: None,
            }
        }
    }
}

/// A by stepping: one step of `stepper` (reset before each) from (1, 0)
/// and from (0, 1) on x'' = −x − 2ζx' with Δt = Ω.
///
/// ```
/// use ode::mechanical::{Newmark, amplification};
/// let a = amplification(&mut Newmark::average_acceleration(1), 100.0, 0.0).unwrap();
/// assert!((a.spectral_radius - 1.0).abs() < 1e-12); // trapezoidal: |λ| = 1
/// ```
#[allow(clippy::needless_range_loop)] // m[row][col] reads as the matrix it is
pub fn amplification(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
    omega_dt: f64,
    zeta: f64,
) -> Result<Amplification, OdeError> {
    let osc = DampedOscillator::new(1.0, zeta, 1.0);
    let mut m = [[0.0; 2]; 2];
    for col in 0..2 {
        let mut x = [if col == 0 { 1.0 } else { 0.0 }];
        let mut v = [if col == 1 { 1.0 } else { 0.0 }];
        stepper.reset();
        stepper.step(&osc, 0.0, omega_dt, &mut x, &mut v)?;
        m[0][col] = x[0];
        m[1][col] = v[0];
    }
    stepper.reset();
    Ok(Amplification::from_matrix(omega_dt, zeta, m))
}

/// A of Newmark(β, γ) written out from the scheme's formulas (slide
/// "Newmark Methods") with aₙ = −xₙ − 2ζvₙ and
/// aₙ₊₁ = −[xₙ + Ωvₙ + Ω²(½ − β)aₙ + 2ζ(vₙ + Ω(1 − γ)aₙ)] / (1 + 2ζγΩ + βΩ²).
///
/// ```
/// use ode::mechanical::analysis::newmark_closed_form;
/// // Central difference, undamped: trace 2 − Ω², determinant 1.
/// let a = newmark_closed_form(0.0, 0.5, 1.5, 0.0);
/// assert!((a.matrix[0][0] + a.matrix[1][1] - (2.0 - 2.25)).abs() < 1e-14);
/// ```
#[allow(clippy::needless_range_loop)]
pub fn newmark_closed_form(beta: f64, gamma: f64, omega_dt: f64, zeta: f64) -> Amplification {
    let h = omega_dt;
    let mut m = [[0.0; 2]; 2];
    for col in 0..2 {
        let (x, v) = if col == 0 { (1.0, 0.0) } else { (0.0, 1.0) };
        let a0 = -x - 2.0 * zeta * v;
        let xp = x + h * v + h * h * (0.5 - beta) * a0;
        let vp = v + h * (1.0 - gamma) * a0;
        let a1 = -(xp + 2.0 * zeta * vp) / (1.0 + 2.0 * zeta * gamma * h + beta * h * h);
        m[0][col] = xp + beta * h * h * a1;
        m[1][col] = vp + gamma * h * a1;
    }
    Amplification::from_matrix(omega_dt, zeta, m)
}

/// Settings of the critical-Ω search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalSearch {
    /// Smallest Ω sampled. Default 1e-3.
    pub omega_min: f64,
    /// Largest Ω sampled. Default 1e3.
    pub omega_max: f64,
    /// Log-spaced samples in [Ω_min, Ω_max] before bisection. Default 600.
    pub samples: usize,
    /// Unstable means ρ > 1 + `rho_tol` (round-off on |λ| = 1). Default 1e-9.
    pub rho_tol: f64,
    /// Bisection stops at this bracket width. Default 1e-12.
    pub omega_tol: f64,
}

impl Default for CriticalSearch {
    fn default() -> Self {
        CriticalSearch {
            omega_min: 1e-3,
            omega_max: 1e3,
            samples: 600,
            rho_tol: 1e-9,
            omega_tol: 1e-12,
        }
    }
}

/// The critical Ω: the first Ω where ρ(A(Ω, ζ)) exceeds 1, by a log-spaced
/// scan and bisection on the stepped amplification matrix. `None` when
/// ρ ≤ 1 + tol at every sample up to Ω_max (unconditionally stable as far as
/// sampled); `Some(0.0)` when already unstable at Ω_min (no stable range,
/// e.g. the constant-acceleration equations).
///
/// ```
/// use ode::mechanical::{Newmark, critical_omega, analysis::CriticalSearch};
/// let c = critical_omega(&mut Newmark::central_difference(1), 0.0, CriticalSearch::default());
/// assert!((c.unwrap().unwrap() - 2.0).abs() < 1e-9);
/// ```
pub fn critical_omega(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
    zeta: f64,
    search: CriticalSearch,
) -> Result<Option<f64>, OdeError> {
    if !(search.omega_min > 0.0 && search.omega_max > search.omega_min && search.samples >= 2) {
        return Err(OdeError::InvalidOption {
            name: "critical search range",
            value: format!("[{}, {}]", search.omega_min, search.omega_max),
            allowed: "0 < omega_min < omega_max and samples ≥ 2",
        });
    }
    let unstable = |s: &mut dyn MechStepper<dyn MechanicalSystem>, om: f64| {
        // A blown-up step (NaN) at huge Ω counts as unstable, not as an error.
        match amplification(s, om, zeta) {
            Ok(a) => Ok(a.spectral_radius.is_nan() || a.spectral_radius > 1.0 + search.rho_tol),
            Err(OdeError::NonFinite { .. }) => Ok(true),
            Err(e) => Err(e),
        }
    };
    if unstable(stepper, search.omega_min)? {
        return Ok(Some(0.0));
    }
    let ratio = (search.omega_max / search.omega_min).powf(1.0 / (search.samples - 1) as f64);
    let mut lo = search.omega_min;
    for k in 1..search.samples {
        let hi = search.omega_min * ratio.powi(k as i32);
        if unstable(stepper, hi)? {
            let mut hi = hi;
            while hi - lo > search.omega_tol * hi.max(1.0) {
                let mid = 0.5 * (lo + hi);
                if unstable(stepper, mid)? {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Ok(Some(0.5 * (lo + hi)));
        }
        lo = hi;
    }
    Ok(None)
}

/// A scheme's analysis: amplification at each sampled Ω and its critical Ω.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SchemeAnalysis {
    /// Method id.
    pub id: String,
    /// Order the method claims.
    pub order: u32,
    /// Newmark β, where the scheme has one.
    pub beta: Option<f64>,
    /// Newmark γ, where the scheme has one.
    pub gamma: Option<f64>,
    /// Physical damping ratio ζ of the model problem.
    pub zeta: f64,
    /// See [`critical_omega`].
    pub critical_omega: Option<f64>,
    /// A(Ω, ζ) at each requested Ω.
    pub samples: Vec<Amplification>,
}

/// Analyse one catalog scheme at damping ζ over the given Ω values.
///
/// ```
/// use ode::mechanical::{analyse, catalog};
/// let e = catalog().into_iter().find(|e| e.id == "fox_goodwin").unwrap();
/// let a = analyse(&e, 0.0, &[0.1, 1.0]).unwrap();
/// assert!((a.critical_omega.unwrap() - 6f64.sqrt()).abs() < 1e-9);
/// // Fox–Goodwin's period error is fourth order: tiny at Ω = 0.1.
/// assert!(a.samples[0].relative_period_error.unwrap().abs() < 1e-6);
/// ```
pub fn analyse(entry: &MechEntry, zeta: f64, omegas: &[f64]) -> Result<SchemeAnalysis, OdeError> {
    let mut s = (entry.build)(1)?;
    let samples = omegas
        .iter()
        .map(|&om| amplification(s.as_mut(), om, zeta))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SchemeAnalysis {
        id: entry.id.to_string(),
        order: entry.order,
        beta: entry.beta,
        gamma: entry.gamma,
        zeta,
        critical_omega: critical_omega(s.as_mut(), zeta, CriticalSearch::default())?,
        samples,
    })
}
