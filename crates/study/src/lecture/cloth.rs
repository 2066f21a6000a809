//! Why implicit: the cloth (slides "A Newmark Method..." and "Implicit
//! Solve": "Typically the equations are linear in v, so we only need to
//! solve a single matrix system. The matrix is generally symmetric positive
//! definite (SPD) and we can use fast solvers such as conjugate gradients").
//!
//! The shipped cloth scene is run at Δt = 5 and 10 times the
//! central-difference limit 2/ω_max (ω_max² the largest eigenvalue of
//! −M⁻¹∂F/∂x at the start, by power iteration) with `central_difference`,
//! the lecture's scheme and the catalog's unconditionally stable Newmark
//! member with γ = ½ (average acceleration: implicit in x and v). A run
//! blows up when a step fails or a particle exceeds 100 m/s (free fall over
//! the run reaches 5 m/s). For the implicit runs: CG iterations per solve,
//! the CG tolerance, and whether the matrix each solve works with is SPD —
//! assembled densely from the system's ∂F/∂v and ∂F/∂x products at the
//! first and the last state, checked for symmetry and by its smallest
//! eigenvalue.

use serde::{Deserialize, Serialize};

use crate::StudyError;
use ode::mechanical::{ImplicitOptions, MechanicalSystem};
use particles::Scene;

/// The matrix of an implicit solve, checked.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SpdCheck {
    /// Which state (`start`, `end`).
    pub state: String,
    /// The matrix, in words.
    pub matrix: String,
    /// Size (dynamic degrees of freedom).
    pub n: usize,
    /// max |W − Wᵀ| / max |W|.
    pub asymmetry: f64,
    /// Smallest eigenvalue of (W + Wᵀ)/2.
    pub min_eigenvalue: f64,
    /// Largest eigenvalue.
    pub max_eigenvalue: f64,
    /// Symmetric (to 10⁻¹²) and positive definite.
    pub spd: bool,
}

/// One cloth run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClothRun {
    /// Integrator.
    pub integrator: String,
    /// Δt (s).
    pub dt: f64,
    /// Δt / (2/ω_max).
    pub multiple: f64,
    /// Ran to the end without blowing up.
    pub survived: bool,
    /// Steps taken.
    pub steps: u64,
    /// Why it stopped.
    pub failure: Option<String>,
    /// Linear solves per step.
    pub solves_per_step: f64,
    /// CG iterations per linear solve (`null` without solves).
    pub cg_per_solve: Option<f64>,
    /// Newton iterations per step.
    pub newton_per_step: f64,
    /// (t, largest particle speed); empty in `lecture.json`, plotted in
    /// `lecture/cloth.json`.
    pub max_speed: Vec<(f64, f64)>,
    /// SPD checks of the solve matrix (implicit runs).
    pub spd: Vec<SpdCheck>,
}

/// The cloth study.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClothStudy {
    /// Dynamic degrees of freedom.
    pub dof: usize,
    /// ω_max at the start (rad/s).
    pub omega_max: f64,
    /// The damping ratio of that mode (Rayleigh quotient of −∂F/∂v).
    pub zeta_max: f64,
    /// Central difference's limit 2/ω_max (s).
    pub dt_cd: f64,
    /// The scene's own Δt (s).
    pub scene_dt: f64,
    /// Critical Ω of the lecture's scheme at ζ_max (from its amplification
    /// matrix), and the Δt limit it implies.
    pub lecture_critical_omega: Option<f64>,
    /// CG relative tolerance of the implicit solves.
    pub cg_rel_tol: f64,
    /// Simulated time of each run (s).
    pub t_end: f64,
    /// The blow-up threshold 2|g|·t_end (m/s).
    pub max_speed: f64,
    /// The runs.
    pub runs: Vec<ClothRun>,
}

fn dynamic(sys: &dyn MechanicalSystem) -> Vec<usize> {
    (0..sys.dof())
        .filter(|&i| sys.inv_mass()[i] > 0.0)
        .collect()
}

/// Dense ∂F/∂x or ∂F/∂v over the dynamic degrees of freedom.
fn jacobian(
    sys: &dyn MechanicalSystem,
    x: &[f64],
    v: &[f64],
    wrt_v: bool,
) -> nalgebra::DMatrix<f64> {
    let idx = dynamic(sys);
    let n = idx.len();
    let dof = sys.dof();
    let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
    let (mut e, mut out) = (vec![0.0; dof], vec![0.0; dof]);
    for (c, &j) in idx.iter().enumerate() {
        e.fill(0.0);
        e[j] = 1.0;
        out.fill(0.0);
        let ok = if wrt_v {
            sys.force_dv(0.0, x, v, &e, &mut out)
        } else {
            sys.force_dx(0.0, x, v, &e, &mut out)
        };
        if ok {
            for (r, &i) in idx.iter().enumerate() {
                m[(r, c)] = out[i];
            }
        }
    }
    m
}

fn spd_check(state: &str, matrix: &str, w: &nalgebra::DMatrix<f64>) -> SpdCheck {
    let n = w.nrows();
    let big = w.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let asym = (w - w.transpose())
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        / big;
    let sym = (w + w.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::new(sym);
    let lo = eig
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let hi = eig
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    SpdCheck {
        state: state.into(),
        matrix: matrix.into(),
        n,
        asymmetry: asym,
        min_eigenvalue: lo,
        max_eigenvalue: hi,
        spd: asym <= 1e-12 && lo > 0.0,
    }
}

/// The solve matrices of an implicit scheme at (x, v): the lecture's
/// half-step M − (Δt/2)∂F/∂v; Newmark's M − βΔt²∂F/∂x − γΔt∂F/∂v.
fn solve_matrices(
    sys: &dyn MechanicalSystem,
    integrator: &str,
    beta_gamma: Option<(f64, f64)>,
    dt: f64,
    x: &[f64],
    v: &[f64],
    state: &str,
) -> Vec<SpdCheck> {
    let idx = dynamic(sys);
    let mass = nalgebra::DMatrix::<f64>::from_diagonal(&nalgebra::DVector::from_iterator(
        idx.len(),
        idx.iter().map(|&i| 1.0 / sys.inv_mass()[i]),
    ));
    let jv = jacobian(sys, x, v, true);
    match (integrator, beta_gamma) {
        ("lecture_newmark", _) => vec![spd_check(
            state,
            "M − (Δt/2)∂F/∂v",
            &(mass - jv * (0.5 * dt)),
        )],
        (_, Some((b, g))) if b > 0.0 => {
            let jx = jacobian(sys, x, v, false);
            vec![spd_check(
                state,
                "M − βΔt²∂F/∂x − γΔt∂F/∂v",
                &(mass - jx * (b * dt * dt) - jv * (g * dt)),
            )]
        }
        _ => Vec::new(),
    }
}

/// Largest eigenvalue of −M⁻¹∂F/∂x by power iteration (it is symmetric in
/// the M inner product), and the damping ratio of that mode.
fn fastest_mode(sys: &dyn MechanicalSystem, x: &[f64], v: &[f64]) -> (f64, f64) {
    let dof = sys.dof();
    let w = sys.inv_mass();
    let mut q: Vec<f64> = (0..dof)
        .map(|i| {
            if w[i] > 0.0 {
                ((i * 7919) % 97) as f64 / 97.0 - 0.5
            } else {
                0.0
            }
        })
        .collect();
    let mut out = vec![0.0; dof];
    let mut lambda = 0.0;
    for _ in 0..2000 {
        out.fill(0.0);
        sys.force_dx(0.0, x, v, &q, &mut out);
        for i in 0..dof {
            out[i] *= -w[i];
        }
        let norm = out.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm == 0.0 {
            break;
        }
        let rq = q.iter().zip(&out).map(|(a, b)| a * b).sum::<f64>()
            / q.iter().map(|a| a * a).sum::<f64>();
        lambda = rq;
        for i in 0..dof {
            q[i] = out[i] / norm;
        }
    }
    out.fill(0.0);
    sys.force_dv(0.0, x, v, &q, &mut out);
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..dof {
        if w[i] > 0.0 {
            num -= q[i] * out[i];
            den += q[i] * q[i] / w[i];
        }
    }
    let omega = lambda.max(0.0).sqrt();
    (omega, (num / den) / (2.0 * omega))
}

/// Run the study on the shipped cloth scene.
pub fn study(cfg: &crate::Config) -> Result<ClothStudy, StudyError> {
    let path = crate::scenes::scene_dir().join("cloth.json");
    let name = path.display().to_string();
    let perr = |e: particles::ParticleError| StudyError::Scene(format!("{name}: {e}"));
    let scene = Scene::load(&path).map_err(perr)?;
    let sys = &scene.system;
    let (x0, v0) = (sys.particles().x0().to_vec(), sys.particles().v0().to_vec());
    let (omega_max, zeta_max) = fastest_mode(sys, &x0, &v0);
    let dt_cd = 2.0 / omega_max;
    // The scene's own duration: a barely unstable mode needs hundreds of
    // steps to grow from rounding to a blow-up.
    let t_end = if cfg.quick { 0.1 } else { scene.spec.t_end };
    let g = crate::scenes::gravity_norm(&scene.spec.forces);
    let max_speed = 2.0 * g * t_end;
    let mech = &cfg.mechanical;
    let lecture_critical_omega = match mech.iter().find(|e| e.id == "lecture_newmark") {
        Some(e) => {
            ode::mechanical::critical_omega((e.build)(1)?.as_mut(), zeta_max, Default::default())?
        }
        None => None,
    };
    // The lecture's examples by id, and the first unconditionally stable
    // Newmark member with γ = ½ (average acceleration) by its parameters.
    let mut ids: Vec<(String, Option<(f64, f64)>)> = mech
        .iter()
        .filter(|e| e.id == "central_difference" || e.id == "lecture_newmark")
        .map(|e| (e.id.to_string(), e.beta.zip(e.gamma)))
        .collect();
    if let Some(e) = mech
        .iter()
        .find(|e| matches!((e.beta, e.gamma), (Some(b), Some(g)) if g == 0.5 && 2.0 * b >= g))
    {
        ids.push((e.id.to_string(), e.beta.zip(e.gamma)));
    }
    // Between central difference's limit and the lecture scheme's (its
    // critical Ω at the fastest mode's damping, over 2), then 5 and 10 times.
    let between = lecture_critical_omega.map(|om| 0.5 * (1.0 + om / 2.0));
    let multiples: Vec<f64> = between.into_iter().chain([5.0, 10.0]).collect();
    let mut runs = Vec::new();
    for &multiple in &multiples {
        let dt = multiple * dt_cd;
        for (id, bg) in &ids {
            // Each run owns a fresh system built from the scene's spec.
            let fresh = Scene::from_spec(scene.spec.clone()).map_err(perr)?.system;
            let mut sim = particles::Simulation::new(fresh, id, dt).map_err(perr)?;
            let n = (t_end / dt).ceil() as u64;
            let mut failure = None;
            let mut speeds = vec![(0.0, 0.0)];
            let mut stats = ode::StepStats::default();
            let mut steps = 0;
            let (mut px, mut pv) = (sim.x().to_vec(), sim.v().to_vec());
            for _ in 0..n {
                px.copy_from_slice(sim.x());
                pv.copy_from_slice(sim.v());
                match sim.step() {
                    Ok(s) => stats += s,
                    Err(e) => {
                        failure = Some(e.to_string());
                        break;
                    }
                }
                steps += 1;
                let vmax = sim
                    .v()
                    .chunks_exact(3)
                    .map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt())
                    .fold(0.0, f64::max);
                speeds.push((sim.t(), vmax));
                if !vmax.is_finite() || vmax > max_speed {
                    failure = Some(format!(
                        "a particle exceeded {max_speed:.1} m/s at t = {:.3} s",
                        sim.t()
                    ));
                    break;
                }
            }
            let implicit = id == "lecture_newmark" || bg.is_some_and(|(b, _)| b > 0.0);
            let mut spd = Vec::new();
            if implicit {
                spd.extend(solve_matrices(sys, id, *bg, dt, &x0, &v0, "start"));
                // At the end, or at the last state before a failure (where an
                // indefinite matrix shows why CG stopped).
                let (xs, vs, label) = if failure.is_none() {
                    (sim.x(), sim.v(), "end")
                } else {
                    (&px[..], &pv[..], "last state before the failure")
                };
                if xs.iter().chain(vs).all(|q| q.is_finite() && q.abs() < 1e6) {
                    spd.extend(solve_matrices(sys, id, *bg, dt, xs, vs, label));
                }
            }
            runs.push(ClothRun {
                integrator: id.clone(),
                dt,
                multiple,
                survived: failure.is_none(),
                steps,
                failure,
                solves_per_step: stats.linear_solves as f64 / steps.max(1) as f64,
                cg_per_solve: (stats.linear_solves > 0)
                    .then(|| stats.cg_iters as f64 / stats.linear_solves as f64),
                newton_per_step: stats.newton_iters as f64 / steps.max(1) as f64,
                max_speed: speeds,
                spd,
            });
        }
    }
    Ok(ClothStudy {
        dof: dynamic(sys).len(),
        omega_max,
        zeta_max,
        dt_cd,
        scene_dt: scene.spec.dt,
        lecture_critical_omega,
        cg_rel_tol: ImplicitOptions::default().cg_rel_tol,
        t_end,
        max_speed,
        runs,
    })
}
