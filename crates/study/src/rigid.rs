//! The rigid-body study (the lecture's homework "rigid body"), from the
//! `rigid` crate: every closed-form check beside its theory value and a
//! pass flag (`rigid_body.json`), the flip of a free body about its middle
//! axis (ω against t), the drift of |L| and of the kinetic energy per
//! integrator, and the shipped scenes' animations.
//!
//! The study is one unit: `rigid::study::run` measures everything and
//! `rigid::study::write` draws it; this module files the result into the
//! report (top-level `rigid_body.json` with `schema_version`, the figures
//! and scenes under `rigid/`) and writes its README section.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use rigid::study::{Check, RigidBodyReport};

use crate::output::{FileEntry, Kind, Writer};
use crate::report::Section;
use crate::sweep::Sweep;
use crate::{Config, SCHEMA_VERSION, StudyError};

/// One check as `rigid_body.json` stores it.
#[derive(Debug, Clone, Copy, serde::Deserialize)]
pub struct CheckRecord {
    /// Measured.
    pub value: f64,
    /// Closed form.
    pub theory: f64,
    /// Allowed |value − theory| (or bound).
    pub tolerance: f64,
    /// Within the tolerance.
    pub pass: bool,
}

/// `rigid_body.json` read back (the checks; the series are in the figures).
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodyFile {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Quick (CI) variant.
    pub quick: bool,
    /// Parameters in words.
    pub parameters: BTreeMap<String, String>,
    /// Flip period per integrator.
    pub flip_period: BTreeMap<String, CheckRecord>,
    /// Elliptic-function period.
    pub flip_period_theory: f64,
    /// |L| drift per integrator.
    pub l_drift: BTreeMap<String, CheckRecord>,
    /// Kinetic-energy drift per integrator.
    pub energy_drift: BTreeMap<String, CheckRecord>,
    /// What each integrator conserves.
    pub conserves: Vec<serde_json::Value>,
    /// Bowling ball: time to rolling.
    pub bowling_roll_time: CheckRecord,
    /// Bowling ball: speed at rolling.
    pub bowling_final_speed: CheckRecord,
    /// Incline, rolling.
    pub incline_acceleration_rolling: CheckRecord,
    /// Incline, slipping.
    pub incline_acceleration_slipping: CheckRecord,
    /// Stack drift with the splitting.
    pub stack_max_drift: CheckRecord,
    /// Stack drift per integrator.
    pub stack_max_drift_by_integrator: BTreeMap<String, f64>,
    /// Momentum residual over impacts.
    pub momentum_residual_max: CheckRecord,
    /// Energy gain over impacts.
    pub energy_gain_max: CheckRecord,
    /// Impact counts.
    pub impacts: [usize; 2],
}

/// The scenes shown animated in the report.
pub const ANIMATED: [&str; 2] = ["dice", "bowling"];

/// Does the report keep this file of the rigid crate's output? Every file
/// but the animations of scenes not in [`ANIMATED`].
fn kept(name: &str) -> bool {
    name.strip_suffix(".gif")
        .is_none_or(|scene| ANIMATED.contains(&scene))
}

/// The rigid-body study as a sweep of one unit.
pub struct RigidStudy;

fn rigid_err(e: rigid::error::RigidError) -> StudyError {
    StudyError::Scene(format!("rigid bodies: {e}"))
}

impl Sweep for RigidStudy {
    const ID: &'static str = "rigid_body";
    type Shared = ();
    type Unit = ();
    type Report = RigidBodyReport;

    fn prepare(_cfg: &Config) -> Result<(), StudyError> {
        Ok(())
    }
    fn keys(_cfg: &Config, _s: &()) -> Vec<String> {
        vec!["rigid_body".into()]
    }
    fn run_unit(
        _cfg: &Config,
        _s: &(),
        _index: usize,
        _out: &std::path::Path,
    ) -> Result<((), Vec<FileEntry>), StudyError> {
        Ok(((), Vec::new()))
    }
    // The measurements are deterministic and take one serial pass, so they
    // run where the report is assembled (after a merge of shards too).
    fn assemble(cfg: &Config, _s: &(), _units: Vec<()>) -> Result<RigidBodyReport, StudyError> {
        rigid::study::run(cfg.quick).map_err(rigid_err)
    }
    fn write(
        _cfg: &Config,
        r: &RigidBodyReport,
        w: &mut Writer,
    ) -> Result<Vec<Section>, StudyError> {
        let dir = w.path("rigid");
        let files = rigid::study::write(r, &dir, true).map_err(rigid_err)?;
        for f in files {
            let p = std::path::Path::new(&f);
            let Some(name) = p.file_name().and_then(|n| n.to_str()) else {
                continue;
            };
            // Two animations in the report (the size budget); the other
            // scenes show their last frame.
            if !kept(name) {
                crate::output::remove_file(p)?;
                continue;
            }
            if name == "rigid_body.json" {
                // Filed at the top level with the schema version instead.
                crate::output::remove_file(p)?;
                continue;
            }
            let kind = if name.ends_with(".json") {
                // Every JSON file of the report carries the schema version.
                let text = crate::output::read_text(p)?;
                let mut v: serde_json::Value = serde_json::from_str(&text)?;
                if let Some(o) = v.as_object_mut() {
                    o.insert("schema_version".into(), SCHEMA_VERSION.into());
                    // The renderer lists its files by path (inside the
                    // staging directory): make them relative to the report,
                    // and keep only those the report keeps, so the record
                    // is the same from run to run.
                    if let Some(serde_json::Value::Array(list)) = o.get_mut("files") {
                        *list = list
                            .iter()
                            .filter_map(|x| x.as_str())
                            .filter_map(|x| std::path::Path::new(x).file_name()?.to_str())
                            .filter(|f| kept(f))
                            .map(|f| serde_json::Value::String(format!("rigid/{f}")))
                            .collect();
                    }
                }
                crate::output::write_bytes(p, serde_json::to_string(&v)?.as_bytes())?;
                Kind::SceneData
            } else {
                Kind::Image
            };
            w.adopt(format!("rigid/{name}"), kind);
        }
        // The series are drawn in the figures; the headline JSON keeps the
        // checks (a megabyte of samples would dwarf them).
        let mut v = serde_json::to_value(r)?;
        if let Some(o) = v.as_object_mut() {
            o.insert("schema_version".into(), SCHEMA_VERSION.into());
            o.remove("flip_series");
            o.remove("drift_series");
        }
        w.json("rigid_body.json", Kind::Report, &v)?;
        Ok(vec![section(r)])
    }
}

fn row(b: &mut String, what: &str, c: &Check) {
    let _ = writeln!(
        b,
        "| {what} | {:.6e} | {:.6e} | {:.1e} | {} |",
        c.value,
        c.theory,
        c.tolerance,
        if c.pass { "pass" } else { "**fail**" }
    );
}

fn section(r: &RigidBodyReport) -> Section {
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** The lecture's homework rigid body: a body's state is (x, q, P, L) — \
         position, unit quaternion, linear and angular momentum — with ẋ = P/m, \
         q̇ = ½ ω q, ω = R I_body⁻¹ Rᵀ L, Ṗ = F, L̇ = τ; collisions apply impulses at contact \
         points with restitution and Coulomb friction. Each check below is a closed form \
         measured by running the `rigid` crate{}; parameters are in `rigid_body.json` \
         (`parameters`).\n",
        if r.quick {
            " (quick run: shorter spans)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        b,
        "| check | measured | theory | tolerance | result |\n|---|---|---|---|---|"
    );
    for (id, c) in &r.flip_period {
        row(&mut b, &format!("flip period of ω₂, `{id}` [s]"), c);
    }
    for (id, c) in &r.l_drift {
        row(&mut b, &format!("max relative drift of abs L, `{id}`"), c);
    }
    for (id, c) in &r.energy_drift {
        row(
            &mut b,
            &format!("max relative drift of kinetic energy, `{id}`"),
            c,
        );
    }
    row(
        &mut b,
        "bowling ball: time to rolling [s]",
        &r.bowling_roll_time,
    );
    row(
        &mut b,
        "bowling ball: speed at rolling [m/s]",
        &r.bowling_final_speed,
    );
    row(
        &mut b,
        "incline, rolling (μ_s = 0.5): acceleration [m/s²]",
        &r.incline_acceleration_rolling,
    );
    row(
        &mut b,
        "incline, slipping (μ = 0.05): acceleration [m/s²]",
        &r.incline_acceleration_slipping,
    );
    row(
        &mut b,
        "stack: largest cube displacement [m]",
        &r.stack_max_drift,
    );
    row(
        &mut b,
        &format!(
            "{} body–body impacts: momentum residual (relative)",
            r.impacts[0]
        ),
        &r.momentum_residual_max,
    );
    row(
        &mut b,
        "impacts: largest kinetic-energy gain (relative)",
        &r.energy_gain_max,
    );
    // One entry per integrator that fails anything, naming what and by how much.
    let mut failed: Vec<String> = Vec::new();
    for (id, c) in &r.flip_period {
        let mut what = Vec::new();
        if !c.pass {
            what.push(format!(
                "the flip period ({:.2} s against {:.2} s)",
                c.value, c.theory
            ));
        }
        if let Some(e) = r.energy_drift.get(id)
            && !e.pass
        {
            what.push(format!("the energy drift ({:.1e} over 1000 s)", e.value));
        }
        if !what.is_empty() {
            failed.push(format!("`{id}` fails {}", what.join(" and ")));
        }
    }
    let _ = writeln!(
        b,
        "\nThe theory values: the flip period is the elliptic-function period of the free \
         body's ω₂ (Jacobi's solution of Euler's equations); a free body conserves |L| and its \
         kinetic energy exactly; the bowling ball slides until v = ωr at t = 2v₀/(7μg), then \
         rolls at 5v₀/7; a sphere rolls down an incline at (5/7)g sin θ and slips at \
         g(sin θ − μ cos θ); a resting stack does not move; impulses conserve momentum and \
         never add energy. **Take away:** the state (x, q, P, L) keeps momentum exact for every \
         integrator (P and L are state variables whose derivatives vanish), but the energy and \
         the period of the flip are only as good as the method: {}.\n",
        if failed.is_empty() {
            "every integrator passes".to_string()
        } else {
            format!("at the study's Δt {}", failed.join("; "))
        }
    );
    let _ = writeln!(
        b,
        "![flip](rigid/rigid_flip.png)\n\n\
         The flip (the \"tennis racket\" or Dzhanibekov effect): ω of a free body spun about \
         its middle axis, for `forward_euler`, `rk4` and the symplectic splitting.\n\n\
         ![drift](rigid/rigid_drift.png)\n\n\
         Relative drift of the kinetic energy of the free body per integrator (log scale); |L| needs no figure: it stays exact to rounding for every integrator (table).\n\n\
         Largest cube displacement of the resting stack over the run, per integrator: {}.\n",
        r.stack_max_drift_by_integrator
            .iter()
            .map(|(k, v)| format!("`{k}` {v:.2e} m"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for name in rigid::study::SCENES {
        if ANIMATED.contains(&name) {
            let _ = writeln!(b, "### {name}\n\n![{name}](rigid/{name}.gif)\n");
        } else {
            let _ = writeln!(
                b,
                "### {name}\n\n![{name}, last frame](rigid/{name}_end.png)\n\n\
                 (The animation: `cargo run --release -p rigid --example rigid_study -- DIR`.)\n"
            );
        }
    }
    Section {
        title: "Rigid bodies".into(),
        body: b,
    }
}
