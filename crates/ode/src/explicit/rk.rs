use std::sync::{Arc, OnceLock};

use super::kernels::{SMALL, accumulate_checked, combine, combine_checked, dt_ok, zeroed};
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
    coef: Arc<ExplicitCoefficients>,
    n: usize,
    /// Stage derivatives, stage-major: k[i*n .. (i+1)*n].
    k: Vec<f64>,
    /// Stage arguments; two of them alternate on the fused path (the hook
    /// reads one while writing the next).
    stage: Vec<f64>,
    stage2: Vec<f64>,
}

/// What an [`ExplicitRk`] needs of its tableau, computed once and shared by
/// every stepper built from it (a catalog solve clones an `Arc` instead of
/// a tableau).
#[derive(Debug, Clone)]
pub(crate) struct ExplicitCoefficients {
    tableau: Tableau,
    /// Non-zero entries of each row of A, so sparse tableaus (SSP, RK4) skip
    /// the zeros instead of streaming extra arrays through memory.
    rows: Vec<Vec<(usize, f64)>>,
    weights: Vec<(usize, f64)>,
    /// Set when the tableau is one the fixed-size kernels know.
    known: Option<Known>,
    /// Every stage's argument is yₙ + Δt aᵢ,ᵢ₋₁ kᵢ₋₁ (one subdiagonal
    /// entry per row: forward Euler, Heun, RK4, the midpoint rule), so it
    /// is formed in the same pass that evaluates kᵢ₋₁
    /// ([`OdeSystem::rhs_axpy`]).
    chain: bool,
}

impl ExplicitCoefficients {
    /// Validate explicitness and precompute the sparse rows.
    pub(crate) fn new(tableau: Tableau) -> Result<Arc<Self>, OdeError> {
        if !tableau.is_explicit() {
            return Err(OdeError::InvalidTableau {
                id: tableau.id().to_string(),
                reason: "A is not strictly lower triangular: the method is implicit".into(),
            });
        }
        let (rows, weights) = (tableau.lower_nonzeros(), tableau.nonzero_weights());
        let chain = rows
            .iter()
            .enumerate()
            .skip(1)
            .all(|(i, r)| r.len() == 1 && r[0].0 == i - 1);
        Ok(Arc::new(ExplicitCoefficients {
            known: Known::of(&tableau),
            rows,
            weights,
            chain,
            tableau,
        }))
    }

    /// The tableau.
    pub(crate) fn tableau(&self) -> &Tableau {
        &self.tableau
    }
}

/// The built-in tableaus' coefficients, computed once per process.
fn shared(
    cell: &'static OnceLock<Arc<ExplicitCoefficients>>,
    t: fn() -> Tableau,
) -> Arc<ExplicitCoefficients> {
    cell.get_or_init(|| ExplicitCoefficients::new(t()).expect("built-in tableaus are explicit"))
        .clone()
}

impl ExplicitRk {
    /// A stepper for a system of dimension `n` from an explicit tableau;
    /// [`OdeError::InvalidTableau`] if A is not strictly lower triangular.
    pub fn new(tableau: Tableau, n: usize) -> Result<Self, OdeError> {
        Ok(Self::from_coefficients(
            ExplicitCoefficients::new(tableau)?,
            n,
        ))
    }

    pub(crate) fn from_coefficients(coef: Arc<ExplicitCoefficients>, n: usize) -> Self {
        let mut st = Self::for_step_into(coef, n);
        if st.stage.len() != n {
            st.stage = zeroed(n);
        }
        st
    }

    /// A stepper that a driver moves only by [`Stepper::step_into`]
    /// (`solve`'s fixed-step path): forward Euler on a large state then
    /// holds no buffer at all, where the in-place [`Stepper::step`] needs
    /// a copy of y to read. A large calloc is not free: from a recycled
    /// heap it is a memset, so a 10⁶-state solve carried an extra 8 MB
    /// pass and its page faults (3911 against 3878 faults per solve).
    /// `step` on it still works: it sizes the copy on first use.
    pub(crate) fn for_step_into(coef: Arc<ExplicitCoefficients>, n: usize) -> Self {
        let s = coef.tableau.stages();
        let m2 = if coef.chain && s >= 3 && n > SMALL {
            n
        } else {
            0
        };
        // Forward Euler on a large state never stores f (one fused pass).
        let euler = coef.chain && s == 1 && n > SMALL;
        ExplicitRk {
            n,
            k: zeroed(if euler { 0 } else { s * n }),
            stage: zeroed(if euler { 0 } else { n }),
            stage2: zeroed(m2),
            coef,
        }
    }

    /// Forward Euler, yₙ₊₁ = yₙ + Δt f(tₙ, yₙ) (slide "Time discretization").
    /// Order 1; stable for |1 + z| ≤ 1, i.e. Δt < 2/|λ| for real λ < 0.
    pub fn forward_euler(n: usize) -> Self {
        static C: OnceLock<Arc<ExplicitCoefficients>> = OnceLock::new();
        Self::from_coefficients(shared(&C, known::forward_euler), n)
    }

    /// SSP RK2 in tableau form (Heun). Order 2; R(z) = 1 + z + z²/2.
    pub fn ssp_rk2_tableau(n: usize) -> Self {
        static C: OnceLock<Arc<ExplicitCoefficients>> = OnceLock::new();
        Self::from_coefficients(shared(&C, known::ssp_rk2), n)
    }

    /// SSP RK3 in tableau form (Shu–Osher). Order 3.
    pub fn ssp_rk3_tableau(n: usize) -> Self {
        static C: OnceLock<Arc<ExplicitCoefficients>> = OnceLock::new();
        Self::from_coefficients(shared(&C, known::ssp_rk3), n)
    }

    /// Classic RK4. Order 4; real-axis boundary ≈ −2.785, imaginary-axis
    /// limit 2√2.
    pub fn rk4(n: usize) -> Self {
        static C: OnceLock<Arc<ExplicitCoefficients>> = OnceLock::new();
        Self::from_coefficients(shared(&C, known::rk4), n)
    }

    /// The tableau this stepper runs.
    pub fn tableau(&self) -> &Tableau {
        &self.coef.tableau
    }

    /// Stage derivative kᵢ from the last step (used by dense output and
    /// embedded error estimates). Empty for a one-stage chain tableau
    /// (forward Euler) on a state longer than 32, whose step is one fused
    /// pass that never stores f, and for i ≥ the stage count.
    pub fn stage_derivative(&self, i: usize) -> &[f64] {
        self.k.get(i * self.n..(i + 1) * self.n).unwrap_or(&[])
    }
}

crate::explicit::explicit_tableau_method!(ExplicitRk, coef.tableau);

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
                match (self.coef.known?, self.n) {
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
        self.check(sys, dt, y.len())?;
        let finite = match self.fixed_step(sys, t, dt, y) {
            Some(finite) => finite,
            None if self.euler_chain() => {
                // Forward Euler in place: the fused pass cannot read y
                // while writing it (a stencil reads neighbours), so it
                // reads a copy: a memcpy and one fused pass instead of
                // the f pass and the update pass.
                if self.stage.len() != y.len() {
                    // Only a `for_step_into` stepper gets here: never on
                    // a driver's path.
                    self.stage = zeroed(y.len());
                }
                self.stage.copy_from_slice(y);
                let b = self.coef.weights.first().map_or(0.0, |w| w.1);
                sys.rhs_axpy(t, &self.stage, &self.stage, dt * b, y, None)
            }
            None => self.generic_step(sys, t, dt, y),
        };
        if !finite {
            check_finite(t + dt, y)?;
        }
        Ok(self.stats())
    }

    /// The state moves from `y` to `y_new` without a copy, and a chain
    /// tableau's stage arguments (forward Euler's yₙ₊₁ itself) are written
    /// in the pass that evaluates f (see [`OdeSystem::rhs_axpy`]); the
    /// result is bitwise that of [`Stepper::step`].
    #[inline]
    fn step_into(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        self.check(sys, dt, y.len())?;
        check_dim("y_new", self.n, y_new.len())?;
        let coef = &*self.coef;
        let finite = if self.n <= SMALL && coef.known.is_some() {
            y_new.copy_from_slice(y);
            match self.fixed_step(sys, t, dt, y_new) {
                Some(finite) => finite,
                None => self.generic_step(sys, t, dt, y_new),
            }
        } else if self.euler_chain() {
            // Forward Euler: y_new = y + Δt b₁ f(t, y) and its finiteness
            // in one pass, f never stored.
            let b = coef.weights.first().map_or(0.0, |w| w.1);
            sys.rhs_axpy(t, y, y, dt * b, y_new, None)
        } else {
            self.stages(sys, t, dt, y);
            combine_checked(y_new, y, &self.coef.weights, &self.k, dt)
        };
        if !finite {
            check_finite(t + dt, y_new)?;
        }
        Ok(self.stats())
    }
}

impl ExplicitRk {
    #[inline(always)]
    fn check<S: OdeSystem + ?Sized>(&self, sys: &S, dt: f64, len: usize) -> Result<(), OdeError> {
        if !dt_ok(dt) {
            check_dt(dt)?;
        }
        check_dim("y", self.n, len)?;
        check_dim("system", self.n, sys.dim())
    }

    /// A one-stage chain tableau (forward Euler) on a large state: the
    /// whole step is one [`OdeSystem::rhs_axpy`], and f is not stored
    /// ([`ExplicitRk::stage_derivative`] is not kept).
    #[inline(always)]
    fn euler_chain(&self) -> bool {
        self.coef.chain && self.coef.tableau.stages() == 1 && self.n > SMALL
    }

    #[inline(always)]
    fn stats(&self) -> StepStats {
        StepStats {
            rhs_evals: self.coef.tableau.stages() as u64,
            ..StepStats::default()
        }
    }

    /// Any tableau and dimension, in place: [`Self::stages`], then
    /// y += Δt Σ bᵢkᵢ with the finiteness check in the same pass.
    fn generic_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &mut [f64],
    ) -> bool {
        self.stages(sys, t, dt, y);
        accumulate_checked(y, &self.coef.weights, &self.k, dt)
    }

    /// Any tableau and dimension: the stage derivatives into `self.k`
    /// from y (unchanged). Chain tableaus on large states form each stage
    /// argument in the pass that evaluates the previous stage; others
    /// combine the argument in a pass of its own (fused kernels).
    fn stages<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, y: &[f64]) {
        let n = self.n;
        let coef = &*self.coef;
        let s = coef.tableau.stages();
        let c = coef.tableau.c();
        if coef.chain && s >= 2 && n > SMALL {
            let (mut cur, mut next) = (&mut self.stage, &mut self.stage2);
            for (i, &ci) in c.iter().enumerate().take(s - 1) {
                let a = dt * coef.rows[i + 1][0].1;
                let ki = &mut self.k[i * n..(i + 1) * n];
                // A stage argument's finiteness is not needed: the final
                // update's check sees any non-finite stage.
                if i == 0 {
                    sys.rhs_axpy(t, y, y, a, cur, Some(ki));
                } else {
                    sys.rhs_axpy(t + ci * dt, cur, y, a, next, Some(ki));
                    std::mem::swap(&mut cur, &mut next);
                }
            }
            sys.rhs(t + c[s - 1] * dt, cur, &mut self.k[(s - 1) * n..s * n]);
            return;
        }
        for (i, &ci) in c.iter().enumerate().take(s) {
            let (done, rest) = self.k.split_at_mut(i * n);
            let ki = &mut rest[..n];
            let row = &coef.rows[i];
            if row.is_empty() {
                sys.rhs(t + ci * dt, y, ki);
                continue;
            }
            combine(&mut self.stage, Some(y), row, done, dt);
            sys.rhs(t + ci * dt, &self.stage, ki);
        }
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

    /// The driver's stepper holds no copy buffer for forward Euler on a
    /// large state, moves it bitwise as the public one does, and still
    /// steps in place when asked (sizing the copy then).
    #[test]
    fn a_step_into_stepper_steps_like_the_public_one() {
        let n = SMALL + 9;
        let sys = Mixed(n);
        let coef = ExplicitRk::forward_euler(1).coef;
        let mut lean = ExplicitRk::for_step_into(coef.clone(), n);
        assert!(lean.stage.is_empty() && lean.k.is_empty());
        let mut public = ExplicitRk::from_coefficients(coef, n);
        let y: Vec<f64> = (0..n).map(|i| 0.2 + 0.01 * i as f64).collect();
        let (mut a, mut b) = (vec![0.0; n], y.clone());
        Stepper::<Mixed>::step_into(&mut lean, &sys, 0.3, 0.02, &y, &mut a).unwrap();
        Stepper::<Mixed>::step(&mut public, &sys, 0.3, 0.02, &mut b).unwrap();
        assert_eq!(a, b);
        let mut c = y.clone();
        Stepper::<Mixed>::step(&mut lean, &sys, 0.3, 0.02, &mut c).unwrap();
        assert_eq!(c, b);
        assert_eq!(lean.stage.len(), n);
    }
}
