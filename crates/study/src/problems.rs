//! The problems the convergence and work-precision studies sweep: the
//! built-in sets beside any a user adds.
//!
//! A [`ProblemSet`] plays for problems the part [`ode::Catalog`] plays for
//! methods: [`crate::Config`] holds one, every sweep iterates it and never
//! names a problem, so a problem added with [`ProblemSet::add`] is run by
//! every method in both studies, gets its own figures and report section,
//! and is sharded and merged like a built-in one.
//!
//! - **Convergence** needs the exact y(t₁) ([`ode::problems::Problem::exact`]): a
//!   fixed-step error is measured against it, and an order fitted to an
//!   error against an approximate reference would stop at the reference's
//!   accuracy. Problems without one take part in work-precision only.
//! - **Work-precision** takes every problem: without an exact solution the
//!   reference is `ode_solvers`' DOP853 at rtol = atol = 10⁻¹², restarted at
//!   each output time, and cross-checked by this crate's highest-order
//!   adaptive method ([`crate::work_precision::reference_for`]).
//!
//! ```
//! use ode::problems::Problem;
//! use ode::OdeSystem;
//! use study::problems::ProblemSet;
//!
//! /// y' = −2ty, y(0) = 1: y = e^(−t²).
//! struct Gauss;
//! impl OdeSystem for Gauss {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) { d[0] = -2.0 * t * y[0]; }
//! }
//! impl Problem for Gauss {
//!     fn name(&self) -> &str { "gauss" }
//!     fn y0(&self) -> Vec<f64> { vec![1.0] }
//!     fn t1(&self) -> f64 { 2.0 }
//!     fn exact(&self, t: f64, out: &mut [f64]) -> bool { out[0] = (-t * t).exp(); true }
//! }
//!
//! let mut set = ProblemSet::standard();
//! let e = set.add(Gauss).unwrap();
//! assert!(e.convergence && e.work_precision);
//! assert!(set.add(Gauss).is_err()); // names are unique
//! ```

use std::sync::Arc;

use ode::problems::Problem;

use crate::StudyError;

/// One problem and the studies that run it.
#[derive(Clone)]
pub struct ProblemEntry {
    /// The problem.
    pub problem: Arc<dyn Problem>,
    /// Run by the convergence study (it has an exact solution at t₁).
    pub convergence: bool,
    /// Run by the work-precision study.
    pub work_precision: bool,
    /// Added by the user (not one of [`ode::problems::standard`]).
    pub user: bool,
}

impl std::fmt::Debug for ProblemEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProblemEntry")
            .field("name", &self.problem.name())
            .field("convergence", &self.convergence)
            .field("work_precision", &self.work_precision)
            .field("user", &self.user)
            .finish()
    }
}

/// The problems of a run, in report order.
#[derive(Clone, Debug, Default)]
pub struct ProblemSet {
    entries: Vec<ProblemEntry>,
}

fn has_exact(p: &dyn Problem) -> bool {
    let mut y = vec![0.0; p.dim()];
    p.exact(p.t1(), &mut y) && y.iter().all(|v| v.is_finite())
}

impl ProblemSet {
    /// No problems.
    pub fn empty() -> Self {
        ProblemSet::default()
    }

    /// The built-in sets: every problem of [`ode::problems::standard`]
    /// with an exact solution in convergence, and the six of
    /// [`crate::work_precision::PROBLEMS`] in work-precision.
    pub fn standard() -> Self {
        let wp = crate::work_precision::PROBLEMS;
        let entries = ode::problems::standard()
            .into_iter()
            .map(|b| {
                let problem: Arc<dyn Problem> = Arc::from(b);
                ProblemEntry {
                    convergence: has_exact(problem.as_ref()),
                    work_precision: wp.iter().any(|(n, _)| *n == problem.name()),
                    user: false,
                    problem,
                }
            })
            .filter(|e| e.convergence || e.work_precision)
            .collect();
        ProblemSet { entries }
    }

    /// Add a problem to both studies (to convergence only if it has an
    /// exact solution at t₁). Checked here, so that a bad problem is an
    /// error naming it rather than a sweep of failures: the name must be
    /// unique and snake_case (`[a-z0-9_]+`: it becomes file names), the
    /// dimension ≥ 1 and equal to y₀'s length, y₀, t₀ and t₁ finite with
    /// t₁ > t₀, and f(t₀, y₀) finite.
    pub fn add(&mut self, p: impl Problem + 'static) -> Result<&ProblemEntry, StudyError> {
        self.add_shared(Arc::new(p))
    }

    /// [`ProblemSet::add`] for a problem already shared.
    pub fn add_shared(&mut self, p: Arc<dyn Problem>) -> Result<&ProblemEntry, StudyError> {
        let name = p.name().to_string();
        let bad = |reason: String| StudyError::BadProblem {
            name: name.clone(),
            reason,
        };
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        {
            return Err(bad(
                "the name must be snake_case, [a-z0-9_]+ (it names files)".into(),
            ));
        }
        if self.get(&name).is_some() {
            return Err(bad("a problem of this name is already in the set".into()));
        }
        let n = p.dim();
        let y0 = p.y0();
        if n == 0 || y0.len() != n {
            return Err(bad(format!(
                "dim() = {n} but y0() has {} components (need equal and ≥ 1)",
                y0.len()
            )));
        }
        if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!("y0[{i}] = {} is not finite", y0[i])));
        }
        let (t0, t1) = (p.t0(), p.t1());
        if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
            return Err(bad(format!("span [{t0}, {t1}]: need finite t0 < t1")));
        }
        let mut d = vec![0.0; n];
        p.rhs(t0, &y0, &mut d);
        if let Some(i) = d.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "f(t0, y0)[{i}] = {} is not finite at t0 = {t0}",
                d[i]
            )));
        }
        self.entries.push(ProblemEntry {
            convergence: has_exact(p.as_ref()),
            work_precision: true,
            user: true,
            problem: p,
        });
        Ok(self.entries.last().expect("just pushed"))
    }

    /// Keep the problems whose entry passes `keep`.
    pub fn retain(&mut self, keep: impl FnMut(&ProblemEntry) -> bool) {
        self.entries.retain(keep);
    }

    /// Keep only the problems named in `names` (the `--problems` filter):
    /// an unknown name is an error with the nearest valid name and the
    /// list of valid ones.
    pub fn filter(&mut self, names: &[String]) -> Result<(), StudyError> {
        let valid: Vec<String> = self.names().into_iter().map(String::from).collect();
        if let Some(n) = names.iter().find(|n| !valid.contains(n)) {
            return Err(StudyError::UnknownProblem {
                name: n.clone(),
                suggestion: crate::methods::suggest(n, &valid).map(String::from),
                valid,
            });
        }
        self.entries
            .retain(|e| names.iter().any(|n| n == e.problem.name()));
        Ok(())
    }

    /// Every entry, in order.
    pub fn entries(&self) -> &[ProblemEntry] {
        &self.entries
    }

    /// The problem named `name`.
    pub fn get(&self, name: &str) -> Option<&Arc<dyn Problem>> {
        self.entries
            .iter()
            .find(|e| e.problem.name() == name)
            .map(|e| &e.problem)
    }

    /// The convergence study's problems, in order.
    pub fn convergence(&self) -> Vec<Arc<dyn Problem>> {
        self.entries
            .iter()
            .filter(|e| e.convergence)
            .map(|e| e.problem.clone())
            .collect()
    }

    /// The work-precision study's problems: the built-in ones in the order
    /// of [`crate::work_precision::PROBLEMS`], then the user's in the order
    /// added.
    pub fn work_precision(&self) -> Vec<Arc<dyn Problem>> {
        let wp = crate::work_precision::PROBLEMS;
        let rank = |e: &ProblemEntry| {
            (!e.user)
                .then(|| wp.iter().position(|(n, _)| *n == e.problem.name()))
                .flatten()
                .unwrap_or(wp.len())
        };
        let mut v: Vec<&ProblemEntry> = self.entries.iter().filter(|e| e.work_precision).collect();
        // Stable: user problems keep their order after the built-in ones.
        v.sort_by_key(|e| rank(e));
        v.into_iter().map(|e| e.problem.clone()).collect()
    }

    /// Every name, in order.
    pub fn names(&self) -> Vec<&str> {
        self.entries.iter().map(|e| e.problem.name()).collect()
    }
}

/// The report's sentence naming the user problems among `present` (the
/// problems a study's results hold) and what their errors are measured
/// against, or `None` if there are none.
pub fn user_note(set: &ProblemSet, present: &[&str], against: &str) -> Option<String> {
    let mine: Vec<String> = set
        .entries
        .iter()
        .filter(|e| e.user && present.contains(&e.problem.name()))
        .map(|e| format!("`{}`", e.problem.name()))
        .collect();
    (!mine.is_empty()).then(|| {
        format!(
            "**Problems added by the user of this run:** {} (each run like a built-in one, \
             against {against}).\n",
            mine.join(", ")
        )
    })
}
