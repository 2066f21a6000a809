//! Error control: tolerances and the weighted RMS error norm
//! (lecture slide "Time discretization": "Δt can be either fixed or
//! adaptively varied for better accuracy and stability").
//!
//! A step's local error estimate e is judged against the per-component scale
//! scᵢ = atolᵢ + rtolᵢ · max(|yₙ,ᵢ|, |yₙ₊₁,ᵢ|), through the weighted RMS norm
//!
//! ‖e‖ = sqrt( (1/n) Σᵢ (eᵢ / scᵢ)² ),
//!
//! and the step is accepted iff ‖e‖ ≤ 1 (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.4, eq. (4.11)).

use crate::OdeError;
use crate::error::check_dim;

/// A tolerance: one value for every component, or one per component.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Tol {
    /// The same value for every component.
    Scalar(f64),
    /// One value per component (length = system dimension).
    PerComponent(Vec<f64>),
}

impl From<f64> for Tol {
    fn from(v: f64) -> Self {
        Tol::Scalar(v)
    }
}

impl From<Vec<f64>> for Tol {
    fn from(v: Vec<f64>) -> Self {
        Tol::PerComponent(v)
    }
}

impl From<&[f64]> for Tol {
    fn from(v: &[f64]) -> Self {
        Tol::PerComponent(v.to_vec())
    }
}

impl Tol {
    fn values(&self) -> &[f64] {
        match self {
            Tol::Scalar(v) => std::slice::from_ref(v),
            Tol::PerComponent(v) => v,
        }
    }
}

/// Validated relative and absolute tolerances for a system of dimension n.
/// Scalar pairs are kept as two numbers (a solve with scalar tolerances
/// allocates nothing for them); per-component values are expanded to one
/// value per component so the norm loop has no branches.
///
/// ```
/// use ode::adaptive::Tolerances;
/// let tol = Tolerances::new(1e-6, 1e-9, 2).unwrap();
/// // e = (1e-6, 0) on y = (1, 0): sc = (1e-9 + 1e-6, 1e-9), ‖e‖ ≈ 0.999/√2.
/// let n = tol.norm(&[1e-6, 0.0], &[1.0, 0.0], &[1.0, 0.0]);
/// assert!((n - (1e-6 / (1e-6 + 1e-9)) / 2f64.sqrt()).abs() < 1e-12);
/// assert!(Tolerances::new(0.0, 1e-9, 2).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Tolerances {
    n: usize,
    /// Per-component values; empty when both tolerances are scalars.
    rtol: Vec<f64>,
    atol: Vec<f64>,
    /// (rtol, atol) when both are scalars: the norm loop then streams only
    /// the state and error vectors.
    scalar: Option<(f64, f64)>,
}

impl Tolerances {
    /// Check and expand: every rtol must be finite and > 0, every atol finite
    /// and ≥ 0 ([`OdeError::InvalidOption`]); per-component vectors must have
    /// length `n` ([`OdeError::DimensionMismatch`]).
    pub fn new(rtol: impl Into<Tol>, atol: impl Into<Tol>, n: usize) -> Result<Self, OdeError> {
        let (rtol, atol) = (rtol.into(), atol.into());
        if let Tol::PerComponent(v) = &rtol {
            check_dim("rtol", n, v.len())?;
        }
        if let Tol::PerComponent(v) = &atol {
            check_dim("atol", n, v.len())?;
        }
        if let Some(v) = rtol.values().iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(OdeError::InvalidOption {
                name: "rtol",
                value: format!("{v}"),
                allowed: "finite and > 0",
            });
        }
        if let Some(v) = atol
            .values()
            .iter()
            .find(|v| !(v.is_finite() && **v >= 0.0))
        {
            return Err(OdeError::InvalidOption {
                name: "atol",
                value: format!("{v}"),
                allowed: "finite and ≥ 0",
            });
        }
        if let (Tol::Scalar(r), Tol::Scalar(a)) = (&rtol, &atol) {
            return Ok(Tolerances {
                n,
                rtol: Vec::new(),
                atol: Vec::new(),
                scalar: Some((*r, *a)),
            });
        }
        let expand = |t: Tol| match t {
            Tol::Scalar(v) => vec![v; n],
            Tol::PerComponent(v) => v,
        };
        Ok(Tolerances {
            n,
            rtol: expand(rtol),
            atol: expand(atol),
            scalar: None,
        })
    }

    /// System dimension the tolerances were built for.
    #[inline]
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The relative tolerance of component `i`.
    #[inline]
    pub fn rtol(&self, i: usize) -> f64 {
        match self.scalar {
            Some((r, _)) => r,
            None => self.rtol[i],
        }
    }

    /// The absolute tolerance of component `i`.
    #[inline]
    pub fn atol(&self, i: usize) -> f64 {
        match self.scalar {
            Some((_, a)) => a,
            None => self.atol[i],
        }
    }

    /// (rtol, atol) when both tolerances are scalars, so a norm loop can
    /// run with them as constants.
    #[inline]
    pub fn as_scalar(&self) -> Option<(f64, f64)> {
        self.scalar
    }

    /// scᵢ = atolᵢ + rtolᵢ · max(|y0ᵢ|, |y1ᵢ|).
    #[inline]
    pub fn scale(&self, i: usize, y0: f64, y1: f64) -> f64 {
        self.atol(i) + self.rtol(i) * y0.abs().max(y1.abs())
    }

    /// Σᵢ (eᵢ/scᵢ)² with scales from `y0` and `y1`, and Σᵢ y1ᵢ·0, which is
    /// 0 iff every y1ᵢ is finite (so callers check the candidate state in the
    /// same pass). Summed in four lanes (component i in lane i mod 4), the order
    /// every error norm of the crate uses, so a built-in pair's kernels and
    /// the tableau path give the same bits.
    #[inline(always)]
    pub fn weighted_sum_sq(&self, e: &[f64], y0: &[f64], y1: &[f64]) -> (f64, f64) {
        match self.scalar {
            Some((rt, at)) => sum_sq_lanes(e, y0, y1, |_, a, b| at + rt * a.abs().max(b.abs())),
            None => sum_sq_lanes(e, y0, y1, |i, a, b| self.scale(i, a, b)),
        }
    }

    /// Weighted RMS norm of `e` with scales from `y0` and `y1` (see the
    /// module docs). A zero scale (atol = 0 and y = 0) makes a nonzero error
    /// infinite, which rejects the step: the user asked for exactness there.
    pub fn norm(&self, e: &[f64], y0: &[f64], y1: &[f64]) -> f64 {
        let n = e.len();
        let (acc, _) = self.weighted_sum_sq(e, y0, y1);
        if n == 0 { 0.0 } else { (acc / n as f64).sqrt() }
    }

    /// The smallest relative tolerance over the components.
    pub fn min_rtol(&self) -> f64 {
        match self.scalar {
            Some((r, _)) => r,
            None => self.rtol.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }

    /// F = max(1, (r_ref/rtol)^(1/p)): the factor by which a method of
    /// order p with an O(Δt^(p+1)) local estimate tightens its local test
    /// (‖e‖·F ≤ 1) to make its global error proportional to the tolerance
    /// below r_ref.
    ///
    /// Error-per-step control gives N ∝ tol^(−1/(p+1)) steps and a global
    /// error ≈ N·tol ∝ tol^(p/(p+1)) on non-dissipative components, so an
    /// order-2 method's error relative to tol grows like tol^(−1/3) (×46 from
    /// 10⁻⁵ to 10⁻¹⁰). With the local tolerance tol·(tol/r_ref)^(1/p) the
    /// global error is ∝ tol·r_ref^(−1/(p+1)) (Shampine, *Numerical Solution
    /// of ODEs* §7.1 on tolerance proportionality); the price is
    /// (r_ref/tol)^(1/(p(p+1))) times the steps.
    pub fn proportionality_factor(&self, p: u32, r_ref: f64) -> f64 {
        let r = self.min_rtol();
        if r > 0.0 && r < r_ref {
            (r_ref / r).powf(1.0 / p as f64)
        } else {
            1.0
        }
    }
}

/// Lanes of the error norms' partial sums: component i is added to lane
/// i mod 4, in increasing i. Independent lanes let a norm loop vectorise,
/// where one running sum is a chain of dependent adds.
pub(crate) const LANES: usize = 4;

/// The lanes of an error-norm sum combined in the one fixed order
/// (s₀ + s₁) + (s₂ + s₃).
#[inline(always)]
pub(crate) fn lane_sum(s: [f64; LANES]) -> f64 {
    (s[0] + s[1]) + (s[2] + s[3])
}

/// (Σᵢ (eᵢ/scᵢ)², Σᵢ y1ᵢ·0) in lanes, scᵢ = `scale(i, y0ᵢ, y1ᵢ)`.
#[inline(always)]
fn sum_sq_lanes(
    e: &[f64],
    y0: &[f64],
    y1: &[f64],
    scale: impl Fn(usize, f64, f64) -> f64,
) -> (f64, f64) {
    let n = e.len();
    let (y0, y1) = (&y0[..n], &y1[..n]);
    let mut acc = [0.0; LANES];
    let mut probe = 0.0;
    for i in 0..n {
        let r = e[i] / scale(i, y0[i], y1[i]);
        acc[i % LANES] += r * r;
        probe += y1[i] * 0.0;
    }
    (lane_sum(acc), probe)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_component_lengths_are_checked() {
        assert!(matches!(
            Tolerances::new(vec![1e-3; 3], 1e-6, 2),
            Err(OdeError::DimensionMismatch { what: "rtol", .. })
        ));
        assert!(matches!(
            Tolerances::new(1e-3, vec![1e-6], 2),
            Err(OdeError::DimensionMismatch { what: "atol", .. })
        ));
    }

    #[test]
    fn scalar_and_expanded_tolerances_agree() {
        let a = Tolerances::new(1e-4, 1e-7, 3).unwrap();
        let b = Tolerances::new(vec![1e-4; 3], vec![1e-7; 3], 3).unwrap();
        let (e, y0, y1) = ([3e-5, -1e-6, 2e-4], [0.5, -2.0, 0.0], [0.6, -1.9, 1e-3]);
        assert_eq!(a.dim(), 3);
        assert_eq!(a.norm(&e, &y0, &y1), b.norm(&e, &y0, &y1));
        for i in 0..3 {
            assert_eq!((a.rtol(i), a.atol(i)), (b.rtol(i), b.atol(i)));
        }
    }

    #[test]
    fn norm_is_rms_of_scaled_errors() {
        let tol = Tolerances::new(vec![0.0 + 1e-3, 1e-3], vec![0.0, 1.0], 2).unwrap();
        // sc = (1e-3·2, 1 + 1e-3·0): errors (2e-3, 1) give ratios (1, 1).
        let n = tol.norm(&[2e-3, 1.0], &[2.0, 0.0], &[1.0, 0.0]);
        assert!((n - 1.0).abs() < 1e-14);
    }
}
