//! The high- and low-frequency signature of a mechanical scheme, measured
//! from its stepped amplification matrix ([`super::analysis`]) and set
//! beside theory: the spectral radius ρ∞ at Ω → ∞ (how much of an
//! unresolved frequency survives a step) and the leading terms c·Ωᵖ of the
//! relative period error and of the algorithmic damping ratio at small Ω
//! (how much a resolved frequency is distorted). These are the numbers by
//! which Hilber–Hughes–Taylor (1977) and Chung–Hulbert (1993) compare
//! dissipative schemes.
//!
//! **ρ∞ is a limit that Ω = 10⁴ does not reach for every scheme.** Where
//! eigenvalues coalesce at Ω → ∞ (average acceleration's double −1,
//! WBZ-α's double root, HHT-α with α = −⅓ and Chung–Hulbert's
//! generalized-α with their triple root at −ρ∞) they separate like
//! Ω^{−2/m} for an m-fold root: the spectral radius at Ω = 10⁴ of
//! generalized-α with ρ∞ = 0.5 is 0.50168 (measured; the exact
//! eigenvalues at that Ω, computed to 50 digits, agree), 1.7·10⁻³ above
//! its limit. [`rho_infinity`] therefore measures the limit itself: the
//! characteristic polynomial of the stepped full matrix at Ω = 10⁴ and
//! 2·10⁴, extrapolated in Ω⁻² (for the undamped oscillator a step depends
//! on Ω through Ω² only, in the variables (x, Δt v, Δt² a)), whose roots
//! are grouped into clusters closer than 10⁻³ and each cluster taken by its
//! centroid (a well-conditioned function of the coefficients even where
//! the individual roots of a multiple root are not, Kato 1966);
//! [`SchemeProperties::rho_at_1e4`] and [`SchemeProperties::rho_at_1e6`] keep the
//! plain spectral radii at Ω = 10⁴ and 10⁶ (by stepping) beside it.

use serde::Serialize;

use super::analysis::{Amplification, amplification, full_amplification_matrix, spectral_radius};
use super::catalog::MechEntry;
use super::{MechStepper, MechanicalSystem};
use crate::{Complex64, OdeError};

/// A leading term c·Ωᵖ of a small-Ω expansion. Coefficient 0 with power 0
/// ([`LeadingTerm::ZERO`]) means the quantity vanishes to all orders
/// (measured: below round-off at every sample).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LeadingTerm {
    /// c.
    pub coefficient: f64,
    /// p.
    pub power: u32,
}

impl LeadingTerm {
    /// Identically zero.
    pub const ZERO: LeadingTerm = LeadingTerm {
        coefficient: 0.0,
        power: 0,
    };

    /// c·Ωᵖ.
    pub fn new(coefficient: f64, power: u32) -> Self {
        LeadingTerm { coefficient, power }
    }

    /// `true` for [`LeadingTerm::ZERO`].
    pub fn is_zero(&self) -> bool {
        self.coefficient == 0.0
    }
}

/// Radius of the clusters of [`clustered_spectral_radius`], relative to
/// max(1, |λ|).
pub const CLUSTER_RADIUS: f64 = 1e-3;

/// max |centroid| over the clusters of `roots` (single linkage at
/// [`CLUSTER_RADIUS`]): the spectral radius of a polynomial whose multiple
/// roots are known only to the square or cube root of the coefficients'
/// round-off, while their centroid is known to the round-off itself.
///
/// ```
/// use ode::{Complex64, mechanical::properties::clustered_spectral_radius};
/// // A triple root at −0.5 perturbed as round-off perturbs it: 1e-6 apart.
/// let r = [-0.5 + 1e-6, -0.5 - 0.5e-6, -0.5 - 0.5e-6]
///     .map(|re| Complex64::new(re, 0.0));
/// assert!((clustered_spectral_radius(&r) - 0.5).abs() < 1e-15);
/// ```
pub fn clustered_spectral_radius(roots: &[Complex64]) -> f64 {
    let n = roots.len();
    let mut label: Vec<usize> = (0..n).collect();
    // Single linkage by repeated merging; n ≤ 8.
    loop {
        let mut merged = false;
        for i in 0..n {
            for j in 0..n {
                let tol = CLUSTER_RADIUS * roots[i].norm().max(roots[j].norm()).max(1.0);
                if label[i] != label[j] && (roots[i] - roots[j]).norm() <= tol {
                    let (from, to) = (label[i].max(label[j]), label[i].min(label[j]));
                    label
                        .iter_mut()
                        .filter(|l| **l == from)
                        .for_each(|l| *l = to);
                    merged = true;
                }
            }
        }
        if !merged {
            break;
        }
    }
    let mut rho = 0.0f64;
    for l in 0..n {
        let members: Vec<Complex64> = (0..n)
            .filter(|&i| label[i] == l)
            .map(|i| roots[i])
            .collect();
        if !members.is_empty() {
            let c = members.iter().sum::<Complex64>() / members.len() as f64;
            rho = rho.max(c.norm());
        }
    }
    rho
}

/// Ω at which the high-frequency limit is measured (and twice it).
pub const OMEGA_INFINITY: f64 = 1e4;

/// The spectral radius at Ω → ∞ (undamped), measured from the stepped full
/// amplification matrix (module docs): characteristic polynomials at
/// Ω = 10⁴ and 2·10⁴ extrapolated in Ω⁻², clustered roots. `None` when the
/// coefficients do not settle (they differ by more than 10⁻³ relative
/// between the two Ω): some eigenvalue grows without bound, as for every
/// explicit scheme. `stepper` must be built for one degree of freedom.
///
/// ```
/// use ode::mechanical::{Newmark, properties::rho_infinity};
/// let r = rho_infinity(&mut Newmark::generalized_alpha(0.5, 1).unwrap()).unwrap().unwrap();
/// assert!((r - 0.5).abs() < 1e-6);
/// assert_eq!(rho_infinity(&mut Newmark::central_difference(1)).unwrap(), None);
/// ```
pub fn rho_infinity(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
) -> Result<Option<f64>, OdeError> {
    let poly = |s: &mut dyn MechStepper<dyn MechanicalSystem>, om: f64| {
        full_amplification_matrix(s, om, 0.0).map(|m| m.characteristic_polynomial())
    };
    let c1 = match poly(stepper, OMEGA_INFINITY) {
        Ok(c) => c,
        Err(OdeError::NonFinite { .. }) => return Ok(None),
        Err(e) => return Err(e),
    };
    let c2 = match poly(stepper, 2.0 * OMEGA_INFINITY) {
        Ok(c) => c,
        Err(OdeError::NonFinite { .. }) => return Ok(None),
        Err(e) => return Err(e),
    };
    let mut limit = Vec::with_capacity(c1.len());
    for (a, b) in c1.iter().zip(&c2) {
        if !(a.is_finite() && b.is_finite()) || (b - a).abs() > 1e-3 * a.abs().max(1.0) {
            return Ok(None);
        }
        // c(Ω) = c∞ + kΩ⁻² + O(Ω⁻⁴), and (2Ω)⁻² = Ω⁻²/4.
        limit.push((4.0 * b - a) / 3.0);
    }
    // Trailing zero coefficients are roots at 0 (Newmark's carried a):
    // Durand–Kerner finds them, but dropping them is exact.
    while limit.len() > 1 && limit.last().is_some_and(|c| c.abs() <= 1e-14) {
        limit.pop();
    }
    let c: Vec<Complex64> = limit.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    let roots = crate::multistep::lmm::polynomial_roots(&c);
    Ok(Some(clustered_spectral_radius(&roots)))
}

/// Ω samples of the small-Ω fits: 12 log-spaced values in [10⁻², 10⁻¹].
pub fn small_omegas() -> Vec<f64> {
    (0..12)
        .map(|k| 10f64.powf(-2.0 + k as f64 / 11.0))
        .collect()
}

/// The leading terms of the relative period error and of the algorithmic
/// damping ratio (undamped, so ξ̄ is all algorithmic) measured over
/// [`small_omegas`]: p is the least-squares slope of ln|e| against ln Ω
/// rounded to an integer (`None` if it is more than 0.25 from one or the
/// samples change sign), c the least-squares fit of e/Ωᵖ = c + dΩ² (the
/// expansions of the Newmark family and the α-methods go up in steps of
/// Ω²). A damping ratio below 10⁻¹¹ at every sample is
/// [`LeadingTerm::ZERO`] (round-off on |λ| = 1 gives ~10⁻¹⁴).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SmallOmegaFit {
    /// Measured leading term of T̄/T − 1.
    pub period_error: Option<LeadingTerm>,
    /// Measured leading term of ξ̄.
    pub damping_ratio: Option<LeadingTerm>,
}

/// Measure [`SmallOmegaFit`] for `stepper` (built for one degree of
/// freedom).
///
/// ```
/// use ode::mechanical::{Newmark, properties::small_omega_fit};
/// // Average acceleration: T̄/T − 1 = Ω²/12 + …, no damping.
/// let f = small_omega_fit(&mut Newmark::average_acceleration(1)).unwrap();
/// let p = f.period_error.unwrap();
/// assert!(p.power == 2 && (p.coefficient - 1.0 / 12.0).abs() < 1e-6);
/// assert!(f.damping_ratio.unwrap().is_zero());
/// ```
pub fn small_omega_fit(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
) -> Result<SmallOmegaFit, OdeError> {
    let om = small_omegas();
    let samples = om
        .iter()
        .map(|&w| amplification(stepper, w, 0.0))
        .collect::<Result<Vec<Amplification>, _>>()?;
    let series = |f: &dyn Fn(&Amplification) -> Option<f64>| -> Option<Vec<f64>> {
        samples.iter().map(f).collect()
    };
    let period = series(&|a| a.relative_period_error).and_then(|e| leading_term(&om, &e));
    let damping = series(&|a| a.damping_ratio).and_then(|e| {
        if e.iter().all(|v| v.abs() < 1e-11) {
            Some(LeadingTerm::ZERO)
        } else {
            leading_term(&om, &e)
        }
    });
    Ok(SmallOmegaFit {
        period_error: period,
        damping_ratio: damping,
    })
}

/// c·Ωᵖ fitted to `e` (module docs of [`SmallOmegaFit`]).
fn leading_term(om: &[f64], e: &[f64]) -> Option<LeadingTerm> {
    let sign = e[0].signum();
    if e.iter()
        .any(|v| v.signum() != sign || *v == 0.0 || !v.is_finite())
    {
        return None;
    }
    let abs: Vec<f64> = e.iter().map(|v| v.abs()).collect();
    let slope = crate::fit::loglog_slope(om, &abs);
    let p = slope.round();
    if !((slope - p).abs() <= 0.25 && p >= 1.0) {
        return None;
    }
    // Least squares for y = c + d·s with y = e/Ωᵖ, s = Ω².
    let n = om.len() as f64;
    let (mut sy, mut ss, mut sss, mut ssy) = (0.0, 0.0, 0.0, 0.0);
    for (&w, &v) in om.iter().zip(e) {
        let (y, s) = (v / w.powi(p as i32), w * w);
        sy += y;
        ss += s;
        sss += s * s;
        ssy += s * y;
    }
    let d = (n * ssy - ss * sy) / (n * sss - ss * ss);
    let c = (sy - d * ss) / n;
    Some(LeadingTerm::new(c, p as u32))
}

/// One scheme's ρ∞ and small-Ω leading terms, measured and from theory
/// (the entry's metadata).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SchemeProperties {
    /// Method id.
    pub id: String,
    /// ρ∞ measured as the Ω → ∞ limit ([`rho_infinity`]); `None` when
    /// unbounded.
    pub rho_infinity: Option<f64>,
    /// The spectral radius at Ω = 10⁴ itself (undamped); `None` when the
    /// step overflows there.
    pub rho_at_1e4: Option<f64>,
    /// The spectral radius at Ω = 10⁶ itself (undamped), by stepping;
    /// `None` when the step overflows there. Closer to ρ∞ than
    /// [`rho_at_1e4`](Self::rho_at_1e4) by at least (10²)^(2/3) where roots
    /// coalesce (module docs), but still ~10⁻⁴ from it for a triple root.
    pub rho_at_1e6: Option<f64>,
    /// ρ∞ from theory ([`MechEntry::rho_infinity_theory`]).
    pub rho_infinity_theory: Option<f64>,
    /// Measured leading term of T̄/T − 1.
    pub period_error: Option<LeadingTerm>,
    /// Leading term of T̄/T − 1 from theory.
    pub period_error_theory: Option<LeadingTerm>,
    /// Measured leading term of the algorithmic damping ratio ξ̄.
    pub damping_ratio: Option<LeadingTerm>,
    /// Leading term of ξ̄ from theory.
    pub damping_ratio_theory: Option<LeadingTerm>,
}

/// Measure a catalog scheme's [`SchemeProperties`] and set them beside the
/// entry's theory.
///
/// ```
/// use ode::mechanical::{MechCatalog, properties::properties};
/// let cat = MechCatalog::standard();
/// let p = properties(cat.get("hht_alpha").unwrap()).unwrap();
/// assert!((p.rho_infinity.unwrap() - p.rho_infinity_theory.unwrap()).abs() < 1e-6);
/// ```
pub fn properties(entry: &MechEntry) -> Result<SchemeProperties, OdeError> {
    let mut s = (entry.build)(1)?;
    let finite = |r: f64| Some(r).filter(|r| r.is_finite());
    let rho_at_1e4 = finite(spectral_radius(s.as_mut(), OMEGA_INFINITY, 0.0)?);
    let rho_at_1e6 = finite(spectral_radius(s.as_mut(), 1e6, 0.0)?);
    let fit = small_omega_fit(s.as_mut())?;
    Ok(SchemeProperties {
        id: entry.id.to_string(),
        rho_infinity: rho_infinity(s.as_mut())?,
        rho_at_1e4,
        rho_at_1e6,
        rho_infinity_theory: entry.rho_infinity_theory,
        period_error: fit.period_error,
        period_error_theory: entry.period_error_theory,
        damping_ratio: fit.damping_ratio,
        damping_ratio_theory: entry.damping_ratio_theory,
    })
}
