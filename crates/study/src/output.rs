//! Writing a report: every file goes into a staging directory first, and
//! only a run that finished moves its files into place, removes the files
//! of earlier runs it owns and no longer writes, and rewrites the manifest
//! and `README.md`. A run that fails part-way leaves the output directory
//! as it was (and its error names the path that failed).
//!
//! The manifest (`manifest.json`) records, per study, every file it wrote
//! (path and kind, so a reader knows which type each JSON file holds), its
//! README sections, and the settings it ran with. Running one study
//! replaces that study's entry and regenerates the README from all entries,
//! so `study convergence` updates its own section and leaves the others.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::report::Section;
use crate::{SCHEMA_VERSION, StudyError};

/// Create a directory (and its parents), naming it in the error.
pub fn create_dir(dir: &Path) -> Result<(), StudyError> {
    std::fs::create_dir_all(dir).map_err(|source| StudyError::Io {
        action: "creating directory",
        path: dir.to_path_buf(),
        source,
    })
}

/// Write a file, creating its directory, naming the path in the error.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    if let Some(dir) = path.parent() {
        create_dir(dir)?;
    }
    std::fs::write(path, bytes).map_err(|source| StudyError::Io {
        action: "writing",
        path: path.to_path_buf(),
        source,
    })
}

/// Remove a file, naming the path in the error.
pub fn remove_file(path: &Path) -> Result<(), StudyError> {
    std::fs::remove_file(path).map_err(|source| StudyError::Io {
        action: "removing",
        path: path.to_path_buf(),
        source,
    })
}

/// Read a file to a string, naming the path in the error.
pub fn read_text(path: &Path) -> Result<String, StudyError> {
    std::fs::read_to_string(path).map_err(|source| StudyError::Io {
        action: "reading",
        path: path.to_path_buf(),
        source,
    })
}

/// What a written file holds (the manifest's `kind`): a JSON kind names the
/// type [`crate::schema::read_back`] parses it with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A study's headline JSON (`stability.json`, ...).
    Report,
    /// A study's secondary JSON (sweeps, curves).
    Data,
    /// A figure's data (a [`crate::plot::PageFile`]).
    Figure,
    /// An SVG, PNG or GIF.
    Image,
    /// A particle scene's run record (`scenes/<name>/<name>.json`).
    SceneData,
    /// Wall-clock timings (machine-dependent; under `timings/`, ignored
    /// by git).
    Timings,
    /// A shard's partial result (`partial/<study>.json`).
    Partial,
    /// Anything else (the `.gitignore` of `timings/`).
    Other,
}

/// One written file, relative to the output directory (`/`-separated).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct FileEntry {
    /// Path relative to the output directory.
    pub path: String,
    /// What it holds.
    pub kind: Kind,
}

/// Collects one study's files in the staging directory.
#[derive(Debug, Clone)]
pub struct Writer {
    root: PathBuf,
    files: Vec<FileEntry>,
}

impl Writer {
    /// A writer into `root` (the staging directory).
    pub fn new(root: PathBuf) -> Self {
        Writer {
            root,
            files: Vec::new(),
        }
    }

    /// The directory files are written into.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Absolute path of `rel`.
    pub fn path(&self, rel: &str) -> PathBuf {
        self.root.join(rel)
    }

    /// Record a file that something else wrote into the root.
    pub fn adopt(&mut self, rel: impl Into<String>, kind: Kind) {
        let path = rel.into().replace('\\', "/");
        if !self.files.iter().any(|f| f.path == path) {
            self.files.push(FileEntry { path, kind });
        }
    }

    /// Write `bytes` to `rel`.
    pub fn bytes(&mut self, rel: &str, kind: Kind, bytes: &[u8]) -> Result<(), StudyError> {
        write_bytes(&self.path(rel), bytes)?;
        self.adopt(rel, kind);
        Ok(())
    }

    /// Write `value` as JSON to `rel`: indented for the headline reports,
    /// the manifest and timings (read by people, diffed in review), compact
    /// for bulk data (sweeps, curves, partials).
    pub fn json<T: Serialize>(
        &mut self,
        rel: &str,
        kind: Kind,
        value: &T,
    ) -> Result<(), StudyError> {
        let text = match kind {
            Kind::Report | Kind::Timings | Kind::Other => serde_json::to_string_pretty(value)?,
            _ => serde_json::to_string(value)?,
        };
        self.bytes(rel, kind, text.as_bytes())
    }

    /// Render a page into `dir/stem.{svg,png,json}`.
    pub fn page(
        &mut self,
        page: &crate::plot::Page,
        dir: &str,
        stem: &str,
    ) -> Result<(), StudyError> {
        // PNG for the report and JSON for the data; an SVG beside every PNG
        // would cost a third of the report's 10 MB budget (`page_as` writes
        // one where wanted).
        self.page_as(page, dir, stem, false)
    }

    /// [`Writer::page`], with or without the SVG (the PNG and the JSON are
    /// always written).
    pub fn page_as(
        &mut self,
        page: &crate::plot::Page,
        dir: &str,
        stem: &str,
        svg: bool,
    ) -> Result<(), StudyError> {
        crate::plot::save_page_as(page, &self.path(dir), stem, svg)?;
        for (ext, kind) in [
            ("svg", Kind::Image),
            ("png", Kind::Image),
            ("json", Kind::Figure),
        ] {
            if ext != "svg" || svg {
                self.adopt(format!("{dir}/{stem}.{ext}"), kind);
            }
        }
        Ok(())
    }

    /// Write a timings file under `timings/` (with the `.gitignore` that
    /// keeps the directory out of version control: timings change from run
    /// to run and machine to machine).
    pub fn timings<T: Serialize>(&mut self, name: &str, value: &T) -> Result<(), StudyError> {
        self.bytes(
            "timings/.gitignore",
            Kind::Other,
            b"# Wall-clock timings differ from run to run: never committed.\n*\n",
        )?;
        self.json(&format!("timings/{name}"), Kind::Timings, value)
    }

    /// Copy a file from another directory (a shard's artifact) into `rel`.
    pub fn copy_in(&mut self, src: &Path, rel: &str, kind: Kind) -> Result<(), StudyError> {
        let dst = self.path(rel);
        if let Some(d) = dst.parent() {
            create_dir(d)?;
        }
        std::fs::copy(src, &dst).map_err(|source| StudyError::Io {
            action: "copying",
            path: src.to_path_buf(),
            source,
        })?;
        self.adopt(rel, kind);
        Ok(())
    }

    /// The files recorded so far, sorted.
    pub fn files(&self) -> Vec<FileEntry> {
        let mut f = self.files.clone();
        f.sort();
        f
    }
}

/// One study's entry in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRecord {
    /// Every file the study wrote, sorted.
    pub files: Vec<FileEntry>,
    /// Its README sections.
    pub sections: Vec<Section>,
    /// Run with `--quick`.
    pub quick: bool,
    /// The `--methods` filter it ran with, if any.
    pub methods: Option<Vec<String>>,
}

/// `manifest.json`: what each study last wrote into this directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Per study id (`stability`, `convergence`, ...).
    pub studies: BTreeMap<String, StudyRecord>,
}

impl Manifest {
    /// The manifest in `out`, or an empty one if there is none. An
    /// unreadable manifest is an error (rather than forgetting which files
    /// the studies own).
    pub fn load(out: &Path) -> Result<Manifest, StudyError> {
        let path = out.join("manifest.json");
        if !path.is_file() {
            return Ok(Manifest {
                schema_version: SCHEMA_VERSION,
                studies: BTreeMap::new(),
            });
        }
        let text = read_text(&path)?;
        serde_json::from_str(&text).map_err(|e| StudyError::Manifest {
            path,
            message: e.to_string(),
        })
    }

    /// Every path some study owns.
    pub fn owned(&self) -> BTreeSet<String> {
        self.studies
            .values()
            .flat_map(|r| r.files.iter().map(|f| f.path.clone()))
            .collect()
    }
}

/// A staging directory inside `out`, removed on drop unless committed.
#[derive(Debug)]
pub struct Staging {
    /// Its path.
    pub dir: PathBuf,
    out: PathBuf,
    done: bool,
}

impl Staging {
    /// Create `out/.study-staging-<pid>` (empty).
    pub fn new(out: &Path) -> Result<Staging, StudyError> {
        create_dir(out)?;
        let dir = out.join(format!(".study-staging-{}", std::process::id()));
        if dir.exists() {
            let _ = std::fs::remove_dir_all(&dir);
        }
        create_dir(&dir)?;
        Ok(Staging {
            dir,
            out: out.to_path_buf(),
            done: false,
        })
    }

    /// Move the new records' files into `out`, remove the files the updated
    /// manifest no longer owns (only files an earlier run recorded), and
    /// write the manifest and, unless `readme` is `None`, the README.
    pub fn commit(
        mut self,
        records: Vec<(String, StudyRecord)>,
        readme: Option<&dyn Fn(&Manifest) -> String>,
    ) -> Result<Manifest, StudyError> {
        let old = Manifest::load(&self.out)?;
        let mut new = old.clone();
        new.schema_version = SCHEMA_VERSION;
        // Every destination directory first: a conflict (a file where a
        // directory must go) fails here, before any file has moved.
        for (_, rec) in &records {
            for f in &rec.files {
                if let Some(d) = self.out.join(&f.path).parent() {
                    create_dir(d)?;
                }
            }
        }
        let mut moved = BTreeSet::new();
        for (id, rec) in records {
            for f in &rec.files {
                // Two studies may write one shared file (timings/.gitignore).
                if !moved.insert(f.path.clone()) {
                    continue;
                }
                let src = self.dir.join(&f.path);
                let dst = self.out.join(&f.path);
                if let Some(d) = dst.parent() {
                    create_dir(d)?;
                }
                std::fs::rename(&src, &dst).map_err(|source| StudyError::Io {
                    action: "moving into place",
                    path: dst.clone(),
                    source,
                })?;
            }
            new.studies.insert(id, rec);
        }
        let keep = new.owned();
        for stale in old.owned().difference(&keep) {
            let p = self.out.join(stale);
            if p.is_file() {
                std::fs::remove_file(&p).map_err(|source| StudyError::Io {
                    action: "removing stale file",
                    path: p.clone(),
                    source,
                })?;
                // Drop directories the removal emptied (never the output dir).
                let mut d = p.parent();
                while let Some(dir) = d {
                    if dir == self.out || std::fs::remove_dir(dir).is_err() {
                        break;
                    }
                    d = dir.parent();
                }
            }
        }
        let text = serde_json::to_string_pretty(&new)?;
        write_bytes(&self.out.join("manifest.json"), text.as_bytes())?;
        if let Some(f) = readme {
            write_bytes(&self.out.join("README.md"), f(&new).as_bytes())?;
        }
        self.done = true;
        let _ = std::fs::remove_dir_all(&self.dir);
        Ok(new)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Total size in bytes of the files a manifest lists (plus the manifest and
/// README), as found in `out`.
pub fn total_size(out: &Path, m: &Manifest) -> (usize, u64) {
    let mut n = 0;
    let mut bytes = 0;
    let extra = ["manifest.json".to_string(), "README.md".to_string()];
    for p in m.owned().iter().chain(extra.iter()) {
        if let Ok(md) = std::fs::metadata(out.join(p)) {
            n += 1;
            bytes += md.len();
        }
    }
    (n, bytes)
}
