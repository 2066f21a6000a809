//! Particle scenes (lecture slides "Particle" to "Friction") and the study
//! that joins the two halves of the lecture: the stiff-spring Δt limit.
//!
//! Every scene shipped in `crates/particles/scenes/` is run with its own
//! integrator, its invariants (energies, momentum, penetration) are plotted,
//! and its frames and GIF are written by the `particles` renderer.
//!
//! The stiff-spring study builds a chain of particles joined by stiff damped
//! springs (F = −k(|d| − L)d̂ − k_d((v_a − v_b)·d̂)d̂, slide "Spring Force
//! (with damping)") and *predicts* the largest stable Δt of every explicit
//! integrator from the eigenvalues λᵢ of the Jacobian of
//! y' = (v, M⁻¹F(x, v)) at rest: a first-order method is stable when every
//! Δtλᵢ lies in {|R(z)| ≤ 1}, so Δt_max = minᵢ rᵢ/|λᵢ| with rᵢ the distance
//! from 0 to the region's boundary along the ray through λᵢ; a mechanical
//! scheme is stable when every mode's Ωᵢ = ωᵢΔt stays below its critical Ω
//! at that mode's damping ζᵢ (ωᵢ = |λᵢ|, ζᵢ = −Re λᵢ/|λᵢ|). The prediction is
//! then checked by running the chain and bisecting on Δt for the step size
//! where the energy really blows up.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use num_complex::Complex64;
use rayon::prelude::*;
use serde::Serialize;

use crate::fit::bisect;
use crate::plot::{Axis, BLACK_RGB, Figure, Legend, Page, Series, save_page, style_for};
use crate::report::{Section, opt};
use crate::{Config, StudyError};
use ode::mechanical::{FirstOrder, MechEntry, MechanicalSystem};
use ode::{Catalog, OdeSystem};
use particles::{ParticleSystem, Particles, Path as Trajectory, Scene, Spring, Springs};

/// One scene run.
#[derive(Debug, Clone, Serialize)]
pub struct SceneRun {
    /// Scene name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// Integrator id and Δt.
    pub integrator: String,
    /// Step size.
    pub dt: f64,
    /// Simulated time.
    pub t_end: f64,
    /// Invariants over time and work (in `scenes/<name>/<name>.json`).
    #[serde(skip)]
    pub report: particles::RunReport,
    /// Steps taken.
    pub steps: u64,
    /// Files the renderer wrote (relative to the reports directory).
    pub files: Vec<String>,
    /// Largest relative drift of the total energy from its initial value.
    pub energy_drift: f64,
}

/// The stiff-spring Δt limit of one integrator.
#[derive(Debug, Clone, Serialize)]
pub struct SpringLimit {
    /// Integrator id.
    pub id: String,
    /// `first_order` (stability region) or `mechanical` (critical Ω).
    pub kind: String,
    /// Δt_max predicted from the Jacobian eigenvalues.
    pub predicted_dt: Option<f64>,
    /// Δt at which the chain really blows up (bisection on runs).
    pub measured_dt: Option<f64>,
    /// measured / predicted.
    pub ratio: Option<f64>,
    /// Steps of each blow-up test run.
    pub steps: usize,
}

/// The stiff-spring study.
#[derive(Debug, Clone, Serialize)]
pub struct StiffSprings {
    /// Particles in the chain (the first pinned).
    pub particles: usize,
    /// Spring stiffness k (N/m).
    pub k: f64,
    /// Spring damping k_d (kg/s).
    pub kd: f64,
    /// Particle mass (kg).
    pub mass: f64,
    /// Eigenvalues of the first-order Jacobian at rest, (re, im), |λ| > 0.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Largest |λ| (the fastest mode's ω).
    pub omega_max: f64,
    /// Simulated seconds of each blow-up test run.
    pub t_run: f64,
    /// One entry per explicit integrator.
    pub limits: Vec<SpringLimit>,
}

/// Everything the scenes study produced.
#[derive(Debug, Clone, Serialize)]
pub struct ScenesReport {
    /// Shipped scenes.
    pub scenes: Vec<SceneRun>,
    /// The stiff-spring study.
    pub stiff_springs: StiffSprings,
}

/// Where the shipped scenes live.
pub fn scene_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../particles/scenes")
}

fn run_one_scene(path: &Path, out: &Path, quick: bool) -> Result<SceneRun, StudyError> {
    let perr = |e: particles::ParticleError| StudyError::Plot(format!("{}: {e}", path.display()));
    let scene = Scene::load(path).map_err(perr)?;
    let scene = if quick {
        let mut spec = scene.spec.clone();
        spec.t_end = (spec.t_end * 0.1).max(spec.dt * 10.0);
        spec.output.frames.retain(|t| *t <= spec.t_end);
        spec.output.gif_frames = spec.output.gif_frames.min(5);
        Scene::from_spec(spec).map_err(perr)?
    } else {
        scene
    };
    let dir = out.join("scenes").join(&scene.spec.name);
    let res = particles::run_scene(&scene, Some(&dir)).map_err(perr)?;
    let e0 = res.report.samples.first().map_or(0.0, |s| s.total);
    let drift = res
        .report
        .samples
        .iter()
        .map(|s| (s.total - e0).abs() / e0.abs().max(1e-300))
        .fold(0.0, f64::max);
    // The renderer lists its files relative to the scene's directory.
    let files = res
        .files
        .iter()
        .map(|f| format!("scenes/{}/{f}", scene.spec.name))
        .collect();
    Ok(SceneRun {
        name: scene.spec.name.clone(),
        description: scene.spec.description.clone(),
        integrator: res.report.integrator.clone(),
        steps: res.report.steps,
        dt: scene.spec.dt,
        t_end: scene.spec.t_end,
        report: res.report,
        files,
        energy_drift: drift,
    })
}

/// The stiff chain: `n` particles of mass `m` on the x axis, spacing 0.1 m,
/// the first static (kinematic), joined by springs (k, k_d) at rest length,
/// the last one displaced by 1 mm so every mode is excited.
pub fn chain(n: usize, m: f64, k: f64, kd: f64) -> ParticleSystem<(Springs,)> {
    let mut p = Particles::new();
    p.push_kinematic(Trajectory::Static { at: [0.0; 3] });
    for i in 1..n {
        let dx = if i == n - 1 { 1e-3 } else { 0.0 };
        p.push_dynamic(m, [0.1 * i as f64 + dx, 0.0, 0.0], [0.0; 3]);
    }
    let springs = (1..n)
        .map(|i| Spring {
            a: i - 1,
            b: i,
            k,
            kd,
            rest: 0.1,
        })
        .collect();
    ParticleSystem::new(p, (Springs(springs),))
}

/// Eigenvalues of the Jacobian of y' = f(y) at `y`, by central differences
/// (step 1e-6 relative) and nalgebra's real Schur form.
pub fn jacobian_eigenvalues(sys: &dyn OdeSystem, y: &[f64]) -> Vec<Complex64> {
    let n = sys.dim();
    let mut j = nalgebra::DMatrix::<f64>::zeros(n, n);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut yp = y.to_vec();
    for c in 0..n {
        let h = 1e-6 * y[c].abs().max(1e-3);
        yp[c] = y[c] + h;
        sys.rhs(0.0, &yp, &mut fp);
        yp[c] = y[c] - h;
        sys.rhs(0.0, &yp, &mut fm);
        yp[c] = y[c];
        for r in 0..n {
            j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    j.complex_eigenvalues()
        .iter()
        .map(|c| Complex64::new(c.re, c.im))
        .collect()
}

/// Distance from 0 to the boundary of {|R| ≤ 1} along the ray through
/// `dir` (|dir| = 1); `None` if no boundary up to 10⁶.
fn ray_boundary(m: &ode::DynStepper, dir: Complex64) -> Option<f64> {
    let grows = |r: f64| {
        m.stability(dir * r)
            .is_none_or(|v| v.norm() > 1.0 + crate::stability::GROWTH_TOL)
    };
    let grid = crate::fit::logspace(1e-4, 1e6, 1000);
    let mut prev = 0.0;
    for &r in &grid {
        if grows(r) {
            return Some(if prev == 0.0 {
                0.0
            } else {
                bisect(prev, r, 1e-12, |x| !grows(x))
            });
        }
        prev = r;
    }
    None
}

/// One step of (x, v) at time t; `false` if the step failed.
type StepFn<'a> = dyn FnMut(f64, &mut [f64], &mut [f64]) -> bool + 'a;

/// An invariant of a sample.
type Pick<'a> = &'a dyn Fn(&particles::Invariants) -> f64;

/// Does the chain blow up within `steps` steps of size `dt`? "Blow up":
/// an error (non-finite state, failed solve) or the total energy
/// (kinetic + elastic) exceeding 4× its initial value, i.e. the amplitude
/// doubling, which the damped chain (energy non-increasing) never does.
fn blows_up(
    step: &mut StepFn<'_>,
    energy: &dyn Fn(&[f64], &[f64]) -> f64,
    x0: &[f64],
    steps: usize,
    dt: f64,
) -> bool {
    let mut x = x0.to_vec();
    let mut v = vec![0.0; x.len()];
    let e0 = energy(&x, &v);
    for k in 0..steps {
        if !step(k as f64 * dt, &mut x, &mut v) {
            return true;
        }
        let e = energy(&x, &v);
        if !e.is_finite() || e > 4.0 * e0 {
            return true;
        }
    }
    false
}

fn measured_limit(mut unstable: impl FnMut(f64) -> bool, guess: f64) -> Option<f64> {
    // Scan up from well below the prediction, then bisect the first blow-up.
    let mut lo = guess * 0.25;
    if unstable(lo) {
        return None;
    }
    let mut hi = lo;
    for _ in 0..60 {
        hi *= 1.1;
        if unstable(hi) {
            return Some(bisect(lo, hi, 1e-6, |d| !unstable(d)));
        }
        lo = hi;
    }
    None
}

/// Run the stiff-spring study over the explicit methods of the catalogs;
/// each blow-up test runs `t_run` seconds of simulated time (at least
/// `min_steps` steps).
pub fn stiff_springs(
    catalog: &Catalog,
    mech: &[MechEntry],
    t_run: f64,
    min_steps: usize,
) -> Result<StiffSprings, StudyError> {
    let (n, m, k, kd) = (8usize, 0.01, 1.0e3, 0.2);
    let sys = FirstOrder(chain(n, m, k, kd));
    let dof = sys.0.dof();
    let mut rest = vec![0.0; 2 * dof];
    for i in 0..n {
        rest[3 * i] = 0.1 * i as f64;
    }
    let all = jacobian_eigenvalues(&sys, &rest);
    let omega_max = all.iter().map(|l| l.norm()).fold(0.0, f64::max);
    // The transverse and pinned degrees of freedom have λ = 0 exactly (free
    // motion, R(0) = 1); finite differences smear those Jordan blocks into
    // |λ| ~ √ε·ω_max, so only |λ| > 10⁻³ω_max are modes.
    let eig: Vec<Complex64> = all
        .into_iter()
        .filter(|l| l.norm() > 1e-3 * omega_max)
        .collect();
    let x0 = chain(n, m, k, kd).particles().x0().to_vec();
    let steps_for = |pred: Option<f64>| {
        pred.filter(|p| *p > 0.0).map_or(min_steps, |p| {
            ((t_run / p) as usize).clamp(min_steps, 200_000)
        })
    };

    let mut jobs: Vec<(String, bool)> = Vec::new();
    for e in catalog.entries() {
        if let Ok(s) = (e.build)(1)
            && !s.is_implicit()
        {
            jobs.push((e.id.clone(), true));
        }
    }
    for e in mech {
        if let Ok(s) = (e.build)(1)
            && !s.is_implicit()
        {
            jobs.push((e.id.to_string(), false));
        }
    }
    let limits = jobs
        .par_iter()
        .map(|(id, first)| -> Result<SpringLimit, StudyError> {
            let predicted = if *first {
                let m1 = catalog.build(id, 1)?;
                eig.iter()
                    .map(|l| ray_boundary(&m1, l / l.norm()).map(|r| r / l.norm()))
                    .try_fold(f64::INFINITY, |acc, d| d.map(|d| acc.min(d)))
            } else {
                let e = mech
                    .iter()
                    .find(|e| e.id == id)
                    .ok_or(StudyError::NoMethods(vec![id.clone()]))?;
                let mut s = (e.build)(1)?;
                let mut best = f64::INFINITY;
                for l in eig.iter().filter(|l| l.im >= 0.0) {
                    // Conjugate pairs are one mode; None: stable at any Ω.
                    let zeta = -l.re / l.norm();
                    if let Some(om) =
                        ode::mechanical::critical_omega(s.as_mut(), zeta, Default::default())?
                    {
                        best = best.min(om / l.norm());
                    }
                }
                best.is_finite().then_some(best)
            };
            let sysc = chain(n, m, k, kd);
            let esys = chain(n, m, k, kd);
            let energy = |x: &[f64], v: &[f64]| esys.invariants(0.0, x, v).total;
            let measured = if *first {
                let mut st = catalog.build(id, 2 * dof)?;
                let fo = FirstOrder(chain(n, m, k, kd));
                let mut y = vec![0.0; 2 * dof];
                let mut step = |t: f64, x: &mut [f64], v: &mut [f64], dt: f64| {
                    y[..dof].copy_from_slice(x);
                    y[dof..].copy_from_slice(v);
                    let ok = st.step(&fo, t, dt, &mut y).is_ok();
                    x.copy_from_slice(&y[..dof]);
                    v.copy_from_slice(&y[dof..]);
                    ok
                };
                let steps = steps_for(predicted);
                measured_limit(
                    |dt| blows_up(&mut |t, x, v| step(t, x, v, dt), &energy, &x0, steps, dt),
                    predicted.unwrap_or(1.0 / omega_max),
                )
            } else {
                let e = mech
                    .iter()
                    .find(|e| e.id == id)
                    .ok_or(StudyError::NoMethods(vec![id.clone()]))?;
                let mut st = (e.build)(dof)?;
                let steps = steps_for(predicted);
                measured_limit(
                    |dt| {
                        st.reset();
                        blows_up(
                            &mut |t, x, v| st.step(&sysc, t, dt, x, v).is_ok(),
                            &energy,
                            &x0,
                            steps,
                            dt,
                        )
                    },
                    predicted.unwrap_or(1.0 / omega_max),
                )
            };
            Ok(SpringLimit {
                steps: steps_for(predicted),
                id: id.clone(),
                kind: if *first { "first_order" } else { "mechanical" }.into(),
                predicted_dt: predicted,
                measured_dt: measured,
                ratio: predicted.zip(measured).map(|(p, m)| m / p),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(StiffSprings {
        particles: n,
        k,
        kd,
        mass: m,
        eigenvalues: eig.iter().map(|l| (l.re, l.im)).collect(),
        omega_max,
        t_run,
        limits,
    })
}

/// Run every shipped scene and the stiff-spring study.
pub fn run(cfg: &Config) -> Result<ScenesReport, StudyError> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(scene_dir())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    let pb = crate::progress::bar(cfg.progress, paths.len() + 1, "scenes");
    let scenes = paths
        .par_iter()
        .map(|p| {
            let r = run_one_scene(p, &cfg.out, cfg.quick);
            pb.inc(1);
            r
        })
        .collect::<Result<Vec<_>, _>>()?;
    let stiff = if cfg.quick {
        stiff_springs(&cfg.catalog, &cfg.mechanical, 0.1, 300)?
    } else {
        stiff_springs(&cfg.catalog, &cfg.mechanical, 2.0, 2000)?
    };
    pb.finish_and_clear();
    Ok(ScenesReport {
        scenes,
        stiff_springs: stiff,
    })
}

fn invariants_page(s: &SceneRun) -> Page {
    let t: Vec<f64> = s.report.samples.iter().map(|x| x.t).collect();
    let series = |f: &dyn Fn(&particles::Invariants) -> f64| -> Vec<(f64, f64)> {
        t.iter()
            .copied()
            .zip(s.report.samples.iter().map(f))
            .collect()
    };
    let kinds: [(&str, Pick); 4] = [
        ("kinetic", &|x| x.kinetic),
        ("potential", &|x| x.potential),
        ("spring", &|x| x.spring),
        ("total", &|x| x.total),
    ];
    let all: Vec<f64> = kinds
        .iter()
        .flat_map(|(_, f)| s.report.samples.iter().map(f))
        .collect();
    let mut e = Figure::new(
        format!("{}: energies ({}, Δt = {})", s.name, s.integrator, s.dt),
        Axis::lin("t [s]", 0.0, s.t_end),
        Axis::lin_fit("energy [J]", all),
    );
    for (i, (name, f)) in kinds.iter().enumerate() {
        let mut ser = Series::indexed(i, *name, series(*f));
        ser.marker_every = (t.len() / 12).max(1);
        e.series.push(ser);
    }
    e.legend = Legend::UpperRight;
    let mom: Vec<(f64, f64)> = series(&|x| (x.momentum.iter().map(|m| m * m).sum::<f64>()).sqrt());
    let mut p = Figure::new(
        format!("{}: linear momentum", s.name),
        Axis::lin("t [s]", 0.0, s.t_end),
        Axis::lin_fit("|Σ m v| [kg m/s]", mom.iter().map(|p| p.1)),
    );
    let mut a = Series::indexed(0, "|momentum|", mom);
    a.marker_every = (t.len() / 12).max(1);
    p.series.push(a);
    p.legend = Legend::UpperRight;
    // Depths are millimetres while momentum is tens of kg m/s: on a shared
    // axis the penetration curves would be flat lines at zero.
    let mm = |f: &dyn Fn(&particles::Invariants) -> f64| -> Vec<(f64, f64)> {
        series(f).into_iter().map(|(t, d)| (t, 1e3 * d)).collect()
    };
    let before = mm(&|x| x.penetration);
    let after = mm(&|x| x.residual_penetration);
    let mut q = Figure::new(
        format!("{}: largest penetration", s.name),
        Axis::lin("t [s]", 0.0, s.t_end),
        Axis::lin_fit(
            "depth [mm]",
            before.iter().chain(&after).map(|p| p.1).chain([0.0]),
        ),
    );
    let mut b = Series::indexed(1, "before response", before);
    b.marker_every = (t.len() / 12).max(1);
    let mut c = Series::indexed(2, "after response", after);
    c.marker_every = (t.len() / 12).max(1);
    q.series.extend([b, c]);
    q.legend = Legend::UpperRight;
    Page::grid(vec![e, p, q], 3, (620, 480))
}

/// Write figures, `scenes.json` and the README section.
pub fn write(r: &ScenesReport, cfg: &Config) -> Result<Section, StudyError> {
    let dir = cfg.out.join("scenes");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(
        cfg.out.join("scenes.json"),
        serde_json::to_string_pretty(r)?,
    )?;
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every scene shipped in `crates/particles/scenes/`, with the integrator \
         and Δt its file names, to its end time{}. Collisions use the lecture's response (slides \
         *Collision Response* to *Friction*): split v into normal and tangential parts, \
         V_N = (V·N)N, V_T = V − V_N, and if V·N < 0 set \
         V' = max(0, 1 − μ|j_n|/(m|V_T|)) V_T − c_R V_N (c_R the restitution, μ the friction \
         coefficient, j_n the normal impulse), moving the particle back to the surface.\n",
        if cfg.quick {
            " (shortened to 10 % in this --quick run)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        b,
        "| scene | integrator | Δt | steps | max abs(E(t) − E(0))/abs(E(0)) |\n|---|---|---|---|---|"
    );
    for s in &r.scenes {
        let _ = writeln!(
            b,
            "| `{}` | `{}` | {} | {} | {:.2e} |",
            s.name, s.integrator, s.dt, s.report.steps, s.energy_drift
        );
    }
    b.push_str(
        "\nThe total energy E = kinetic + potential + spring is not an invariant of these scenes: \
         collisions (restitution < 1), friction, drag and spring damping remove energy, and \
         kinematic particles on prescribed paths (the paddle) or time-dependent wind add it; the \
         column shows how far it moved, the plots show where.\n\n",
    );
    for s in &r.scenes {
        save_page(&invariants_page(s), &dir, &format!("{}_invariants", s.name))?;
        let gif = s.files.iter().find(|f| f.ends_with(".gif"));
        let still = s.files.iter().rfind(|f| f.ends_with(".png"));
        let _ = writeln!(b, "### {}\n\n{}\n", s.name, s.description);
        let _ = writeln!(b, "![{0} invariants](scenes/{0}_invariants.png)\n", s.name);
        if let Some(g) = gif {
            let _ = writeln!(b, "![{} animation]({g})\n", s.name);
        } else if let Some(p) = still {
            let _ = writeln!(b, "![{} frame]({p})\n", s.name);
        }
    }
    let st = &r.stiff_springs;
    let mut fig = Figure::new(
        "stiff spring chain: largest stable Δt, predicted vs measured",
        Axis::log_fit(
            "Δt [s]",
            st.limits
                .iter()
                .flat_map(|l| [l.predicted_dt, l.measured_dt])
                .flatten(),
        ),
        Axis::lin("", -0.5, st.limits.len() as f64 - 0.5),
    );
    let mut pred = Series::indexed(0, "predicted from eigenvalues", vec![]).markers_only();
    let mut meas = Series::indexed(1, "measured blow-up", vec![]).markers_only();
    (pred.color, pred.marker) = style_for(0);
    (meas.color, meas.marker) = style_for(3);
    for (i, l) in st.limits.iter().enumerate() {
        if let Some(p) = l.predicted_dt {
            pred.points.push((p, i as f64));
        }
        if let Some(m) = l.measured_dt {
            meas.points.push((m, i as f64));
        }
        fig.y_categories.push(l.id.clone());
    }
    pred.marker = crate::plot::Marker::Ring;
    fig.series.push(Series::line("", BLACK_RGB, vec![]));
    fig.series.extend([pred, meas]);
    fig.legend = Legend::UpperLeft;
    save_page(
        &Page::grid(vec![fig], 1, (900, 300 + 30 * st.limits.len() as u32)),
        &dir,
        "stiff_springs",
    )?;
    let _ = writeln!(
        b,
        "### Stiff springs: predicted vs measured Δt limit\n\n\
         A chain of {} particles (m = {} kg, the first pinned) joined by springs k = {} N/m, \
         k_d = {} kg/s. The Jacobian of y' = (v, M⁻¹F) at rest has its fastest eigenvalue at \
         |λ| = {:.2} s⁻¹ (≈ 2√(k/m) = {:.2}). Predicted limit: a first-order method needs every \
         Δtλᵢ inside {{|R(z)| ≤ 1}}, Δt_max = minᵢ rᵢ/|λᵢ| with rᵢ the distance to the region's \
         boundary along λᵢ's ray; a mechanical scheme needs every mode's ωᵢΔt below its critical \
         Ω at the mode's damping. Measured: runs of {} s simulated time (at least 2000 steps), \
         bisected on Δt for the first blow-up (total energy above 4× its initial value — the \
         damped chain's energy never grows — or a failed step).\n\n\
         ![stiff springs](scenes/stiff_springs.png)\n",
        st.particles,
        st.mass,
        st.k,
        st.kd,
        st.omega_max,
        2.0 * (st.k / st.mass).sqrt(),
        st.t_run
    );
    let _ = writeln!(
        b,
        "| integrator | kind | predicted Δt_max | measured | measured / predicted |\n|---|---|---|---|---|"
    );
    for l in &st.limits {
        let _ = writeln!(
            b,
            "| `{}` | {} | {} | {} | {} |",
            l.id,
            l.kind,
            l.predicted_dt.map_or("—".into(), |v| format!("{v:.5e}")),
            l.measured_dt.map_or("—".into(), |v| format!("{v:.5e}")),
            opt(l.ratio, 4)
        );
    }
    let _ = writeln!(
        b,
        "\n**Take away:** the step-size limit of an explicit integrator on a spring system is \
         not a mystery: it is the method's stability interval divided by the stiffest \
         eigenvalue of the force Jacobian, Δt ≲ r/ω_max ~ r/(2√(k/m)); doubling k cuts the \
         allowed Δt by √2, and a method with a longer interval along the eigenvalues' rays (RK4 \
         along the imaginary axis, 2√2) buys a larger Δt. A measured/predicted ratio slightly above 1 is \
         the finite run length: just past the boundary the growth per step is tiny; slightly \
         below 1 (symplectic Euler) means the energy criterion tripped early: close to its \
         limit the scheme conserves a modified energy, and the true energy it is judged by \
         oscillates by a factor that grows without bound as ωΔt → 2."
    );
    Ok(Section {
        title: "Particle scenes and the stiff-spring limit".into(),
        body: b,
    })
}
