//! The one convergence test of odelab's Newton iterations, shared by
//! [`super::Newton`]'s stage solves and by families that iterate on the
//! core's matrices themselves (Radau IIA's transformed simplified Newton).
//!
//! With θₖ = ‖δₖ‖/‖δₖ₋₁‖ the observed contraction rate of the increments
//! and ηₖ = θₖ/(1 − θₖ), the distance of the iterate to the solution is at
//! most ηₖ‖δₖ‖ (a contraction with factor θ); the iteration has converged
//! when ηₖ‖δₖ‖ ≤ κ in the caller's weighted norm (Hairer & Wanner, *Solving
//! ODEs II*, §IV.8, eq. (8.10)). The first increment of a solve is judged
//! with the rate of the previous solve, η^0.8, only when the caller trusts
//! that rate (the same matrix). An increment more than [`RDIV`] times the
//! last diverges (CVODE's test); a rate at which θ^(iterations left)·η‖δ‖
//! still exceeds κ, or above the caller's refresh rate, is slow: the caller
//! re-linearizes or gives up.

/// Ratio of successive increments above which the iteration has diverged.
pub(crate) const RDIV: f64 = 2.0;

/// What one increment says about the iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// η‖δ‖ ≤ κ: the iterate after this increment is the solution.
    Converged,
    /// Contracting, not there yet.
    Continue,
    /// θ > 2: the increments grow.
    Diverged,
    /// Contracting too slowly to meet κ within the iterations left, or
    /// slower than the caller's refresh rate: the matrix is poor.
    Slow,
}

/// State of the rate-based convergence test over one solve.
///
/// ```
/// use ode::nonlinear::{RateTest, Verdict};
/// // Increments 1, 0.1, 0.01 at κ = 0.01: θ = 0.1 and η = 1/9, so
/// // η‖δ‖ = 0.011 after the second and 0.0011 after the third.
/// let mut t = RateTest::new(1e-2, None);
/// assert_eq!(t.observe(1.0, 10, 0.5), Verdict::Continue);
/// assert_eq!(t.observe(0.1, 9, 0.5), Verdict::Continue);
/// assert_eq!(t.observe(0.01, 8, 0.5), Verdict::Converged);
/// assert!((t.rate() - 0.1).abs() < 1e-15);
/// // Growing increments diverge.
/// let mut t = RateTest::new(1e-2, None);
/// t.observe(1.0, 10, 0.5);
/// assert_eq!(t.observe(3.0, 9, 0.5), Verdict::Diverged);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateTest {
    kappa: f64,
    eta: f64,
    trust_first: bool,
    prev: f64,
    rate: f64,
    k: usize,
}

impl RateTest {
    /// A test to κ. `eta_prev`: the η the previous solve ended with, if the
    /// caller trusts it for this one (same matrix); the first increment is
    /// then judged with η_prev^0.8, else a second increment is needed.
    pub fn new(kappa: f64, eta_prev: Option<f64>) -> Self {
        let (eta, trust_first) = match eta_prev {
            Some(e) => (e.max(f64::EPSILON).powf(0.8), true),
            None => (1.0, false),
        };
        Self::with_first(kappa, eta, trust_first)
    }

    /// A test to κ starting from η = `eta`, accepting a first increment
    /// with η‖δ‖ ≤ κ iff `trust_first` (a matrix evaluated at the start).
    pub(crate) fn with_first(kappa: f64, eta: f64, trust_first: bool) -> Self {
        RateTest {
            kappa,
            eta,
            trust_first,
            prev: f64::NAN,
            rate: 0.0,
            k: 0,
        }
    }

    /// θ of an increment of norm `nrm` against the previous one (0 for the
    /// first increment since the last [`restart`](Self::restart)).
    #[inline]
    pub fn theta(&self, nrm: f64) -> f64 {
        if self.k > 0 { nrm / self.prev } else { 0.0 }
    }

    /// `true` once a rate has been measured (two increments with the same
    /// matrix).
    #[inline]
    pub fn has_rate(&self) -> bool {
        self.k > 0
    }

    /// Judge the increment of norm `nrm`, with `left` iterations left in
    /// the budget; `slow_rate` is the rate above which the caller would
    /// rather re-linearize.
    pub fn observe(&mut self, nrm: f64, left: usize, slow_rate: f64) -> Verdict {
        let theta = self.theta(nrm);
        if self.k > 0 {
            self.rate = self.rate.max(theta);
            // Between 1 and 2 the iteration is not contracting yet but need
            // not diverge: an iterate that crosses the sign of a component
            // the tolerance does not resolve flips a Jacobian entry and
            // costs one step back (Robertson near 10¹⁰: y₂ ≈ 10⁻¹² with
            // atol 10⁻⁸ and the entry 2k₂y₂·cΔt ≈ ±4·10³), which the next
            // iteration undoes.
            if theta > RDIV {
                return Verdict::Diverged;
            }
            self.eta = if theta < 1.0 {
                theta / (1.0 - theta)
            } else {
                f64::INFINITY
            };
        }
        if nrm == 0.0 || ((self.k > 0 || self.trust_first) && self.eta * nrm <= self.kappa) {
            return Verdict::Converged;
        }
        self.prev = nrm;
        self.k += 1;
        // Hairer & Wanner's rule: at rate θ the remaining iterations reduce
        // the increment at best to θ^left·‖δ‖; if even that misses κ the
        // matrix is too poor for this solve.
        let left = i32::try_from(left).unwrap_or(i32::MAX);
        if self.k > 1 && (theta > slow_rate || self.eta * nrm * theta.powi(left) > self.kappa) {
            return Verdict::Slow;
        }
        Verdict::Continue
    }

    /// A new run with the same matrix: the rate is measured afresh, η is
    /// kept.
    pub(crate) fn begin_run(&mut self) {
        self.prev = f64::NAN;
        self.rate = 0.0;
        self.k = 0;
    }

    /// A new matrix (re-linearized or refactored): forget the rate and η.
    pub fn restart(&mut self) {
        self.begin_run();
        self.eta = 1.0;
    }

    /// The current η = θ/(1 − θ) (1 before any rate was measured).
    pub fn eta(&self) -> f64 {
        self.eta
    }

    /// The largest θ seen since the last restart (0 after one increment).
    pub fn rate(&self) -> f64 {
        self.rate
    }
}
