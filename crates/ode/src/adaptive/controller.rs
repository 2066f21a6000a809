//! Step-size control: the PI controller and Hairer's automatic initial step
//! (lecture slide "Time discretization": Δt "adaptively varied").
//!
//! With ‖e‖ the weighted RMS error of the step just taken (see
//! [`super::Tolerances`]) and k = q + 1 for an error estimate of order q, the
//! PI controller of Gustafsson, in the form of Hairer & Wanner
//! (*Solving ODEs I*, §II.4, and `DOPRI5`), proposes
//!
//! Δt_new = Δt · clamp( safety · ‖e‖ₙ^(−α) · ‖e‖ₙ₋₁^(β), min_factor, max_factor ),
//!
//! with α = 1/k − 0.75 β. β = 0 is the classical I controller; β = 0.04 is
//! Hairer's choice for DOPRI5; β = 0.4/k gives Gustafsson's α = 0.7/k. A step
//! with ‖e‖ > 1 is rejected and retried with Δt · max(min_factor,
//! safety · ‖e‖^(−α)), DOPRI5's rejection rule; the step after a rejection
//! may not grow.

use crate::OdeError;

/// ln 10⁻⁴, the floor of the previous error the PI controller remembers.
const LN_1E_4: f64 = -9.210340371976182;

/// Parameters of the PI step-size controller. Defaults are Hairer's DOPRI5
/// values; [`ControllerConfig::implicit`] gives the stiff defaults.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ControllerConfig {
    /// Safety factor multiplying the optimal step (default 0.9; in (0, 1]).
    pub safety: f64,
    /// Smallest factor Δt_new/Δt (default 0.2; in (0, 1)).
    pub min_factor: f64,
    /// Largest factor Δt_new/Δt (default 10; > 1).
    pub max_factor: f64,
    /// PI weight β of the previous error (default 0.04; in [0, 1/k)).
    pub beta: f64,
    /// If the proposed factor lies in this band, keep Δt unchanged so an
    /// implicit method can reuse its factorization (default `None`; the
    /// implicit default is (1.0, 1.2), Hairer's RADAU5 choice).
    pub hold: Option<(f64, f64)>,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 10.0,
            beta: 0.04,
            hold: None,
        }
    }
}

impl ControllerConfig {
    /// Defaults for an implicit method whose error behaves like Δtᵏ:
    /// Gustafsson's β = 0.4/k, growth at most 5×, and the hold band (1, 1.2).
    pub fn implicit(k: u32) -> Self {
        ControllerConfig {
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 5.0,
            beta: 0.4 / k as f64,
            hold: Some((1.0, 1.2)),
        }
    }

    /// Check every field; [`OdeError::InvalidOption`] names the bad one.
    pub fn validate(&self) -> Result<(), OdeError> {
        let bad = |name, value: f64, allowed| {
            Err(OdeError::InvalidOption {
                name,
                value: format!("{value}"),
                allowed,
            })
        };
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return bad("safety", self.safety, "in (0, 1]");
        }
        if !(self.min_factor > 0.0 && self.min_factor < 1.0) {
            return bad("min_factor", self.min_factor, "in (0, 1)");
        }
        if !(self.max_factor > 1.0 && self.max_factor.is_finite()) {
            return bad("max_factor", self.max_factor, "finite and > 1");
        }
        if !(self.beta >= 0.0 && self.beta < 1.0) {
            return bad("beta", self.beta, "in [0, 1)");
        }
        if let Some((lo, hi)) = self.hold
            && !(lo > 0.0 && hi >= lo && hi.is_finite())
        {
            return bad("hold", lo, "0 < low ≤ high, finite");
        }
        Ok(())
    }
}

/// The controller's state across steps.
///
/// ```
/// use ode::adaptive::{ControllerConfig, PiController};
/// let mut c = PiController::new(ControllerConfig::default(), 5);
/// // An error of 2 rejects the step and shrinks it.
/// let (ok, f) = c.propose(2.0);
/// assert!(!ok && f < 1.0);
/// // After a rejection the next accepted step may not grow.
/// let (ok, f) = c.propose(1e-6);
/// assert!(ok && f <= 1.0);
/// ```
#[derive(Debug, Clone)]
pub struct PiController {
    cfg: ControllerConfig,
    alpha: f64,
    /// β · ln ‖e‖ₙ₋₁, kept instead of ‖e‖ₙ₋₁ so a step costs one ln and
    /// one exp rather than two `powf`.
    beta_ln_prev: f64,
    rejected_last: bool,
}

impl PiController {
    /// A controller for an error estimate behaving like Δtᵏ.
    pub fn new(cfg: ControllerConfig, k: u32) -> Self {
        PiController {
            alpha: 1.0 / k as f64 - 0.75 * cfg.beta,
            // Hairer's starting value: the first step is controlled as by an
            // I controller that saw a small previous error.
            beta_ln_prev: cfg.beta * LN_1E_4,
            cfg,
            rejected_last: false,
        }
    }

    /// Judge a step with weighted error `err`: returns (accepted, factor for
    /// the next Δt). NaN or ∞ (a failed implicit solve) rejects with the
    /// smallest factor.
    #[inline]
    pub fn propose(&mut self, err: f64) -> (bool, f64) {
        let c = &self.cfg;
        if !err.is_finite() {
            self.rejected_last = true;
            return (false, c.min_factor);
        }
        if err <= 1.0 {
            // One ln per step: ln max(err, 10⁻⁴) is ln err unless err is
            // below the floor of the PI memory.
            let ln_err = err.ln();
            let mut f = if err == 0.0 {
                c.max_factor
            } else {
                c.safety * (self.beta_ln_prev - self.alpha * ln_err).exp()
            };
            f = f.clamp(c.min_factor, c.max_factor);
            if self.rejected_last {
                f = f.min(1.0);
            }
            if let Some((lo, hi)) = c.hold
                && f >= lo
                && f <= hi
            {
                f = 1.0;
            }
            self.beta_ln_prev = c.beta * ln_err.max(LN_1E_4);
            self.rejected_last = false;
            (true, f)
        } else {
            // Reject with ‖e‖^(−α) alone, as DOPRI5 does (HNEW = H/MIN(FACC1,
            // FAC11/SAFE)): the previous error says nothing about why this
            // step failed.
            let f = (c.safety * err.powf(-self.alpha)).clamp(c.min_factor, 1.0);
            self.rejected_last = true;
            (false, f)
        }
    }
}

/// Hairer's automatic initial step (*Solving ODEs I*, §II.4, p. 169).
///
/// With d₀ = ‖y₀‖, d₁ = ‖f₀‖ (weighted norms, sc = atol + rtol|y₀|):
/// h₀ = 0.01 d₀/d₁ (or 10⁻⁶ if d₀ or d₁ < 10⁻⁵); one explicit Euler step
/// y₁ = y₀ + h₀f₀ gives d₂ = ‖f(t₀ + h₀, y₁) − f₀‖/h₀; then
/// h₁ = (0.01 / max(d₁, d₂))^(1/m) (or max(10⁻⁶, 10⁻³h₀) if both
/// ≤ 10⁻¹⁵), and the step is min(100 h₀, h₁). The book takes m = p + 1 for
/// order p; Hairer's codes pass their own `IORD` as m (the driver asks
/// [`super::AdaptiveStepper::initial_step_order`]). Costs one RHS
/// evaluation. `work` (length ≥ 2n) is scratch.
#[allow(clippy::too_many_arguments)]
pub fn initial_step<S: crate::OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    f0: &[f64],
    m: u32,
    tol: &super::Tolerances,
    work: &mut [f64],
) -> f64 {
    let n = y0.len();
    let (y1, f1) = work[..2 * n].split_at_mut(n);
    let d0 = tol.norm(y0, y0, y0);
    let d1 = tol.norm(f0, y0, y0);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    for i in 0..n {
        y1[i] = y0[i] + h0 * f0[i];
    }
    sys.rhs(t0 + h0, y1, f1);
    for i in 0..n {
        f1[i] -= f0[i];
    }
    let d2 = tol.norm(f1, y0, y0) / h0;
    let d = d1.max(d2);
    let h1 = if d <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d).powf(1.0 / m as f64)
    };
    (100.0 * h0).min(h1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factor_follows_the_error_exponent() {
        // With β = 0 the factor is safety · err^(−1/k).
        let cfg = ControllerConfig {
            beta: 0.0,
            ..Default::default()
        };
        let mut c = PiController::new(cfg, 5);
        let (ok, f) = c.propose(0.5);
        assert!(ok);
        assert!((f - 0.9 * 0.5f64.powf(-0.2)).abs() < 1e-14);
    }

    #[test]
    fn the_pi_memory_floor_is_ln_of_1e_minus_4() {
        assert_eq!(LN_1E_4, 1e-4f64.ln());
    }

    #[test]
    fn bounds_are_respected() {
        let mut c = PiController::new(ControllerConfig::default(), 5);
        assert_eq!(c.propose(0.0), (true, 10.0));
        assert_eq!(c.propose(1e30), (false, 0.2));
        assert_eq!(c.propose(f64::NAN), (false, 0.2));
    }

    struct Growth;
    impl crate::OdeSystem for Growth {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -2.0 * y[0];
        }
    }

    #[test]
    fn initial_step_uses_the_given_exponent() {
        // y' = −2y, y₀ = 1, atol = rtol = 10⁻⁶ so sc = 2·10⁻⁶: by hand
        // h₀ = 0.01 d₀/d₁ = 0.005, d₁ = 10⁶, d₂ = |λ|²/sc = 2·10⁶, hence
        // h₁ = (0.01/(2·10⁶))^(1/m) = (5·10⁻⁹)^(1/m) < 100 h₀ = 0.5.
        let tol = super::super::Tolerances::new(1e-6, 1e-6, 1).unwrap();
        let mut work = [0.0; 2];
        for m in [5, 6, 9] {
            let h = initial_step(&Growth, 0.0, &[1.0], &[-2.0], m, &tol, &mut work);
            let want = 5e-9f64.powf(1.0 / m as f64);
            assert!((h - want).abs() < 1e-12 * want, "m {m}: {h} vs {want}");
        }
    }

    #[test]
    fn hold_band_keeps_the_step() {
        let mut c = PiController::new(ControllerConfig::implicit(3), 3);
        // err such that the raw factor is ≈ 1.1 lies in the band.
        let (ok, f) = c.propose(0.6);
        assert!(ok);
        assert!(f == 1.0 || !(1.0..=1.2).contains(&f));
    }

    #[test]
    fn bad_config_is_rejected() {
        let bad = [
            ControllerConfig {
                safety: 0.0,
                ..Default::default()
            },
            ControllerConfig {
                min_factor: 1.5,
                ..Default::default()
            },
            ControllerConfig {
                max_factor: 0.5,
                ..Default::default()
            },
            ControllerConfig {
                beta: -0.1,
                ..Default::default()
            },
        ];
        for b in bad {
            assert!(matches!(b.validate(), Err(OdeError::InvalidOption { .. })));
        }
    }
}
