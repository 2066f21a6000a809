use num_complex::Complex64;

use super::kernels::{accumulate_checked, combine};
use crate::error::{check_dim, check_dt, check_finite};
use crate::stepper::{Method, StabilityProperties, StepStats, Stepper};
use crate::tableau::{Tableau, known};
use crate::{OdeError, OdeSystem};

/// A tableau-driven explicit Runge–Kutta stepper.
///
/// kᵢ = f(tₙ + cᵢΔt, yₙ + Δt Σ_{j<i} aᵢⱼ kⱼ),  yₙ₊₁ = yₙ + Δt Σᵢ bᵢ kᵢ.
///
/// Order: the tableau's (verified against the order conditions). Stability:
/// R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙, a polynomial of degree s; no explicit method
/// is A-stable. The stage vectors kᵢ are preallocated; `step` does not
/// allocate.
///
/// ```
/// use ode::{ExplicitRk, OdeSystem, Stepper, Method};
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
/// }
/// let mut rk4 = ExplicitRk::rk4(1);
/// assert_eq!((rk4.id(), rk4.order()), ("rk4", 4));
/// let mut y = [1.0];
/// for n in 0..10 { rk4.step(&Decay, n as f64 * 0.1, 0.1, &mut y).unwrap(); }
/// assert!((y[0] - (-1.0f64).exp()).abs() < 1e-6);
/// ```
#[derive(Debug, Clone)]
pub struct ExplicitRk {
    tableau: Tableau,
    n: usize,
    /// Stage derivatives, stage-major: k[i*n .. (i+1)*n].
    k: Vec<f64>,
    stage: Vec<f64>,
    /// Non-zero entries of each row of A, so sparse tableaus (SSP, RK4) skip
    /// the zeros instead of streaming extra arrays through memory.
    rows: Vec<Vec<(usize, f64)>>,
    weights: Vec<(usize, f64)>,
}

impl ExplicitRk {
    /// A stepper for a system of dimension `n` from an explicit tableau;
    /// [`OdeError::InvalidTableau`] if A is not strictly lower triangular.
    pub fn new(tableau: Tableau, n: usize) -> Result<Self, OdeError> {
        if !tableau.is_explicit() {
            return Err(OdeError::InvalidTableau {
                id: tableau.id().to_string(),
                reason: "A is not strictly lower triangular: the method is implicit".into(),
            });
        }
        let s = tableau.stages();
        let rows = (0..s)
            .map(|i| {
                (0..i)
                    .filter(|&j| tableau.a(i, j) != 0.0)
                    .map(|j| (j, tableau.a(i, j)))
                    .collect()
            })
            .collect();
        let weights = tableau
            .b()
            .iter()
            .enumerate()
            .filter(|(_, b)| **b != 0.0)
            .map(|(i, b)| (i, *b))
            .collect();
        Ok(ExplicitRk {
            n,
            k: vec![0.0; s * n],
            stage: vec![0.0; n],
            rows,
            weights,
            tableau,
        })
    }

    /// Forward Euler, yₙ₊₁ = yₙ + Δt f(tₙ, yₙ) (slide "Time discretization").
    /// Order 1; stable for |1 + z| ≤ 1, i.e. Δt < 2/|λ| for real λ < 0.
    pub fn forward_euler(n: usize) -> Self {
        Self::new(known::forward_euler(), n).expect("explicit")
    }

    /// SSP RK2 in tableau form (Heun). Order 2; R(z) = 1 + z + z²/2.
    pub fn ssp_rk2_tableau(n: usize) -> Self {
        Self::new(known::ssp_rk2(), n).expect("explicit")
    }

    /// SSP RK3 in tableau form (Shu–Osher). Order 3.
    pub fn ssp_rk3_tableau(n: usize) -> Self {
        Self::new(known::ssp_rk3(), n).expect("explicit")
    }

    /// Classic RK4. Order 4; real-axis boundary ≈ −2.785, imaginary-axis
    /// limit 2√2.
    pub fn rk4(n: usize) -> Self {
        Self::new(known::rk4(), n).expect("explicit")
    }

    /// The tableau this stepper runs.
    pub fn tableau(&self) -> &Tableau {
        &self.tableau
    }

    /// Stage derivative kᵢ from the last step (used by dense output and
    /// embedded error estimates).
    pub fn stage_derivative(&self, i: usize) -> &[f64] {
        &self.k[i * self.n..(i + 1) * self.n]
    }
}

impl Method for ExplicitRk {
    fn id(&self) -> &str {
        self.tableau.id()
    }
    fn order(&self) -> u32 {
        self.tableau.order()
    }
    fn is_implicit(&self) -> bool {
        false
    }
    fn stability(&self, z: Complex64) -> Option<Complex64> {
        self.tableau.stability(z)
    }
    fn stability_properties(&self) -> Option<StabilityProperties> {
        Some(StabilityProperties {
            a_stable: false,
            l_stable: false,
        })
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for ExplicitRk {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        check_dt(dt)?;
        let n = self.n;
        check_dim("y", n, y.len())?;
        check_dim("system", n, sys.dim())?;
        let s = self.tableau.stages();
        let c = self.tableau.c();
        for (i, &ci) in c.iter().enumerate().take(s) {
            let (done, rest) = self.k.split_at_mut(i * n);
            let ki = &mut rest[..n];
            let row = &self.rows[i];
            if row.is_empty() {
                sys.rhs(t + ci * dt, y, ki);
                continue;
            }
            combine(&mut self.stage, Some(y), row, done, dt);
            sys.rhs(t + ci * dt, &self.stage, ki);
        }
        if !accumulate_checked(y, &self.weights, &self.k, dt) {
            check_finite(t + dt, y)?;
        }
        Ok(StepStats {
            rhs_evals: s as u64,
            ..StepStats::default()
        })
    }
}
