//! Explicit embedded Runge–Kutta pairs with FSAL and dense output
//! (lecture slides "Runge-Kutta Schemes" and "Time discretization").

use std::sync::{Arc, OnceLock};

use super::tableaus::{
    self, BS3_A, BS3_C, BS3_DENSE, BS3_E, DOP853_A, DOP853_A13, DOP853_BHAT3, DOP853_C, DOP853_D,
    DOP853_E3_FULL, DOP853_E5, DOP853_E5_FULL, DOPRI5_A, DOPRI5_C, DOPRI5_E,
};
use super::tolerance::{LANES, lane_sum};
use super::{AdaptiveStepper, Attempt, ControllerConfig, Tolerances};
use crate::error::{check_dim, check_dt, check_finite};
use crate::explicit::kernels::{all_finite, combine, zeroed};
use crate::stepper::{StepStats, Stepper};
use crate::{OdeError, OdeSystem, Tableau};

/// How the local error is estimated.
#[derive(Debug, Clone)]
enum Estimate {
    /// e = Δt Σ (bᵢ − b̂ᵢ) kᵢ, judged in the weighted RMS norm.
    Embedded(Vec<(usize, f64)>),
    /// DOP853's combination of a 5th- and a 3rd-order estimate (Hairer,
    /// Nørsett & Wanner, *Solving ODEs I*, §II.10, eq. (10.17)):
    /// err = |Δt| · S₅ / sqrt(n (S₅ + 0.01 S₃)), with S_q = Σᵢ (e_q,ᵢ/scᵢ)²
    /// and e_q = Σ (b − b̂_q)ⱼ kⱼ. It behaves like Δt⁸ for small Δt and
    /// stays reliable (the S₃ term) for large Δt.
    Dop853 {
        e5: Vec<(usize, f64)>,
        e3: Vec<(usize, f64)>,
    },
}

/// The continuous extension.
#[derive(Debug, Clone)]
enum Dense {
    /// y(tₙ + θΔt) = yₙ + Δt Σᵢ kᵢ Σₘ Pᵢₘ θᵐ⁺¹ over the stages.
    Poly(Vec<Vec<f64>>),
    /// DOP853's 7th-order interpolant from 3 extra stages.
    Dop853 { rows: Vec<Vec<(usize, f64)>> },
    /// Cubic Hermite on (yₙ, f(tₙ, yₙ), yₙ₊₁, f(tₙ₊₁, yₙ₊₁)); a pair
    /// without FSAL evaluates the last derivative when the dense output is
    /// first needed, and the next step reuses it as its first stage.
    Hermite,
}

/// The built-in pairs, whose coefficients the fixed-size kernels have as
/// compile-time constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Builtin {
    Bs3,
    Dopri5,
    Dop853,
}

/// An embedded pair: a validated explicit tableau with embedded weights b̂,
/// its error estimate and its continuous extension, computed once and
/// shared by every [`EmbeddedRk`] built from it (a solve through the
/// catalog clones an `Arc`, not a tableau).
///
/// Any explicit tableau with embedded weights makes a pair
/// ([`EmbeddedPair::new`]): the error estimate is e = Δt Σ (bᵢ − b̂ᵢ) kᵢ of
/// order min(p, p̂) + 1, and the continuous extension is the cubic Hermite
/// interpolant (order min(p, 3)) unless coefficients of a higher-order one
/// are given ([`EmbeddedPair::with_dense_output`]).
///
/// ```
/// use ode::Tableau;
/// use ode::adaptive::{AdaptiveStepper, EmbeddedPair, EmbeddedRk, Tolerances};
/// // Heun–Euler 2(1): b = (½, ½) of order 2, b̂ = (1, 0) of order 1.
/// let t = Tableau::new("heun_euler", 2, vec![vec![0.0, 0.0], vec![1.0, 0.0]],
///                      vec![0.5, 0.5], vec![0.0, 1.0]).unwrap()
///     .with_embedded(vec![1.0, 0.0], 1).unwrap();
/// let pair = std::sync::Arc::new(EmbeddedPair::new(t).unwrap());
/// let m = EmbeddedRk::from_pair(pair, 2);
/// assert_eq!(AdaptiveStepper::<ode::problems::VanDerPol>::error_order(&m), 2);
/// ```
#[derive(Debug, Clone)]
pub struct EmbeddedPair {
    tableau: Tableau,
    rows: Vec<Vec<(usize, f64)>>,
    weights: Vec<(usize, f64)>,
    fsal: bool,
    estimate: Estimate,
    dense: Dense,
    error_order: u32,
    dense_order: u32,
    /// Exponent m of the automatic initial step's (0.01/max(d₁, d₂))^(1/m).
    initial_step_order: u32,
    /// Stage slots beyond the tableau's (DOP853's dense stages, a
    /// non-FSAL Hermite pair's f(tₙ₊₁, yₙ₊₁)).
    extra_stages: usize,
    controller: ControllerConfig,
    builtin: Option<Builtin>,
}

impl EmbeddedPair {
    /// A pair from an explicit tableau with embedded weights, with the cubic
    /// Hermite continuous extension. Errors: the tableau is not explicit or
    /// has no embedded weights ([`OdeError::InvalidTableau`]).
    pub fn new(tableau: Tableau) -> Result<Self, OdeError> {
        let bad = |reason: &str| OdeError::InvalidTableau {
            id: tableau.id().to_string(),
            reason: reason.into(),
        };
        if !tableau.is_explicit() {
            return Err(bad(
                "A is not strictly lower triangular: an explicit pair is needed",
            ));
        }
        let Some((b_hat, p_hat)) = tableau.embedded() else {
            return Err(bad("no embedded weights b̂ for an error estimate"));
        };
        let diff: Vec<(usize, f64)> = tableau
            .b()
            .iter()
            .zip(b_hat)
            .enumerate()
            .map(|(i, (b, bh))| (i, b - bh))
            .filter(|(_, d)| *d != 0.0)
            .collect();
        let s = tableau.stages();
        let fsal = tableau.c()[s - 1] == 1.0
            && tableau.b()[s - 1] == 0.0
            && (0..s).all(|j| tableau.a(s - 1, j) == tableau.b()[j]);
        let p = tableau.order();
        Ok(EmbeddedPair {
            rows: tableau.lower_nonzeros(),
            weights: tableau.nonzero_weights(),
            fsal,
            estimate: Estimate::Embedded(diff),
            dense: Dense::Hermite,
            error_order: p.min(p_hat) + 1,
            dense_order: p.min(3),
            initial_step_order: p + 1,
            extra_stages: usize::from(!fsal),
            controller: ControllerConfig::default(),
            builtin: None,
            tableau,
        })
    }

    /// Replace the Hermite extension by the polynomial one
    /// y(tₙ + θΔt) = yₙ + Δt Σᵢ kᵢ Σₘ Pᵢₘ θᵐ⁺¹ of the given `order`, with
    /// `coefficients[i] = (Pᵢ₁, Pᵢ₂, …)` for each stage i. Errors
    /// ([`OdeError::InvalidTableau`]): not one row per stage, rows of
    /// different or zero length (degree ≤ 15), non-finite entries, or
    /// Σₘ Pᵢₘ ≠ bᵢ (the interpolant must end on yₙ₊₁).
    pub fn with_dense_output(
        mut self,
        coefficients: Vec<Vec<f64>>,
        order: u32,
    ) -> Result<Self, OdeError> {
        let s = self.tableau.stages();
        let bad = |reason: String| OdeError::InvalidTableau {
            id: self.tableau.id().to_string(),
            reason,
        };
        if coefficients.len() != s {
            return Err(bad(format!(
                "dense output has {} rows, expected one per stage ({s})",
                coefficients.len()
            )));
        }
        let deg = coefficients[0].len();
        if deg == 0 || deg > 15 || coefficients.iter().any(|r| r.len() != deg) {
            return Err(bad(
                "dense-output rows must all have the same length, 1 to 15".into(),
            ));
        }
        for (i, row) in coefficients.iter().enumerate() {
            if row.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "non-finite dense-output coefficient in row {i}"
                )));
            }
            let sum: f64 = row.iter().sum();
            let b = self.tableau.b()[i];
            if (sum - b).abs() > crate::tableau::TABLEAU_TOL * (1.0 + b.abs()) {
                return Err(bad(format!(
                    "dense-output row {i} sums to {sum} but b[{i}] = {b}: the interpolant must end on the step's solution"
                )));
            }
        }
        self.dense = Dense::Poly(coefficients);
        self.dense_order = order;
        if !self.fsal {
            self.extra_stages = 0;
        }
        Ok(self)
    }

    /// The tableau (main weights b, embedded b̂).
    pub fn tableau(&self) -> &Tableau {
        &self.tableau
    }

    /// Bogacki–Shampine 3(2), FSAL, cubic Hermite dense output (`bs3`).
    pub fn bs3() -> Arc<Self> {
        static P: OnceLock<Arc<EmbeddedPair>> = OnceLock::new();
        P.get_or_init(|| {
            let p = BS3_DENSE.iter().map(|r| r.to_vec()).collect();
            let mut pair = EmbeddedPair::new(tableaus::bs3())
                .and_then(|pair| pair.with_dense_output(p, 3))
                .expect("published BS3 coefficients");
            pair.builtin = Some(Builtin::Bs3);
            Arc::new(pair)
        })
        .clone()
    }

    /// Dormand–Prince 5(4), FSAL, Shampine's 4th-order dense output (`dopri5`).
    pub fn dopri5() -> Arc<Self> {
        static P: OnceLock<Arc<EmbeddedPair>> = OnceLock::new();
        P.get_or_init(|| {
            let p = tableaus::DOPRI5_DENSE.iter().map(|r| r.to_vec()).collect();
            let mut pair = EmbeddedPair::new(tableaus::dopri5())
                .and_then(|pair| pair.with_dense_output(p, 4))
                .expect("published DOPRI5 coefficients");
            // Hairer's DOPRI5 calls HINIT with IORD = 5, the exponent of its
            // error estimate, not the book's p + 1 = 6; the peer ode_solvers
            // Dopri5 does the same (powf(1/5)). That first step saves one
            // step on the Lorenz benchmark at tol 1e-6 and 1e-8.
            pair.initial_step_order = 5;
            pair.builtin = Some(Builtin::Dopri5);
            Arc::new(pair)
        })
        .clone()
    }

    /// Dormand–Prince 8(5,3) with DOP853's error estimator and its 7th-order
    /// dense output (`dop853`).
    pub fn dop853() -> Arc<Self> {
        static P: OnceLock<Arc<EmbeddedPair>> = OnceLock::new();
        P.get_or_init(|| {
            let t = tableaus::dop853();
            let e5 = DOP853_E5.to_vec();
            let mut e3: Vec<f64> = t.b()[..12].to_vec();
            for &(j, v) in DOP853_BHAT3 {
                e3[j] -= v;
            }
            let e3 = e3
                .into_iter()
                .enumerate()
                .filter(|(_, v)| *v != 0.0)
                .collect();
            let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); 3];
            for &(i, j, v) in DOP853_A.iter().filter(|e| e.0 >= 13) {
                rows[i - 13].push((j, v));
            }
            let mut pair = EmbeddedPair::new(t).expect("published DOP853 coefficients");
            pair.estimate = Estimate::Dop853 { e5, e3 };
            pair.dense = Dense::Dop853 { rows };
            pair.error_order = 8;
            pair.dense_order = 7;
            pair.extra_stages = 3;
            // DOP853's HINIT gets IORD = 8, but this pair keeps the book's
            // p + 1 = 9: with 8, the loose-tolerance Kepler runs come out more
            // accurate than tolerance-proportional (fitted slope 0.83, outside
            // the 1 ± 0.15 of tests/adaptive_accuracy.rs).
            pair.initial_step_order = 9;
            pair.builtin = Some(Builtin::Dop853);
            Arc::new(pair)
        })
        .clone()
    }
}

/// `self.f::<S, P, ST, N>(args)` for the built-in pair and dimension of
/// `self` among the compiled instantiations (N = 1…6), `$miss` for any
/// other: the fixed-size kernels are chosen once per call by one `match`.
macro_rules! builtin_dispatch {
    ($self:ident . $f:ident $args:tt else $miss:expr) => {
        match ($self.pair.builtin, $self.n) {
            (Some(Builtin::Bs3), 1) => $self.$f::<S, Bs3C, 4, 1> $args,
            (Some(Builtin::Bs3), 2) => $self.$f::<S, Bs3C, 4, 2> $args,
            (Some(Builtin::Bs3), 3) => $self.$f::<S, Bs3C, 4, 3> $args,
            (Some(Builtin::Bs3), 4) => $self.$f::<S, Bs3C, 4, 4> $args,
            (Some(Builtin::Bs3), 5) => $self.$f::<S, Bs3C, 4, 5> $args,
            (Some(Builtin::Bs3), 6) => $self.$f::<S, Bs3C, 4, 6> $args,
            (Some(Builtin::Dopri5), 1) => $self.$f::<S, Dopri5C, 7, 1> $args,
            (Some(Builtin::Dopri5), 2) => $self.$f::<S, Dopri5C, 7, 2> $args,
            (Some(Builtin::Dopri5), 3) => $self.$f::<S, Dopri5C, 7, 3> $args,
            (Some(Builtin::Dopri5), 4) => $self.$f::<S, Dopri5C, 7, 4> $args,
            (Some(Builtin::Dopri5), 5) => $self.$f::<S, Dopri5C, 7, 5> $args,
            (Some(Builtin::Dopri5), 6) => $self.$f::<S, Dopri5C, 7, 6> $args,
            (Some(Builtin::Dop853), 1) => $self.$f::<S, Dop853C, 13, 1> $args,
            (Some(Builtin::Dop853), 2) => $self.$f::<S, Dop853C, 13, 2> $args,
            (Some(Builtin::Dop853), 3) => $self.$f::<S, Dop853C, 13, 3> $args,
            (Some(Builtin::Dop853), 4) => $self.$f::<S, Dop853C, 13, 4> $args,
            (Some(Builtin::Dop853), 5) => $self.$f::<S, Dop853C, 13, 5> $args,
            (Some(Builtin::Dop853), 6) => $self.$f::<S, Dop853C, 13, 6> $args,
            _ => $miss,
        }
    };
}

/// Coefficients of a built-in FSAL pair at compile time: with them as
/// constants the unrolled stage loops drop the zero entries of A (a third
/// of DOP853's) and fold the products, and small systems pay for the
/// arithmetic rather than for loads of coefficients.
trait PairConsts<const ST: usize> {
    const A: [[f64; ST]; ST];
    const C: [f64; ST];
    /// b − b̂ (bs3, dopri5) or DOP853's e₅.
    const E: [f64; ST];
    /// DOP853's e₃ (zeros for the others).
    const E3: [f64; ST];
    /// DOP853's combined estimate instead of the embedded one.
    const DOP853: bool;
}

struct Bs3C;
impl PairConsts<4> for Bs3C {
    const A: [[f64; 4]; 4] = BS3_A;
    const C: [f64; 4] = BS3_C;
    const E: [f64; 4] = BS3_E;
    const E3: [f64; 4] = [0.0; 4];
    const DOP853: bool = false;
}

struct Dopri5C;
impl PairConsts<7> for Dopri5C {
    const A: [[f64; 7]; 7] = DOPRI5_A;
    const C: [f64; 7] = DOPRI5_C;
    const E: [f64; 7] = DOPRI5_E;
    const E3: [f64; 7] = [0.0; 7];
    const DOP853: bool = false;
}

struct Dop853C;
impl PairConsts<13> for Dop853C {
    const A: [[f64; 13]; 13] = DOP853_A13;
    const C: [f64; 13] = {
        let mut c = [0.0; 13];
        let mut i = 0;
        while i < 13 {
            c[i] = DOP853_C[i];
            i += 1;
        }
        c
    };
    const E: [f64; 13] = DOP853_E5_FULL;
    const E3: [f64; 13] = DOP853_E3_FULL;
    const DOP853: bool = true;
}

/// An explicit embedded Runge–Kutta pair: `bs3`, `dopri5`, `dop853`, or
/// any [`EmbeddedPair`].
///
/// Stages kᵢ = f(tₙ + cᵢΔt, yₙ + Δt Σⱼ aᵢⱼkⱼ); the step
/// yₙ₊₁ = yₙ + Δt Σ bᵢkᵢ is of order p and the embedded
/// ŷₙ₊₁ = yₙ + Δt Σ b̂ᵢkᵢ of order p̂ < p; their difference estimates the
/// error of ŷ, and the step continues with y (local extrapolation). When
/// the last stage is f(tₙ₊₁, yₙ₊₁) (FSAL) it is reused as the next step's
/// first stage, so an accepted step costs s − 1 evaluations. Stability: R(z)
/// of b, a polynomial; not A-stable.
///
/// | id | p(p̂) | stages | evals/step | dense order |
/// |----|------|--------|------------|-------------|
/// | `bs3` | 3(2) | 4 | 3 | 3 (Hermite) |
/// | `dopri5` | 5(4) | 7 | 6 | 4 (Shampine) |
/// | `dop853` | 8(5,3) | 13 | 12 | 7 (+3 evals when used) |
///
/// The workspace (stages and states) is one block allocated in the
/// constructor; the coefficients are shared.
///
/// ```
/// use ode::adaptive::{AdaptiveStepper, EmbeddedRk, Tolerances};
/// use ode::{Method, OdeSystem};
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0]; }
/// }
/// let mut m = EmbeddedRk::dopri5(1);
/// let tol = Tolerances::new(1e-8, 1e-10, 1).unwrap();
/// let mut y1 = [0.0];
/// let a = AdaptiveStepper::<Decay>::attempt(&mut m, &Decay, 0.0, 0.1, &[1.0], &mut y1, &tol).unwrap();
/// assert!(a.err < 1.0 && (y1[0] - (-0.1f64).exp()).abs() < 1e-9);
/// ```
#[derive(Debug, Clone)]
pub struct EmbeddedRk {
    pair: Arc<EmbeddedPair>,
    n: usize,
    /// [k (stage-major, (s + extra)·n) | stage n | y₀ n | y₁ n | poly 7n].
    buf: Vec<f64>,
    /// Start t₀ of the current step; k₀ = f(t₀, y₀) when `k0_valid`.
    t0: f64,
    k0_valid: bool,
    /// Size and end of the last step, y₁ its solution.
    h: f64,
    t1: f64,
    accepted_pending: bool,
    dense_ready: bool,
    /// A non-FSAL Hermite pair evaluated f(t₁, y₁) into the extra slot.
    f1_ready: bool,
}

/// Mutable views of the workspace block.
struct Parts<'a> {
    k: &'a mut [f64],
    stage: &'a mut [f64],
    y0: &'a mut [f64],
    y1: &'a mut [f64],
    poly: &'a mut [f64],
}

/// The workspace block cut into its parts (`kl` = length of the stages).
#[inline(always)]
fn split(buf: &mut [f64], n: usize, kl: usize) -> Parts<'_> {
    let (k, rest) = buf.split_at_mut(kl);
    let (stage, rest) = rest.split_at_mut(n);
    let (y0, rest) = rest.split_at_mut(n);
    let (y1, poly) = rest.split_at_mut(n);
    Parts {
        k,
        stage,
        y0,
        y1,
        poly,
    }
}

impl EmbeddedRk {
    /// A stepper for dimension `n` from an explicit tableau with embedded
    /// weights (Hermite dense output, see [`EmbeddedPair::new`]): the
    /// public way to run one's own pair adaptively.
    pub fn new(tableau: Tableau, n: usize) -> Result<Self, OdeError> {
        Ok(Self::from_pair(Arc::new(EmbeddedPair::new(tableau)?), n))
    }

    /// A stepper for dimension `n` running `pair`.
    pub fn from_pair(pair: Arc<EmbeddedPair>, n: usize) -> Self {
        Self::from_shared(pair, n)
    }

    pub(crate) fn from_shared(pair: Arc<EmbeddedPair>, n: usize) -> Self {
        let s = pair.tableau.stages() + pair.extra_stages;
        let poly = if matches!(pair.dense, Dense::Dop853 { .. }) {
            7
        } else {
            0
        };
        EmbeddedRk {
            buf: zeroed((s + 3 + poly) * n),
            pair,
            n,
            t0: f64::NAN,
            k0_valid: false,
            h: 0.0,
            t1: f64::NAN,
            accepted_pending: false,
            dense_ready: false,
            f1_ready: false,
        }
    }

    /// Bogacki–Shampine 3(2), FSAL, cubic Hermite dense output (`bs3`).
    pub fn bs3(n: usize) -> Self {
        Self::from_shared(EmbeddedPair::bs3(), n)
    }

    /// Dormand–Prince 5(4), FSAL, Shampine's 4th-order dense output (`dopri5`).
    pub fn dopri5(n: usize) -> Self {
        Self::from_shared(EmbeddedPair::dopri5(), n)
    }

    /// Dormand–Prince 8(5,3) with DOP853's error estimator and its 7th-order
    /// dense output (`dop853`).
    pub fn dop853(n: usize) -> Self {
        Self::from_shared(EmbeddedPair::dop853(), n)
    }

    /// The tableau (main weights b, embedded b̂).
    pub fn tableau(&self) -> &Tableau {
        &self.pair.tableau
    }

    /// The pair this stepper runs.
    pub fn pair(&self) -> &Arc<EmbeddedPair> {
        &self.pair
    }

    /// `true` if the last stage is f(tₙ₊₁, yₙ₊₁) and is reused.
    pub fn is_fsal(&self) -> bool {
        self.pair.fsal
    }

    #[inline(always)]
    fn k_len(&self) -> usize {
        (self.pair.tableau.stages() + self.pair.extra_stages) * self.n
    }

    #[inline(always)]
    fn parts(&mut self) -> Parts<'_> {
        let kl = self.k_len();
        split(&mut self.buf, self.n, kl)
    }

    #[inline(always)]
    fn y0(&self) -> &[f64] {
        let o = self.k_len() + self.n;
        &self.buf[o..o + self.n]
    }

    #[inline(always)]
    fn y1(&self) -> &[f64] {
        let o = self.k_len() + 2 * self.n;
        &self.buf[o..o + self.n]
    }

    /// Decide whether the first stage of a step from (t, y) is already in
    /// k₀ (FSAL after an accepted step, the Hermite f₁ of a non-FSAL pair,
    /// or the same start as a rejected attempt), and move it there.
    #[inline(always)]
    fn reuse_first_stage(&mut self, t: f64, y: &[f64]) -> bool {
        let n = self.n;
        let s = self.pair.tableau.stages();
        let (fsal, f1_ready) = (self.pair.fsal, self.f1_ready);
        if self.accepted_pending {
            self.accepted_pending = false;
            self.k0_valid = false;
            self.f1_ready = false;
            if !(t == self.t1 && y == self.y1()) {
                return false;
            }
            let src = if fsal {
                s - 1
            } else if f1_ready {
                s
            } else {
                return false;
            };
            let p = self.parts();
            let (first, rest) = p.k.split_at_mut(src * n);
            copy_small(&mut first[..n], &rest[..n]);
            copy_small(p.y0, y);
            self.t0 = t;
            self.k0_valid = true;
            true
        } else {
            self.k0_valid && t == self.t0 && y == self.y0()
        }
    }

    /// Compute all stages of a step from (t, y) of size dt into k and the
    /// solution into y₁; returns the RHS evaluations made.
    fn stages<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, y: &[f64]) -> u64 {
        let n = self.n;
        let mut evals = 0;
        if !self.reuse_first_stage(t, y) {
            let p = self.parts();
            copy_small(p.y0, y);
            sys.rhs(t, y, &mut p.k[..n]);
            self.t0 = t;
            evals += 1;
            self.k0_valid = true;
        }
        let s = self.pair.tableau.stages();
        if !self.fixed_kernel(sys, t, dt, y) && !self.wide_kernel(sys, t, dt, y) {
            let kl = self.k_len();
            let pair = &*self.pair;
            let c = pair.tableau.c();
            let p = split(&mut self.buf, n, kl);
            for i in 1..s {
                let last_fsal = pair.fsal && i == s - 1;
                let (done, rest) = p.k.split_at_mut(i * n);
                let target: &mut [f64] = if last_fsal { p.y1 } else { p.stage };
                combine(target, Some(y), &pair.rows[i], done, dt);
                sys.rhs(t + c[i] * dt, target, &mut rest[..n]);
            }
            if !pair.fsal {
                combine(p.y1, Some(y), &pair.weights, p.k, dt);
            }
        }
        evals += s as u64 - 1;
        self.h = dt;
        self.dense_ready = false;
        evals
    }

    /// Stages 2…s of a built-in pair at any dimension with the
    /// coefficients known at compile time: each stage's argument is one
    /// pass over the components with the sum over earlier stages unrolled
    /// and its zero terms gone, which vectorises (the peer's fixed-size
    /// vectors get the same from their type). Bitwise the generic path:
    /// the same products added in the same order. `false` for a pair that
    /// is not built in.
    #[inline]
    fn wide_kernel<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, y: &[f64]) -> bool {
        match self.pair.builtin {
            Some(Builtin::Bs3) => self.wide::<S, Bs3C, 4>(sys, t, dt, y),
            Some(Builtin::Dopri5) => self.wide::<S, Dopri5C, 7>(sys, t, dt, y),
            Some(Builtin::Dop853) => self.wide::<S, Dop853C, 13>(sys, t, dt, y),
            None => return false,
        }
        true
    }

    fn wide<S: OdeSystem + ?Sized, P: PairConsts<ST>, const ST: usize>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
    ) {
        let n = self.n;
        let kl = self.k_len();
        let p = split(&mut self.buf, n, kl);
        macro_rules! stages {
            ($($i:literal)*) => {$(
                if $i < ST {
                    // The FSAL stage's argument is yₙ₊₁.
                    let target: &mut [f64] = if $i == ST - 1 { &mut *p.y1 } else { &mut *p.stage };
                    wide_stage::<S, P, ST, $i>(sys, t, dt, y, p.k, target, n);
                }
            )*};
        }
        stages!(1 2 3 4 5 6 7 8 9 10 11 12);
    }

    /// The error norm of a built-in pair at any dimension, with its weights
    /// at compile time; `None` for other pairs. Bitwise
    /// [`Self::error_norm`].
    #[inline]
    fn wide_norm(&self, tol: &Tolerances) -> Option<f64> {
        Some(match self.pair.builtin? {
            Builtin::Bs3 => self.wide_norm_of::<Bs3C, 4>(tol),
            Builtin::Dopri5 => self.wide_norm_of::<Dopri5C, 7>(tol),
            Builtin::Dop853 => self.wide_norm_of::<Dop853C, 13>(tol),
        })
    }

    fn wide_norm_of<P: PairConsts<ST>, const ST: usize>(&self, tol: &Tolerances) -> f64 {
        let n = self.n;
        if n == 0 {
            return 0.0;
        }
        let k = &self.buf[..ST * n];
        let (y0, y1) = (&self.y0()[..n], &self.y1()[..n]);
        let h = self.h;
        // The scale as one closure, so scalar tolerances are constants of
        // the loop (which then vectorises) and per-component ones a load.
        let (s5, s3) = match tol.as_scalar() {
            Some((rt, at)) => {
                Self::norm_sums::<P, ST>(k, y0, y1, h, |_, a, b| at + rt * a.abs().max(b.abs()))
            }
            None => Self::norm_sums::<P, ST>(k, y0, y1, h, |m, a, b| tol.scale(m, a, b)),
        };
        // S₅ carries Σ y₁·0: not finite iff y₁ or an error term is not.
        if !s5.is_finite() {
            return f64::INFINITY;
        }
        if P::DOP853 {
            dop853_combine(h, n, s5, s3)
        } else {
            (s5 / n as f64).sqrt()
        }
    }

    /// (S₅ + Σ y₁·0, S₃) of [`Self::wide_norm_of`], from the stage
    /// derivatives `k` (stage j at j·n).
    ///
    /// In blocks of `BLOCK` components: first each component's squared
    /// weighted errors into a stack buffer (a loop without a running sum,
    /// so it vectorises), then the buffer summed in `LANES` lanes.
    #[inline(always)]
    fn norm_sums<P: PairConsts<ST>, const ST: usize>(
        k: &[f64],
        y0: &[f64],
        y1: &[f64],
        h: f64,
        scale: impl Fn(usize, f64, f64) -> f64,
    ) -> (f64, f64) {
        let n = y0.len();
        let mut s5 = [0.0; LANES];
        let mut s3 = [0.0; LANES];
        let (mut t5, mut t3) = ([0.0; BLOCK], [0.0; BLOCK]);
        let mut start = 0;
        while start < n {
            let len = BLOCK.min(n - start);
            let k: [&[f64]; ST] = std::array::from_fn(|j| &k[j * n + start..j * n + start + len]);
            let (y0b, y1b) = (&y0[start..start + len], &y1[start..start + len]);
            let (t5b, t3b) = (&mut t5[..len], &mut t3[..len]);
            for i in 0..len {
                let sc = scale(start + i, y0b[i], y1b[i]);
                let (mut a, mut b) = (0.0, 0.0);
                for j in 0..ST {
                    if P::E[j] != 0.0 {
                        a += if P::DOP853 { P::E[j] } else { h * P::E[j] } * k[j][i];
                    }
                    if P::DOP853 && P::E3[j] != 0.0 {
                        b += P::E3[j] * k[j][i];
                    }
                }
                // y₁·0 is +0 for a finite y₁ (the square is ≥ 0, so it is
                // unchanged) and NaN else.
                t5b[i] = (a / sc) * (a / sc) + y1b[i] * 0.0;
                if P::DOP853 {
                    t3b[i] = (b / sc) * (b / sc);
                }
            }
            add_lanes(&mut s5, t5b);
            if P::DOP853 {
                add_lanes(&mut s3, t3b);
            }
            start += len;
        }
        (lane_sum(s5), lane_sum(s3))
    }

    /// Stages 2…s of a built-in pair with the stage count ST and dimension
    /// N known at compile time (n ≤ 6): every loop unrolls and the stage
    /// derivatives stay on the stack until the step is done. Returns
    /// `false` if there is no instantiation; the generic path then runs.
    #[inline]
    fn fixed_kernel<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, y: &[f64]) -> bool {
        builtin_dispatch!(self.kernel(sys, t, dt, y) else return false);
        true
    }

    fn kernel<S: OdeSystem + ?Sized, P: PairConsts<ST>, const ST: usize, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
    ) {
        let p = self.parts();
        let mut k = [[0.0; N]; ST];
        k[0].copy_from_slice(&p.k[..N]);
        let mut y0 = [0.0; N];
        y0.copy_from_slice(&y[..N]);
        let y1 = stage_loop::<S, P, ST, N>(sys, t, dt, &y0, &mut k);
        p.y1[..N].copy_from_slice(&y1);
        for (i, ki) in k.iter().enumerate().skip(1) {
            p.k[i * N..(i + 1) * N].copy_from_slice(ki);
        }
    }

    /// The whole trial step of a built-in pair at n ≤ 6: first-stage reuse,
    /// the stages, the candidate and the error norm in one pass with the
    /// stage derivatives and error vectors on the stack. The arithmetic and
    /// its order are those of the generic path ([`Self::stages`] then
    /// [`Self::error_norm`]) up to the rounding of coefficient products the
    /// compiler folds, so both take the same steps (`tests/adaptive_fused.rs`).
    /// Returns `None` if there is no instantiation, else (‖e‖, RHS evaluations).
    #[inline]
    fn fused_attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
        tol: &Tolerances,
    ) -> Option<(f64, u64)> {
        Some(builtin_dispatch!(self.fused(sys, t, dt, y, y_new, tol) else return None))
    }

    #[allow(clippy::too_many_arguments)]
    fn fused<S: OdeSystem + ?Sized, P: PairConsts<ST>, const ST: usize, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
        tol: &Tolerances,
    ) -> (f64, u64) {
        let mut y0 = [0.0; N];
        y0.copy_from_slice(&y[..N]);
        let mut k = [[0.0; N]; ST];
        let mut evals = ST as u64 - 1;
        let (t0, t1, pending, k0_valid) = (self.t0, self.t1, self.accepted_pending, self.k0_valid);
        let p = self.parts();
        // The same reuse rule as `stages`: after an accepted step, the FSAL
        // stage if this step continues from its end; after a rejection, the
        // first stage if the retry starts from the same point.
        if pending && t == t1 && y0[..] == p.y1[..N] {
            k[0].copy_from_slice(&p.k[(ST - 1) * N..ST * N]);
        } else if !pending && k0_valid && t == t0 && y0[..] == p.y0[..N] {
            k[0].copy_from_slice(&p.k[..N]);
        } else {
            sys.rhs(t, &y0, &mut k[0]);
            evals += 1;
        }
        let y1 = stage_loop::<S, P, ST, N>(sys, t, dt, &y0, &mut k);
        let err = if P::DOP853 {
            dop853_norm::<P, ST, N>(tol, dt, &y0, &y1, &k)
        } else {
            let mut e = [0.0; N];
            for j in 0..ST {
                if P::E[j] != 0.0 {
                    let hd = dt * P::E[j];
                    for m in 0..N {
                        e[m] += hd * k[j][m];
                    }
                }
            }
            let (acc, nonfinite) = tol.weighted_sum_sq(&e, &y0, &y1);
            if nonfinite != 0.0 {
                f64::INFINITY
            } else {
                (acc / N as f64).sqrt()
            }
        };
        for (i, ki) in k.iter().enumerate() {
            p.k[i * N..(i + 1) * N].copy_from_slice(ki);
        }
        p.y1[..N].copy_from_slice(&y1);
        p.y0[..N].copy_from_slice(&y0);
        y_new[..N].copy_from_slice(&y1);
        self.accepted_pending = false;
        self.f1_ready = false;
        self.k0_valid = true;
        self.t0 = t;
        self.h = dt;
        self.dense_ready = false;
        (err, evals)
    }

    /// Weighted RMS norm of the error estimate; ∞ if yₙ₊₁ is not finite (a
    /// non-finite candidate is an infinitely bad step: the controller shrinks
    /// Δt instead of the solve failing on an overflow it can avoid).
    #[inline(always)]
    fn error_norm(&mut self, tol: &Tolerances) -> f64 {
        let n = self.n;
        let h = self.h;
        let kl = self.k_len();
        let pair = &*self.pair;
        let p = split(&mut self.buf, n, kl);
        if n == 0 {
            return 0.0;
        }
        match &pair.estimate {
            Estimate::Embedded(d) => {
                // e = Δt Σ dⱼ kⱼ into the free stage buffer, then one
                // fused pass for the norm and the finiteness of yₙ₊₁.
                p.stage.fill(0.0);
                combine(p.stage, None, d, p.k, h);
                let (acc, nonfinite) = tol.weighted_sum_sq(p.stage, p.y0, p.y1);
                if nonfinite != 0.0 {
                    return f64::INFINITY;
                }
                (acc / n as f64).sqrt()
            }
            Estimate::Dop853 { e5, e3 } => {
                let (y0, y1, k) = (&*p.y0, &*p.y1, &*p.k);
                if !all_finite(y1) {
                    return f64::INFINITY;
                }
                let (mut s5, mut s3) = ([0.0; LANES], [0.0; LANES]);
                for i in 0..n {
                    let sc = tol.scale(i, y0[i], y1[i]);
                    let (mut a, mut b) = (0.0, 0.0);
                    for &(j, dj) in e5 {
                        a += dj * k[j * n + i];
                    }
                    for &(j, dj) in e3 {
                        b += dj * k[j * n + i];
                    }
                    s5[i % LANES] += (a / sc) * (a / sc);
                    s3[i % LANES] += (b / sc) * (b / sc);
                }
                dop853_combine(h, n, lane_sum(s5), lane_sum(s3))
            }
        }
    }

    /// Evaluate whatever the continuous extension needs beyond the step's
    /// stages: DOP853's three extra stages, or f(t₁, y₁) for a Hermite pair
    /// without FSAL. Returns the RHS evaluations.
    fn prepare<S: OdeSystem + ?Sized>(&mut self, sys: &S) -> u64 {
        if self.dense_ready {
            return 0;
        }
        self.dense_ready = true;
        let n = self.n;
        let h = self.h;
        let t0 = self.t0;
        let s = self.pair.tableau.stages();
        let kl = self.k_len();
        let pair = &*self.pair;
        let p = split(&mut self.buf, n, kl);
        match &pair.dense {
            Dense::Poly(_) => 0,
            Dense::Hermite => {
                if pair.fsal {
                    return 0;
                }
                sys.rhs(t0 + h, p.y1, &mut p.k[s * n..(s + 1) * n]);
                self.f1_ready = true;
                1
            }
            Dense::Dop853 { rows } => {
                for (r, row) in rows.iter().enumerate() {
                    let i = 13 + r;
                    let (done, rest) = p.k.split_at_mut(i * n);
                    combine(p.stage, Some(p.y0), row, done, h);
                    sys.rhs(t0 + DOP853_C[i] * h, p.stage, &mut rest[..n]);
                }
                let (f, k) = (&mut *p.poly, &*p.k);
                for i in 0..n {
                    let dy = p.y1[i] - p.y0[i];
                    let (f0, f1) = (k[i], k[12 * n + i]);
                    f[i] = dy;
                    f[n + i] = h * f0 - dy;
                    f[2 * n + i] = 2.0 * dy - h * (f1 + f0);
                    for r in 0..4 {
                        f[(3 + r) * n + i] = 0.0;
                    }
                }
                for &(r, j, d) in DOP853_D {
                    let hd = h * d;
                    for i in 0..n {
                        f[(3 + r) * n + i] += hd * k[j * n + i];
                    }
                }
                3
            }
        }
    }
}

/// Stage I of a built-in pair over n components: target = y + Σⱼ<I (Δt aᵢⱼ) kⱼ
/// with I and the coefficients constants (the sum unrolls, zero terms
/// vanish, the component loop vectorises), then k_I = f(t + c_I Δt, target).
#[inline(always)]
fn wide_stage<S: OdeSystem + ?Sized, P: PairConsts<ST>, const ST: usize, const I: usize>(
    sys: &S,
    t: f64,
    dt: f64,
    y: &[f64],
    k: &mut [f64],
    target: &mut [f64],
    n: usize,
) {
    let (done, rest) = k.split_at_mut(I * n);
    let ks: [&[f64]; I] = std::array::from_fn(|j| &done[j * n..(j + 1) * n]);
    let w: [f64; I] = std::array::from_fn(|j| dt * P::A[I][j]);
    let (y, target) = (&y[..n], &mut target[..n]);
    for m in 0..n {
        let mut acc = y[m];
        for j in 0..I {
            if P::A[I][j] != 0.0 {
                acc += w[j] * ks[j][m];
            }
        }
        target[m] = acc;
    }
    sys.rhs(t + P::C[I] * dt, target, &mut rest[..n]);
}

/// Components per block of the wide error norm's first pass (two 256-byte
/// stack buffers).
const BLOCK: usize = 32;

/// s[l] += Σ t[i] over i ≡ l (mod LANES), in increasing i: the lane order
/// of [`Tolerances::weighted_sum_sq`] for a block starting at a multiple
/// of `LANES`.
#[inline(always)]
fn add_lanes(s: &mut [f64; LANES], t: &[f64]) {
    let chunks = t.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..LANES {
            s[l] += c[l];
        }
    }
    for (l, v) in rest.iter().enumerate() {
        s[l] += v;
    }
}

/// err = |Δt| S₅ / sqrt(n (S₅ + 0.01 S₃)), 0 when both sums vanish.
#[inline(always)]
fn dop853_combine(h: f64, n: usize, s5: f64, s3: f64) -> f64 {
    if s5 == 0.0 && s3 == 0.0 {
        return 0.0;
    }
    h.abs() * s5 / (n as f64 * (s5 + 0.01 * s3)).sqrt()
}

/// DOP853's error norm with the weights at compile time; ∞ for a
/// non-finite candidate.
#[inline(always)]
fn dop853_norm<P: PairConsts<ST>, const ST: usize, const N: usize>(
    tol: &Tolerances,
    dt: f64,
    y0: &[f64; N],
    y1: &[f64; N],
    k: &[[f64; N]; ST],
) -> f64 {
    if !y1.iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let (mut e5, mut e3) = ([0.0; N], [0.0; N]);
    for j in 0..ST {
        if P::E[j] != 0.0 {
            for m in 0..N {
                e5[m] += P::E[j] * k[j][m];
            }
        }
        if P::E3[j] != 0.0 {
            for m in 0..N {
                e3[m] += P::E3[j] * k[j][m];
            }
        }
    }
    let (mut s5, mut s3) = ([0.0; LANES], [0.0; LANES]);
    for m in 0..N {
        let sc = tol.scale(m, y0[m], y1[m]);
        s5[m % LANES] += (e5[m] / sc) * (e5[m] / sc);
        s3[m % LANES] += (e3[m] / sc) * (e3[m] / sc);
    }
    dop853_combine(dt, N, lane_sum(s5), lane_sum(s3))
}

/// Stages 2…ST of a built-in pair with ST, N and the coefficients known at
/// compile time: kᵢ = f(t + cᵢΔt, y₀ + Δt Σⱼ<ᵢ aᵢⱼ kⱼ) on the stack, k₀
/// given. Each stage is its own instantiation with its index a constant,
/// so the sums unroll, zero aᵢⱼ cost nothing and the products fold.
/// Returns the last stage's argument, which is yₙ₊₁ for an FSAL pair.
#[inline(always)]
fn stage_loop<S: OdeSystem + ?Sized, P: PairConsts<ST>, const ST: usize, const N: usize>(
    sys: &S,
    t: f64,
    dt: f64,
    y0: &[f64; N],
    k: &mut [[f64; N]; ST],
) -> [f64; N] {
    let mut last = *y0;
    macro_rules! stages {
        ($($i:literal)*) => {$(
            if $i < ST {
                last = fixed_stage::<S, P, ST, N, $i>(sys, t, dt, y0, k);
            }
        )*};
    }
    stages!(1 2 3 4 5 6 7 8 9 10 11 12);
    last
}

/// Stage I of [`stage_loop`].
#[inline(always)]
fn fixed_stage<
    S: OdeSystem + ?Sized,
    P: PairConsts<ST>,
    const ST: usize,
    const N: usize,
    const I: usize,
>(
    sys: &S,
    t: f64,
    dt: f64,
    y0: &[f64; N],
    k: &mut [[f64; N]; ST],
) -> [f64; N] {
    let mut acc = *y0;
    for j in 0..I {
        let a = P::A[I][j];
        if a != 0.0 {
            let h = dt * a;
            for m in 0..N {
                acc[m] += h * k[j][m];
            }
        }
    }
    sys.rhs(t + P::C[I] * dt, &acc, &mut k[I]);
    acc
}

/// dst ← src for the short vectors of small systems without a `memcpy`
/// call (which dominates a copy of 2–8 values).
#[inline(always)]
fn copy_small(dst: &mut [f64], src: &[f64]) {
    match dst.len() {
        1 => dst[..1].copy_from_slice(&src[..1]),
        2 => dst[..2].copy_from_slice(&src[..2]),
        3 => dst[..3].copy_from_slice(&src[..3]),
        4 => dst[..4].copy_from_slice(&src[..4]),
        5 => dst[..5].copy_from_slice(&src[..5]),
        6 => dst[..6].copy_from_slice(&src[..6]),
        7 => dst[..7].copy_from_slice(&src[..7]),
        8 => dst[..8].copy_from_slice(&src[..8]),
        _ => dst.copy_from_slice(src),
    }
}

crate::explicit::explicit_tableau_method!(EmbeddedRk, pair.tableau);

impl<S: OdeSystem + ?Sized> AdaptiveStepper<S> for EmbeddedRk {
    fn error_order(&self) -> u32 {
        self.pair.error_order
    }
    fn dense_order(&self) -> u32 {
        self.pair.dense_order
    }
    fn dense_degree(&self) -> u32 {
        match &self.pair.dense {
            Dense::Poly(p) => p.first().map_or(1, |r| r.len() as u32),
            Dense::Dop853 { .. } => 7,
            Dense::Hermite => 3,
        }
    }
    fn initial_step_order(&self) -> u32 {
        self.pair.initial_step_order
    }
    fn default_controller(&self) -> ControllerConfig {
        self.pair.controller
    }
    fn dim(&self) -> usize {
        self.n
    }

    fn seed_derivative(&mut self, t: f64, y: &[f64], f: &[f64]) {
        let n = self.n;
        self.accepted_pending = false;
        self.f1_ready = false;
        self.t0 = t;
        let p = self.parts();
        copy_small(p.y0, y);
        copy_small(&mut p.k[..n], f);
        self.k0_valid = true;
    }

    #[inline]
    fn attempt(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        y: &[f64],
        y_new: &mut [f64],
        tol: &Tolerances,
    ) -> Result<Attempt, OdeError> {
        // One branch on the fast path; the specific error only on failure.
        let n = self.n;
        if !(dt.is_finite() && dt > 0.0)
            || y.len() != n
            || y_new.len() != n
            || sys.dim() != n
            || tol.dim() != n
        {
            check_dt(dt)?;
            check_dim("y", n, y.len())?;
            check_dim("y_new", n, y_new.len())?;
            check_dim("system", n, sys.dim())?;
            check_dim("tolerances", n, tol.dim())?;
        }
        let (e, evals) = match self.fused_attempt(sys, t, dt, y, y_new, tol) {
            Some(r) => r,
            None => {
                let evals = self.stages(sys, t, dt, y);
                copy_small(y_new, self.y1());
                let e = match self.wide_norm(tol) {
                    Some(e) => e,
                    None => self.error_norm(tol),
                };
                (e, evals)
            }
        };
        let err = if e.is_nan() { f64::INFINITY } else { e };
        Ok(Attempt {
            err,
            stats: StepStats {
                rhs_evals: evals,
                ..StepStats::default()
            },
        })
    }

    fn accept(&mut self) {
        self.accepted_pending = true;
        self.t1 = self.t0 + self.h;
    }

    fn prepare_dense(&mut self, sys: &S) -> StepStats {
        StepStats {
            rhs_evals: self.prepare(sys),
            ..StepStats::default()
        }
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        let n = self.n;
        let s = self.pair.tableau.stages();
        let k = &self.buf[..self.k_len()];
        let (y0, y1) = (self.y0(), self.y1());
        match &self.pair.dense {
            Dense::Poly(p) => {
                let mut q = [0.0; 16];
                for (qi, row) in q.iter_mut().zip(p) {
                    // Horner in θ: Σₘ Pₘ θᵐ⁺¹.
                    let mut acc = 0.0;
                    for &c in row.iter().rev() {
                        acc = acc * theta + c;
                    }
                    *qi = acc * theta * self.h;
                }
                copy_small(out, y0);
                for (j, qj) in q.iter().take(p.len()).enumerate() {
                    if *qj != 0.0 {
                        for (o, kv) in out.iter_mut().zip(&k[j * n..(j + 1) * n]) {
                            *o += qj * kv;
                        }
                    }
                }
            }
            Dense::Hermite => {
                let last = if self.pair.fsal { s - 1 } else { s };
                debug_assert!(
                    self.pair.fsal || self.dense_ready,
                    "prepare_dense before dense"
                );
                super::hermite_cubic(
                    theta,
                    self.h,
                    y0,
                    &k[..n],
                    y1,
                    &k[last * n..(last + 1) * n],
                    out,
                );
            }
            Dense::Dop853 { .. } => {
                debug_assert!(self.dense_ready, "prepare_dense before dense");
                let o = self.k_len() + 3 * n;
                let f = &self.buf[o..o + 7 * n];
                let (x, x1) = (theta, 1.0 - theta);
                for i in 0..n {
                    let c = |r: usize| f[r * n + i];
                    let v = c(5) + x * c(6);
                    let v = c(4) + x1 * v;
                    let v = c(3) + x * v;
                    let v = c(2) + x1 * v;
                    let v = c(1) + x * v;
                    let v = c(0) + x1 * v;
                    out[i] = y0[i] + x * v;
                }
            }
        }
    }

    fn reset(&mut self) {
        self.k0_valid = false;
        self.accepted_pending = false;
        self.dense_ready = false;
        self.f1_ready = false;
    }
}

impl<S: OdeSystem + ?Sized> Stepper<S> for EmbeddedRk {
    /// One step with the main weights b (order p), no error control; the
    /// FSAL stage is reused when the next call continues from yₙ₊₁.
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64]) -> Result<StepStats, OdeError> {
        check_dt(dt)?;
        check_dim("y", self.n, y.len())?;
        check_dim("system", self.n, sys.dim())?;
        let evals = self.stages(sys, t, dt, y);
        y.copy_from_slice(self.y1());
        check_finite(t + dt, y)?;
        self.accepted_pending = true;
        self.t1 = self.t0 + dt;
        Ok(StepStats {
            rhs_evals: evals,
            ..StepStats::default()
        })
    }

    fn reset(&mut self) {
        AdaptiveStepper::<S>::reset(self);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Method;

    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -y[0];
        }
    }

    #[test]
    fn all_pairs_are_fsal() {
        assert!(EmbeddedRk::bs3(1).is_fsal());
        assert!(EmbeddedRk::dopri5(1).is_fsal());
        assert!(EmbeddedRk::dop853(1).is_fsal());
    }

    #[test]
    fn dense_output_hits_both_endpoints() {
        let tol = Tolerances::new(1e-6, 1e-9, 1).unwrap();
        for mut m in [
            EmbeddedRk::bs3(1),
            EmbeddedRk::dopri5(1),
            EmbeddedRk::dop853(1),
            EmbeddedRk::new(tableaus::dopri5(), 1).unwrap(),
        ] {
            let mut y1 = [0.0];
            AdaptiveStepper::<Decay>::attempt(&mut m, &Decay, 0.0, 0.2, &[1.0], &mut y1, &tol)
                .unwrap();
            AdaptiveStepper::<Decay>::accept(&mut m);
            AdaptiveStepper::<Decay>::prepare_dense(&mut m, &Decay);
            let mut out = [0.0];
            AdaptiveStepper::<Decay>::dense(&m, 0.0, &mut out);
            assert!((out[0] - 1.0).abs() < 1e-15, "{}", Method::id(&m));
            AdaptiveStepper::<Decay>::dense(&m, 1.0, &mut out);
            assert!((out[0] - y1[0]).abs() < 1e-14, "{}", Method::id(&m));
        }
    }

    #[test]
    fn fixed_step_form_has_the_pair_order() {
        // One dopri5 step on y' = −y: local error ≈ C Δt⁶.
        let mut m = EmbeddedRk::dopri5(1);
        let mut errs = Vec::new();
        for h in [0.4, 0.2] {
            let mut y = [1.0];
            Stepper::<Decay>::reset(&mut m);
            Stepper::<Decay>::step(&mut m, &Decay, 0.0, h, &mut y).unwrap();
            errs.push((y[0] - (-h).exp()).abs());
        }
        let slope = (errs[0] / errs[1]).log2();
        assert!((slope - 6.0).abs() < 0.3, "local slope {slope}");
    }

    #[test]
    fn a_pair_needs_embedded_weights_and_an_explicit_tableau() {
        assert!(matches!(
            EmbeddedPair::new(crate::tableau::known::rk4()),
            Err(OdeError::InvalidTableau { .. })
        ));
        let pair = EmbeddedPair::new(tableaus::dopri5()).unwrap();
        // Σₘ Pᵢₘ must be bᵢ.
        let mut p: Vec<Vec<f64>> = tableaus::DOPRI5_DENSE.iter().map(|r| r.to_vec()).collect();
        p[0][0] += 1e-3;
        assert!(matches!(
            pair.with_dense_output(p, 4),
            Err(OdeError::InvalidTableau { .. })
        ));
    }
}
