use super::kernels::{accumulate_checked, combine, dt_ok};
use crate::error::{check_dim, check_dt, check_finite};
use crate::stepper::{StepStats, Stepper};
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
    /// Set when the tableau is one the fixed-size kernels know.
    known: Option<Known>,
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
        let (rows, weights) = (tableau.lower_nonzeros(), tableau.nonzero_weights());
        Ok(ExplicitRk {
            n,
            k: vec![0.0; s * n],
            stage: vec![0.0; n],
            rows,
            weights,
            known: Known::of(&tableau),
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

crate::explicit::explicit_tableau_method!(ExplicitRk);

/// The stored tableaus whose coefficients the fixed-size kernels have as
/// literals, so the unrolled loops fold their zeros and constants away.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Known {
    ForwardEuler,
    SspRk2,
    SspRk3,
    Rk4,
}

/// Coefficients of a [`Known`] tableau at compile time.
trait Coefficients<const ST: usize> {
    const A: [[f64; ST]; ST];
    const B: [f64; ST];
    const C: [f64; ST];
}

struct ForwardEulerC;
impl Coefficients<1> for ForwardEulerC {
    const A: [[f64; 1]; 1] = [[0.0]];
    const B: [f64; 1] = [1.0];
    const C: [f64; 1] = [0.0];
}

struct SspRk2C;
impl Coefficients<2> for SspRk2C {
    const A: [[f64; 2]; 2] = [[0.0, 0.0], [1.0, 0.0]];
    const B: [f64; 2] = [0.5, 0.5];
    const C: [f64; 2] = [0.0, 1.0];
}

struct SspRk3C;
impl Coefficients<3> for SspRk3C {
    const A: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.25, 0.25, 0.0]];
    const B: [f64; 3] = [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0];
    const C: [f64; 3] = [0.0, 1.0, 0.5];
}

struct Rk4C;
impl Coefficients<4> for Rk4C {
    const A: [[f64; 4]; 4] = [
        [0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ];
    const B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
    const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
}

/// `true` if the tableau's coefficients are bitwise those of `K`.
fn matches<K: Coefficients<ST>, const ST: usize>(t: &Tableau) -> bool {
    t.stages() == ST
        && t.b() == K::B
        && t.c() == K::C
        && (0..ST).all(|i| (0..ST).all(|j| t.a(i, j).to_bits() == K::A[i][j].to_bits()))
}

impl Known {
    fn of(t: &Tableau) -> Option<Known> {
        if matches::<ForwardEulerC, 1>(t) {
            Some(Known::ForwardEuler)
        } else if matches::<SspRk2C, 2>(t) {
            Some(Known::SspRk2)
        } else if matches::<SspRk3C, 3>(t) {
            Some(Known::SspRk3)
        } else if matches::<Rk4C, 4>(t) {
            Some(Known::Rk4)
        } else {
            None
        }
    }
}

impl ExplicitRk {
    /// A whole step of a [`Known`] tableau at n ≤ 6 with the stage count,
    /// dimension and coefficients known at compile time: loops unroll,
    /// zero coefficients vanish and the stages live on the stack, written
    /// back to `self.k` for [`ExplicitRk::stage_derivative`]. Returns
    /// `None` if there is no instantiation (the generic path runs), else
    /// whether y ended finite. Terms are added in the generic path's order
    /// with the same coefficients, so the result is bitwise the same.
    ///
    /// Known cost: when the RHS is not inlined (e.g. `Heat1d` at n = 2),
    /// the unrolled combination reads each fresh stage with one vector
    /// load over the RHS's scalar stores, which the store buffer cannot
    /// forward (≈ +12 ns per RK4 step measured). Volatile scalar reads fix
    /// that but cost ≈ 25 % on inlined tiny RHS (Lorenz), so were not kept.
    #[inline]
    fn fixed_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &mut [f64],
    ) -> Option<bool> {
        macro_rules! dispatch {
            ($($known:ident => $c:ty, $st:literal;)*) => {
                match (self.known?, self.n) {
                    $(
                        (Known::$known, 1) => self.kernel::<S, $c, $st, 1>(sys, t, dt, y),
                        (Known::$known, 2) => self.kernel::<S, $c, $st, 2>(sys, t, dt, y),
                        (Known::$known, 3) => self.kernel::<S, $c, $st, 3>(sys, t, dt, y),
                        (Known::$known, 4) => self.kernel::<S, $c, $st, 4>(sys, t, dt, y),
                        (Known::$known, 5) => self.kernel::<S, $c, $st, 5>(sys, t, dt, y),
                        (Known::$known, 6) => self.kernel::<S, $c, $st, 6>(sys, t, dt, y),
                    )*
                    _ => return None,
                }
            };
        }
        Some(dispatch! {
            ForwardEuler => ForwardEulerC, 1;
            SspRk2 => SspRk2C, 2;
            SspRk3 => SspRk3C, 3;
            Rk4 => Rk4C, 4;
        })
    }

    #[inline(never)]
    fn kernel<S, K, const ST: usize, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &mut [f64],
    ) -> bool
    where
        S: OdeSystem + ?Sized,
        K: Coefficients<ST>,
    {
        let y: &mut [f64; N] = (&mut y[..N]).try_into().expect("length checked by step");
        let y0 = *y;
        // Stages go straight into the stepper's buffer: no copy at the end.
        let (k, _) = self.k.as_chunks_mut::<N>();
        let k: &mut [[f64; N]; ST] = (&mut k[..ST]).try_into().expect("s·n stage buffer");
        for i in 0..ST {
            let mut acc = y0;
            for (kj, &aij) in k[..i].iter().zip(&K::A[i]) {
                if aij != 0.0 {
                    let hw = dt * aij;
                    for m in 0..N {
                        acc[m] += hw * kj[m];
                    }
                }
            }
            sys.rhs(t + K::C[i] * dt, &acc, &mut k[i]);
        }
        let mut y1 = y0;
        for (ki, bi) in k.iter().zip(K::B) {
            if bi != 0.0 {
                let hw = dt * bi;
                for m in 0..N {
                    y1[m] += hw * ki[m];
                }
            }
        }
        *y = y1;
        y1.iter().all(|v| v.is_finite())
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for ExplicitRk {
    #[inline]
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        if !dt_ok(dt) {
            check_dt(dt)?;
        }
        let n = self.n;
        check_dim("y", n, y.len())?;
        check_dim("system", n, sys.dim())?;
        let s = self.tableau.stages();
        let finite = match self.fixed_step(sys, t, dt, y) {
            Some(finite) => finite,
            None => self.generic_step(sys, t, dt, y),
        };
        if !finite {
            check_finite(t + dt, y)?;
        }
        Ok(StepStats {
            rhs_evals: s as u64,
            ..StepStats::default()
        })
    }
}

impl ExplicitRk {
    /// Any tableau and dimension: stage vectors in `self.k`, fused kernels.
    fn generic_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &mut [f64],
    ) -> bool {
        let n = self.n;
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
        accumulate_checked(y, &self.weights, &self.k, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Method;

    /// y' = (−y₁ + sin t, y₀ y₁ − y₂, …): nonlinear and t-dependent, so
    /// every stage node and coupling is exercised.
    struct Mixed(usize);
    impl OdeSystem for Mixed {
        fn dim(&self) -> usize {
            self.0
        }
        fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
            let n = self.0;
            for i in 0..n {
                d[i] = y[(i + 1) % n] * y[i] - y[(i + 2) % n] + t.sin();
            }
        }
    }

    #[test]
    fn fixed_size_kernel_is_bitwise_the_generic_path() {
        let builders: [fn(usize) -> ExplicitRk; 4] = [
            ExplicitRk::forward_euler,
            ExplicitRk::ssp_rk2_tableau,
            ExplicitRk::ssp_rk3_tableau,
            ExplicitRk::rk4,
        ];
        for build in builders {
            for n in 1..=6 {
                let sys = Mixed(n);
                let (mut fast, mut slow) = (build(n), build(n));
                let mut y_fast: Vec<f64> = (0..n).map(|i| 0.3 + 0.1 * i as f64).collect();
                let mut y_slow = y_fast.clone();
                for s in 0..5 {
                    let t = 0.7 + 0.05 * s as f64;
                    assert_eq!(fast.fixed_step(&sys, t, 0.05, &mut y_fast), Some(true));
                    assert!(slow.generic_step(&sys, t, 0.05, &mut y_slow));
                    assert_eq!(y_fast, y_slow, "{} n = {n}", fast.id());
                    assert_eq!(fast.k, slow.k, "{} n = {n}", fast.id());
                }
                // Overflow to ∞ is reported by both paths.
                let mut y_big = vec![1e200; n];
                assert_eq!(fast.fixed_step(&sys, 0.0, 1.0, &mut y_big), Some(false));
            }
        }
        // No instantiation beyond n = 6: the generic path runs.
        let mut big = ExplicitRk::rk4(7);
        assert_eq!(big.fixed_step(&Mixed(7), 0.0, 0.1, &mut [0.1; 7]), None);
    }
}
