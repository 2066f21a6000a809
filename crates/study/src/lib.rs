//! # study: the reports of odelab
//!
//! Stability, convergence, work-precision, Newmark and particle-scene
//! studies. Every experiment is a plain function taking the method catalog
//! and returning a serialisable result; plotting, the JSON files and the
//! generated `reports/README.md` consume those results, and the tests call
//! the same functions. Studies iterate the catalogs and never name methods
//! (except the lecture's forward-Euler example), so a method added to
//! [`ode::Catalog`] appears in every study without a change here.
//!
//! ```no_run
//! let cfg = study::Config::new("reports".into());
//! study::run(study::Study::All, &cfg).unwrap();
//! ```
#![warn(missing_docs)]

pub mod convergence;
pub mod fit;
pub mod newmark;
pub mod plot;
pub mod progress;
pub mod report;
pub mod scenes;
pub mod stability;
pub mod work_precision;

use std::path::PathBuf;
use std::time::Instant;

use ode::Catalog;
use ode::mechanical::MechEntry;
use thiserror::Error;

/// Errors of the study runner (plotting and I/O; numerical failures inside a
/// sweep are recorded in the results, not raised).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum StudyError {
    /// Writing a report file failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// Serialising results failed.
    #[error("JSON error: {0}")]
    Json(#[from] serde_json::Error),
    /// Rendering a plot failed.
    #[error("plotting failed: {0}")]
    Plot(String),
    /// A method from the catalog could not be built or run where it must.
    #[error(transparent)]
    Ode(#[from] ode::OdeError),
    /// A `--methods` filter named no method of the catalogs.
    #[error("no method matches the filter {0:?}")]
    NoMethods(Vec<String>),
}

/// Which study to run (also the `study` binary's subcommands, whose help
/// text is these variants' docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::Subcommand)]
pub enum Study {
    /// Every study, then README.md in the output directory.
    All,
    /// Stability regions, order stars, boundaries, Δt sweeps.
    Stability,
    /// Convergence orders.
    Convergence,
    /// Work-precision diagrams.
    WorkPrecision,
    /// Newmark-family spectral analysis.
    Newmark,
    /// Particle scenes and the stiff-spring study.
    Scenes,
}

/// What to run and where to write it.
#[derive(Debug, Clone)]
pub struct Config {
    /// Output directory (default `reports/`).
    pub out: PathBuf,
    /// CI-sized sweeps through the same code paths.
    pub quick: bool,
    /// Show progress bars (the binary sets this when stderr is a terminal).
    pub progress: bool,
    /// The first-order methods to study.
    pub catalog: Catalog,
    /// The second-order (mechanical) schemes to study.
    pub mechanical: Vec<MechEntry>,
}

impl Config {
    /// Full run of [`Catalog::standard`] into `out`, no progress bars.
    pub fn new(out: PathBuf) -> Self {
        Config {
            out,
            quick: false,
            progress: false,
            catalog: Catalog::standard(),
            mechanical: ode::mechanical::catalog(),
        }
    }

    /// Keep only the methods whose id is in `ids`.
    pub fn filter_methods(&mut self, ids: &[String]) -> Result<(), StudyError> {
        self.catalog.retain(|e| ids.iter().any(|i| i == &e.id));
        self.mechanical.retain(|e| ids.iter().any(|i| i == e.id));
        if self.catalog.entries().is_empty() && self.mechanical.is_empty() {
            return Err(StudyError::NoMethods(ids.to_vec()));
        }
        Ok(())
    }
}

/// What a run produced.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Report sections (markdown), in order.
    pub sections: Vec<report::Section>,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
}

/// Run `study` with `cfg`, writing into `cfg.out`.
pub fn run(study: Study, cfg: &Config) -> Result<Summary, StudyError> {
    let t0 = Instant::now();
    std::fs::create_dir_all(&cfg.out)?;
    let mut sections = Vec::new();
    let all = study == Study::All;
    if all || study == Study::Stability {
        let r = stability::run(cfg)?;
        sections.push(stability::write(&r, cfg)?);
    }
    if all || study == Study::Convergence {
        let r = convergence::run(cfg)?;
        sections.push(convergence::write(&r, cfg)?);
    }
    if all || study == Study::WorkPrecision {
        let r = work_precision::run(cfg)?;
        sections.push(work_precision::write(&r, cfg)?);
    }
    if all || study == Study::Newmark {
        let r = newmark::run(cfg)?;
        sections.push(newmark::write(&r, cfg)?);
    }
    if all || study == Study::Scenes {
        let r = scenes::run(cfg)?;
        sections.push(scenes::write(&r, cfg)?);
    }
    let seconds = t0.elapsed().as_secs_f64();
    if all {
        report::write_readme(&cfg.out, &sections, seconds, cfg.quick)?;
    }
    Ok(Summary { sections, seconds })
}
