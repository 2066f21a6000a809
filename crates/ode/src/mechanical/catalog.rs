//! The catalog of mechanical schemes, so studies iterate them by id
//! ([`MechCatalog`], a value like the first-order [`crate::Catalog`]: the
//! standard schemes plus whatever a user registers).

use std::sync::Arc;

use super::alpha::AlphaParams;
use super::properties::LeadingTerm;
use super::{DynMechStepper, LectureNewmark, Newmark, SymplecticEuler, Yoshida4};
use crate::OdeError;

/// Builds a mechanical stepper for a number of degrees of freedom.
pub type MechBuilder = Arc<dyn Fn(usize) -> Result<DynMechStepper, OdeError> + Send + Sync>;

/// One mechanical scheme: its id, constructor and the metadata studies
/// need (theory values to set beside measurements).
#[derive(Clone)]
pub struct MechEntry {
    /// Stable id (the stepper's [`crate::Method::id`]).
    pub id: &'static str,
    /// Newmark β, for members of the Newmark family proper (αm = αf = 0);
    /// the α-methods have theirs in [`alpha`](Self::alpha).
    pub beta: Option<f64>,
    /// Newmark γ, like [`beta`](Self::beta).
    pub gamma: Option<f64>,
    /// The full (αm, αf, β, γ) of the Newmark family and the α-methods.
    pub alpha: Option<AlphaParams>,
    /// Global order of accuracy in x and v (for the lecture's scheme the
    /// order with velocity-dependent forces; 2 without).
    pub order: u32,
    /// Spectral radius at Ω → ∞ on x'' = −ω²x from theory; `None` when it
    /// is unbounded (explicit schemes) or not known.
    pub rho_infinity_theory: Option<f64>,
    /// Leading term of the relative period error T̄/T − 1 at small Ω
    /// (undamped) from theory; `None` where not derived.
    pub period_error_theory: Option<LeadingTerm>,
    /// Leading term of the algorithmic damping ratio ξ̄ at small Ω
    /// (undamped) from theory ([`LeadingTerm::ZERO`] for a
    /// non-dissipative scheme); `None` where not derived.
    pub damping_ratio_theory: Option<LeadingTerm>,
    /// Constructor.
    pub build: MechBuilder,
}

impl std::fmt::Debug for MechEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MechEntry")
            .field("id", &self.id)
            .field("alpha", &self.alpha)
            .field("order", &self.order)
            .finish()
    }
}

impl MechEntry {
    /// An entry with no theory metadata (fill the public fields as known).
    ///
    /// ```
    /// use ode::mechanical::{MechEntry, SymplecticEuler};
    /// let e = MechEntry::new("my_euler", 1, |n| Ok(Box::new(SymplecticEuler::new(n))));
    /// assert_eq!((e.build)(2).unwrap().id(), "symplectic_euler");
    /// ```
    pub fn new(
        id: &'static str,
        order: u32,
        build: impl Fn(usize) -> Result<DynMechStepper, OdeError> + Send + Sync + 'static,
    ) -> Self {
        MechEntry {
            id,
            beta: None,
            gamma: None,
            alpha: None,
            order,
            rho_infinity_theory: None,
            period_error_theory: None,
            damping_ratio_theory: None,
            build: Arc::new(build),
        }
    }

    /// An entry of the Newmark family or an α-method with parameters
    /// `params`: order, ρ∞ and the small-Ω leading terms from
    /// [`AlphaParams`]' theory; [`beta`](Self::beta) and
    /// [`gamma`](Self::gamma) set for Newmark proper (αm = αf = 0).
    ///
    /// ```
    /// use ode::mechanical::{AlphaParams, MechCatalog, MechEntry, Newmark};
    /// // Generalized-α at ρ∞ = 0.5 under an id of the caller's choice.
    /// let p = AlphaParams::generalized(0.5).unwrap();
    /// let e = MechEntry::alpha("ga_0_5", p, move |n| {
    ///     Ok(Box::new(Newmark::with_params(p, n, Default::default())?))
    /// });
    /// assert_eq!(e.rho_infinity_theory, Some(0.5));
    /// let mut cat = MechCatalog::empty();
    /// cat.register(e);
    /// assert_eq!(cat.build("ga_0_5", 2).unwrap().id(), "generalized_alpha");
    /// ```
    pub fn alpha(
        id: &'static str,
        params: AlphaParams,
        build: impl Fn(usize) -> Result<DynMechStepper, OdeError> + Send + Sync + 'static,
    ) -> Self {
        let newmark = params.alpha_m() == 0.0 && params.alpha_f() == 0.0;
        MechEntry {
            id,
            beta: newmark.then_some(params.beta()),
            gamma: newmark.then_some(params.gamma()),
            alpha: Some(params),
            order: params.order(),
            rho_infinity_theory: params.rho_infinity_theory(),
            period_error_theory: params.period_error_theory(),
            damping_ratio_theory: params.damping_ratio_theory(),
            build: Arc::new(build),
        }
    }
}

/// The mechanical schemes studies run, by id.
///
/// ```
/// use ode::mechanical::MechCatalog;
/// let cat = MechCatalog::standard();
/// assert!(cat.ids().any(|id| id == "generalized_alpha"));
/// let s = cat.build("hht_alpha", 3).unwrap();
/// assert_eq!(s.carried_len(), 3); // aₙ per degree of freedom
/// assert!(cat.build("no_such", 1).is_err());
/// ```
#[derive(Debug, Clone, Default)]
pub struct MechCatalog {
    entries: Vec<MechEntry>,
}

/// HHT's α of the standard `hht_alpha` entry (and WBZ's of `wbz_alpha`):
/// ρ∞ = 0.9/1.1 ≈ 0.818.
pub const DEFAULT_ALPHA: f64 = -0.1;

/// ρ∞ of the standard `generalized_alpha` entry.
pub const DEFAULT_RHO_INFINITY: f64 = 0.8;

impl MechCatalog {
    /// An empty catalog.
    pub fn empty() -> Self {
        MechCatalog::default()
    }

    /// Every mechanical scheme the crate ships: the Newmark presets, the
    /// α-methods `hht_alpha` (α = −0.1), `wbz_alpha` (α = −0.1) and
    /// `generalized_alpha` (ρ∞ = 0.8), then `symplectic_euler`, `yoshida4`
    /// and `lecture_newmark`. The general `newmark` (any β, γ) is
    /// [`Newmark::new`] and the α-methods at other parameters
    /// [`Newmark::hht_alpha`], [`Newmark::wbz_alpha`],
    /// [`Newmark::generalized_alpha`]: register them with
    /// [`MechEntry::alpha`] under ids of your choice.
    pub fn standard() -> Self {
        let mut c = MechCatalog::empty();
        fn nm(
            c: &mut MechCatalog,
            id: &'static str,
            beta: f64,
            gamma: f64,
            build: fn(usize) -> Newmark,
        ) {
            let p = AlphaParams::newmark(beta, gamma).expect("valid preset");
            c.register(MechEntry::alpha(id, p, move |n| Ok(Box::new(build(n)))));
        }
        nm(
            &mut c,
            "constant_acceleration",
            0.0,
            0.0,
            Newmark::constant_acceleration,
        );
        nm(
            &mut c,
            "central_difference",
            0.0,
            0.5,
            Newmark::central_difference,
        );
        nm(
            &mut c,
            "average_acceleration",
            0.25,
            0.5,
            Newmark::average_acceleration,
        );
        nm(
            &mut c,
            "linear_acceleration",
            1.0 / 6.0,
            0.5,
            Newmark::linear_acceleration,
        );
        nm(&mut c, "fox_goodwin", 1.0 / 12.0, 0.5, Newmark::fox_goodwin);
        nm(
            &mut c,
            "newmark_dissipative",
            0.3025,
            0.6,
            Newmark::newmark_dissipative,
        );
        let hht = AlphaParams::hht(DEFAULT_ALPHA).expect("valid default");
        c.register(MechEntry::alpha("hht_alpha", hht, |n| {
            Ok(Box::new(Newmark::hht_alpha(DEFAULT_ALPHA, n)?))
        }));
        let wbz = AlphaParams::wbz(DEFAULT_ALPHA).expect("valid default");
        c.register(MechEntry::alpha("wbz_alpha", wbz, |n| {
            Ok(Box::new(Newmark::wbz_alpha(DEFAULT_ALPHA, n)?))
        }));
        let ga = AlphaParams::generalized(DEFAULT_RHO_INFINITY).expect("valid default");
        c.register(MechEntry::alpha("generalized_alpha", ga, |n| {
            Ok(Box::new(Newmark::generalized_alpha(
                DEFAULT_RHO_INFINITY,
                n,
            )?))
        }));
        // Undamped, symplectic Euler's A has trace 2 − Ω² and determinant 1,
        // as central difference's, and the lecture's scheme is velocity
        // Verlet: both share central difference's −Ω²/24 and |λ| = 1.
        let cd_period = Some(LeadingTerm::new(-1.0 / 24.0, 2));
        let mut e = MechEntry::new("symplectic_euler", 1, |n| {
            Ok(Box::new(SymplecticEuler::new(n)))
        });
        e.period_error_theory = cd_period;
        e.damping_ratio_theory = Some(LeadingTerm::ZERO);
        c.register(e);
        let mut e = MechEntry::new("yoshida4", 4, |n| Ok(Box::new(Yoshida4::new(n))));
        e.damping_ratio_theory = Some(LeadingTerm::ZERO);
        c.register(e);
        let mut e = MechEntry::new("lecture_newmark", 1, |n| {
            Ok(Box::new(LectureNewmark::new(n)))
        });
        e.period_error_theory = cd_period;
        e.damping_ratio_theory = Some(LeadingTerm::ZERO);
        c.register(e);
        c
    }

    /// Register `entry` (replacing one of the same id, in its place).
    pub fn register(&mut self, entry: MechEntry) {
        if let Some(e) = self.entries.iter_mut().find(|e| e.id == entry.id) {
            *e = entry;
        } else {
            self.entries.push(entry);
        }
    }

    /// All entries in registration order.
    pub fn entries(&self) -> &[MechEntry] {
        &self.entries
    }

    /// All ids in registration order.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|e| e.id)
    }

    /// The entry `id`.
    pub fn get(&self, id: &str) -> Option<&MechEntry> {
        self.entries.iter().find(|e| e.id == id)
    }

    /// Build the scheme `id` for `dof` degrees of freedom;
    /// [`OdeError::UnknownMethod`] if no entry has this id.
    pub fn build(&self, id: &str, dof: usize) -> Result<DynMechStepper, OdeError> {
        let e = self
            .get(id)
            .ok_or_else(|| OdeError::UnknownMethod { id: id.to_string() })?;
        (e.build)(dof)
    }
}

impl<'a> IntoIterator for &'a MechCatalog {
    type Item = &'a MechEntry;
    type IntoIter = std::slice::Iter<'a, MechEntry>;
    fn into_iter(self) -> Self::IntoIter {
        self.entries.iter()
    }
}

/// The entries of [`MechCatalog::standard`], the Newmark presets first
/// (kept for callers that iterate a list).
///
/// ```
/// let ids: Vec<_> = ode::mechanical::catalog().iter().map(|e| e.id).collect();
/// assert!(ids.contains(&"lecture_newmark") && ids.contains(&"yoshida4"));
/// let cd = ode::mechanical::catalog()[1].clone();
/// let s = (cd.build)(3).unwrap();
/// assert_eq!(s.id(), cd.id);
/// ```
pub fn catalog() -> Vec<MechEntry> {
    MechCatalog::standard().entries
}
