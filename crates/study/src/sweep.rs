//! The shape every study has, so each can run whole, as one shard of N, or
//! be merged from shards: a deterministic list of independent units
//! (a method on a problem, a scene, ...), a function computing one unit, a
//! serial finishing pass (timings, which must not run two at a time), and
//! the assembly of all units into the report that is then written.
//!
//! `study <sub> --shard K/N` computes units K−1, K−1+N, K−1+2N, … (a
//! deterministic round-robin slice, so expensive neighbours spread over
//! shards) and writes them with their keys to `partial/<study>.json`;
//! `study merge DIR…` reads the partials, checks that they were made with
//! the same settings and cover every unit exactly once, copies the files
//! the units wrote (scene frames) and assembles and writes the report
//! exactly as a single run does. A single run sends its units through the
//! same JSON round trip, so the two paths cannot drift apart.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::output::{FileEntry, Kind, Writer};
use crate::report::Section;
use crate::{Config, SCHEMA_VERSION, StudyError};

/// One slice of a sharded run: the `k`-th (1-based) of `n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1 ≤ k ≤ n.
    pub k: usize,
    /// Number of shards, ≥ 1.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("--shard {s:?}: expected K/N with 1 ≤ K ≤ N, e.g. 2/8");
        let (k, n) = s.trim().split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl Shard {
    /// Does unit `i` belong to this shard?
    pub fn owns(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// A study as a sweep of independent units.
pub trait Sweep {
    /// Study id (`stability`, ...), the name of its partial file.
    const ID: &'static str;
    /// Inputs every unit needs, computed once per process (deterministic).
    type Shared: Sync;
    /// One unit's result.
    type Unit: Serialize + DeserializeOwned + Send;
    /// The assembled result.
    type Report;
    /// Compute the shared inputs.
    fn prepare(cfg: &Config) -> Result<Self::Shared, StudyError>;
    /// Keys of all units, in order (stable across runs with one config).
    fn keys(cfg: &Config, shared: &Self::Shared) -> Vec<String>;
    /// Compute unit `index`; files it writes go under `out` and are listed.
    fn run_unit(
        cfg: &Config,
        shared: &Self::Shared,
        index: usize,
        out: &Path,
    ) -> Result<(Self::Unit, Vec<FileEntry>), StudyError>;
    /// A serial pass over this process's units after the parallel one.
    fn finish(
        cfg: &Config,
        shared: &Self::Shared,
        units: &mut [Self::Unit],
    ) -> Result<(), StudyError> {
        let _ = (cfg, shared, units);
        Ok(())
    }
    /// All units, in key order, into the report.
    fn assemble(
        cfg: &Config,
        shared: &Self::Shared,
        units: Vec<Self::Unit>,
    ) -> Result<Self::Report, StudyError>;
    /// Figures, JSON and README sections of the report.
    fn write(
        cfg: &Config,
        report: &Self::Report,
        w: &mut Writer,
    ) -> Result<Vec<Section>, StudyError>;
}

/// The settings a partial was computed with; shards merge only if equal.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Settings {
    /// `--quick`.
    pub quick: bool,
    /// `--methods`, if given.
    pub methods: Option<Vec<String>>,
    /// Names of the convergence and work-precision problems (`null` in
    /// partials written before user problems existed).
    #[serde(default)]
    pub problems: Option<Vec<String>>,
    /// Version of the `study` crate.
    pub version: String,
}

impl Settings {
    /// The settings of `cfg`.
    pub fn of(cfg: &Config) -> Settings {
        Settings {
            quick: cfg.quick,
            methods: cfg.methods.clone(),
            problems: Some(cfg.problems.names().into_iter().map(String::from).collect()),
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }
}

/// One computed unit in a partial file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PartialUnit {
    /// Position in the study's unit list.
    pub index: usize,
    /// Its key.
    pub key: String,
    /// The unit's result.
    pub value: serde_json::Value,
    /// Files the unit wrote, relative to the shard's directory.
    pub artifacts: Vec<FileEntry>,
}

/// `partial/<study>.json`: the units one shard computed.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Partial {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Study id.
    pub study: String,
    /// Which shard.
    pub shard: Shard,
    /// Settings of the run.
    pub settings: Settings,
    /// Keys of every unit of the study (all shards).
    pub keys: Vec<String>,
    /// The units of this shard.
    pub units: Vec<PartialUnit>,
}

/// A partial read from a shard directory.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The shard's directory.
    pub dir: PathBuf,
    /// Its content.
    pub partial: Partial,
}

/// Where a study's units come from.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// Compute them (all, or this config's shard).
    Compute,
    /// Take them from shards' partials of this study.
    Merge(&'a [Loaded]),
}

fn progress_bar(cfg: &Config, n: usize, what: &str) -> indicatif::ProgressBar {
    crate::progress::bar(cfg.progress, n, what)
}

/// Run study `S`: compute (or merge) its units and write the report — or,
/// for a shard, the partial file.
pub fn run<S: Sweep>(
    cfg: &Config,
    w: &mut Writer,
    source: Source<'_>,
) -> Result<Vec<Section>, StudyError> {
    let shared = S::prepare(cfg)?;
    let keys = S::keys(cfg, &shared);
    let mut entries: Vec<PartialUnit> = match source {
        Source::Compute => {
            let mine: Vec<usize> = (0..keys.len())
                .filter(|&i| cfg.shard.is_none_or(|s| s.owns(i)))
                .collect();
            let pb = progress_bar(cfg, mine.len(), S::ID);
            let root = w.root().to_path_buf();
            let computed = mine
                .par_iter()
                .map(|&i| {
                    let r = S::run_unit(cfg, &shared, i, &root);
                    pb.inc(1);
                    r.map(|(u, a)| (i, u, a))
                })
                .collect::<Result<Vec<_>, _>>()?;
            pb.finish_and_clear();
            let (mut idx, mut units, mut arts) = (Vec::new(), Vec::new(), Vec::new());
            for (i, u, a) in computed {
                idx.push(i);
                units.push(u);
                arts.push(a);
            }
            S::finish(cfg, &shared, &mut units)?;
            idx.into_iter()
                .zip(units)
                .zip(arts)
                .map(|((index, u), artifacts)| {
                    Ok(PartialUnit {
                        index,
                        key: keys[index].clone(),
                        value: serde_json::to_value(&u)?,
                        artifacts,
                    })
                })
                .collect::<Result<Vec<_>, StudyError>>()?
        }
        Source::Merge(parts) => {
            let mut all = Vec::new();
            for l in parts {
                if l.partial.keys != keys {
                    return Err(StudyError::Merge(format!(
                        "{}: the partial of {} lists other units than this build computes \
                         ({} vs {} units); shards and merge must use the same version and settings",
                        l.dir.display(),
                        S::ID,
                        l.partial.keys.len(),
                        keys.len()
                    )));
                }
                for u in &l.partial.units {
                    for a in &u.artifacts {
                        w.copy_in(&l.dir.join(&a.path), &a.path, a.kind)?;
                    }
                    all.push(u.clone());
                }
            }
            all
        }
    };
    for e in &entries {
        for a in &e.artifacts {
            w.adopt(a.path.clone(), a.kind);
        }
    }
    if let (Source::Compute, Some(shard)) = (source, cfg.shard) {
        let partial = Partial {
            schema_version: SCHEMA_VERSION,
            study: S::ID.to_string(),
            shard,
            settings: Settings::of(cfg),
            keys,
            units: entries,
        };
        w.json(&format!("partial/{}.json", S::ID), Kind::Partial, &partial)?;
        return Ok(Vec::new());
    }
    entries.sort_by_key(|e| e.index);
    for (i, e) in entries.iter().enumerate() {
        if e.index != i || e.key != keys[i] {
            let missing = (0..keys.len())
                .find(|j| !entries.iter().any(|e| e.index == *j))
                .map_or("a duplicate".to_string(), |j| {
                    format!("unit {j} ({})", keys[j])
                });
            return Err(StudyError::Merge(format!(
                "{}: the shards do not cover every unit exactly once: {missing}",
                S::ID
            )));
        }
    }
    if entries.len() != keys.len() {
        return Err(StudyError::Merge(format!(
            "{}: {} of {} units present; a shard is missing",
            S::ID,
            entries.len(),
            keys.len()
        )));
    }
    let units = entries
        .into_iter()
        .map(|e| {
            serde_json::from_value(e.value)
                .map_err(|err| StudyError::Merge(format!("{}: unit {}: {err}", S::ID, e.key)))
        })
        .collect::<Result<Vec<S::Unit>, _>>()?;
    let report = S::assemble(cfg, &shared, units)?;
    S::write(cfg, &report, w)
}

/// Read every `partial/*.json` of the shard directories.
pub fn load(dirs: &[PathBuf]) -> Result<Vec<Loaded>, StudyError> {
    let mut out = Vec::new();
    for dir in dirs {
        let pdir = dir.join("partial");
        let rd = std::fs::read_dir(&pdir).map_err(|source| StudyError::Io {
            action: "reading shard directory",
            path: pdir.clone(),
            source,
        })?;
        let mut paths: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        for p in paths {
            let text = crate::output::read_text(&p)?;
            let partial: Partial = serde_json::from_str(&text).map_err(|e| {
                StudyError::Merge(format!("{}: not a partial result: {e}", p.display()))
            })?;
            if partial.schema_version != SCHEMA_VERSION {
                return Err(StudyError::Merge(format!(
                    "{}: schema_version {} (this build writes {SCHEMA_VERSION})",
                    p.display(),
                    partial.schema_version
                )));
            }
            out.push(Loaded {
                dir: dir.clone(),
                partial,
            });
        }
    }
    Ok(out)
}
