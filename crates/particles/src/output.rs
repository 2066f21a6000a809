//! Running a scene end to end: invariants and the energy budget as JSON,
//! still frames as SVG and PNG, a numbered PNG sequence, an animated GIF
//! and the trajectory, as the scene's `output` asks.

use std::io::Write as _;

use serde::Serialize;

use crate::error::ParticleError;
use crate::render::{self, Frame};
use crate::run::RunReport;
use crate::scene::{Scene, TrajectoryFormat};

/// What a scene run produced.
#[derive(Debug, Clone, Serialize)]
pub struct SceneOutput {
    /// Scene name.
    pub scene: String,
    /// Invariants over time, work done and the energy budget.
    pub report: RunReport,
    /// Files written, relative to the output directory (`/`-separated):
    /// `<name>_t1.00.svg`, `<name>_t1.00.png`, `<name>.gif`,
    /// `frames/frame_0001.png`, …, `<name>_trajectory.csv` (or `.json`),
    /// `<name>.json`.
    pub files: Vec<String>,
}

fn io<'a>(
    action: &'static str,
    path: &'a std::path::Path,
) -> impl Fn(std::io::Error) -> ParticleError + 'a {
    move |source| ParticleError::Io {
        action,
        path: path.display().to_string(),
        source,
    }
}

/// Steps at which `count` evenly spaced frames fall (the first at step 0,
/// the last at `total`).
fn evenly(count: usize, total: u64) -> Vec<u64> {
    match count {
        0 => Vec::new(),
        1 => vec![0],
        n => (0..n)
            .map(|k| ((k as f64 * total as f64 / (n - 1) as f64).round() as u64).min(total))
            .collect(),
    }
}

/// Run `scene` to its `t_end`; if `out_dir` is given, write
/// `<name>.json` (the [`SceneOutput`]) and the pictures and trajectory the
/// scene's `output` asks for.
pub fn run_scene(
    scene: &Scene,
    out_dir: Option<&std::path::Path>,
) -> Result<SceneOutput, ParticleError> {
    let spec = &scene.spec;
    let o = &spec.output;
    let mut sim = scene.simulation()?;
    let dt = spec.dt;
    let total = (spec.t_end / dt - 1e-9).ceil().max(0.0) as u64;
    let step_of = |t: f64| ((t / dt).round().max(0.0) as u64).min(total);
    let still: Vec<u64> = o.frames.iter().map(|&t| step_of(t)).collect();
    let gif_at = if o.gif_frames > 0 {
        let every = (total / o.gif_frames as u64).max(1);
        (0..=total).step_by(every as usize).collect()
    } else {
        Vec::new()
    };
    let seq_at = evenly(o.sequence, total);
    let traj_at = o.trajectory.map_or(Vec::new(), |t| evenly(t.frames, total));
    let (mut stills, mut movie, mut seq, mut traj) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let want = out_dir.is_some();
    let mut grab = |k: u64, t: f64, x: &[f64], p: &crate::Particles| {
        if !want {
            return;
        }
        let hit = |at: &[u64]| at.binary_search(&k).is_ok();
        let (s, g, q, r) = (
            still.contains(&k),
            hit(&gif_at),
            hit(&seq_at),
            hit(&traj_at),
        );
        if s || g || q || r {
            let f = Frame::capture(p, t, x);
            if s {
                stills.push(f.clone());
            }
            if g {
                movie.push(f.clone());
            }
            if q {
                seq.push(f.clone());
            }
            if r {
                traj.push(f);
            }
        }
    };
    grab(0, 0.0, sim.x(), sim.system().particles());
    let mut k = 0u64;
    let report = sim.run_with(spec.t_end, o.sample_every, |s| {
        k += 1;
        grab(k, s.t(), s.x(), s.system().particles());
    })?;
    let mut files = Vec::new();
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir).map_err(io("creating output directory", dir))?;
        let mut all: Vec<Frame> = stills.clone();
        all.extend(movie.iter().cloned());
        all.extend(seq.iter().cloned());
        // Frames share one camera: fitted to the union of the frames.
        let cam = render::camera(scene, &all);
        for f in &stills {
            for ext in ["svg", "png"] {
                let name = format!("{}_t{:.2}.{ext}", spec.name, f.t);
                let path = dir.join(&name);
                if ext == "svg" {
                    render::svg(scene, &cam, f, &path)?;
                } else {
                    render::png(scene, &cam, f, &path)?;
                }
                files.push(name);
            }
        }
        if !movie.is_empty() {
            let name = format!("{}.gif", spec.name);
            let delay = ((spec.t_end / movie.len() as f64) * 1000.0).clamp(20.0, 500.0) as u32;
            render::gif(scene, &cam, &movie, delay, &dir.join(&name))?;
            files.push(name);
        }
        if !seq.is_empty() {
            let sub = dir.join("frames");
            std::fs::create_dir_all(&sub).map_err(io("creating output directory", &sub))?;
            for (i, f) in seq.iter().enumerate() {
                let name = format!("frames/frame_{:04}.png", i + 1);
                render::png(scene, &cam, f, &dir.join(&name))?;
                files.push(name);
            }
        }
        if let Some(tr) = o.trajectory {
            let name = match tr.format {
                TrajectoryFormat::Csv => format!("{}_trajectory.csv", spec.name),
                TrajectoryFormat::Json => format!("{}_trajectory.json", spec.name),
            };
            let path = dir.join(&name);
            write_trajectory(&traj, tr.format, &path)?;
            files.push(name);
        }
        let name = format!("{}.json", spec.name);
        files.push(name.clone());
        let out = SceneOutput {
            scene: spec.name.clone(),
            report: report.clone(),
            files: files.clone(),
        };
        let path = dir.join(&name);
        let text = serde_json::to_string_pretty(&out).map_err(|e| ParticleError::Render {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        std::fs::write(&path, text).map_err(io("writing report", &path))?;
    }
    Ok(SceneOutput {
        scene: spec.name.clone(),
        report,
        files,
    })
}

fn write_trajectory(
    frames: &[Frame],
    format: TrajectoryFormat,
    path: &std::path::Path,
) -> Result<(), ParticleError> {
    let file = std::fs::File::create(path).map_err(io("writing trajectory", path))?;
    let mut w = std::io::BufWriter::new(file);
    let err = io("writing trajectory", path);
    match format {
        TrajectoryFormat::Csv => {
            writeln!(w, "frame,t,particle,alive,x,y,z").map_err(&err)?;
            for (k, f) in frames.iter().enumerate() {
                for (i, p) in f.x.chunks_exact(3).enumerate() {
                    let alive = f.age.as_ref().is_none_or(|a| !a[i].is_nan());
                    writeln!(
                        w,
                        "{k},{},{i},{},{},{},{}",
                        f.t,
                        u8::from(alive),
                        p[0],
                        p[1],
                        p[2]
                    )
                    .map_err(&err)?;
                }
            }
        }
        TrajectoryFormat::Json => {
            #[derive(Serialize)]
            struct Out<'a> {
                particles: usize,
                frames: Vec<F<'a>>,
            }
            #[derive(Serialize)]
            struct F<'a> {
                t: f64,
                x: &'a [f64],
                #[serde(skip_serializing_if = "Option::is_none")]
                alive: Option<Vec<bool>>,
            }
            let out = Out {
                particles: frames.first().map_or(0, |f| f.x.len() / 3),
                frames: frames
                    .iter()
                    .map(|f| F {
                        t: f.t,
                        x: &f.x,
                        alive: f
                            .age
                            .as_ref()
                            .map(|a| a.iter().map(|v| !v.is_nan()).collect()),
                    })
                    .collect(),
            };
            serde_json::to_writer(&mut w, &out).map_err(|e| ParticleError::Render {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        }
    }
    w.flush().map_err(err)
}
