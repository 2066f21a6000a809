//! The α-methods of structural dynamics: Hilber–Hughes–Taylor (HHT-α),
//! Wood–Bossak–Zienkiewicz (WBZ-α) and Chung–Hulbert's generalized-α, as
//! parameters of the one Newmark-family stepper [`Newmark`].
//!
//! All of them keep Newmark's updates (slide "Newmark Methods")
//!
//! xₙ₊₁ = xₙ + Δt vₙ + Δt²[(½ − β)aₙ + βaₙ₊₁],
//! vₙ₊₁ = vₙ + Δt[(1 − γ)aₙ + γaₙ₊₁],
//!
//! and weigh the equation of motion between tₙ and tₙ₊₁ (Chung & Hulbert
//! 1993, J. Appl. Mech. 60:371, eq. (2)–(4), with x_{n+1−α} = (1 − α)xₙ₊₁ + αxₙ):
//!
//! M[(1 − αm)aₙ₊₁ + αm aₙ] = F(tₙ₊₁ − αfΔt, (1 − αf)xₙ₊₁ + αf xₙ, (1 − αf)vₙ₊₁ + αf vₙ).
//!
//! On a linear system F = −Kx − Cv this is Chung–Hulbert's form exactly (the
//! force of the weighted state is the weighted force); for nonlinear F the
//! force is evaluated at the weighted state (the "generalized midpoint"
//! reading), so no force of the previous step has to be kept. In the
//! residual form of [`super::solve`] the unknown is u = aₙ₊₁ with
//! s = 1 − αm, c = 1, ψ = −αm aₙ/(1 − αm), cₓ = (1 − αf)βΔt² and
//! c_v = (1 − αf)γΔt: a plain residual on the one Newton.
//!
//! Special cases (sign conventions of Chung–Hulbert, who write HHT's α as
//! −αf and WBZ's α as αm):
//! - Newmark: αm = αf = 0;
//! - HHT-α (Hilber, Hughes & Taylor 1977, Earthq. Eng. Struct. Dyn. 5:283):
//!   αm = 0, αf = −α, γ = ½ − α, β = ¼(1 − α)², α ∈ [−⅓, 0];
//! - WBZ-α (Wood, Bossak & Zienkiewicz 1980, Int. J. Numer. Meth. Eng.
//!   15:1562): αm = α, αf = 0, γ = ½ − α, β = ¼(1 − α)², α ∈ [−1, 0];
//! - generalized-α with Chung–Hulbert's optimal parameters for a spectral
//!   radius ρ∞ ∈ [0, 1] at Ω → ∞: αm = (2ρ∞ − 1)/(ρ∞ + 1),
//!   αf = ρ∞/(ρ∞ + 1), γ = ½ − αm + αf, β = ¼(1 − αm + αf)².
//!
//! Every one of these is second order in x and v (γ = ½ − αm + αf) and
//! unconditionally stable on x'' = −ω²x (αm ≤ αf ≤ ½,
//! β ≥ ¼ + ½(αf − αm); Chung–Hulbert eq. (24)). The scheme carries aₙ,
//! which is *not* M⁻¹F(tₙ, xₙ, vₙ) here: one step is a 3×3 map of
//! (x, v, a) per degree of freedom, with a third, spurious eigenvalue that
//! tends to αm/(αm − 1) as Ω → 0.
//!
//! Leading terms at small Ω = ωΔt (undamped), with λ = e^{Ω̄(−ξ̄ ± i)} the
//! principal eigenvalues, relative period error T̄/T − 1 = Ω/Ω̄ − 1 and
//! algorithmic damping ratio ξ̄, derived here by a series expansion of the
//! characteristic polynomial det(A − λI) = 0 in Ω with λ = exp(iΩ + z₂Ω² + …)
//! (sympy; cross-checked by measurement in `tests/mechanical_alpha.rs`):
//! - Newmark (β, γ), or any αm = αf (the characteristic polynomial then
//!   factors into Newmark(β, γ)'s times (λ(αm − 1) − αm)):
//!   T̄/T − 1 = (β/2 + γ²/8 − 3γ/8 + 11/96)Ω² + …, i.e. (β/2 − 1/24)Ω² for
//!   γ = ½ (average acceleration Ω²/12, central difference −Ω²/24), and
//!   −Ω⁴/480 for Fox–Goodwin (β = 1/12, γ = ½);
//!   ξ̄ = ½(γ − ½)Ω + O(Ω³), zero to all orders for γ = ½;
//! - second-order α-schemes: T̄/T − 1 = [½(β − αf² + αmαf) − 1/24]Ω² + …,
//!   ξ̄ = ½(αf − αm)(β − αf + αmαf)Ω³ + O(Ω⁵); hence
//!   HHT-α: (1/12 − α/4 − 3α²/8)Ω² and −α(1 + α)²Ω³/8;
//!   WBZ-α: (1/12 − α/4 + α²/8)Ω² and −α(1 − α)²Ω³/8;
//!   generalized-α: (11ρ⁴ + 8ρ³ − 6ρ² + 8ρ + 11)/(24(1 + ρ)⁴)·Ω² and
//!   (1 − ρ)³/(2(1 + ρ)³)·Ω³ (ρ = ρ∞).

use serde::Serialize;

use super::Newmark;
use super::properties::{LeadingTerm, clustered_spectral_radius};
use crate::{Complex64, OdeError};

/// Which named family a parameter set came from; it decides the stepper's
/// id and the closed form of ρ∞.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[non_exhaustive]
pub enum AlphaFamily {
    /// Newmark(β, γ): αm = αf = 0.
    Newmark,
    /// HHT-α with its α ∈ [−⅓, 0].
    Hht {
        /// HHT's α.
        alpha: f64,
    },
    /// WBZ-α with its α ∈ [−1, 0].
    Wbz {
        /// WBZ's α.
        alpha: f64,
    },
    /// Generalized-α with Chung–Hulbert's optimal parameters.
    Generalized {
        /// The spectral radius at Ω → ∞, in [0, 1].
        rho_infinity: f64,
    },
    /// Any αm, αf, β, γ.
    Custom,
}

/// The four parameters (αm, αf, β, γ) of a Newmark-family α-scheme (module
/// docs), validated at construction.
///
/// ```
/// use ode::mechanical::AlphaParams;
/// let p = AlphaParams::generalized(0.5).unwrap();
/// assert!((p.alpha_m() - 0.0).abs() < 1e-15 && (p.alpha_f() - 1.0 / 3.0).abs() < 1e-15);
/// // ρ∞ = ½ is HHT-α with α = −⅓.
/// let h = AlphaParams::hht(-1.0 / 3.0).unwrap();
/// assert!((p.beta() - h.beta()).abs() < 1e-15 && (p.gamma() - h.gamma()).abs() < 1e-15);
/// assert!(AlphaParams::hht(-0.5).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AlphaParams {
    alpha_m: f64,
    alpha_f: f64,
    beta: f64,
    gamma: f64,
    family: AlphaFamily,
}

fn invalid(name: &'static str, v: f64, allowed: &'static str) -> OdeError {
    OdeError::InvalidOption {
        name,
        value: v.to_string(),
        allowed,
    }
}

impl AlphaParams {
    /// Newmark(β, γ): αm = αf = 0. Errors: [`OdeError::InvalidOption`]
    /// unless β and γ are finite and ≥ 0.
    pub fn newmark(beta: f64, gamma: f64) -> Result<Self, OdeError> {
        for (name, v) in [("beta", beta), ("gamma", gamma)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(name, v, "finite and ≥ 0"));
            }
        }
        Ok(AlphaParams {
            alpha_m: 0.0,
            alpha_f: 0.0,
            beta,
            gamma,
            family: AlphaFamily::Newmark,
        })
    }

    /// HHT-α (Hilber, Hughes & Taylor 1977): αm = 0, αf = −α,
    /// γ = ½ − α, β = ¼(1 − α)². Second order; unconditionally stable for
    /// α ∈ [−⅓, 0], with ρ∞ = (1 + α)/(1 − α) ∈ [½, 1] (α = 0 is average
    /// acceleration; α = −⅓ puts a triple eigenvalue at −½ at Ω → ∞).
    /// Errors: [`OdeError::InvalidOption`] for α outside [−⅓, 0].
    pub fn hht(alpha: f64) -> Result<Self, OdeError> {
        // −⅓ as the user types it (-1.0 / 3.0) must pass.
        if !(alpha.is_finite() && (-1.0 / 3.0..=0.0).contains(&alpha)) {
            return Err(invalid("hht alpha", alpha, "in [−1/3, 0]"));
        }
        Ok(AlphaParams {
            alpha_m: 0.0,
            alpha_f: -alpha,
            beta: 0.25 * (1.0 - alpha) * (1.0 - alpha),
            gamma: 0.5 - alpha,
            family: AlphaFamily::Hht { alpha },
        })
    }

    /// WBZ-α (Wood, Bossak & Zienkiewicz 1980): αm = α, αf = 0,
    /// γ = ½ − α, β = ¼(1 − α)². Second order; unconditionally stable for
    /// every α ≤ 0 (Chung–Hulbert's condition αm ≤ αf ≤ ½,
    /// β ≥ ¼ + ½(αf − αm) holds since β − ¼ + α/2 = α²/4), with a double
    /// eigenvalue −(1 + α)/(1 − α) at Ω → ∞: ρ∞ = (1 + α)/(1 − α), which
    /// covers [0, 1] for α ∈ [−1, 0] (α = −1 is generalized-α with ρ∞ = 0).
    /// Errors: [`OdeError::InvalidOption`] for α outside [−1, 0].
    pub fn wbz(alpha: f64) -> Result<Self, OdeError> {
        if !(alpha.is_finite() && (-1.0..=0.0).contains(&alpha)) {
            return Err(invalid("wbz alpha", alpha, "in [−1, 0]"));
        }
        Ok(AlphaParams {
            alpha_m: alpha,
            alpha_f: 0.0,
            beta: 0.25 * (1.0 - alpha) * (1.0 - alpha),
            gamma: 0.5 - alpha,
            family: AlphaFamily::Wbz { alpha },
        })
    }

    /// Generalized-α with Chung & Hulbert's (1993) optimal parameters for
    /// the spectral radius ρ∞ ∈ [0, 1] at Ω → ∞: αm = (2ρ∞ − 1)/(ρ∞ + 1),
    /// αf = ρ∞/(ρ∞ + 1), γ = ½ − αm + αf, β = ¼(1 − αm + αf)². Second
    /// order, unconditionally stable, and at Ω → ∞ all three eigenvalues
    /// meet at −ρ∞ (the choice that minimises low-frequency damping for a
    /// given ρ∞). ρ∞ = 1 is non-dissipative (principal eigenvalues those of
    /// average acceleration, spurious one −1); ρ∞ = 0 annihilates the
    /// highest frequencies in one step (asymptotic annihilation).
    /// Errors: [`OdeError::InvalidOption`] for ρ∞ outside [0, 1].
    pub fn generalized(rho_infinity: f64) -> Result<Self, OdeError> {
        if !(rho_infinity.is_finite() && (0.0..=1.0).contains(&rho_infinity)) {
            return Err(invalid("rho_infinity", rho_infinity, "in [0, 1]"));
        }
        let r = rho_infinity;
        let am = (2.0 * r - 1.0) / (r + 1.0);
        let af = r / (r + 1.0);
        let d = 1.0 - am + af;
        Ok(AlphaParams {
            alpha_m: am,
            alpha_f: af,
            beta: 0.25 * d * d,
            gamma: 0.5 - am + af,
            family: AlphaFamily::Generalized { rho_infinity: r },
        })
    }

    /// Any (αm, αf, β, γ). Errors: [`OdeError::InvalidOption`] unless all are
    /// finite, αm < 1 and αf < 1 (the weights 1 − αm of aₙ₊₁ and 1 − αf of
    /// the new state must be positive), β ≥ 0 and γ ≥ 0. Stability and
    /// order are then the caller's choice: second order iff
    /// γ = ½ − αm + αf, unconditionally stable (Chung–Hulbert) if also
    /// αm ≤ αf ≤ ½ and β ≥ ¼ + ½(αf − αm).
    pub fn new(alpha_m: f64, alpha_f: f64, beta: f64, gamma: f64) -> Result<Self, OdeError> {
        for (name, v) in [("alpha_m", alpha_m), ("alpha_f", alpha_f)] {
            if !(v.is_finite() && v < 1.0) {
                return Err(invalid(name, v, "finite and < 1"));
            }
        }
        let mut p = Self::newmark(beta, gamma)?;
        p.alpha_m = alpha_m;
        p.alpha_f = alpha_f;
        if alpha_m != 0.0 || alpha_f != 0.0 {
            p.family = AlphaFamily::Custom;
        }
        Ok(p)
    }

    /// αm, the weight of aₙ in the inertia term.
    pub fn alpha_m(&self) -> f64 {
        self.alpha_m
    }
    /// αf, the weight of (xₙ, vₙ, tₙ) in the force term.
    pub fn alpha_f(&self) -> f64 {
        self.alpha_f
    }
    /// Newmark β.
    pub fn beta(&self) -> f64 {
        self.beta
    }
    /// Newmark γ.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }
    /// The named family these parameters came from.
    pub fn family(&self) -> AlphaFamily {
        self.family
    }

    /// The stepper id of the family: `newmark`, `hht_alpha`, `wbz_alpha`,
    /// `generalized_alpha` or `alpha_family` (custom).
    pub fn id(&self) -> &'static str {
        match self.family {
            AlphaFamily::Newmark => "newmark",
            AlphaFamily::Hht { .. } => "hht_alpha",
            AlphaFamily::Wbz { .. } => "wbz_alpha",
            AlphaFamily::Generalized { .. } => "generalized_alpha",
            AlphaFamily::Custom => "alpha_family",
        }
    }

    /// Second order iff γ = ½ − αm + αf (Chung–Hulbert eq. (16); Newmark's
    /// γ = ½), first order otherwise.
    pub fn order(&self) -> u32 {
        if (self.gamma - (0.5 - self.alpha_m + self.alpha_f)).abs() <= 1e-12 {
            2
        } else {
            1
        }
    }

    /// Chung–Hulbert's sufficient condition for unconditional stability of
    /// a second-order scheme on x'' = −ω²x: αm ≤ αf ≤ ½ and
    /// β ≥ ¼ + ½(αf − αm); for Newmark (αm = αf = 0) it is Newmark's
    /// 2β ≥ γ ≥ ½.
    pub fn unconditionally_stable(&self) -> bool {
        let (am, af) = (self.alpha_m, self.alpha_f);
        let eps = 1e-14;
        if am == 0.0 && af == 0.0 {
            return self.gamma >= 0.5 - eps && 2.0 * self.beta >= self.gamma - eps;
        }
        self.order() == 2
            && am <= af + eps
            && af <= 0.5 + eps
            && self.beta >= 0.25 + 0.5 * (af - am) - eps
    }

    /// The spectral radius at Ω → ∞ from theory (undamped), `None` when it
    /// is unbounded (β = 0: the explicit x update lets some eigenvalue grow
    /// like Ω²). HHT-α and WBZ-α: (1 + α)/(1 − α); generalized-α: its ρ∞;
    /// Newmark (and any αm = αf): the larger root modulus of
    /// βλ² + (γ + ½ − 2β)λ + (β − γ + ½) = 0 (with the spurious
    /// |αm/(αm − 1)| when αm ≠ 0); otherwise the largest root modulus of the
    /// Ω → ∞ limit of the characteristic cubic,
    /// 2β(1 − αf)λ³ + (6αfβ − 2αfγ − αf − 4β + 2γ + 1)λ² +
    /// (−6αfβ + 4αfγ + 2β − 2γ + 1)λ + (2αfβ − 2αfγ + αf) = 0
    /// (derived from det(A − λI) in the variables (x, Δt v, Δt² a), where
    /// the limit exists), with coalescing roots taken by their centroid.
    ///
    /// ```
    /// use ode::mechanical::AlphaParams;
    /// let avg = AlphaParams::newmark(0.25, 0.5).unwrap();
    /// assert!((avg.rho_infinity_theory().unwrap() - 1.0).abs() < 1e-12);
    /// // β = (γ + ½)²/4: a double root at −(γ + ½ − 2β)/(2β) = −9/11.
    /// let diss = AlphaParams::newmark(0.3025, 0.6).unwrap();
    /// assert!((diss.rho_infinity_theory().unwrap() - 9.0 / 11.0).abs() < 1e-12);
    /// assert_eq!(AlphaParams::newmark(0.0, 0.5).unwrap().rho_infinity_theory(), None);
    /// ```
    pub fn rho_infinity_theory(&self) -> Option<f64> {
        let (am, af, b, g) = (self.alpha_m, self.alpha_f, self.beta, self.gamma);
        match self.family {
            AlphaFamily::Hht { alpha } | AlphaFamily::Wbz { alpha } => {
                return Some((1.0 + alpha) / (1.0 - alpha));
            }
            AlphaFamily::Generalized { rho_infinity } => return Some(rho_infinity),
            _ => {}
        }
        if b == 0.0 {
            return None;
        }
        if am == af {
            let spurious = if am == 0.0 {
                0.0
            } else {
                (am / (am - 1.0)).abs()
            };
            return Some(newmark_limit_radius(b, g).max(spurious));
        }
        let c = [
            2.0 * b * (1.0 - af),
            6.0 * af * b - 2.0 * af * g - af - 4.0 * b + 2.0 * g + 1.0,
            -6.0 * af * b + 4.0 * af * g + 2.0 * b - 2.0 * g + 1.0,
            2.0 * af * b - 2.0 * af * g + af,
        ];
        let c: Vec<Complex64> = c.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        let roots = crate::multistep::lmm::polynomial_roots(&c);
        Some(clustered_spectral_radius(&roots))
    }

    /// Leading term c·Ωᵖ of the relative period error T̄/T − 1 at small Ω
    /// (undamped), from the series expansion in the module docs; `None`
    /// where no expansion was derived (a first-order scheme with αm ≠ αf,
    /// or a vanishing Ω² coefficient outside Newmark).
    pub fn period_error_theory(&self) -> Option<LeadingTerm> {
        let (am, af, b, g) = (self.alpha_m, self.alpha_f, self.beta, self.gamma);
        if am == af {
            let c2 = b / 2.0 + g * g / 8.0 - 3.0 * g / 8.0 + 11.0 / 96.0;
            if c2.abs() > 1e-14 {
                return Some(LeadingTerm::new(c2, 2));
            }
            let c4 = -(11520.0 * b * b + 5760.0 * b * g * g - 17280.0 * b * g + 5280.0 * b
                - 2160.0 * g.powi(4)
                + 1440.0 * g.powi(3)
                + 9240.0 * g * g
                - 8280.0 * g
                + 2057.0)
                / 92160.0;
            return Some(LeadingTerm::new(c4, 4));
        }
        if self.order() != 2 {
            return None;
        }
        let c2 = 0.5 * (b - af * af + am * af) - 1.0 / 24.0;
        (c2.abs() > 1e-14).then(|| LeadingTerm::new(c2, 2))
    }

    /// Leading term c·Ωᵖ of the algorithmic damping ratio ξ̄ at small Ω
    /// (undamped), from the series expansion in the module docs:
    /// [`LeadingTerm::ZERO`] when ξ̄ vanishes to all orders (αm = αf with
    /// γ = ½: the principal eigenvalues are those of a non-dissipative
    /// Newmark scheme, |λ| = 1 while stable); `None` where no expansion was
    /// derived.
    pub fn damping_ratio_theory(&self) -> Option<LeadingTerm> {
        let (am, af, b, g) = (self.alpha_m, self.alpha_f, self.beta, self.gamma);
        if am == af {
            return Some(if g == 0.5 {
                LeadingTerm::ZERO
            } else {
                LeadingTerm::new(0.5 * (g - 0.5), 1)
            });
        }
        if self.order() != 2 {
            return None;
        }
        let c3 = 0.5 * (af - am) * (b - af + am * af);
        (c3 != 0.0).then(|| LeadingTerm::new(c3, 3))
    }
}

/// The larger root modulus of βλ² + (γ + ½ − 2β)λ + (β − γ + ½) = 0, the
/// Ω → ∞ limit of Newmark's characteristic polynomial (β > 0).
fn newmark_limit_radius(b: f64, g: f64) -> f64 {
    let (p, q) = ((g + 0.5 - 2.0 * b) / b, (b - g + 0.5) / b);
    // Discriminant (γ + ½)² − 4β, scaled: exactly 0 for the double roots of
    // average acceleration and β = (γ + ½)²/4, where round-off would
    // otherwise turn into a √ε error.
    let disc = ((g + 0.5) * (g + 0.5) - 4.0 * b) / (b * b);
    if disc.abs() <= 1e-14 * (1.0 + p * p) {
        (0.5 * p).abs()
    } else if disc < 0.0 {
        q.abs().sqrt()
    } else {
        let s = disc.sqrt();
        let (r1, r2) = (0.5 * (-p + s), 0.5 * (-p - s));
        r1.abs().max(r2.abs())
    }
}

impl Newmark {
    /// HHT-α for `dof` degrees of freedom, id `hht_alpha` ([`AlphaParams::hht`]:
    /// α ∈ [−⅓, 0], ρ∞ = (1 + α)/(1 − α), second order, unconditionally
    /// stable). The catalog entry `hht_alpha` is α = −0.1 (ρ∞ = 9/11 ≈ 0.818,
    /// the moderate dissipation HHT recommend); this builds any α.
    ///
    /// ```
    /// use ode::{Method, mechanical::Newmark};
    /// let s = Newmark::hht_alpha(-0.3, 2).unwrap();
    /// assert_eq!((s.id(), s.order()), ("hht_alpha", 2));
    /// assert!(Newmark::hht_alpha(0.1, 2).is_err());
    /// ```
    pub fn hht_alpha(alpha: f64, dof: usize) -> Result<Self, OdeError> {
        Self::with_params(AlphaParams::hht(alpha)?, dof, Default::default())
    }

    /// WBZ-α for `dof` degrees of freedom, id `wbz_alpha`
    /// ([`AlphaParams::wbz`]: α ∈ [−1, 0], ρ∞ = (1 + α)/(1 − α)). The
    /// catalog entry `wbz_alpha` is α = −0.1, the same ρ∞ as the `hht_alpha`
    /// entry, so the two show the different placement of their damping.
    pub fn wbz_alpha(alpha: f64, dof: usize) -> Result<Self, OdeError> {
        Self::with_params(AlphaParams::wbz(alpha)?, dof, Default::default())
    }

    /// Generalized-α for `dof` degrees of freedom with spectral radius
    /// ρ∞ ∈ [0, 1] at Ω → ∞, id `generalized_alpha`
    /// ([`AlphaParams::generalized`]). The catalog entry `generalized_alpha`
    /// is ρ∞ = 0.8, inside the 0.5–0.8 range commonly recommended, with
    /// dissipation comparable to the `hht_alpha` entry's ρ∞ ≈ 0.818.
    ///
    /// ```
    /// use ode::mechanical::{MechStepper, Newmark, systems::DampedOscillator};
    /// let osc = DampedOscillator::new(1.0, 0.0, 1.0);
    /// let mut s = Newmark::generalized_alpha(0.5, 1).unwrap();
    /// let (mut x, mut v) = ([1.0], [0.0]);
    /// for k in 0..100 {
    ///     s.step(&osc, k as f64 * 0.01, 0.01, &mut x, &mut v).unwrap();
    /// }
    /// assert!((x[0] - 1f64.cos()).abs() < 1e-4 && (v[0] + 1f64.sin()).abs() < 1e-4);
    /// ```
    pub fn generalized_alpha(rho_infinity: f64, dof: usize) -> Result<Self, OdeError> {
        Self::with_params(
            AlphaParams::generalized(rho_infinity)?,
            dof,
            Default::default(),
        )
    }
}
