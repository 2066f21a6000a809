//! Newton and the one-linearization variant (slide "Backward Euler":
//! "Newton iteration.... linearize, solve, linearize, solve, etc. Some
//! applications (that allow for larger errors) only use one linearize and
//! solve cycle").
//!
//! Backward Euler on two nonlinear stiff problems — Van der Pol μ = 1000 on
//! [0, 790] (the slow branch up to just before the fold at |x| = 1, where
//! the Jacobian entry μ(1 − x²) changes sign) and Robertson's kinetics on
//! [0, 40] (a fast initial transient) — solved three ways through the
//! crate's one Newton ([`ode::nonlinear::Newton`]): full Newton (a new
//! Jacobian and factorization every iteration), modified Newton (the
//! default: J kept while it contracts) and the lecture's single
//! linearize-and-solve per step ([`NewtonMode::Linearized`], the linearly
//! implicit Euler method). Per Δt: Newton iterations per step (mean and
//! largest), the error at t₁ against the independent reference
//! (`ode_solvers`' DOP853 at 10⁻¹², relative per component), and the
//! difference between the one-linearization and the Newton solutions.

use serde::{Deserialize, Serialize};

use crate::StudyError;
use ode::implicit::{Dirk, ImplicitConfig};
use ode::nonlinear::{NewtonMode, NewtonParams};
use ode::problems::Problem;
use ode::{OdeSystem, Stepper};

/// One solve mode at one Δt.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NewtonPoint {
    /// `full`, `modified` or `linearized`.
    pub mode: String,
    /// Δt.
    pub dt: f64,
    /// Newton iterations per step, mean.
    pub iters_mean: Option<f64>,
    /// Newton iterations of the worst step.
    pub iters_max: Option<u64>,
    /// Jacobian evaluations over the run.
    pub jacobians: Option<u64>,
    /// Factorizations over the run.
    pub factorizations: Option<u64>,
    /// Relative per-component error at t₁ against the reference.
    pub error: Option<f64>,
    /// Relative per-component difference from the full-Newton solution.
    pub diff_from_newton: Option<f64>,
    /// Why the run failed.
    pub failure: Option<String>,
}

/// One problem of the comparison.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NewtonProblem {
    /// Problem name.
    pub problem: String,
    /// End time.
    pub t_end: f64,
    /// Reference y(t₁).
    pub reference: Vec<f64>,
    /// How it was computed.
    pub reference_how: String,
    /// Points, mode-major.
    pub points: Vec<NewtonPoint>,
}

/// The comparison.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NewtonStudy {
    /// Both problems.
    pub problems: Vec<NewtonProblem>,
}

fn run(
    p: &dyn Problem,
    mode: NewtonMode,
    t_end: f64,
    dt: f64,
) -> Result<(Vec<f64>, Vec<u64>, ode::StepStats), String> {
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            mode,
            ..NewtonParams::default()
        },
    };
    let mut be = Dirk::backward_euler_with(p.dim(), cfg).map_err(|e| e.to_string())?;
    let sys: &dyn OdeSystem = p;
    let mut y = p.y0();
    let n = (t_end / dt).round() as usize;
    let mut iters = Vec::with_capacity(n);
    let mut total = ode::StepStats::default();
    for k in 0..n {
        let st = be
            .step(sys, k as f64 * dt, dt, &mut y)
            .map_err(|e| e.to_string())?;
        iters.push(st.newton_iters);
        total += st;
    }
    Ok((y, iters, total))
}

fn rel(a: &[f64], b: &[f64], scale: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(scale)
        .map(|((x, y), s)| (x - y).abs() / s)
        .fold(0.0, f64::max)
}

/// One problem: Δt = t₁/N for N = 100 … 6400 (quick: three).
fn one(name: &str, t_end: f64, quick: bool) -> Result<NewtonProblem, StudyError> {
    let p = crate::work_precision::problem(name)?;
    let mut ya = p.y0();
    let mut ta = 0.0;
    let mut steps = 0u64;
    for j in 1..=10 {
        let tb = t_end * j as f64 / 10.0;
        let (yb, s) = crate::work_precision::dop853_segment(p.as_ref(), ta, tb, &ya)?;
        steps += s as u64;
        (ta, ya) = (tb, yb);
    }
    let reference = ya;
    // Small components (Van der Pol's y₂ = O(1/μ), Robertson's y₂ ≈ 10⁻⁵)
    // are measured against their own size at t₁.
    let scale: Vec<f64> = reference.iter().map(|v| v.abs().max(1e-300)).collect();
    let ns: Vec<usize> = if quick {
        vec![100, 400, 1600]
    } else {
        vec![100, 200, 400, 800, 1600, 3200, 6400]
    };
    let mut points = Vec::new();
    let mut newton_y: Vec<Option<Vec<f64>>> = Vec::new();
    for (m, mname) in [
        (NewtonMode::Full, "full"),
        (NewtonMode::Modified, "modified"),
        (NewtonMode::Linearized, "linearized"),
    ] {
        for (k, &n) in ns.iter().enumerate() {
            let dt = t_end / n as f64;
            match run(p.as_ref(), m, t_end, dt) {
                Ok((y, iters, total)) => {
                    if m == NewtonMode::Full {
                        newton_y.push(Some(y.clone()));
                    }
                    let diff = newton_y
                        .get(k)
                        .and_then(|v| v.as_ref())
                        .map(|yn| rel(&y, yn, &scale));
                    points.push(NewtonPoint {
                        mode: mname.into(),
                        dt,
                        iters_mean: Some(
                            iters.iter().sum::<u64>() as f64 / iters.len().max(1) as f64,
                        ),
                        iters_max: iters.iter().max().copied(),
                        jacobians: Some(total.jac_evals),
                        factorizations: Some(total.factorizations),
                        error: Some(rel(&y, &reference, &scale)),
                        diff_from_newton: diff,
                        failure: None,
                    });
                }
                Err(e) => {
                    if m == NewtonMode::Full {
                        newton_y.push(None);
                    }
                    points.push(NewtonPoint {
                        mode: mname.into(),
                        dt,
                        iters_mean: None,
                        iters_max: None,
                        jacobians: None,
                        factorizations: None,
                        error: None,
                        diff_from_newton: None,
                        failure: Some(e),
                    });
                }
            }
        }
    }
    Ok(NewtonProblem {
        problem: name.into(),
        t_end,
        reference,
        reference_how: format!(
            "ode_solvers 0.6 DOP853, rtol = atol = {:e}, ten segments, {steps} accepted steps",
            crate::work_precision::REF_TOL
        ),
        points,
    })
}

/// Run the comparison on both problems.
pub fn study(quick: bool) -> Result<NewtonStudy, StudyError> {
    Ok(NewtonStudy {
        problems: vec![
            one("van_der_pol_stiff", 790.0, quick)?,
            one("robertson", 40.0, quick)?,
        ],
    })
}
