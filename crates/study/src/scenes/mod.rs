//! Particle scenes (lecture slides "Particle" to "Friction") and the study
//! that joins the two halves of the lecture: the stiff-spring Δt limit.
//!
//! Every scene shipped in `crates/particles/scenes/` is run with its own
//! integrator, its invariants (energies, momentum, penetration) are plotted,
//! its energy budget is accounted ([`budget`]), and its frames and GIF are
//! written by the `particles` renderer. [`checks`] compares small scenes
//! with the lecture's formulas.
//!
//! The stiff-spring study builds a chain of particles joined by stiff damped
//! springs (F = −k(|d| − L)d̂ − k_d((v_a − v_b)·d̂)d̂, slide "Spring Force
//! (with damping)") and *predicts* the largest stable Δt of every integrator
//! from the eigenvalues λᵢ of the Jacobian of y' = (v, M⁻¹F(x, v)) at rest:
//! a first-order method is stable when every Δtλᵢ lies in {|R(z)| ≤ 1}, so
//! Δt_max = minᵢ rᵢ/|λᵢ| with rᵢ the distance from 0 to the region's
//! boundary along the ray through λᵢ (no limit when no ray meets a
//! boundary, as for an A-stable method); a mechanical scheme is stable when
//! every mode's Ωᵢ = ωᵢΔt stays below its critical Ω at that mode's damping
//! ζᵢ (ωᵢ = |λᵢ|, ζᵢ = −Re λᵢ/|λᵢ|). The prediction is then checked by
//! running the chain and bisecting on Δt for the step size where the energy
//! really blows up — or, with no limit, by running it at 10, 100 and 1000
//! times the fastest explicit limit.

pub mod budget;
pub mod checks;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::fit::bisect;
use crate::output::{FileEntry, Kind, Writer};
use crate::plot::{Axis, BLACK_RGB, Figure, Legend, Page, Series, style_for};
use crate::report::{Section, opt};
use crate::sweep::Sweep;
use crate::{Config, SCHEMA_VERSION, StudyError};
use ode::mechanical::{FirstOrder, MechanicalSystem};
use ode::{Catalog, OdeSystem};
use particles::{Guard, ParticleSystem, Particles, Path as Trajectory, Scene, Spring, Springs};

/// The guard every scene of the study runs under, bound by bound where the
/// scene file sets none: a run whose ledger cannot explain half of the
/// energy in play (energy the integrator made or lost), or whose springs
/// stretch by more than 30 %, ends with [`particles::ParticleError::GuardTripped`]
/// at the first such step instead of filing a blown-up animation. The
/// shipped scenes stay well inside it (largest budget residual 0.27 of the
/// energy scale, `magnets`); the cloth run with `forward_euler` (energy
/// 21.9 → 58.9 J, springs stretched 44 %) trips it.
pub const STUDY_GUARD: Guard = Guard {
    energy: Some(0.5),
    stretch: Some(0.3),
};

/// `g` with every bound it leaves unset taken from [`STUDY_GUARD`].
pub fn with_study_guard(g: Guard) -> Guard {
    Guard {
        energy: g.energy.or(STUDY_GUARD.energy),
        stretch: g.stretch.or(STUDY_GUARD.stretch),
    }
}

/// One scene run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SceneRun {
    /// Scene name.
    pub name: String,
    /// Its description (from the scene file).
    pub description: String,
    /// Integrator id.
    pub integrator: String,
    /// Step size.
    pub dt: f64,
    /// Simulated time.
    pub t_end: f64,
    /// Steps taken.
    pub steps: u64,
    /// The guard the run was held to ([`with_study_guard`] of the scene
    /// file's own).
    #[serde(default)]
    pub guard: Guard,
    /// Files the renderer wrote (relative to the reports directory).
    pub files: Vec<String>,
    /// Largest |E(t) − E(0)|/|E(0)| (physical dissipation and work included,
    /// and meaningless when E(0) is near 0 or negative: see `budget`).
    pub energy_drift: f64,
    /// The energy budget: E(t) + dissipated − work in against E(0).
    pub budget: budget::Budget,
    /// Invariant samples (t, kinetic, potential, spring, total, |momentum|,
    /// penetration before and after the response), for the figures.
    pub samples: Vec<[f64; 8]>,
}

/// The stiff-spring Δt limit of one integrator.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SpringLimit {
    /// Integrator id.
    pub id: String,
    /// `first_order` (stability region) or `mechanical` (critical Ω).
    pub kind: String,
    /// The method solves equations in the new state.
    pub implicit: bool,
    /// Δt_max predicted from the Jacobian eigenvalues; `null` when no mode
    /// has a limit (`limit_kind` = `no_limit`).
    pub predicted_dt: Option<f64>,
    /// Δt at which the chain really blows up (bisection on runs); `null`
    /// without a limit.
    pub measured_dt: Option<f64>,
    /// measured / predicted.
    pub ratio: Option<f64>,
    /// `limit` or `no_limit`.
    pub limit_kind: String,
    /// Without a limit: the largest of the steps tried in turn (10, 100,
    /// 1000 × 2/ω_max) up to which every run stayed stable; `null` if the
    /// first blew up.
    pub stable_up_to: Option<f64>,
    /// Without a limit: the first tried step at which the (nonlinear) chain
    /// blew up after all; `null` if none did.
    pub blew_up_at: Option<f64>,
    /// Steps of each blow-up test run.
    pub steps: usize,
    /// The first test run that ended on a solver failure rather than a
    /// blow-up (such a run counts as not blown up), with its Δt.
    pub solver_failure: Option<String>,
}

/// The stiff-spring study.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    /// One entry per integrator.
    pub limits: Vec<SpringLimit>,
}

/// Everything the scenes study produced (`scenes.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScenesReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Shipped scenes.
    pub scenes: Vec<SceneRun>,
    /// The stiff-spring study.
    pub stiff_springs: StiffSprings,
    /// The scenes checked against the lecture's formulas.
    pub checks: Vec<checks::Check>,
}

/// A scene's run record as written next to its frames
/// (`scenes/<name>/<name>.json`): the particle crate's output with
/// `schema_version` added.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SceneFile {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The rest of the file as the particle crate wrote it.
    #[serde(flatten)]
    pub content: serde_json::Map<String, serde_json::Value>,
}

/// Where the shipped scenes live.
pub fn scene_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../particles/scenes")
}

/// |g| of a scene's `forces.gravity` (9.81 m/s² if it has none or it is not
/// three numbers).
pub fn gravity_norm(forces: &serde_json::Map<String, serde_json::Value>) -> f64 {
    forces
        .get("gravity")
        .and_then(|g| serde_json::from_value::<[f64; 3]>(g.clone()).ok())
        .map_or(9.81, |g| (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt())
}

/// The shipped scene files, sorted.
pub fn scene_paths() -> Result<Vec<PathBuf>, StudyError> {
    let dir = scene_dir();
    let rd = std::fs::read_dir(&dir).map_err(|source| StudyError::Io {
        action: "reading scene directory",
        path: dir.clone(),
        source,
    })?;
    let mut paths: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    Ok(paths)
}

fn run_one_scene(
    path: &Path,
    out: &Path,
    quick: bool,
) -> Result<(SceneRun, Vec<FileEntry>), StudyError> {
    let perr = |e: particles::ParticleError| StudyError::Scene(format!("{}: {e}", path.display()));
    let scene = Scene::load(path).map_err(perr)?;
    // The report's animations keep at most 30 frames (the scene files ask
    // for up to 80; the report's size budget is 10 MB).
    let mut spec = scene.spec.clone();
    spec.guard = with_study_guard(spec.guard);
    spec.output.gif_frames = spec.output.gif_frames.min(30);
    if quick {
        spec.t_end = (spec.t_end * 0.1).max(spec.dt * 10.0);
        spec.output.frames.retain(|t| *t <= spec.t_end);
        spec.output.gif_frames = spec.output.gif_frames.min(5);
    }
    let scene = Scene::from_spec(spec).map_err(perr)?;
    let dir = out.join("scenes").join(&scene.spec.name);
    let res = particles::run_scene(&scene, Some(&dir)).map_err(perr)?;
    let e0 = res.report.samples.first().map_or(0.0, |s| s.total);
    let drift = res
        .report
        .samples
        .iter()
        .map(|s| (s.total - e0).abs() / e0.abs().max(1e-300))
        .fold(0.0, f64::max);
    let mut artifacts = Vec::new();
    let mut files = Vec::new();
    // The renderer lists its files relative to the scene's directory.
    let prefix = format!("scenes/{}", scene.spec.name);
    for name in &res.files {
        let path = dir.join(name);
        let f = &path;
        // The report shows the animation and PNG stills; the renderer's
        // SVG stills would cost a tenth of the 10 MB budget.
        if name.ends_with(".svg") {
            crate::output::remove_file(f)?;
            continue;
        }
        let rel = format!("{prefix}/{}", name.replace('\\', "/"));
        let kind = if rel.ends_with(".json") {
            // Add the schema version to the particle crate's run record.
            let text = crate::output::read_text(f)?;
            let mut content: serde_json::Map<String, serde_json::Value> =
                serde_json::from_str(&text)?;
            // The renderer lists its files relative to the scene's
            // directory: make them relative to the report, and drop the SVG
            // stills removed above.
            if let Some(serde_json::Value::Array(list)) = content.get_mut("files") {
                list.retain(|v| v.as_str().is_some_and(|p| !p.ends_with(".svg")));
                for v in list.iter_mut() {
                    if let Some(p) = v.as_str() {
                        *v = serde_json::Value::String(format!("{prefix}/{p}"));
                    }
                }
            }
            let file = SceneFile {
                schema_version: SCHEMA_VERSION,
                content,
            };
            crate::output::write_bytes(f, serde_json::to_string(&file)?.as_bytes())?;
            Kind::SceneData
        } else {
            Kind::Image
        };
        artifacts.push(FileEntry {
            path: rel.clone(),
            kind,
        });
        files.push(rel);
    }
    let budget = budget::budget(&res.report);
    let samples = res
        .report
        .samples
        .iter()
        .map(|x| {
            [
                x.t,
                x.kinetic,
                x.potential,
                x.spring,
                x.total,
                x.momentum.iter().map(|m| m * m).sum::<f64>().sqrt(),
                x.penetration,
                x.residual_penetration,
            ]
        })
        .collect();
    Ok((
        SceneRun {
            name: scene.spec.name.clone(),
            description: scene.spec.description.clone(),
            integrator: res.report.integrator.clone(),
            steps: res.report.steps,
            guard: scene.spec.guard,
            dt: scene.spec.dt,
            t_end: scene.spec.t_end,
            files,
            energy_drift: drift,
            budget,
            samples,
        },
        artifacts,
    ))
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

/// An invariant of a sample.
type Pick<'a> = &'a dyn Fn(&[f64; 8]) -> f64;

/// One step of (x, v) at time t.
type StepFn<'a> = dyn FnMut(f64, &mut [f64], &mut [f64]) -> Result<(), ode::OdeError> + 'a;

/// Does the chain blow up within `steps` steps of size `dt`? "Blow up":
/// a non-finite state or the total energy (kinetic + elastic) exceeding 4×
/// its initial value, i.e. the amplitude doubling, which the damped chain
/// (energy non-increasing) never does. A step that fails for another reason
/// (a Newton iteration that does not converge) ends the run without
/// counting as a blow-up; its message is kept in `solver_failure`.
fn blows_up(
    step: &mut StepFn<'_>,
    energy: &dyn Fn(&[f64], &[f64]) -> f64,
    x0: &[f64],
    steps: usize,
    dt: f64,
    solver_failure: &mut Option<String>,
) -> bool {
    let mut x = x0.to_vec();
    let mut v = vec![0.0; x.len()];
    let e0 = energy(&x, &v);
    for k in 0..steps {
        match step(k as f64 * dt, &mut x, &mut v) {
            Ok(()) => {}
            Err(ode::OdeError::NonFinite { .. }) => return true,
            Err(e) => {
                if solver_failure.is_none() {
                    *solver_failure = Some(format!("Δt = {dt:.5e}: {e}"));
                }
                return false;
            }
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

/// The chain's parameters and modes, shared by every limit unit.
#[derive(Debug, Clone)]
pub struct Chain {
    n: usize,
    m: f64,
    k: f64,
    kd: f64,
    eig: Vec<Complex64>,
    omega_max: f64,
    x0: Vec<f64>,
    t_run: f64,
    min_steps: usize,
}

/// The chain of [`chain`] with n = 8, m = 0.01 kg, k = 10³ N/m,
/// k_d = 0.2 kg/s and its Jacobian eigenvalues at rest.
pub fn chain_setup(t_run: f64, min_steps: usize) -> Chain {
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
    let eig = all
        .into_iter()
        .filter(|l| l.norm() > 1e-3 * omega_max)
        .collect();
    Chain {
        n,
        m,
        k,
        kd,
        eig,
        omega_max,
        x0: chain(n, m, k, kd).particles().x0().to_vec(),
        t_run,
        min_steps,
    }
}

/// Every integrator of the catalogs: (id, first-order?).
pub fn limit_jobs(catalog: &Catalog, mech: &[ode::mechanical::MechEntry]) -> Vec<(String, bool)> {
    let mut jobs: Vec<(String, bool)> = catalog.ids().map(|i| (i.to_string(), true)).collect();
    jobs.extend(mech.iter().map(|e| (e.id.to_string(), false)));
    jobs
}

/// The limit of one integrator on the chain.
pub fn spring_limit(
    catalog: &Catalog,
    mech: &[ode::mechanical::MechEntry],
    c: &Chain,
    id: &str,
    first: bool,
) -> Result<SpringLimit, StudyError> {
    let (n, m, k, kd) = (c.n, c.m, c.k, c.kd);
    let dof = 3 * n;
    let entry = mech.iter().find(|e| e.id == id);
    let implicit = if first {
        catalog.build(id, 1)?.is_implicit()
    } else {
        let e = entry.ok_or_else(|| StudyError::BadMethods(format!("no scheme {id}")))?;
        (e.build)(1)?.is_implicit()
    };
    let predicted = if first {
        let m1 = catalog.build(id, 1)?;
        let mut best: Option<f64> = None;
        for l in &c.eig {
            if let Some(r) = crate::stability::ray_boundary(&m1, l / l.norm()) {
                let d = r / l.norm();
                best = Some(best.map_or(d, |b: f64| b.min(d)));
            }
        }
        best
    } else {
        let e = entry.ok_or_else(|| StudyError::BadMethods(format!("no scheme {id}")))?;
        let mut s = (e.build)(1)?;
        let mut best = f64::INFINITY;
        for l in c.eig.iter().filter(|l| l.im >= 0.0) {
            // Conjugate pairs are one mode; None: stable at any Ω.
            let zeta = -l.re / l.norm();
            if let Some(om) = ode::mechanical::critical_omega(s.as_mut(), zeta, Default::default())?
            {
                best = best.min(om / l.norm());
            }
        }
        best.is_finite().then_some(best)
    };
    let steps_for = |pred: Option<f64>| {
        pred.filter(|p| *p > 0.0).map_or(c.min_steps, |p| {
            ((c.t_run / p) as usize).clamp(c.min_steps, 200_000)
        })
    };
    let esys = chain(n, m, k, kd);
    let energy = |x: &[f64], v: &[f64]| esys.invariants(0.0, x, v).total;
    let steps = steps_for(predicted);
    let solver_failure = std::cell::RefCell::new(None::<String>);
    let mut blew_up_at = None;
    let sf = &solver_failure;
    let mut unstable: Box<dyn FnMut(f64) -> bool + '_> = if first {
        let mut st = catalog.build(id, 2 * dof)?;
        let fo = FirstOrder(chain(n, m, k, kd));
        let mut y = vec![0.0; 2 * dof];
        let x0 = c.x0.clone();
        Box::new(move |dt| {
            st.reset();
            let mut step = |t: f64, x: &mut [f64], v: &mut [f64]| {
                y[..dof].copy_from_slice(x);
                y[dof..].copy_from_slice(v);
                let r = st.step(&fo, t, dt, &mut y).map(|_| ());
                x.copy_from_slice(&y[..dof]);
                v.copy_from_slice(&y[dof..]);
                r
            };
            blows_up(&mut step, &energy, &x0, steps, dt, &mut sf.borrow_mut())
        })
    } else {
        let e = entry.ok_or_else(|| StudyError::BadMethods(format!("no scheme {id}")))?;
        let mut st = (e.build)(dof)?;
        let sysc = chain(n, m, k, kd);
        let x0 = c.x0.clone();
        Box::new(move |dt| {
            st.reset();
            blows_up(
                &mut |t, x, v| st.step(&sysc, t, dt, x, v).map(|_| ()),
                &energy,
                &x0,
                steps,
                dt,
                &mut sf.borrow_mut(),
            )
        })
    };
    let (measured, stable_up_to) = match predicted {
        Some(p) => (measured_limit(&mut unstable, p), None),
        None => {
            // Linear theory promises no limit; the chain is nonlinear (its
            // springs turn), so the promise is tested at growing steps.
            let base = 2.0 / c.omega_max;
            let mut stable = None;
            for f in [10.0, 100.0, 1000.0] {
                if unstable(f * base) {
                    blew_up_at = Some(f * base);
                    break;
                }
                stable = Some(f * base);
            }
            (None, stable)
        }
    };
    drop(unstable);
    Ok(SpringLimit {
        steps,
        id: id.to_string(),
        kind: if first { "first_order" } else { "mechanical" }.into(),
        implicit,
        predicted_dt: predicted,
        measured_dt: measured,
        ratio: predicted.zip(measured).map(|(p, m)| m / p),
        limit_kind: if predicted.is_some() {
            "limit"
        } else {
            "no_limit"
        }
        .into(),
        stable_up_to,
        blew_up_at,
        solver_failure: solver_failure.into_inner(),
    })
}

/// Run the stiff-spring study over every integrator of the catalogs; each
/// blow-up test runs `t_run` seconds of simulated time (at least
/// `min_steps` steps).
pub fn stiff_springs(
    catalog: &Catalog,
    mech: &[ode::mechanical::MechEntry],
    t_run: f64,
    min_steps: usize,
) -> Result<StiffSprings, StudyError> {
    use rayon::prelude::*;
    let c = chain_setup(t_run, min_steps);
    let limits = limit_jobs(catalog, mech)
        .par_iter()
        .map(|(id, first)| spring_limit(catalog, mech, &c, id, *first))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(springs_report(&c, limits))
}

fn springs_report(c: &Chain, limits: Vec<SpringLimit>) -> StiffSprings {
    StiffSprings {
        particles: c.n,
        k: c.k,
        kd: c.kd,
        mass: c.m,
        eigenvalues: c.eig.iter().map(|l| (l.re, l.im)).collect(),
        omega_max: c.omega_max,
        t_run: c.t_run,
        limits,
    }
}

/// One unit of the scenes study.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// A shipped scene.
    Scene(Box<SceneRun>),
    /// A stiff-spring limit.
    Limit(SpringLimit),
    /// A formula check.
    Check(checks::Check),
}

/// Shared inputs of the scenes study.
pub struct Shared {
    paths: Vec<PathBuf>,
    chain: Chain,
    limits: Vec<(String, bool)>,
}

/// The checks, by name.
const CHECKS: [&str; 5] = [
    "bouncing_ball",
    "incline",
    "sliding_stop",
    "two_balls",
    "monopole",
];

fn run_check(name: &str) -> Result<checks::Check, StudyError> {
    match name {
        "bouncing_ball" => checks::bouncing_ball(&scene_dir()),
        "incline" => checks::incline(),
        "sliding_stop" => checks::sliding_stop(),
        "two_balls" => checks::two_balls(),
        _ => checks::monopole(&scene_dir()),
    }
}

/// The scenes study as a sweep over scenes, integrators and checks.
pub struct ScenesStudy;

impl Sweep for ScenesStudy {
    const ID: &'static str = "scenes";
    type Shared = Shared;
    type Unit = Unit;
    type Report = ScenesReport;

    fn prepare(cfg: &Config) -> Result<Shared, StudyError> {
        let (t_run, min_steps) = if cfg.quick { (0.1, 300) } else { (2.0, 2000) };
        Ok(Shared {
            paths: scene_paths()?,
            chain: chain_setup(t_run, min_steps),
            limits: limit_jobs(&cfg.catalog, &cfg.mechanical),
        })
    }
    fn keys(_cfg: &Config, s: &Shared) -> Vec<String> {
        let mut k: Vec<String> = s
            .paths
            .iter()
            .map(|p| {
                format!(
                    "scene/{}",
                    p.file_stem()
                        .map_or(String::new(), |s| s.to_string_lossy().into_owned())
                )
            })
            .collect();
        k.extend(s.limits.iter().map(|(id, _)| format!("limit/{id}")));
        k.extend(CHECKS.iter().map(|c| format!("check/{c}")));
        k
    }
    fn run_unit(
        cfg: &Config,
        s: &Shared,
        index: usize,
        out: &Path,
    ) -> Result<(Unit, Vec<FileEntry>), StudyError> {
        let (np, nl) = (s.paths.len(), s.limits.len());
        if index < np {
            let (r, a) = run_one_scene(&s.paths[index], out, cfg.quick)?;
            Ok((Unit::Scene(Box::new(r)), a))
        } else if index < np + nl {
            let (id, first) = &s.limits[index - np];
            Ok((
                Unit::Limit(spring_limit(
                    &cfg.catalog,
                    &cfg.mechanical,
                    &s.chain,
                    id,
                    *first,
                )?),
                Vec::new(),
            ))
        } else {
            Ok((Unit::Check(run_check(CHECKS[index - np - nl])?), Vec::new()))
        }
    }
    fn assemble(_cfg: &Config, s: &Shared, units: Vec<Unit>) -> Result<ScenesReport, StudyError> {
        let (mut scenes, mut limits, mut checks) = (Vec::new(), Vec::new(), Vec::new());
        for u in units {
            match u {
                Unit::Scene(r) => scenes.push(*r),
                Unit::Limit(l) => limits.push(l),
                Unit::Check(c) => checks.push(c),
            }
        }
        Ok(ScenesReport {
            schema_version: SCHEMA_VERSION,
            scenes,
            stiff_springs: springs_report(&s.chain, limits),
            checks,
        })
    }
    fn write(cfg: &Config, r: &ScenesReport, w: &mut Writer) -> Result<Vec<Section>, StudyError> {
        write(r, cfg, w)
    }
}

fn invariants_page(s: &SceneRun) -> Page {
    let t: Vec<f64> = s.samples.iter().map(|x| x[0]).collect();
    let every = (t.len() / 12).max(1);
    let series = |f: Pick| -> Vec<(f64, f64)> { s.samples.iter().map(|x| (x[0], f(x))).collect() };
    let kinds: [(&str, Pick); 4] = [
        ("kinetic", &|x| x[1]),
        ("potential", &|x| x[2]),
        ("spring", &|x| x[3]),
        ("total E", &|x| x[4]),
    ];
    let all: Vec<f64> = kinds
        .iter()
        .flat_map(|(_, f)| s.samples.iter().map(f))
        .collect();
    let mut e = Figure::new(
        format!("{}: energies ({}, Δt = {})", s.name, s.integrator, s.dt),
        Axis::lin("t [s]", 0.0, s.t_end),
        Axis::lin_fit("energy [J]", all),
    );
    for (i, (name, f)) in kinds.iter().enumerate() {
        let mut ser = Series::indexed(i, *name, series(*f));
        ser.marker_every = every;
        e.series.push(ser);
    }
    // The budget: E(t) + dissipated − work in should stay at E(0).
    let b = &s.budget;
    let closed: Vec<(f64, f64)> = b.samples.iter().map(|q| (q.0, q.1 + q.2 - q.3)).collect();
    let mut bf = Figure::new(
        format!("{}: energy budget", s.name),
        Axis::lin("t [s]", 0.0, s.t_end),
        Axis::lin_fit(
            "energy [J]",
            b.samples
                .iter()
                .flat_map(|q| [q.1, q.1 + q.2 - q.3, q.2, q.3])
                .chain([b.e0]),
        ),
    );
    let mut ser = Series::indexed(3, "E(t)", b.samples.iter().map(|q| (q.0, q.1)).collect());
    ser.marker_every = every;
    bf.series.push(ser);
    let mut ser = Series::indexed(0, "E + dissipated − work in", closed);
    ser.marker_every = every;
    bf.series.push(ser);
    let mut ser = Series::indexed(
        1,
        "dissipated",
        b.samples.iter().map(|q| (q.0, q.2)).collect(),
    );
    ser.marker_every = every;
    bf.series.push(ser);
    let mut ser = Series::indexed(2, "work in", b.samples.iter().map(|q| (q.0, q.3)).collect());
    ser.marker_every = every;
    bf.series.push(ser);
    bf.series
        .push(Series::line("E(0)", BLACK_RGB, vec![(0.0, b.e0), (s.t_end, b.e0)]).dashed());
    bf.notes.push(format!(
        "residual max |E + dissipated − work in − E(0)| = {:.2e} of {:.3e} J",
        b.relative_residual, b.scale
    ));
    let mom = series(&|x| x[5]);
    let mut p = Figure::new(
        format!("{}: linear momentum", s.name),
        Axis::lin("t [s]", 0.0, s.t_end),
        Axis::lin_fit("|Σ m v| [kg m/s]", mom.iter().map(|p| p.1)),
    );
    let mut a = Series::indexed(0, "|momentum|", mom);
    a.marker_every = every;
    p.series.push(a);
    // Depths are millimetres while momentum is tens of kg m/s: on a shared
    // axis the penetration curves would be flat lines at zero.
    let before: Vec<(f64, f64)> = series(&|x| 1e3 * x[6]);
    let after: Vec<(f64, f64)> = series(&|x| 1e3 * x[7]);
    let mut q = Figure::new(
        format!("{}: largest penetration", s.name),
        Axis::lin("t [s]", 0.0, s.t_end),
        Axis::lin_fit(
            "depth [mm]",
            before.iter().chain(&after).map(|p| p.1).chain([0.0]),
        ),
    );
    let mut b1 = Series::indexed(1, "before response", before);
    b1.marker_every = every;
    let mut c1 = Series::indexed(2, "after response", after);
    c1.marker_every = every;
    q.series.extend([b1, c1]);
    Page::grid(vec![e, bf, p, q], 2, (800, 440))
}

fn checks_page(r: &ScenesReport) -> Page {
    let mut panels = Vec::new();
    for c in &r.checks {
        let pts: Vec<f64> = c
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.0))
            .collect();
        let ys: Vec<f64> = c
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.1))
            .collect();
        let log = c.id == "monopole_force";
        let (xa, ya) = if log {
            (
                Axis::log_fit("r [m]", pts),
                Axis::log_fit("F_x on q₁ [N]", ys),
            )
        } else if c.id == "two_ball_collision" {
            (Axis::lin_fit("x [m]", pts), Axis::lin_fit("y [m]", ys))
        } else {
            (
                Axis::lin_fit("t [s]", pts),
                Axis::lin_fit("", ys.into_iter().chain([0.0])),
            )
        };
        let mut f = Figure::new(
            format!("{}{}", c.title, if c.passed { "" } else { " — FAILS" }),
            xa,
            ya,
        );
        for (i, (label, p)) in c.series.iter().enumerate() {
            // Runs with restitution dashed: they lie on top of their c_R = 0
            // twins when the closed form holds for both.
            let mut s = Series::method(i, label.contains("c_R = 0.5"), label.clone());
            s.points = p.clone();
            s.marker_every = (p.len() / 10).max(1);
            if log && i == 1 {
                s = Series::line(label.clone(), BLACK_RGB, p.clone()).dashed();
            }
            f.series.push(s);
        }
        if c.id == "bouncing_ball_apex" {
            for row in &c.rows {
                let y = row.expected + r_of(c);
                f.series
                    .push(Series::line("", BLACK_RGB, vec![(0.0, y), (4.0, y)]).dotted());
            }
            f.notes.push("dotted: c_R^(2k)(h₀ − r) + r".into());
        }
        if c.id == "sliding_stop"
            && let Some(row) = c.rows.first()
        {
            f.series.push(
                Series::line(
                    "v₀²/(2μ_k g)",
                    BLACK_RGB,
                    vec![(0.0, row.expected), (1.5, row.expected)],
                )
                .dashed(),
            );
        }
        panels.push(f);
    }
    Page::grid(panels, 2, (820, 480))
}

/// The ball radius a bouncing-ball check measured from (its formula text).
fn r_of(c: &checks::Check) -> f64 {
    c.formula
        .split("r = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0)
}

/// Write figures, `scenes.json` and the README sections.
pub fn write(r: &ScenesReport, cfg: &Config, w: &mut Writer) -> Result<Vec<Section>, StudyError> {
    // The time series are in each scene's figure JSON and run record; the
    // headline file keeps the numbers.
    let mut lean = r.clone();
    for s in &mut lean.scenes {
        s.samples.clear();
        s.budget.samples.clear();
    }
    for c in &mut lean.checks {
        c.series.clear();
    }
    w.json("scenes.json", Kind::Report, &lean)?;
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
        "The total energy E = kinetic + potential + spring is not an invariant of these scenes: \
         collisions (restitution < 1), friction, drag and spring damping remove energy, and \
         kinematic particles on prescribed paths or time-dependent wind add it. The table is \
         therefore an energy *budget*: the energy removed at collision hooks and by drag and \
         damping (\"dissipated\"), the energy added at collision hooks (a moving kinematic body \
         pushing, a particle projected out of a surface) and the work of wind and kinematic \
         particles (\"work in\"), and the \
         residual max_t |E(t) + dissipated(t) − work in(t) − E(0)| as a fraction of the energy in \
         play (the largest of |E(0)|, |E(t)|, dissipated, work in) — what is left is the \
         integrator's own energy error. Powers are integrated by the trapezoidal rule over the \
         steps; collision energy is measured across each hook.\n"
    );
    let _ = writeln!(
        b,
        "**Guarded runs.** Every run is held to a guard checked after each step: the budget \
         residual over the energy scale at most {}, the largest relative spring extension \
         (|d| − L)/L at most {} (bounds a scene file sets itself take precedence). A run past \
         either ends the study with an error naming the bound, the value, t and the step, so \
         no animation below shows a blow-up. (The cloth with `forward_euler` trips it.)\n",
        opt(STUDY_GUARD.energy, 1),
        opt(STUDY_GUARD.stretch, 1)
    );
    let _ = writeln!(
        b,
        "| scene | integrator | Δt | steps | E(0) [J] | E(t_end) [J] | dissipated [J] | work in [J] | budget residual |\n|---|---|---|---|---|---|---|---|---|"
    );
    for s in &r.scenes {
        let bu = &s.budget;
        let _ = writeln!(
            b,
            "| `{}` | `{}` | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.2e} |",
            s.name,
            s.integrator,
            s.dt,
            s.steps,
            bu.e0,
            bu.e_end,
            bu.dissipated,
            bu.work_in,
            bu.relative_residual
        );
    }
    b.push('\n');
    for s in &r.scenes {
        // PNG only: the report's size budget goes to the scenes' animations.
        w.page_as(
            &invariants_page(s),
            "scenes",
            &format!("{}_invariants", s.name),
            false,
        )?;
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
    let mut sections = vec![Section {
        title: "Particle scenes".into(),
        body: b,
    }];

    // Course material: the formula checks.
    w.page(&checks_page(r), "scenes", "checks")?;
    let mut c = String::new();
    let _ = writeln!(
        c,
        "Small scenes, each compared with the lecture's formula; every row is a measured value \
         against the closed form (the numbers are in `scenes.json` under `checks`).\n\n\
         ![checks](scenes/checks.png)\n"
    );
    for ch in &r.checks {
        let _ = writeln!(
            c,
            "### {}{}\n\n{} Integrator `{}`{}. Tolerance: {:.3e} ({}).\n",
            ch.title,
            if ch.passed { "" } else { " — FAILS" },
            ch.formula,
            ch.integrator,
            if ch.dt > 0.0 {
                format!(", Δt = {}", ch.dt)
            } else {
                String::new()
            },
            ch.tolerance,
            ch.tolerance_kind
        );
        if let Some(k) = &ch.known_issue {
            let _ = writeln!(c, "**Known issue:** {k}.\n");
        }
        let _ = writeln!(
            c,
            "| quantity | measured | formula | error | |\n|---|---|---|---|---|"
        );
        for row in &ch.rows {
            let _ = writeln!(
                c,
                "| {} | {:.6e} | {:.6e} | {:.1e} | {} |",
                row.label,
                row.measured,
                row.expected,
                row.error,
                match (row.tolerance, row.passed) {
                    (None, _) => "(for comparison)",
                    (_, true) => "ok",
                    (_, false) => "**fails**",
                }
            );
        }
        c.push('\n');
    }
    sections.push(Section {
        title: "Scenes as course material".into(),
        body: c,
    });

    let st = &r.stiff_springs;
    let mut fig = Figure::new(
        "stiff spring chain: largest stable Δt, predicted vs measured",
        Axis::log_fit(
            "Δt [s]",
            st.limits
                .iter()
                .flat_map(|l| [l.predicted_dt, l.measured_dt, l.stable_up_to])
                .flatten(),
        ),
        Axis::lin("", -0.5, st.limits.len() as f64 - 0.5),
    );
    let mut pred = Series::indexed(0, "predicted from eigenvalues", vec![]).markers_only();
    let mut meas = Series::indexed(1, "measured blow-up", vec![]).markers_only();
    let mut none = Series::indexed(2, "no limit: stable up to", vec![]).markers_only();
    (pred.color, pred.marker) = style_for(0);
    (meas.color, meas.marker) = style_for(3);
    (none.color, none.marker) = style_for(2);
    for (i, l) in st.limits.iter().enumerate() {
        if let Some(p) = l.predicted_dt {
            pred.points.push((p, i as f64));
        }
        if let Some(m) = l.measured_dt {
            meas.points.push((m, i as f64));
        }
        if let Some(m) = l.stable_up_to {
            none.points.push((m, i as f64));
        }
        fig.y_categories.push(l.id.clone());
    }
    pred.marker = crate::plot::Marker::Ring;
    fig.series.extend([pred, meas, none]);
    fig.legend = Legend::Outside;
    w.page(
        &Page::grid(vec![fig], 1, (1100, 300 + 28 * st.limits.len() as u32)),
        "scenes",
        "stiff_springs",
    )?;
    let mut d = String::new();
    let _ = writeln!(
        d,
        "A chain of {} particles (m = {} kg, the first pinned) joined by springs k = {} N/m, \
         k_d = {} kg/s. The Jacobian of y' = (v, M⁻¹F) at rest has its fastest eigenvalue at \
         |λ| = {:.2} s⁻¹ (≈ 2√(k/m) = {:.2}). Predicted limit: a first-order method needs every \
         Δtλᵢ inside {{|R(z)| ≤ 1}}, Δt_max = minᵢ rᵢ/|λᵢ| with rᵢ the distance to the region's \
         boundary along λᵢ's ray (no limit if no ray meets a boundary); a mechanical scheme needs \
         every mode's ωᵢΔt below its critical Ω at the mode's damping. Measured: runs of {} s \
         simulated time (at least 2000 steps), bisected on Δt for the first blow-up (total energy \
         above 4× its initial value — the damped chain's energy never grows — or a failed step); \
         a method without a limit is run at 10, 100 and 1000 × 2/ω_max instead.\n\n\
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
        d,
        "| integrator | kind | implicit | predicted Δt_max | measured | measured / predicted | note |\n|---|---|---|---|---|---|---|"
    );
    for l in &st.limits {
        let (p, m) = if l.limit_kind == "no_limit" {
            (
                "no limit (linear theory)".to_string(),
                match (l.stable_up_to, l.blew_up_at) {
                    (Some(v), None) => format!("stable at every Δt tried, up to {v:.3e}"),
                    (Some(v), Some(b)) => format!("stable up to {v:.3e}; blew up at {b:.3e}"),
                    (None, Some(b)) => format!("blew up at {b:.3e}"),
                    (None, None) => "—".into(),
                },
            )
        } else {
            (
                l.predicted_dt.map_or("—".into(), |v| format!("{v:.5e}")),
                l.measured_dt
                    .map_or("no blow-up found".into(), |v| format!("{v:.5e}")),
            )
        };
        let _ = writeln!(
            d,
            "| `{}` | {} | {} | {p} | {m} | {} | {} |",
            l.id,
            l.kind,
            if l.implicit { "yes" } else { "no" },
            opt(l.ratio, 4),
            l.solver_failure.as_ref().map_or(String::new(), |f| format!(
                "a test run ended on a solver failure (not counted as a blow-up): {f}"
            ))
        );
    }
    let held: Vec<String> = st
        .limits
        .iter()
        .filter(|l| l.limit_kind == "no_limit" && l.blew_up_at.is_none())
        .map(|l| format!("`{}`", l.id))
        .collect();
    let broke: Vec<String> = st
        .limits
        .iter()
        .filter(|l| l.limit_kind == "no_limit" && l.blew_up_at.is_some())
        .map(|l| format!("`{}`", l.id))
        .collect();
    let _ = writeln!(
        d,
        "\n**Take away:** the step-size limit of an explicit integrator on a spring system is \
         not a mystery: it is the method's stability interval divided by the stiffest \
         eigenvalue of the force Jacobian, Δt ≲ r/ω_max ~ r/(2√(k/m)); doubling k cuts the \
         allowed Δt by √2, and a method with a longer interval along the eigenvalues' rays (RK4 \
         along the imaginary axis, 2√2) buys a larger Δt. Linear theory gives no limit to the \
         A-stable methods and the unconditionally stable Newmark members; on this (nonlinear) \
         chain {} ran stably at every step tried{}. The lecture's scheme is implicit only in v, \
         so its limit is finite — larger than central difference's because it treats the damping \
         implicitly. A measured/predicted ratio slightly above 1 is the finite run length: just \
         past the boundary the growth per step is tiny; slightly below 1 (symplectic Euler) means \
         the energy criterion tripped early: close to its limit the scheme conserves a modified \
         energy, and the true energy it is judged by oscillates by a factor that grows without \
         bound as ωΔt → 2.",
        if held.is_empty() {
            "none".to_string()
        } else {
            held.join(", ")
        },
        if broke.is_empty() {
            String::new()
        } else {
            format!(
                ", while {} blew up at a large step although linear analysis gives no limit — \
                 an effect of the nonlinear chain or of the implicit solve, since the first-order \
                 trapezoidal rule, the same method as average acceleration on this problem, did not",
                broke.join(", ")
            )
        }
    );
    sections.push(Section {
        title: "The stiff-spring limit".into(),
        body: d,
    });
    Ok(sections)
}
