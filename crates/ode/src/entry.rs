//! One catalog entry: a method's id, what studies need to know about it
//! ([`MethodInfo`]), and how to build it.
//!
//! This module sits below the families and the catalog: every family
//! (`explicit`, `adaptive`, `implicit`, …) exports its entries as a
//! `catalog_entries()` function built from the constructors here, and
//! [`crate::Catalog::standard`] concatenates them. No family imports the
//! catalog, and the catalog imports no family internals.
//!
//! # Registering a method is one line
//!
//! | what you have | the line |
//! |---|---|
//! | an explicit tableau | `Entry::tableau(my_tableau)?` |
//! | an explicit tableau with embedded weights b̂ | `Entry::tableau(my_pair)?` (runs fixed-step and adaptively) |
//! | a stepper type (any family) | `Entry::fixed("id", \|n\| MyStepper::new(n))?` |
//! | a stepper that is also an [`AdaptiveStepper`] | `Entry::adaptive("id", \|n\| MyStepper::new(n))?` |
//!
//! The metadata is read off the method itself (a probe built once at
//! dimension 1): order, implicitness and A/L-stability from
//! [`Method`], embedded and dense orders from [`AdaptiveStepper`]. What a
//! probe cannot tell is added with the chainable setters
//! [`Entry::multistep`], [`Entry::fit_window`] and [`Entry::family`].
//!
//! Tableau and embedded-pair entries are *monomorphised* by
//! [`crate::solve()`]: the solve is compiled for the caller's system type, so
//! the right-hand side inlines into the stage loop. Entries from a builder
//! run through a boxed stepper (one virtual call per step, one per
//! right-hand side), which is what an implicit method pays anyway next to
//! its linear algebra.

use std::sync::Arc;

use crate::adaptive::{AdaptiveStepper, EmbeddedPair, EmbeddedRk};
use crate::explicit::{ExplicitCoefficients, ExplicitRk, SspRk2, SspRk3};
use crate::stepper::{DynStepper, Method, Stepper};
use crate::tableau::Tableau;
use crate::{OdeError, OdeSystem};

/// The family a method belongs to; studies pick what they can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub enum Family {
    /// Explicit one-step method for y' = f(t, y).
    Explicit,
    /// Implicit one-step method for y' = f(t, y).
    Implicit,
    /// Method with an embedded error estimate and dense output: it runs
    /// fixed-step through [`crate::Catalog::build`] and adaptively through
    /// [`crate::Catalog::build_adaptive`] (and both through [`crate::solve()`]).
    Adaptive,
}

/// The error band in which a convergence study fits a method's order:
/// above the floor set by round-off (and, for implicit methods, by the
/// Newton tolerance), below the pre-asymptotic regime.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FitWindow {
    /// Smallest error that still measures truncation error.
    pub floor: f64,
    /// Largest error that is already asymptotic.
    pub ceiling: f64,
}

impl FitWindow {
    /// (10⁻¹², 10⁻⁴): the window of the convergence study for methods whose
    /// only floor is round-off.
    pub const DEFAULT: FitWindow = FitWindow {
        floor: 1e-12,
        ceiling: 1e-4,
    };
}

impl Default for FitWindow {
    fn default() -> Self {
        FitWindow::DEFAULT
    }
}

/// What studies, tests and the CLI need to know about a method without
/// building it.
///
/// ```
/// let cat = ode::Catalog::standard();
/// let dop853 = cat.info("dop853").unwrap();
/// assert_eq!((dop853.order, dop853.embedded_order, dop853.dense_order), (8, Some(5), Some(7)));
/// assert!(dop853.adaptive && !dop853.implicit && !dop853.a_stable);
/// let be = cat.info("backward_euler").unwrap();
/// assert!(be.implicit && be.a_stable && be.l_stable && !be.adaptive);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MethodInfo {
    /// Family.
    pub family: Family,
    /// Classical order p (global error O(Δtᵖ)).
    pub order: u32,
    /// Order of the embedded solution the error estimate compares against
    /// (`None` without an error estimate).
    pub embedded_order: Option<u32>,
    /// Order of the continuous extension (`None` without one; fixed-step
    /// solves interpolate by cubic Hermite whatever the method).
    pub dense_order: Option<u32>,
    /// |R(z)| ≤ 1 on the closed left half-plane (as the method's theory claims).
    pub a_stable: bool,
    /// A-stable and R(∞) = 0.
    pub l_stable: bool,
    /// A step solves equations in the new state.
    pub implicit: bool,
    /// The method carries more than one past state (it has no single R(z)).
    pub multistep: bool,
    /// It has an error estimate and runs with [`crate::Scheme::Adaptive`].
    pub adaptive: bool,
    /// It runs with [`crate::Scheme::Fixed`] (every built-in method; a
    /// method registered only adaptively does not).
    pub fixed_step: bool,
    /// Where its order can be fitted.
    pub fit_window: FitWindow,
}

impl MethodInfo {
    /// The metadata of a built method (multistep `false`, default fit window).
    pub fn of<M: Method + ?Sized>(m: &M) -> Self {
        let props = m.stability_properties();
        MethodInfo {
            family: if m.is_implicit() {
                Family::Implicit
            } else {
                Family::Explicit
            },
            order: m.order(),
            embedded_order: None,
            dense_order: None,
            a_stable: props.is_some_and(|p| p.a_stable),
            l_stable: props.is_some_and(|p| p.l_stable),
            implicit: m.is_implicit(),
            multistep: false,
            adaptive: false,
            fixed_step: true,
            fit_window: FitWindow::DEFAULT,
        }
    }

    /// Add what an adaptive method knows: its embedded order (error order
    /// − 1) and dense-output order; the family becomes [`Family::Adaptive`].
    pub fn of_adaptive<A: AdaptiveStepper<dyn OdeSystem> + ?Sized>(a: &A) -> Self {
        MethodInfo {
            family: Family::Adaptive,
            embedded_order: Some(a.error_order().saturating_sub(1)),
            dense_order: Some(a.dense_order()),
            adaptive: true,
            ..MethodInfo::of(a)
        }
    }
}

/// Builds a first-order stepper for a given dimension.
pub type FirstOrderBuilder = Arc<dyn Fn(usize) -> Result<DynStepper, OdeError> + Send + Sync>;

/// Builds an adaptive stepper for a given dimension.
pub type AdaptiveBuilder =
    Arc<dyn Fn(usize) -> Result<crate::adaptive::DynAdaptive, OdeError> + Send + Sync>;

/// How `solve` runs an entry: the tableau-driven explicit families are
/// compiled for the caller's system; everything else is boxed.
#[derive(Clone)]
pub(crate) enum Kind {
    Explicit(Arc<ExplicitCoefficients>),
    SspRk2,
    SspRk3,
    Pair(Arc<EmbeddedPair>),
    Boxed,
}

/// One catalog entry.
///
/// ```
/// use ode::{Catalog, Entry, Tableau};
/// // Ralston's second-order method, one line to register.
/// let ralston = Tableau::new("ralston2", 2, vec![vec![0.0, 0.0], vec![2.0 / 3.0, 0.0]],
///                            vec![0.25, 0.75], vec![0.0, 2.0 / 3.0]).unwrap();
/// let mut cat = Catalog::standard();
/// cat.add(Entry::tableau(ralston).unwrap());
/// let info = cat.info("ralston2").unwrap();
/// assert_eq!((info.order, info.implicit, info.adaptive), (2, false, false));
/// ```
#[derive(Clone)]
pub struct Entry {
    /// Stable id.
    pub id: String,
    /// Family (the same as `info.family`).
    pub family: Family,
    /// Metadata.
    pub info: MethodInfo,
    /// Constructor of the fixed-step form for a system of the given dimension.
    pub build: FirstOrderBuilder,
    /// Constructor of the adaptive form, if the method has one.
    pub adaptive: Option<AdaptiveBuilder>,
    pub(crate) kind: Kind,
    /// [`id_key`] of the id, set when the entry joins a catalog.
    pub(crate) key: u64,
}

/// The first 8 bytes of an id and its length, as one integer.
#[inline]
pub(crate) fn id_key(id: &str) -> u64 {
    let b = id.as_bytes();
    let mut k = [0u8; 8];
    let m = b.len().min(7);
    k[..m].copy_from_slice(&b[..m]);
    k[7] = b.len() as u8;
    u64::from_le_bytes(k)
}

impl std::fmt::Debug for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Entry")
            .field("id", &self.id)
            .field("info", &self.info)
            .finish()
    }
}

impl Entry {
    /// An explicit tableau (its id is the tableau's): run by
    /// [`ExplicitRk`], or, if the tableau has embedded weights b̂, by
    /// [`EmbeddedRk`] fixed-step and adaptively. Errors: the tableau is
    /// not explicit ([`OdeError::InvalidTableau`]).
    pub fn tableau(tableau: Tableau) -> Result<Self, OdeError> {
        if tableau.embedded().is_some() {
            return Ok(Entry::pair(Arc::new(EmbeddedPair::new(tableau)?)));
        }
        let coef = ExplicitCoefficients::new(tableau)?;
        let probe = ExplicitRk::from_coefficients(coef.clone(), 1);
        let c = coef.clone();
        Ok(Entry {
            id: coef.tableau().id().to_string(),
            family: Family::Explicit,
            info: MethodInfo::of(&probe),
            build: Arc::new(move |n| Ok(Box::new(ExplicitRk::from_coefficients(c.clone(), n)))),
            adaptive: None,
            kind: Kind::Explicit(coef),
            key: 0,
        })
    }

    /// An embedded pair with its error estimate and continuous extension
    /// (see [`EmbeddedPair`]), run by [`EmbeddedRk`] fixed-step and
    /// adaptively; the id is the pair's tableau's.
    ///
    /// ```
    /// use ode::Entry;
    /// use ode::adaptive::EmbeddedPair;
    /// let e = Entry::pair(EmbeddedPair::dopri5());
    /// assert_eq!((e.id.as_str(), e.info.dense_order), ("dopri5", Some(4)));
    /// ```
    pub fn pair(data: Arc<EmbeddedPair>) -> Self {
        let probe = EmbeddedRk::from_shared(data.clone(), 1);
        let (d1, d2) = (data.clone(), data.clone());
        Entry {
            id: data.tableau().id().to_string(),
            family: Family::Adaptive,
            info: MethodInfo {
                // The published embedded order (DOP853's 5; its error
                // estimate still behaves like Δt⁸).
                embedded_order: data.tableau().embedded().map(|e| e.1),
                ..MethodInfo::of_adaptive(&probe)
            },
            build: Arc::new(move |n| Ok(Box::new(EmbeddedRk::from_shared(d1.clone(), n)))),
            adaptive: Some(Arc::new(move |n| {
                Ok(Box::new(EmbeddedRk::from_shared(d2.clone(), n)))
            })),
            kind: Kind::Pair(data),
            key: 0,
        }
    }

    /// The lecture's SSP RK2 and SSP RK3 forms (compiled for the caller's
    /// system like a tableau).
    pub(crate) fn ssp(stages: usize) -> Self {
        let (kind, probe): (Kind, Box<dyn Method>) = if stages == 2 {
            (Kind::SspRk2, Box::new(SspRk2::new(1)))
        } else {
            (Kind::SspRk3, Box::new(SspRk3::new(1)))
        };
        let build: FirstOrderBuilder = if stages == 2 {
            Arc::new(|n| Ok(Box::new(SspRk2::new(n))))
        } else {
            Arc::new(|n| Ok(Box::new(SspRk3::new(n))))
        };
        Entry {
            id: probe.id().to_string(),
            family: Family::Explicit,
            info: MethodInfo::of(probe.as_ref()),
            build,
            adaptive: None,
            kind,
            key: 0,
        }
    }

    /// A fixed-step method of any family from its constructor; the
    /// metadata comes from a probe built at dimension 1. The id may differ
    /// from the stepper's own [`Method::id`] (a variant of a method, e.g.
    /// another linear solver); solutions are labelled with the catalog id.
    ///
    /// ```
    /// use ode::Entry;
    /// use ode::implicit::{Dirk, ImplicitConfig};
    /// let e = Entry::fixed("backward_euler", |n| Dirk::by_id("backward_euler", n, ImplicitConfig::default())).unwrap();
    /// assert!(e.info.l_stable && e.info.implicit);
    /// ```
    pub fn fixed<T, F>(id: &str, build: F) -> Result<Self, OdeError>
    where
        T: for<'a> Stepper<dyn OdeSystem + 'a> + 'static,
        F: Fn(usize) -> Result<T, OdeError> + Send + Sync + 'static,
    {
        let probe = build(1)?;
        let info = MethodInfo::of(&probe);
        Ok(Entry {
            id: id.to_string(),
            family: info.family,
            info,
            build: Arc::new(move |n| Ok(Box::new(build(n)?))),
            adaptive: None,
            kind: Kind::Boxed,
            key: 0,
        })
    }

    /// A method that runs both fixed-step and adaptively, from its
    /// constructor (metadata from a probe at dimension 1).
    ///
    /// ```
    /// use ode::Entry;
    /// use ode::adaptive::TrBdf2;
    /// let e = Entry::adaptive("trbdf2", |n| Ok(TrBdf2::new(n))).unwrap();
    /// assert_eq!((e.info.order, e.info.embedded_order), (2, Some(2)));
    /// assert!(e.info.adaptive && e.info.l_stable);
    /// ```
    pub fn adaptive<T, F>(id: &str, build: F) -> Result<Self, OdeError>
    where
        T: for<'a> Stepper<dyn OdeSystem + 'a>
            + for<'a> AdaptiveStepper<dyn OdeSystem + 'a>
            + 'static,
        F: Fn(usize) -> Result<T, OdeError> + Send + Sync + 'static,
    {
        let probe = build(1)?;
        let info = MethodInfo::of_adaptive(&probe);
        let build = Arc::new(build);
        let b2 = build.clone();
        Ok(Entry {
            id: id.to_string(),
            family: Family::Adaptive,
            info,
            build: Arc::new(move |n| Ok(Box::new(build(n)?))),
            adaptive: Some(Arc::new(move |n| Ok(Box::new(b2(n)?)))),
            kind: Kind::Boxed,
            key: 0,
        })
    }

    /// An entry from boxed builders under a given id and metadata (the
    /// form of [`crate::Catalog::register`]).
    pub fn from_builders(
        id: &str,
        info: MethodInfo,
        build: FirstOrderBuilder,
        adaptive: Option<AdaptiveBuilder>,
    ) -> Self {
        Entry {
            id: id.to_string(),
            family: info.family,
            info,
            build,
            adaptive,
            kind: Kind::Boxed,
            key: 0,
        }
    }

    /// Mark the method as multistep (no single stability function R(z)).
    pub fn multistep(mut self) -> Self {
        self.info.multistep = true;
        self
    }

    /// Set the error band of the convergence fit.
    pub fn fit_window(mut self, floor: f64, ceiling: f64) -> Self {
        self.info.fit_window = FitWindow { floor, ceiling };
        self
    }

    /// Override the family.
    pub fn family(mut self, family: Family) -> Self {
        self.family = family;
        self.info.family = family;
        self
    }

    /// `true` if the method runs with error control.
    pub fn is_adaptive(&self) -> bool {
        self.adaptive.is_some()
    }
}
