//! Running a scene end to end: invariants as JSON, still frames as SVG and
//! PNG, and an animated GIF.

use serde::Serialize;

use crate::error::ParticleError;
use crate::render::{self, Frame};
use crate::run::RunReport;
use crate::scene::Scene;

/// What a scene run produced.
#[derive(Debug, Clone, Serialize)]
pub struct SceneOutput {
    /// Scene name.
    pub scene: String,
    /// Invariants over time and work done.
    pub report: RunReport,
    /// Files written.
    pub files: Vec<String>,
}

/// Run `scene` to its `t_end`; if `out_dir` is given, write
/// `<name>.json` (the [`SceneOutput`]), one SVG and one PNG per requested
/// frame time and `<name>.gif` when `gif_frames > 0`.
pub fn run_scene(
    scene: &Scene,
    out_dir: Option<&std::path::Path>,
) -> Result<SceneOutput, ParticleError> {
    let spec = &scene.spec;
    let mut sim = scene.simulation()?;
    let dt = spec.dt;
    let total = (spec.t_end / dt - 1e-9).ceil().max(0.0) as u64;
    let step_of = |t: f64| ((t / dt).round().max(0.0) as u64).min(total);
    let still: Vec<u64> = spec.output.frames.iter().map(|&t| step_of(t)).collect();
    let gif_every = if spec.output.gif_frames > 0 {
        (total / spec.output.gif_frames as u64).max(1)
    } else {
        u64::MAX
    };
    let mut stills = Vec::new();
    let mut movie = Vec::new();
    let grab = |k: u64, t: f64, x: &[f64], stills: &mut Vec<Frame>, movie: &mut Vec<Frame>| {
        if out_dir.is_none() {
            return;
        }
        if still.contains(&k) {
            stills.push(Frame { t, x: x.to_vec() });
        }
        if k.is_multiple_of(gif_every) {
            movie.push(Frame { t, x: x.to_vec() });
        }
    };
    grab(0, 0.0, sim.x(), &mut stills, &mut movie);
    let mut k = 0u64;
    let report = sim.run(spec.t_end, spec.output.sample_every, |t, x, _| {
        k += 1;
        grab(k, t, x, &mut stills, &mut movie);
    })?;
    let mut files = Vec::new();
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir).map_err(|source| ParticleError::Io {
            action: "creating output directory",
            path: dir.display().to_string(),
            source,
        })?;
        let mut all = stills.clone();
        all.extend(movie.iter().cloned());
        for (i, still) in stills.iter().enumerate() {
            for ext in ["svg", "png"] {
                let path = dir.join(format!("{}_t{:.2}.{ext}", spec.name, still.t));
                // Frames share one camera: render from the union of frames.
                let mut frames = all.clone();
                frames.swap(0, i);
                if ext == "svg" {
                    render::svg(scene, &frames, 0, &path)?;
                } else {
                    render::png(scene, &frames, 0, &path)?;
                }
                files.push(path.display().to_string());
            }
        }
        if !movie.is_empty() && spec.output.gif_frames > 0 {
            let path = dir.join(format!("{}.gif", spec.name));
            let delay = ((spec.t_end / movie.len() as f64) * 1000.0).clamp(20.0, 500.0) as u32;
            render::gif(scene, &movie, delay, &path)?;
            files.push(path.display().to_string());
        }
        let out = SceneOutput {
            scene: spec.name.clone(),
            report: report.clone(),
            files: files.clone(),
        };
        let path = dir.join(format!("{}.json", spec.name));
        let text = serde_json::to_string_pretty(&out).map_err(|e| ParticleError::Render {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        std::fs::write(&path, text).map_err(|source| ParticleError::Io {
            action: "writing report",
            path: path.display().to_string(),
            source,
        })?;
        files.push(path.display().to_string());
    }
    Ok(SceneOutput {
        scene: spec.name.clone(),
        report,
        files,
    })
}
