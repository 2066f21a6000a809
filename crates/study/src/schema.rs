//! Reading written files back through their types: every JSON file a study
//! writes has a type here that derives `Deserialize`, chosen by the kind
//! and path the manifest records (`tests/studies.rs` reads every file of a
//! run back through this).

use crate::output::{Kind, Manifest};
use crate::{SCHEMA_VERSION, StudyTiming};

fn parse<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    serde_json::from_str(text).map_err(|e| e.to_string())
}

/// Parse `text` (the file at `rel`, of `kind`) as its type and return its
/// `schema_version`; an error names what did not parse. Non-JSON kinds
/// return `Ok(None)`.
pub fn read_back(rel: &str, kind: Kind, text: &str) -> Result<Option<u32>, String> {
    let v = match kind {
        Kind::Image | Kind::Other => return Ok(None),
        Kind::Report => match rel {
            "stability.json" => parse::<crate::stability::StabilityReport>(text)?.schema_version,
            "convergence.json" => {
                parse::<crate::convergence::ConvergenceReport>(text)?.schema_version
            }
            "work_precision.json" => {
                parse::<crate::work_precision::WorkPrecisionReport>(text)?.schema_version
            }
            "newmark.json" => parse::<crate::newmark::NewmarkReport>(text)?.schema_version,
            "scenes.json" => parse::<crate::scenes::ScenesReport>(text)?.schema_version,
            "lecture.json" => parse::<crate::lecture::LectureReport>(text)?.schema_version,
            "rigid_body.json" => parse::<crate::rigid::RigidBodyFile>(text)?.schema_version,
            other => return Err(format!("no report type for {other}")),
        },
        Kind::Data => return Err(format!("no data type for {rel}")),
        Kind::Figure => parse::<crate::plot::PageFile>(text)?.schema_version,
        Kind::SceneData => parse::<crate::scenes::SceneFile>(text)?.schema_version,
        Kind::Timings => {
            if rel == "timings/work_precision.json" {
                parse::<crate::work_precision::TimingsFile>(text)?.schema_version
            } else {
                parse::<StudyTiming>(text)?.schema_version
            }
        }
        Kind::Partial => parse::<crate::sweep::Partial>(text)?.schema_version,
    };
    Ok(Some(v))
}

/// Read back every file `manifest` lists under `out` (and the manifest
/// itself); the errors, one per file that failed or carries another schema
/// version.
pub fn read_back_all(out: &std::path::Path, manifest: &Manifest) -> Vec<String> {
    let mut errors = Vec::new();
    if manifest.schema_version != SCHEMA_VERSION {
        errors.push(format!(
            "manifest.json: schema_version {}",
            manifest.schema_version
        ));
    }
    for rec in manifest.studies.values() {
        for f in &rec.files {
            let path = out.join(&f.path);
            let text = match std::fs::read_to_string(&path) {
                Ok(t) => t,
                Err(e) if f.kind == Kind::Image || f.kind == Kind::Other => {
                    if !path.is_file() {
                        errors.push(format!("{}: {e}", f.path));
                    }
                    continue;
                }
                Err(e) => {
                    errors.push(format!("{}: {e}", f.path));
                    continue;
                }
            };
            match read_back(&f.path, f.kind, &text) {
                Ok(Some(v)) if v != SCHEMA_VERSION => {
                    errors.push(format!("{}: schema_version {v}", f.path))
                }
                Ok(_) => {}
                Err(e) => errors.push(format!("{}: {e}", f.path)),
            }
        }
    }
    errors
}
