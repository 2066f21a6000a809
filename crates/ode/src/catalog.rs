//! The method catalog: every method by id with its metadata, so studies,
//! tests and the CLI iterate it instead of naming methods (adding a method
//! here, or registering one at run time, makes it appear in every study).
//!
//! The catalog is assembled from the families' own lists
//! (`explicit::catalog_entries`, `adaptive::catalog_entries`,
//! `implicit::catalog_entries`); a family exports its entries and never
//! imports the catalog. Adding a family is one line in
//! [`Catalog::standard`]; adding a method to a family is one line in its
//! list (see [`Entry`] for the forms).

use std::sync::{Arc, OnceLock};

pub use crate::entry::{AdaptiveBuilder, Entry, Family, FirstOrderBuilder, FitWindow, MethodInfo};

use crate::OdeError;
use crate::stepper::DynStepper;
use crate::tableau::Tableau;

/// The list of methods studies run, by id.
///
/// ```
/// let cat = ode::Catalog::standard();
/// let rk4 = cat.build("rk4", 2).unwrap();
/// assert_eq!(rk4.order(), 4);
/// assert!(cat.ids().any(|id| id == "forward_euler"));
/// // Metadata without building anything:
/// assert_eq!(cat.info("dopri5").unwrap().dense_order, Some(4));
/// ```
#[derive(Debug, Clone, Default)]
pub struct Catalog {
    entries: Vec<Entry>,
}

impl Catalog {
    /// An empty catalog.
    pub fn empty() -> Self {
        Catalog::default()
    }

    /// Every method the crate ships: the fixed-step-only methods first
    /// (explicit, then implicit), then the adaptive ones, each group in its
    /// families' order.
    pub fn standard() -> Self {
        let mut all = crate::explicit::catalog_entries();
        all.extend(crate::adaptive::catalog_entries());
        all.extend(crate::implicit::catalog_entries());
        all.extend(crate::multistep::catalog_entries());
        let (fixed, adaptive): (Vec<Entry>, Vec<Entry>) =
            all.into_iter().partition(|e| !e.is_adaptive());
        let mut c = Catalog::empty();
        for e in fixed.into_iter().chain(adaptive) {
            c.add(e);
        }
        c
    }

    /// The standard catalog, built once per process: what [`crate::solve()`]
    /// looks ids up in.
    pub fn global() -> &'static Catalog {
        static C: OnceLock<Catalog> = OnceLock::new();
        C.get_or_init(Catalog::standard)
    }

    /// Add an entry, replacing one of the same id.
    pub fn add(&mut self, mut entry: Entry) {
        entry.key = crate::entry::id_key(&entry.id);
        self.entries.retain(|e| e.id != entry.id);
        self.entries.push(entry);
    }

    /// Register a first-order method under `id` (replacing one of the same
    /// id); its metadata is read off an instance built for dimension 1.
    pub fn register(
        &mut self,
        id: &str,
        family: Family,
        build: impl Fn(usize) -> Result<DynStepper, OdeError> + Send + Sync + 'static,
    ) {
        let info = match build(1) {
            Ok(probe) => MethodInfo {
                family,
                ..MethodInfo::of(probe.as_ref())
            },
            Err(_) => MethodInfo {
                family,
                order: 0,
                embedded_order: None,
                dense_order: None,
                a_stable: false,
                l_stable: false,
                implicit: family == Family::Implicit,
                multistep: false,
                adaptive: false,
                fixed_step: true,
                fit_window: FitWindow::DEFAULT,
            },
        };
        self.add(Entry::from_builders(id, info, Arc::new(build), None));
    }

    /// Register an adaptive method under `id`: it becomes the adaptive form
    /// of the entry `id` if there is one, else a new entry that runs only
    /// with [`crate::Scheme::Adaptive`] (its fixed-step builder is
    /// [`OdeError::Unsupported`], and `info.fixed_step` is `false`).
    pub fn register_adaptive(
        &mut self,
        id: &str,
        build: impl Fn(usize) -> Result<crate::adaptive::DynAdaptive, OdeError> + Send + Sync + 'static,
    ) {
        let probe = build(1).ok();
        let adaptive: AdaptiveBuilder = Arc::new(build);
        if let Some(e) = self.entries.iter_mut().find(|e| e.id == id) {
            e.adaptive = Some(adaptive);
            e.kind = crate::entry::Kind::Boxed;
            e.info.adaptive = true;
            if let Some(p) = probe {
                let a = MethodInfo::of_adaptive(p.as_ref());
                e.info.embedded_order = a.embedded_order;
                e.info.dense_order = a.dense_order;
            }
            return;
        }
        let info = match &probe {
            Some(p) => MethodInfo {
                fixed_step: false,
                ..MethodInfo::of_adaptive(p.as_ref())
            },
            None => MethodInfo {
                family: Family::Adaptive,
                order: 0,
                embedded_order: None,
                dense_order: None,
                a_stable: false,
                l_stable: false,
                implicit: false,
                multistep: false,
                adaptive: true,
                fixed_step: false,
                fit_window: FitWindow::DEFAULT,
            },
        };
        let owned = id.to_string();
        let fixed: FirstOrderBuilder = Arc::new(move |_| {
            Err(OdeError::Unsupported {
                method: owned.clone(),
                reason: "registered only as an adaptive method; use Scheme::Adaptive".into(),
            })
        });
        self.add(Entry::from_builders(id, info, fixed, Some(adaptive)));
    }

    /// Register an explicit tableau method; its id is the tableau's. A
    /// tableau with embedded weights b̂ becomes an adaptive pair (cubic
    /// Hermite dense output) that runs fixed-step and adaptively, and so
    /// appears in every study.
    pub fn register_tableau(&mut self, tableau: Tableau) -> Result<(), OdeError> {
        self.add(Entry::tableau(tableau)?);
        Ok(())
    }

    /// All entries in registration order.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The entries that run with error control.
    pub fn adaptive_entries(&self) -> impl Iterator<Item = &Entry> {
        self.entries.iter().filter(|e| e.is_adaptive())
    }

    /// The entry `id`.
    #[inline]
    pub fn entry(&self, id: &str) -> Option<&Entry> {
        // The first bytes as one integer decide almost every comparison
        // without a call to memcmp.
        let key = crate::entry::id_key(id);
        self.entries.iter().find(|e| e.key == key && e.id == id)
    }

    /// The metadata of `id`.
    pub fn info(&self, id: &str) -> Option<MethodInfo> {
        self.entry(id).map(|e| e.info)
    }

    /// Keep only the entries for which `keep` is `true`.
    pub fn retain(&mut self, keep: impl FnMut(&Entry) -> bool) {
        self.entries.retain(keep);
    }

    /// All ids in registration order.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|e| e.id.as_str())
    }

    /// `true` if `id` can run with error control.
    pub fn is_adaptive(&self, id: &str) -> bool {
        self.entry(id).is_some_and(|e| e.is_adaptive())
    }

    /// Build the fixed-step form of method `id` for dimension `n`.
    pub fn build(&self, id: &str, n: usize) -> Result<DynStepper, OdeError> {
        let e = self
            .entry(id)
            .ok_or_else(|| OdeError::UnknownMethod { id: id.to_string() })?;
        (e.build)(n)
    }

    /// Build the adaptive method `id` for dimension `n`;
    /// [`OdeError::UnknownMethod`] if no method has this id,
    /// [`OdeError::Unsupported`] if it has no error estimate.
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
            .entry(id)
            .ok_or_else(|| OdeError::UnknownMethod { id: id.to_string() })?;
        match &e.adaptive {
            Some(b) => b(n),
            None => Err(not_adaptive(id)),
        }
    }
}

/// The error for [`crate::Scheme::Adaptive`] with a method that has no
/// error estimate.
pub(crate) fn not_adaptive(id: &str) -> OdeError {
    OdeError::Unsupported {
        method: id.to_string(),
        reason: "it has no embedded error estimate; use Scheme::Fixed".into(),
    }
}
