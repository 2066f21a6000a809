//! # study: the reports of odelab
//!
//! Stability, convergence, work-precision, Newmark, particle-scene and
//! lecture studies. Every experiment is a plain function taking the method
//! catalogs and returning a serialisable result; plotting, the JSON files
//! and the generated `reports/README.md` consume those results, and the
//! tests call the same functions. Studies iterate the catalogs and never
//! name methods (except the lecture's own examples: forward Euler on
//! y' = −y, the stiff comparison of forward/backward Euler, the trapezoidal
//! rule and the lecture's Newmark scheme, and the SSP averaging forms), so a
//! method added to [`ode::Catalog`] appears in every study without a change
//! here.
//!
//! Problems are treated the same way: the convergence and work-precision
//! studies iterate [`Config::problems`] ([`problems::ProblemSet`]), so a
//! user's own problem added there (e.g. an [`ode::problems::Custom`] from
//! closures) is run by every method, with its figures and report section,
//! beside the built-in ones.
//!
//! Each study is a [`sweep::Sweep`]: a list of independent units, so it runs
//! whole, as one shard of a cluster job (`--shard K/N`, see
//! [`sweep`]), or is merged from shards (`study merge DIR…`). Output goes
//! through [`output`]: staged, moved into place only when the run succeeds,
//! listed in `manifest.json`, with stale files of earlier runs removed.
//! Wall-clock timings go to `timings/` (ignored by git), so rerunning the
//! main job on an unchanged tree leaves `git status` clean.
//!
//! ```no_run
//! let cfg = study::Config::new("reports".into());
//! study::run(&study::Study::EACH, &cfg).unwrap();
//! ```
//!
//! ## On a cluster
//!
//! `crates/study/scripts/slurm_sweep.sh` runs the shards as a Slurm job
//! array and the merge as a job that depends on it:
//!
//! ```text
//! sbatch --array=1-8 crates/study/scripts/slurm_sweep.sh   # shards 1/8 … 8/8
//! ```
#![warn(missing_docs)]

pub mod contour;
pub mod convergence;
pub mod env;
pub mod fit;
pub mod lecture;
pub mod methods;
pub mod newmark;
pub mod output;
pub mod plot;
pub mod problems;
pub mod progress;
pub mod report;
pub mod rigid;
pub mod scenes;
pub mod schema;
pub mod stability;
pub mod sweep;
pub mod work_precision;

use std::path::PathBuf;
use std::time::Instant;

use ode::Catalog;
use ode::mechanical::MechEntry;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::methods::MethodKind;
use crate::output::{Manifest, Staging, StudyRecord, Writer};
use crate::sweep::{Shard, Source};

/// Version of every JSON file the studies write (key `schema_version`);
/// raised when a key changes meaning. Version 2: `schema_version` itself,
/// the manifest, partial results, timings split out of the reports.
pub const SCHEMA_VERSION: u32 = 2;

/// Errors of the study runner (I/O, plotting, command-line input, merging;
/// numerical failures inside a sweep are recorded in the results, not
/// raised).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A file operation failed.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done.
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Serialising or parsing results failed.
    #[error("JSON error: {0}")]
    Json(#[from] serde_json::Error),
    /// Rendering a plot failed.
    #[error("plotting failed: {0}")]
    Plot(String),
    /// A particle scene could not be loaded or run.
    #[error("scene {0}")]
    Scene(String),
    /// A method from the catalog could not be built or run where it must.
    #[error(transparent)]
    Ode(#[from] ode::OdeError),
    /// A `--methods` id is in no catalog.
    #[error(
        "unknown method id `{id}`{}; valid ids: {}",
        suggestion.as_ref().map_or(String::new(), |s| format!(" (did you mean `{s}`?)")),
        valid.join(", ")
    )]
    UnknownMethod {
        /// The id given.
        id: String,
        /// The nearest valid id, if close.
        suggestion: Option<String>,
        /// Every valid id.
        valid: Vec<String>,
    },
    /// A `--methods` id that none of the studies run uses.
    #[error(
        "method `{id}` does not apply to {}; it applies to: {}",
        studies.join(", "),
        applies_to.join(", ")
    )]
    NotApplicable {
        /// The id given.
        id: String,
        /// The studies asked for.
        studies: Vec<String>,
        /// The studies that run it.
        applies_to: Vec<String>,
    },
    /// A malformed `--methods` list.
    #[error("{0}")]
    BadMethods(String),
    /// A `--problems` name that is in no problem set.
    #[error(
        "unknown problem `{name}`{}; valid problems: {}",
        suggestion.as_ref().map_or(String::new(), |s| format!(" (did you mean `{s}`?)")),
        valid.join(", ")
    )]
    UnknownProblem {
        /// The name given.
        name: String,
        /// The nearest valid name, if close.
        suggestion: Option<String>,
        /// Every valid name.
        valid: Vec<String>,
    },
    /// A problem that cannot be added to a [`problems::ProblemSet`].
    #[error("problem `{name}`: {reason}")]
    BadProblem {
        /// Its name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// Shards that cannot be merged.
    #[error("cannot merge: {0}")]
    Merge(String),
    /// An unreadable manifest.
    #[error("manifest {}: {message}", path.display())]
    Manifest {
        /// Its path.
        path: PathBuf,
        /// The parse error.
        message: String,
    },
}

/// A study (the `study` binary's subcommands).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Study {
    /// Stability regions, order stars, boundaries, Δt sweeps.
    Stability,
    /// Convergence orders and error constants.
    Convergence,
    /// Work-precision diagrams.
    WorkPrecision,
    /// Newmark-family spectral analysis, orders, γ sweep.
    Newmark,
    /// Particle scenes, their formula checks, the stiff-spring limit.
    Scenes,
    /// The lecture's claims: stiff behaviour, SSP forms, Newton, the cloth.
    Lecture,
    /// Rigid bodies: closed-form checks, the flip, drifts, scenes.
    Rigid,
}

impl Study {
    /// Every study, in report order.
    pub const EACH: [Study; 7] = [
        Study::Stability,
        Study::Convergence,
        Study::WorkPrecision,
        Study::Newmark,
        Study::Lecture,
        Study::Scenes,
        Study::Rigid,
    ];

    /// Id in file names and the manifest (`work_precision`).
    pub fn id(self) -> &'static str {
        match self {
            Study::Stability => "stability",
            Study::Convergence => "convergence",
            Study::WorkPrecision => "work_precision",
            Study::Newmark => "newmark",
            Study::Scenes => "scenes",
            Study::Lecture => "lecture",
            Study::Rigid => "rigid_body",
        }
    }

    /// Subcommand name (`work-precision`).
    pub fn command(self) -> &'static str {
        match self {
            Study::WorkPrecision => "work-precision",
            Study::Rigid => "rigid",
            s => s.id(),
        }
    }

    /// Does this study run methods of `kind`?
    pub fn applies_to(self, kind: MethodKind) -> bool {
        match self {
            Study::Stability | Study::Convergence | Study::WorkPrecision => {
                kind == MethodKind::FirstOrder
            }
            Study::Newmark => kind == MethodKind::Mechanical,
            Study::Scenes | Study::Lecture | Study::Rigid => true,
        }
    }

    /// Whether `cfg` leaves this study any method to run.
    fn has_methods(self, cfg: &Config) -> bool {
        (self.applies_to(MethodKind::FirstOrder) && !cfg.catalog.entries().is_empty())
            || (self.applies_to(MethodKind::Mechanical) && !cfg.mechanical.is_empty())
    }

    fn dispatch(
        self,
        cfg: &Config,
        w: &mut Writer,
        src: Source<'_>,
    ) -> Result<Vec<report::Section>, StudyError> {
        match self {
            Study::Stability => sweep::run::<stability::StabilityStudy>(cfg, w, src),
            Study::Convergence => sweep::run::<convergence::ConvergenceStudy>(cfg, w, src),
            Study::WorkPrecision => sweep::run::<work_precision::WorkPrecisionStudy>(cfg, w, src),
            Study::Newmark => sweep::run::<newmark::NewmarkStudy>(cfg, w, src),
            Study::Scenes => sweep::run::<scenes::ScenesStudy>(cfg, w, src),
            Study::Lecture => sweep::run::<lecture::LectureStudy>(cfg, w, src),
            Study::Rigid => sweep::run::<rigid::RigidStudy>(cfg, w, src),
        }
    }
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
    /// Print one line per finished study to stderr.
    pub log: bool,
    /// The first-order methods to study.
    pub catalog: Catalog,
    /// The second-order (mechanical) schemes to study.
    pub mechanical: Vec<MechEntry>,
    /// The problems of the convergence and work-precision studies: the
    /// built-in sets, and any added with [`problems::ProblemSet::add`].
    pub problems: problems::ProblemSet,
    /// The `--methods` filter applied, if any (recorded in the manifest).
    pub methods: Option<Vec<String>>,
    /// Compute only this slice of every sweep (writes partial results).
    pub shard: Option<Shard>,
}

impl Config {
    /// Full run of [`Catalog::standard`] into `out`, no progress output.
    pub fn new(out: PathBuf) -> Self {
        Config {
            out,
            quick: false,
            progress: false,
            log: false,
            catalog: Catalog::standard(),
            mechanical: ode::mechanical::catalog(),
            problems: problems::ProblemSet::standard(),
            methods: None,
            shard: None,
        }
    }

    /// Keep only the methods whose id is in `ids` (already validated with
    /// [`methods::validate`]).
    pub fn filter_methods(&mut self, ids: &[String]) -> Result<(), StudyError> {
        self.catalog.retain(|e| ids.iter().any(|i| i == &e.id));
        self.mechanical.retain(|e| ids.iter().any(|i| i == e.id));
        if self.catalog.entries().is_empty() && self.mechanical.is_empty() {
            return Err(StudyError::BadMethods(format!("no method matches {ids:?}")));
        }
        self.methods = Some(ids.to_vec());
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
    /// Files the output directory's manifest lists (plus manifest and README).
    pub files: usize,
    /// Their total size in bytes.
    pub bytes: u64,
    /// Studies skipped because no selected method applies.
    pub skipped: Vec<Study>,
}

/// Wall time of one study (`timings/run_<study>.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyTiming {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Study id.
    pub study: String,
    /// Seconds.
    pub seconds: f64,
}

fn record(cfg: &Config, w: &Writer, sections: Vec<report::Section>) -> StudyRecord {
    StudyRecord {
        files: w.files(),
        sections,
        quick: cfg.quick,
        methods: cfg.methods.clone(),
    }
}

fn run_studies(
    studies: &[Study],
    cfg: &Config,
    merged: Option<&[sweep::Loaded]>,
) -> Result<Summary, StudyError> {
    let t0 = Instant::now();
    let staging = Staging::new(&cfg.out)?;
    let mut records = Vec::new();
    let mut all_sections = Vec::new();
    let mut skipped = Vec::new();
    for &study in studies {
        if merged.is_none() && !study.has_methods(cfg) {
            skipped.push(study);
            if cfg.log {
                eprintln!("{}: skipped (no selected method applies)", study.command());
            }
            continue;
        }
        let t = Instant::now();
        let mut w = Writer::new(staging.dir.clone());
        let mine: Vec<sweep::Loaded> = merged
            .unwrap_or_default()
            .iter()
            .filter(|l| l.partial.study == study.id())
            .cloned()
            .collect();
        let source = match merged {
            Some(_) => Source::Merge(&mine),
            None => Source::Compute,
        };
        let sections = study.dispatch(cfg, &mut w, source)?;
        let seconds = t.elapsed().as_secs_f64();
        w.timings(
            &format!("run_{}.json", study.id()),
            &StudyTiming {
                schema_version: SCHEMA_VERSION,
                study: study.id().into(),
                seconds,
            },
        )?;
        if cfg.log {
            eprintln!(
                "{}: {} files, {seconds:.1} s",
                study.command(),
                w.files().len()
            );
        }
        all_sections.extend(sections.iter().cloned());
        records.push((study.id().to_string(), record(cfg, &w, sections)));
    }
    let readme = |m: &Manifest| report::readme(m);
    let manifest = staging.commit(
        records,
        if cfg.shard.is_some() {
            None
        } else {
            Some(&readme)
        },
    )?;
    let (files, bytes) = output::total_size(&cfg.out, &manifest);
    Ok(Summary {
        sections: all_sections,
        seconds: t0.elapsed().as_secs_f64(),
        files,
        bytes,
        skipped,
    })
}

/// Run `studies` with `cfg`, writing into `cfg.out` (or, with
/// `cfg.shard`, that shard's partial results).
pub fn run(studies: &[Study], cfg: &Config) -> Result<Summary, StudyError> {
    run_studies(studies, cfg, None)
}

/// Merge the partial results in `dirs` (from `--shard K/N` runs with equal
/// settings) into the report in `out`: the same files a single run writes.
pub fn merge(dirs: &[PathBuf], out: PathBuf, log: bool) -> Result<Summary, StudyError> {
    let mut cfg = Config::new(out);
    cfg.log = log;
    merge_with(cfg, dirs)
}

/// [`merge`] into `cfg.out` with the catalogs and problems of `cfg` (for
/// shards of a run that registered its own methods or added its own
/// problems: the merge needs them to write the report). The shards'
/// `--quick` and `--methods` settings are applied to `cfg`; a problem the
/// shards ran that `cfg` lacks is an error.
pub fn merge_with(mut cfg: Config, dirs: &[PathBuf]) -> Result<Summary, StudyError> {
    let parts = sweep::load(dirs)?;
    let Some(first) = parts.first() else {
        return Err(StudyError::Merge(
            "no partial results (partial/*.json) in the given directories".into(),
        ));
    };
    let settings = first.partial.settings.clone();
    let n = first.partial.shard.n;
    for l in &parts {
        if l.partial.settings != settings || l.partial.shard.n != n {
            return Err(StudyError::Merge(format!(
                "{} was made with other settings ({:?}, shard {}/{}) than {} ({settings:?}, N = {n})",
                l.dir.display(),
                l.partial.settings,
                l.partial.shard.k,
                l.partial.shard.n,
                first.dir.display()
            )));
        }
    }
    cfg.quick = settings.quick;
    if let Some(ids) = &settings.methods {
        cfg.filter_methods(ids)?;
    }
    if let Some(names) = &settings.problems {
        if let Some(missing) = names.iter().find(|n| cfg.problems.get(n).is_none()) {
            return Err(StudyError::Merge(format!(
                "the shards ran problem `{missing}`, which this merge's configuration lacks \
                 (merge with study::merge_with and a Config holding it)"
            )));
        }
        cfg.problems
            .retain(|e| names.iter().any(|n| n == e.problem.name()));
    }
    let studies: Vec<Study> = Study::EACH
        .into_iter()
        .filter(|s| parts.iter().any(|l| l.partial.study == s.id()))
        .collect();
    for s in &studies {
        let ks: Vec<usize> = parts
            .iter()
            .filter(|l| l.partial.study == s.id())
            .map(|l| l.partial.shard.k)
            .collect();
        let mut sorted = ks.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != ks.len() {
            return Err(StudyError::Merge(format!(
                "{}: a shard appears twice among the directories",
                s.id()
            )));
        }
    }
    run_studies(&studies, &cfg, Some(&parts))
}
