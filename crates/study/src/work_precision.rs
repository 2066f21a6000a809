//! Work-precision: accuracy bought per unit of work (lecture slide "Backward
//! Euler vs. Forward Euler": "Each B.E. time step may be much harder to
//! solve than a F.E. time step ... Not always clear which is better").
//!
//! Every fixed-step method of the catalog runs a Δt sweep and every adaptive
//! method a tolerance sweep, on a non-stiff set (Van der Pol μ = 1, Lorenz,
//! Kepler) and a stiff set (Van der Pol μ = 1000, Robertson, Brusselator).
//! The error at t₁ is ‖y − y_ref‖∞ / ‖y_ref‖∞ against a reference computed by
//! an *independent* implementation: the `ode_solvers` crate's DOP853 at
//! rtol = atol = [`REF_TOL`] (stiffness detection off), or Kepler's exact
//! solution. Work is counted as right-hand-side evaluations (including
//! those spent on finite-difference Jacobians) and wall time. A run that
//! fails (blow-up, Newton failure, step budget) is recorded with its reason
//! and the sweep continues.

use std::cell::Cell;
use std::fmt::Write as _;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::plot::{Axis, Figure, Legend, Page, Series, save_page};
use crate::report::Section;
use crate::{Config, StudyError};
use ode::Ivp;
use ode::problems::Problem;
use ode::{Catalog, OdeSystem, Output, Scheme, SolveOptions};

/// Tolerance of the reference solutions.
pub const REF_TOL: f64 = 1e-12;

/// The problems: (name, stiff).
pub const PROBLEMS: [(&str, bool); 6] = [
    ("van_der_pol", false),
    ("lorenz", false),
    ("kepler", false),
    ("van_der_pol_stiff", true),
    ("robertson", true),
    ("brusselator_1d", true),
];

/// One setting of one sweep.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    /// Δt (fixed) or rtol (adaptive).
    pub setting: f64,
    /// Relative error at t₁; `null` if the run failed.
    pub error: Option<f64>,
    /// Right-hand-side evaluations (up to the failure, if it failed).
    pub rhs_evals: u64,
    /// Wall-clock seconds of the solve: the fastest of `runs` identical
    /// solves (DiffEqDevTools' `numruns` idea), the RHS counter off.
    pub seconds: f64,
    /// Number of timed solves behind `seconds`.
    pub runs: u32,
    /// Accepted steps.
    pub steps: u64,
    /// Why the run failed.
    pub failure: Option<String>,
}

/// One method on one problem.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    /// Problem name.
    pub problem: String,
    /// Method id.
    pub method: String,
    /// `fixed` (setting = Δt) or `adaptive` (setting = rtol, atol = 10⁻³ rtol).
    pub mode: String,
    /// The problem is in the stiff set.
    pub stiff: bool,
    /// The sweep.
    pub points: Vec<Point>,
}

/// A reference solution.
#[derive(Debug, Clone, Serialize)]
pub struct Reference {
    /// Problem name.
    pub problem: String,
    /// How it was computed.
    pub how: String,
    /// t₁.
    pub t1: f64,
    /// y(t₁).
    pub y: Vec<f64>,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct WorkPrecisionReport {
    /// Every (problem, method) sweep.
    pub runs: Vec<Run>,
    /// The references used.
    pub references: Vec<Reference>,
}

/// Sizes of the sweeps.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Largest steps × dimension of a fixed-step run.
    pub work_cap: u64,
    /// Step budget of an adaptive run.
    pub max_steps: u64,
    /// Tolerances 10⁻³ … 10^-tol_decades-2.
    pub tol_decades: i32,
    /// Wall time of a point is the fastest of up to `max_runs` solves...
    pub max_runs: u32,
    /// ...repeated while their total stays under this many seconds, so a
    /// point's time is not one sample of the scheduler's noise.
    pub timing_budget: f64,
}

impl Options {
    /// Full or CI-sized.
    pub fn new(quick: bool) -> Self {
        if quick {
            Options {
                work_cap: 20_000,
                max_steps: 5_000,
                tol_decades: 3,
                max_runs: 3,
                timing_budget: 1e-3,
            }
        } else {
            Options {
                work_cap: 400_000,
                max_steps: 200_000,
                tol_decades: 8,
                max_runs: 15,
                timing_budget: 10e-3,
            }
        }
    }
}

/// Owns a problem and counts its right-hand-side evaluations.
struct Counting {
    p: Box<dyn Problem>,
    rhs: Cell<u64>,
}

impl OdeSystem for Counting {
    fn dim(&self) -> usize {
        self.p.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        self.rhs.set(self.rhs.get() + 1);
        self.p.rhs(t, y, d)
    }
    fn jacobian(&self, t: f64, y: &[f64], j: &mut [f64]) -> bool {
        self.p.jacobian(t, y, j)
    }
    fn jvp(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.p.jvp(t, y, v, out)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.p.jacobian_pattern()
    }
    fn jacobian_sparse_values(&self, t: f64, y: &[f64], v: &mut [f64]) -> bool {
        self.p.jacobian_sparse_values(t, y, v)
    }
    fn is_linear(&self) -> bool {
        self.p.is_linear()
    }
}

struct Dop853Adapter<'a>(&'a dyn Problem);

impl ode_solvers::System<f64, ode_solvers::DVector<f64>> for Dop853Adapter<'_> {
    fn system(&self, t: f64, y: &ode_solvers::DVector<f64>, dy: &mut ode_solvers::DVector<f64>) {
        self.0.rhs(t, y.as_slice(), dy.as_mut_slice());
    }
}

fn problem(name: &str) -> Result<Box<dyn Problem>, StudyError> {
    ode::problems::by_name(name).ok_or_else(|| StudyError::Plot(format!("problem {name} missing")))
}

/// The reference solution at t₁: exact where known, else `ode_solvers`' DOP853.
pub fn reference(name: &str) -> Result<Reference, StudyError> {
    let p = problem(name)?;
    let t1 = p.t1();
    let mut y = vec![0.0; p.dim()];
    if p.exact(t1, &mut y) {
        return Ok(Reference {
            problem: name.into(),
            how: "exact solution".into(),
            t1,
            y,
        });
    }
    let y0 = ode_solvers::DVector::from_vec(p.y0());
    let mut s = ode_solvers::Dop853::from_param(
        Dop853Adapter(p.as_ref()),
        p.t0(),
        t1,
        t1 - p.t0(),
        y0,
        REF_TOL,
        REF_TOL,
        0.9,
        0.0,
        0.333,
        6.0,
        t1 - p.t0(),
        0.0,
        u32::MAX,
        u32::MAX,
        ode_solvers::OutputType::Sparse,
    );
    let stats = s
        .integrate()
        .map_err(|e| StudyError::Plot(format!("reference for {name}: {e}")))?;
    let last = s
        .y_out()
        .last()
        .ok_or_else(|| StudyError::Plot(format!("reference for {name}: no output")))?;
    Ok(Reference {
        problem: name.into(),
        how: format!(
            "ode_solvers 0.6 DOP853, rtol = atol = {REF_TOL:e}, {} accepted steps",
            stats.accepted_steps
        ),
        t1,
        y: last.as_slice().to_vec(),
    })
}

#[allow(clippy::too_many_arguments)]
fn one_point(
    catalog: &Catalog,
    method: &str,
    scheme: &Scheme,
    setting: f64,
    name: &str,
    reference: &[f64],
    max_steps: u64,
    timing: (u32, f64),
) -> Result<Point, StudyError> {
    let sys = Counting {
        p: problem(name)?,
        rhs: Cell::new(0),
    };
    let (t0, t1, y0) = (sys.p.t0(), sys.p.t1(), sys.p.y0());
    let opts = SolveOptions {
        output: Output::Final,
        max_steps,
        ..Default::default()
    };
    // The first solve gives the error, the work and a first time; repeats
    // (the bare problem, same steps: the solve is deterministic) run while
    // the time spent is under the budget, so a slow point costs one solve
    // as before and a fast one whose first run was preempted gets retried.
    let start = Instant::now();
    let r = catalog.solve(
        &Ivp::new(&sys, (t0, t1), &y0),
        method,
        scheme.clone(),
        &opts,
    );
    let mut seconds = start.elapsed().as_secs_f64();
    let rhs_evals = sys.rhs.get();
    let (max_runs, budget) = timing;
    let (mut spent, mut runs) = (seconds, 1u32);
    while runs < max_runs && spent < budget {
        let start = Instant::now();
        let timed = catalog.solve(
            &Ivp::new(sys.p.as_ref(), (t0, t1), &y0),
            method,
            scheme.clone(),
            &opts,
        );
        let s = start.elapsed().as_secs_f64();
        std::hint::black_box(timed.map(|sol| sol.y_end)).ok();
        seconds = seconds.min(s);
        spent += s;
        runs += 1;
    }
    Ok(match r {
        Ok(sol) => {
            let scale = reference
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(1e-300);
            let err = sol
                .y_end
                .iter()
                .zip(reference)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / scale;
            let finite = err.is_finite();
            Point {
                setting,
                error: finite.then_some(err),
                rhs_evals,
                seconds,
                runs,
                steps: sol.stats.accepted,
                failure: (!finite).then(|| "non-finite result".into()),
            }
        }
        Err(e) => Point {
            setting,
            error: None,
            rhs_evals,
            seconds,
            runs,
            steps: 0,
            failure: Some(e.to_string()),
        },
    })
}

/// Run the study on the catalog.
pub fn analyze(
    catalog: &Catalog,
    opts: &Options,
    progress: bool,
) -> Result<WorkPrecisionReport, StudyError> {
    let references = PROBLEMS
        .par_iter()
        .map(|(n, _)| reference(n))
        .collect::<Result<Vec<_>, _>>()?;
    // Jobs: one per (problem, method, setting); results regrouped in order.
    let mut jobs = Vec::new();
    for (pi, (name, _)) in PROBLEMS.iter().enumerate() {
        let p = problem(name)?;
        let span = p.t1() - p.t0();
        let dim = p.dim() as u64;
        for id in catalog.ids() {
            if catalog.is_adaptive(id) {
                for k in 0..opts.tol_decades {
                    let rtol = 10f64.powi(-3 - k);
                    jobs.push((
                        pi,
                        id.to_string(),
                        Scheme::adaptive(rtol, 1e-3 * rtol),
                        rtol,
                    ));
                }
            } else {
                let mut n = 50u64;
                while n * dim <= opts.work_cap {
                    let dt = span / n as f64;
                    jobs.push((pi, id.to_string(), Scheme::fixed(dt), dt));
                    n *= 2;
                }
            }
        }
    }
    let pb = crate::progress::bar(progress, jobs.len(), "work-precision");
    let points = jobs
        .par_iter()
        .map(|(pi, id, scheme, setting)| {
            let (name, _) = PROBLEMS[*pi];
            let budget = if matches!(scheme, Scheme::Fixed { .. }) {
                u64::MAX
            } else {
                opts.max_steps
            };
            let r = one_point(
                catalog,
                id,
                scheme,
                *setting,
                name,
                &references[*pi].y,
                budget,
                (opts.max_runs, opts.timing_budget),
            );
            pb.inc(1);
            r
        })
        .collect::<Result<Vec<_>, _>>()?;
    pb.finish_and_clear();
    let mut runs: Vec<Run> = Vec::new();
    for ((pi, id, scheme, _), pt) in jobs.iter().zip(points) {
        let (name, stiff) = PROBLEMS[*pi];
        let mode = if matches!(scheme, Scheme::Fixed { .. }) {
            "fixed"
        } else {
            "adaptive"
        };
        match runs.last_mut() {
            Some(r) if r.problem == name && r.method == *id => r.points.push(pt),
            _ => runs.push(Run {
                problem: name.into(),
                method: id.clone(),
                mode: mode.into(),
                stiff,
                points: vec![pt],
            }),
        }
    }
    Ok(WorkPrecisionReport { runs, references })
}

/// Analyse `cfg.catalog`.
pub fn run(cfg: &Config) -> Result<WorkPrecisionReport, StudyError> {
    analyze(&cfg.catalog, &Options::new(cfg.quick), cfg.progress)
}

fn figure(problem: &str, runs: &[&Run], by_time: bool) -> Figure {
    let x = |p: &Point| {
        if by_time {
            p.seconds.max(1e-7)
        } else {
            p.rhs_evals.max(1) as f64
        }
    };
    let xs = runs.iter().flat_map(|r| r.points.iter().map(x));
    let es = runs
        .iter()
        .flat_map(|r| r.points.iter().filter_map(|p| p.error))
        .filter(|e| *e < 10.0)
        .map(|e| e.max(1e-14));
    let mut fig = Figure::new(
        format!(
            "{problem}: error vs {}",
            if by_time {
                "wall time"
            } else {
                "RHS evaluations"
            }
        ),
        Axis::log_fit(
            if by_time {
                "wall time [s]"
            } else {
                "RHS evaluations"
            },
            xs,
        ),
        Axis::log_fit("relative error at t₁", es.chain([1.0])),
    );
    for (i, r) in runs.iter().enumerate() {
        let label = if r.mode == "adaptive" {
            format!("{} (adaptive)", r.method)
        } else {
            r.method.clone()
        };
        let mut s = Series::indexed(i, label, vec![]);
        for p in &r.points {
            match p.error {
                Some(e) if e <= fig.y.max => s.points.push((x(p), e.max(fig.y.min))),
                _ => s.failed.push(x(p)),
            }
        }
        fig.series.push(s);
    }
    // One legend per page, beside the right panel.
    fig.legend = if by_time {
        Legend::Outside
    } else {
        Legend::Hidden
    };
    fig
}

/// Write figures, `work_precision.json` and the README section.
pub fn write(r: &WorkPrecisionReport, cfg: &Config) -> Result<Section, StudyError> {
    let dir = cfg.out.join("work_precision");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(
        cfg.out.join("work_precision.json"),
        serde_json::to_string_pretty(r)?,
    )?;
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every fixed-step method over Δt = (t₁ − t₀)/N, N = 50·2ᵏ (up to \
         N·dim ≤ {}), and every adaptive method over rtol = 10⁻³ … 10^−{} with atol = 10⁻³·rtol \
         (budget {} steps), on the non-stiff set (Van der Pol μ = 1, Lorenz, Kepler e = 0.5) and the \
         stiff set (Van der Pol μ = 1000, Robertson, Brusselator). The error is \
         ‖y(t₁) − y_ref‖∞/‖y_ref‖∞; the references come from an independent implementation, the \
         `ode_solvers` crate's DOP853 at rtol = atol = {REF_TOL:e} (Kepler: the exact solution). \
         Work is every evaluation of f (finite-difference Jacobian columns included) and wall \
         time, the fastest of up to {} identical solves within {} ms per point (two points run \
         in parallel on the 2-core machine, so times are indicative). Failed \
         runs (blow-up, Newton failure, step budget) are the crosses on the top edge; the sweep \
         goes on past them.\n",
        Options::new(cfg.quick).work_cap,
        2 + Options::new(cfg.quick).tol_decades,
        Options::new(cfg.quick).max_steps,
        Options::new(cfg.quick).max_runs,
        Options::new(cfg.quick).timing_budget * 1e3
    );
    let _ = writeln!(b, "| problem | reference |\n|---|---|");
    for re in &r.references {
        let _ = writeln!(b, "| `{}` | {} |", re.problem, re.how);
    }
    b.push('\n');
    for (name, stiff) in PROBLEMS {
        let runs: Vec<&Run> = r.runs.iter().filter(|x| x.problem == name).collect();
        if runs.is_empty() {
            continue;
        }
        let figs = vec![figure(name, &runs, false), figure(name, &runs, true)];
        save_page(&Page::grid(figs, 2, (860, 640)), &dir, name)?;
        let failed: usize = runs
            .iter()
            .map(|x| x.points.iter().filter(|p| p.error.is_none()).count())
            .sum();
        let total: usize = runs.iter().map(|x| x.points.len()).sum();
        let best = runs
            .iter()
            .filter_map(|x| {
                x.points
                    .iter()
                    .filter(|p| p.error.is_some_and(|e| e <= 1e-6))
                    .map(|p| p.rhs_evals)
                    .min()
                    .map(|w| (w, x.method.as_str()))
            })
            .min();
        let _ = writeln!(
            b,
            "### {name}{}\n\n![{name}](work_precision/{name}.png)\n\n{failed} of {total} runs failed. {}\n",
            if stiff { " (stiff)" } else { "" },
            match best {
                Some((w, m)) =>
                    format!("Cheapest run with error ≤ 10⁻⁶: `{m}` with {w} RHS evaluations."),
                None => "No run reached an error of 10⁻⁶.".into(),
            }
        );
    }
    let _ = writeln!(
        b,
        "**Take away:** on the non-stiff set high-order explicit methods win — the slope of each \
         curve is −p (error ∝ work⁻ᵖ for fixed steps), so higher order pays off as soon as the \
         accuracy asked for is moderate, and adaptive steps pay off on problems with changing time \
         scales. On Robertson and Van der Pol μ = 1000 the explicit methods fail until Δt is below \
         their stability limit, however little accuracy is asked for (the adaptive explicit \
         pairs spend the same evaluations at every tolerance: their step is set by stability, \
         not accuracy), while the L-stable adaptive `trbdf2` gets there at a fraction of the \
         cost; fixed-step implicit methods fail at Van der Pol's relaxation jumps, which need \
         small steps only briefly. The Brusselator with 32 cells is only mildly stiff, and an \
         explicit method inside its stability limit is cheapest there — the lecture's \"not \
         always clear which is better\", decided by the eigenvalues of the Jacobian against \
         the accuracy asked for."
    );
    Ok(Section {
        title: "Work-precision".into(),
        body: b,
    })
}
