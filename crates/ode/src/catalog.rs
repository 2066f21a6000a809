//! The method catalog: every method by id, so studies iterate it instead of
//! naming methods (adding a method here, or registering one at run time,
//! makes it appear in every study).

use std::sync::Arc;

use crate::OdeError;
use crate::explicit::{ExplicitRk, SspRk2, SspRk3};
use crate::stepper::DynStepper;
use crate::tableau::Tableau;

/// The family a method belongs to; studies pick what they can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub enum Family {
    /// Explicit one-step method for y' = f(t, y).
    Explicit,
    /// Implicit one-step method for y' = f(t, y).
    Implicit,
    /// Method with an embedded error estimate and dense output: it runs
    /// fixed-step through [`Catalog::build`] and adaptively through
    /// [`Catalog::build_adaptive`].
    Adaptive,
}

/// Builds an adaptive stepper for a given dimension.
pub type AdaptiveBuilder =
    Arc<dyn Fn(usize) -> Result<crate::adaptive::DynAdaptive, OdeError> + Send + Sync>;

/// One adaptive catalog entry.
#[derive(Clone)]
pub struct AdaptiveEntry {
    /// Stable id (the same id as its fixed-step entry).
    pub id: String,
    /// Constructor for a system of the given dimension.
    pub build: AdaptiveBuilder,
}

impl std::fmt::Debug for AdaptiveEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AdaptiveEntry")
            .field("id", &self.id)
            .finish()
    }
}

/// Builds a first-order stepper for a given dimension.
pub type FirstOrderBuilder = Arc<dyn Fn(usize) -> Result<DynStepper, OdeError> + Send + Sync>;

/// One catalog entry.
#[derive(Clone)]
pub struct Entry {
    /// Stable id.
    pub id: String,
    /// Family.
    pub family: Family,
    /// Constructor for a system of the given dimension.
    pub build: FirstOrderBuilder,
}

impl std::fmt::Debug for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Entry")
            .field("id", &self.id)
            .field("family", &self.family)
            .finish()
    }
}

/// The list of methods studies run.
///
/// ```
/// let cat = ode::Catalog::standard();
/// let rk4 = cat.build("rk4", 2).unwrap();
/// assert_eq!(rk4.order(), 4);
/// assert!(cat.ids().any(|id| id == "forward_euler"));
/// ```
#[derive(Debug, Clone, Default)]
pub struct Catalog {
    entries: Vec<Entry>,
    adaptive: Vec<AdaptiveEntry>,
}

impl Catalog {
    /// An empty catalog.
    pub fn empty() -> Self {
        Catalog::default()
    }

    /// Every method the crate ships.
    pub fn standard() -> Self {
        let mut c = Catalog::empty();
        c.register("forward_euler", Family::Explicit, |n| {
            Ok(Box::new(ExplicitRk::forward_euler(n)))
        });
        c.register("ssp_rk2", Family::Explicit, |n| {
            Ok(Box::new(SspRk2::new(n)))
        });
        c.register("ssp_rk3", Family::Explicit, |n| {
            Ok(Box::new(SspRk3::new(n)))
        });
        c.register("rk4", Family::Explicit, |n| {
            Ok(Box::new(ExplicitRk::rk4(n)))
        });
        crate::implicit::register(&mut c);
        crate::adaptive::register(&mut c);
        crate::rosenbrock::register(&mut c);
        crate::radau::register(&mut c);
        c
    }

    /// Register an adaptive method under `id` (replacing one of the same id).
    pub fn register_adaptive(
        &mut self,
        id: &str,
        build: impl Fn(usize) -> Result<crate::adaptive::DynAdaptive, OdeError> + Send + Sync + 'static,
    ) {
        self.adaptive.retain(|e| e.id != id);
        self.adaptive.push(AdaptiveEntry {
            id: id.to_string(),
            build: Arc::new(build),
        });
    }

    /// All adaptive entries in registration order.
    pub fn adaptive_entries(&self) -> &[AdaptiveEntry] {
        &self.adaptive
    }

    /// `true` if `id` can run with error control.
    pub fn is_adaptive(&self, id: &str) -> bool {
        self.adaptive.iter().any(|e| e.id == id)
    }

    /// Build the adaptive method `id` for dimension `n`;
    /// [`OdeError::UnknownMethod`] if no adaptive method has this id.
    ///
    /// ```
    /// let cat = ode::Catalog::standard();
    /// assert!(cat.build_adaptive("dopri5", 3).is_ok());
    /// assert!(cat.build_adaptive("rk4", 3).is_err());
    /// ```
    pub fn build_adaptive(
        &self,
        id: &str,
        n: usize,
    ) -> Result<crate::adaptive::DynAdaptive, OdeError> {
        let e = self
            .adaptive
            .iter()
            .find(|e| e.id == id)
            .ok_or_else(|| OdeError::UnknownMethod { id: id.to_string() })?;
        (e.build)(n)
    }

    /// Register a first-order method under `id` (replacing one of the same id).
    pub fn register(
        &mut self,
        id: &str,
        family: Family,
        build: impl Fn(usize) -> Result<DynStepper, OdeError> + Send + Sync + 'static,
    ) {
        self.entries.retain(|e| e.id != id);
        self.entries.push(Entry {
            id: id.to_string(),
            family,
            build: Arc::new(build),
        });
    }

    /// Register an explicit tableau method; its id is the tableau's.
    pub fn register_tableau(&mut self, tableau: Tableau) -> Result<(), OdeError> {
        // Validate explicitness now, not at first use.
        ExplicitRk::new(tableau.clone(), 1)?;
        let id = tableau.id().to_string();
        self.register(&id, Family::Explicit, move |n| {
            Ok(Box::new(ExplicitRk::new(tableau.clone(), n)?))
        });
        Ok(())
    }

    /// All entries in registration order.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// All ids in registration order.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|e| e.id.as_str())
    }

    /// Build the method `id` for dimension `n`.
    pub fn build(&self, id: &str, n: usize) -> Result<DynStepper, OdeError> {
        let e = self
            .entries
            .iter()
            .find(|e| e.id == id)
            .ok_or_else(|| OdeError::UnknownMethod { id: id.to_string() })?;
        (e.build)(n)
    }
}
