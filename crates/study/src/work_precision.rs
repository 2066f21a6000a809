//! Work-precision: accuracy bought per unit of work (lecture slide "Backward
//! Euler vs. Forward Euler": "Each B.E. time step may be much harder to
//! solve than a F.E. time step ... Not always clear which is better").
//!
//! Every fixed-step method of the catalog runs a Δt sweep and every adaptive
//! method a tolerance sweep, on a non-stiff set (Van der Pol μ = 1, Lorenz,
//! Kepler) and a stiff set (Van der Pol μ = 1000, Robertson, Brusselator).
//! Each run records the state at [`OUTPUT_TIMES`] evenly spaced times and is
//! compared with a reference trajectory at those times computed by an
//! *independent* implementation: the `ode_solvers` crate's DOP853 at
//! rtol = atol = [`REF_TOL`], restarted at every output time so each
//! reference value is a step end, not an interpolant (Kepler: the exact
//! solution). A second solution by this crate's highest-order adaptive
//! method of the right kind (explicit for the non-stiff set, implicit for
//! the stiff set) is recorded as a cross-check.
//!
//! Errors are relative per component: component i is measured against its
//! own scale sᵢ = max over the reference trajectory of |yᵢ| (so Robertson's
//! y₂ ≈ 10⁻⁵ counts as much as y₁ ≈ 1). The final-time error is
//! maxᵢ |yᵢ(t₁) − refᵢ(t₁)|/sᵢ; the trajectory error is the L2 (RMS) norm
//! over all output times and components of (yᵢ(tⱼ) − refᵢ(tⱼ))/sᵢ. Work is
//! counted as right-hand-side evaluations (including those spent on
//! finite-difference Jacobians and dense output); wall times are measured
//! afterwards, serially, and written to `timings/` only. A run that fails
//! (blow-up, Newton failure, step budget) is recorded with its reason and
//! the sweep continues.

use std::cell::Cell;
use std::fmt::Write as _;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::output::{FileEntry, Kind, Writer};
use crate::plot::{Axis, Figure, Page, Series};
use crate::report::Section;
use crate::sweep::Sweep;
use crate::{Config, SCHEMA_VERSION, StudyError};
use ode::driver::{FixedSpan, integrate_fixed_output};
use std::sync::Arc;

use crate::problems::ProblemSet;
use ode::problems::Problem;
use ode::{Catalog, Ivp, OdeSystem, Output, Scheme, SolveOptions};

/// Tolerance of the reference solutions.
pub const REF_TOL: f64 = 1e-12;

/// Output times per run (evenly spaced, t₁ the last), for the trajectory
/// error. Fixed steps Δt = (t₁ − t₀)/(50·2ᵏ) land on every one of them.
pub const OUTPUT_TIMES: usize = 50;

/// The problems: (name, stiff).
pub const PROBLEMS: [(&str, bool); 6] = [
    ("van_der_pol", false),
    ("lorenz", false),
    ("kepler", false),
    ("van_der_pol_stiff", true),
    ("robertson", true),
    ("brusselator_1d", true),
];

/// The span of a problem in this study: the problem's own, except Van der
/// Pol μ = 1000, whose default t₁ = 2(3 − 2 ln 2)μ ≈ 3227.4 ends on the fold
/// |x| → 1 just before a relaxation jump, where the solution at t₁ depends on
/// t₁ violently (a 1 % change of t₁ moves x by 3). t₁ = 2000 lies on a slow
/// branch, about 400 time units from the jumps before (≈ 1614) and after
/// (≈ 2421); `tests/work_precision.rs` checks that y(t₁ ± 10) stays close.
pub fn span(p: &dyn Problem) -> (f64, f64) {
    match p.name() {
        "van_der_pol_stiff" => (p.t0(), 2000.0),
        _ => (p.t0(), p.t1()),
    }
}

/// Wall time of one point: the median of `runs` serial solves and their
/// spread.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Timing {
    /// Median seconds.
    pub median: f64,
    /// Fastest run.
    pub min: f64,
    /// Slowest run.
    pub max: f64,
    /// Number of solves.
    pub runs: u32,
}

/// One setting of one sweep.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Point {
    /// Δt (fixed) or rtol (adaptive).
    pub setting: f64,
    /// ‖y(t₁) − y_ref‖∞/‖y_ref‖∞ (the max-norm measure of earlier reports);
    /// `null` if the run failed.
    pub error: Option<f64>,
    /// Relative per-component error at t₁: maxᵢ |yᵢ − refᵢ|/sᵢ.
    pub error_final: Option<f64>,
    /// L2 (RMS) over the output times and components of (yᵢ − refᵢ)/sᵢ.
    pub error_l2: Option<f64>,
    /// Right-hand-side evaluations (up to the failure, if it failed).
    pub rhs_evals: u64,
    /// Wall time: not written here (it differs from run to run); see
    /// `timings/work_precision.json`. Always `null` in `work_precision.json`.
    pub seconds: Option<f64>,
    /// Timed solves: `null` here, see `timings/work_precision.json`.
    pub runs: Option<u32>,
    /// Accepted steps.
    pub steps: u64,
    /// Why the run failed.
    pub failure: Option<String>,
    /// The measured wall time (kept in memory and in shard partials; left
    /// out of `work_precision.json`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<Timing>,
}

/// One method on one problem.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run {
    /// Problem name.
    pub problem: String,
    /// Method id.
    pub method: String,
    /// Catalog family of the method.
    pub family: String,
    /// `fixed` (setting = Δt) or `adaptive` (setting = rtol, atol = 10⁻³ rtol).
    pub mode: String,
    /// The problem is in the stiff set.
    pub stiff: bool,
    /// The sweep.
    pub points: Vec<Point>,
}

/// A second solution of a reference problem, by another method.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrossCheck {
    /// How it was computed.
    pub how: String,
    /// Largest relative per-component difference from the reference over
    /// the output times; `null` if the cross-check solve failed.
    pub max_rel_diff: Option<f64>,
    /// Why it failed.
    pub failure: Option<String>,
}

/// A reference solution.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Reference {
    /// Problem name.
    pub problem: String,
    /// How it was computed.
    pub how: String,
    /// t₀.
    pub t0: f64,
    /// t₁.
    pub t1: f64,
    /// y(t₁).
    pub y: Vec<f64>,
    /// The output times.
    pub times: Vec<f64>,
    /// y at each output time (row per time); not written to
    /// `work_precision.json` (recomputed by every run and shard).
    #[serde(skip_serializing, default)]
    pub trajectory: Vec<Vec<f64>>,
    /// Component scales sᵢ = max over the trajectory of |yᵢ| (1 where a
    /// component stays 0).
    pub scale: Vec<f64>,
    /// An independent second solution, if computed.
    pub cross_check: Option<CrossCheck>,
}

/// The whole study (`work_precision.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorkPrecisionReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Every (problem, method) sweep.
    pub runs: Vec<Run>,
    /// The references used.
    pub references: Vec<Reference>,
}

/// Wall times of every point (`timings/work_precision.json`, not committed).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TimingsFile {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// (problem, method, setting, timing) per point.
    pub points: Vec<(String, String, f64, Option<Timing>)>,
}

/// Sizes of the sweeps.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Largest steps × dimension of a fixed-step run.
    pub work_cap: u64,
    /// Step budget of an adaptive run.
    pub max_steps: u64,
    /// Tolerances 10⁻³ … 10^-(tol_decades+2).
    pub tol_decades: i32,
    /// Fewest serial timed solves per point (for a median)...
    pub min_runs: u32,
    /// ...and most, repeated while their total stays under
    /// `timing_budget` seconds.
    pub max_runs: u32,
    /// Seconds per point beyond which no more repeats are started.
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
                min_runs: 3,
                max_runs: 3,
                timing_budget: 1e-3,
            }
        } else {
            Options {
                work_cap: 400_000,
                max_steps: 200_000,
                tol_decades: 8,
                min_runs: 3,
                max_runs: 9,
                timing_budget: 0.05,
            }
        }
    }
}

/// Counts a problem's right-hand-side evaluations.
struct Counting<'a> {
    p: &'a dyn Problem,
    rhs: Cell<u64>,
}

impl OdeSystem for Counting<'_> {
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

/// A problem of the standard set by name.
pub fn problem(name: &str) -> Result<Box<dyn Problem>, StudyError> {
    ode::problems::by_name(name).ok_or_else(|| StudyError::Plot(format!("problem {name} missing")))
}

/// The output times of a span: t₀ + j(t₁ − t₀)/M, j = 1..M, computed as a
/// fixed-step grid computes its points (so fixed steps land on them).
pub fn output_times(t0: f64, t1: f64) -> Vec<f64> {
    let d = (t1 - t0) / OUTPUT_TIMES as f64;
    (1..=OUTPUT_TIMES)
        .map(|j| {
            if j == OUTPUT_TIMES {
                t1
            } else {
                t0 + j as f64 * d
            }
        })
        .collect()
}

/// `ode_solvers`' DOP853 from (t_a, y_a) to t_b at [`REF_TOL`].
pub fn dop853_segment(
    p: &dyn Problem,
    ta: f64,
    tb: f64,
    ya: &[f64],
) -> Result<(Vec<f64>, u32), StudyError> {
    let y0 = ode_solvers::DVector::from_vec(ya.to_vec());
    let mut s = ode_solvers::Dop853::from_param(
        Dop853Adapter(p),
        ta,
        tb,
        tb - ta,
        y0,
        REF_TOL,
        REF_TOL,
        0.9,
        0.0,
        0.333,
        6.0,
        tb - ta,
        0.0,
        u32::MAX,
        u32::MAX,
        ode_solvers::OutputType::Sparse,
    );
    let stats = s
        .integrate()
        .map_err(|e| StudyError::Plot(format!("reference for {}: {e}", p.name())))?;
    let last = s
        .y_out()
        .last()
        .ok_or_else(|| StudyError::Plot(format!("reference for {}: no output", p.name())))?;
    Ok((last.as_slice().to_vec(), stats.accepted_steps))
}

/// Largest relative per-component difference of two trajectories.
fn max_rel(a: &[Vec<f64>], b: &[Vec<f64>], scale: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| {
            x.iter()
                .zip(y)
                .zip(scale)
                .map(|((p, q), s)| (p - q).abs() / s)
        })
        .fold(0.0, f64::max)
}

/// The reference trajectory of a built-in problem by name
/// ([`reference_for`]).
pub fn reference(name: &str) -> Result<Reference, StudyError> {
    reference_for(problem(name)?.as_ref())
}

/// The reference trajectory: exact where known, else `ode_solvers`'
/// DOP853 restarted at every output time; plus the cross-check.
pub fn reference_for(p: &dyn Problem) -> Result<Reference, StudyError> {
    let name = p.name();
    let (t0, t1) = span(p);
    let times = output_times(t0, t1);
    let n = p.dim();
    let mut trajectory = Vec::new();
    let mut y = vec![0.0; n];
    let how = if p.exact(t1, &mut y) {
        for &t in &times {
            let mut v = vec![0.0; n];
            p.exact(t, &mut v);
            trajectory.push(v);
        }
        "exact solution".to_string()
    } else {
        let mut ya = p.y0();
        let mut ta = t0;
        let mut steps = 0u64;
        for &tb in &times {
            let (yb, s) = dop853_segment(p, ta, tb, &ya)?;
            steps += s as u64;
            trajectory.push(yb.clone());
            (ta, ya) = (tb, yb);
        }
        format!(
            "ode_solvers 0.6 DOP853, rtol = atol = {REF_TOL:e}, restarted at each of the \
             {OUTPUT_TIMES} output times, {steps} accepted steps"
        )
    };
    let y_end = trajectory.last().cloned().unwrap_or_default();
    let scale: Vec<f64> = (0..n)
        .map(|i| {
            let m = trajectory.iter().fold(0.0f64, |m, v| m.max(v[i].abs()));
            if m > 0.0 { m } else { 1.0 }
        })
        .collect();
    let cross_check = cross_check(p, t0, t1, &times, &trajectory, &scale);
    Ok(Reference {
        problem: name.into(),
        how,
        t0,
        t1,
        y: y_end,
        times,
        trajectory,
        scale,
        cross_check,
    })
}

/// The standard catalog's highest-order adaptive method, implicit for a
/// stiff problem and explicit otherwise, at rtol = 10⁻¹¹, atol = 10⁻¹³.
fn cross_check(
    p: &dyn Problem,
    t0: f64,
    t1: f64,
    times: &[f64],
    reference: &[Vec<f64>],
    scale: &[f64],
) -> Option<CrossCheck> {
    let cat = Catalog::standard();
    let id = cat
        .adaptive_entries()
        .filter_map(|e| cat.build(&e.id, 1).ok().map(|m| (e.id.clone(), m)))
        .filter(|(_, m)| m.is_implicit() == p.is_stiff())
        .max_by_key(|(_, m)| m.order())
        .map(|(id, _)| id)?;
    let (rtol, atol) = (1e-11, 1e-13);
    let opts = SolveOptions {
        output: Output::Times(times.to_vec()),
        max_steps: 2_000_000,
        ..Default::default()
    };
    let how = format!("{id} (this crate), rtol = {rtol:e}, atol = {atol:e}");
    let sys: &dyn OdeSystem = p;
    Some(
        match cat.solve(
            &Ivp::new(sys, (t0, t1), &p.y0()),
            &id,
            Scheme::adaptive(rtol, atol),
            &opts,
        ) {
            Ok(sol) => {
                let traj: Vec<Vec<f64>> = (0..sol.len()).map(|i| sol.state(i).to_vec()).collect();
                CrossCheck {
                    how,
                    max_rel_diff: Some(max_rel(&traj, reference, scale)),
                    failure: None,
                }
            }
            Err(e) => CrossCheck {
                how,
                max_rel_diff: None,
                failure: Some(e.to_string()),
            },
        },
    )
}

/// Errors of a run against the reference: (max-norm at t₁, per-component
/// at t₁, L2 over the trajectory).
fn errors(traj: &[Vec<f64>], r: &Reference) -> Option<(f64, f64, f64)> {
    if traj.len() != r.trajectory.len() || traj.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let last = traj.last()?;
    let refmax = r.y.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let legacy = last
        .iter()
        .zip(&r.y)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / refmax;
    let fin = last
        .iter()
        .zip(&r.y)
        .zip(&r.scale)
        .fold(0.0f64, |m, ((a, b), s)| m.max((a - b).abs() / s));
    let (mut sum, mut count) = (0.0, 0usize);
    for (row, rr) in traj.iter().zip(&r.trajectory) {
        for ((a, b), s) in row.iter().zip(rr).zip(&r.scale) {
            sum += ((a - b) / s).powi(2);
            count += 1;
        }
    }
    Some((legacy, fin, (sum / count.max(1) as f64).sqrt()))
}

/// One solve: the trajectory at the output times, steps, or the failure.
fn solve_once(
    catalog: &Catalog,
    method: &str,
    scheme: &Scheme,
    sys: &dyn OdeSystem,
    p: &dyn Problem,
    max_steps: u64,
) -> Result<(Vec<Vec<f64>>, u64), String> {
    let (t0, t1) = span(p);
    let times = output_times(t0, t1);
    let n = p.dim();
    match scheme {
        Scheme::Fixed { dt } => {
            let mut st = catalog.build(method, n).map_err(|e| e.to_string())?;
            let mut y = p.y0();
            let mut traj = vec![Vec::new(); times.len()];
            let totals = integrate_fixed_output(
                st.as_mut(),
                sys,
                FixedSpan { t0, t1, dt: *dt },
                &mut y,
                &times,
                |k, _, yk| traj[k] = yk.to_vec(),
                |_, _| {},
            )
            .map_err(|e| e.to_string())?;
            Ok((traj, totals.steps))
        }
        Scheme::Adaptive { .. } => {
            let opts = SolveOptions {
                output: Output::Times(times),
                max_steps,
                ..Default::default()
            };
            let sol = catalog
                .solve(
                    &Ivp::new(sys, (t0, t1), &p.y0()),
                    method,
                    scheme.clone(),
                    &opts,
                )
                .map_err(|e| e.to_string())?;
            let traj = (0..sol.len()).map(|i| sol.state(i).to_vec()).collect();
            Ok((traj, sol.stats.accepted))
        }
    }
}

/// The sweep's settings for a method on a problem.
fn settings(catalog: &Catalog, id: &str, p: &dyn Problem, opts: &Options) -> Vec<(Scheme, f64)> {
    if catalog.is_adaptive(id) {
        (0..opts.tol_decades)
            .map(|k| {
                let rtol = 10f64.powi(-3 - k);
                (Scheme::adaptive(rtol, 1e-3 * rtol), rtol)
            })
            .collect()
    } else {
        let (t0, t1) = span(p);
        let mut v = Vec::new();
        let mut n = OUTPUT_TIMES as u64;
        while n * p.dim() as u64 <= opts.work_cap {
            let dt = (t1 - t0) / n as f64;
            v.push((Scheme::fixed(dt), dt));
            n *= 2;
        }
        v
    }
}

/// Sweep one method on one problem (errors and work; no timing) against
/// its reference ([`reference_for`]); `stiff` files it in the stiff set.
pub fn run_one(
    catalog: &Catalog,
    id: &str,
    p: &dyn Problem,
    r: &Reference,
    opts: &Options,
) -> Result<Run, StudyError> {
    let (name, stiff) = (p.name(), p.is_stiff());
    let family = catalog
        .entries()
        .iter()
        .find(|e| e.id == id)
        .map_or_else(|| "unknown".into(), |e| format!("{:?}", e.family));
    let adaptive = catalog.is_adaptive(id);
    let mut points = Vec::new();
    for (scheme, setting) in settings(catalog, id, p, opts) {
        let sys = Counting {
            p,
            rhs: Cell::new(0),
        };
        let budget = if adaptive { opts.max_steps } else { u64::MAX };
        let res = solve_once(catalog, id, &scheme, &sys, p, budget);
        let rhs_evals = sys.rhs.get();
        points.push(match res {
            Ok((traj, steps)) => match errors(&traj, r) {
                Some((e, f, l2)) => Point {
                    setting,
                    error: Some(e),
                    error_final: Some(f),
                    error_l2: Some(l2),
                    rhs_evals,
                    seconds: None,
                    runs: None,
                    steps,
                    failure: None,
                    timing: None,
                },
                None => Point {
                    setting,
                    error: None,
                    error_final: None,
                    error_l2: None,
                    rhs_evals,
                    seconds: None,
                    runs: None,
                    steps,
                    failure: Some("non-finite result".into()),
                    timing: None,
                },
            },
            Err(msg) => Point {
                setting,
                error: None,
                error_final: None,
                error_l2: None,
                rhs_evals,
                seconds: None,
                runs: None,
                steps: 0,
                failure: Some(msg),
                timing: None,
            },
        });
    }
    Ok(Run {
        problem: name.into(),
        method: id.into(),
        family,
        mode: if adaptive { "adaptive" } else { "fixed" }.into(),
        stiff,
        points,
    })
}

/// Time every point of `run` serially: at least `min_runs` solves, more
/// (up to `max_runs`) while under the budget; median and spread.
pub fn time_run(
    catalog: &Catalog,
    run: &mut Run,
    p: &dyn Problem,
    opts: &Options,
) -> Result<(), StudyError> {
    let pts = settings(catalog, &run.method, p, opts);
    for (pt, (scheme, _)) in run.points.iter_mut().zip(pts) {
        let budget = if run.mode == "adaptive" {
            opts.max_steps
        } else {
            u64::MAX
        };
        let mut times = Vec::new();
        let mut spent = 0.0;
        while times.len() < opts.min_runs as usize
            || (times.len() < opts.max_runs as usize && spent < opts.timing_budget)
        {
            let start = Instant::now();
            let sys: &dyn OdeSystem = p;
            let r = solve_once(catalog, &run.method, &scheme, sys, p, budget);
            let s = start.elapsed().as_secs_f64();
            std::hint::black_box(r.ok());
            times.push(s);
            spent += s;
        }
        times.sort_by(f64::total_cmp);
        let m = times.len();
        let median = if m % 2 == 1 {
            times[m / 2]
        } else {
            0.5 * (times[m / 2 - 1] + times[m / 2])
        };
        pt.timing = Some(Timing {
            median,
            min: times[0],
            max: times[m - 1],
            runs: m as u32,
        });
    }
    Ok(())
}

/// Every (problem index, method) job, problem-major.
fn jobs(catalog: &Catalog, problems: usize) -> Vec<(usize, String)> {
    let mut v = Vec::new();
    for pi in 0..problems {
        for id in catalog.ids() {
            v.push((pi, id.to_string()));
        }
    }
    v
}

/// Every (problem, method) run of the study on a catalog over the built-in
/// problems ([`analyze_problems`] of [`ProblemSet::standard`]).
pub fn analyze(catalog: &Catalog, opts: &Options) -> Result<Vec<Run>, StudyError> {
    analyze_problems(catalog, &ProblemSet::standard(), opts)
}

/// Every (problem, method) run over the work-precision problems of `set`,
/// in parallel, without sharding or timing (tests and library use; errors
/// and work only, as [`run_one`]).
pub fn analyze_problems(
    catalog: &Catalog,
    set: &ProblemSet,
    opts: &Options,
) -> Result<Vec<Run>, StudyError> {
    use rayon::prelude::*;
    let problems = set.work_precision();
    let references = problems
        .par_iter()
        .map(|p| reference_for(p.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    jobs(catalog, problems.len())
        .par_iter()
        .map(|(pi, id)| run_one(catalog, id, problems[*pi].as_ref(), &references[*pi], opts))
        .collect()
}

/// The work-precision study as a sweep over (problem, method).
pub struct WorkPrecisionStudy;

/// Shared inputs: the problems, the jobs and the references.
pub struct Shared {
    problems: Vec<Arc<dyn Problem>>,
    jobs: Vec<(usize, String)>,
    references: Vec<Reference>,
}

impl Sweep for WorkPrecisionStudy {
    const ID: &'static str = "work_precision";
    type Shared = Shared;
    type Unit = Run;
    type Report = WorkPrecisionReport;

    fn prepare(cfg: &Config) -> Result<Shared, StudyError> {
        use rayon::prelude::*;
        let problems = cfg.problems.work_precision();
        let references = problems
            .par_iter()
            .map(|p| reference_for(p.as_ref()))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Shared {
            jobs: jobs(&cfg.catalog, problems.len()),
            problems,
            references,
        })
    }
    fn keys(_cfg: &Config, s: &Shared) -> Vec<String> {
        s.jobs
            .iter()
            .map(|(p, m)| format!("{}/{m}", s.problems[*p].name()))
            .collect()
    }
    fn run_unit(
        cfg: &Config,
        s: &Shared,
        index: usize,
        _out: &std::path::Path,
    ) -> Result<(Run, Vec<FileEntry>), StudyError> {
        let (pi, id) = &s.jobs[index];
        let r = run_one(
            &cfg.catalog,
            id,
            s.problems[*pi].as_ref(),
            &s.references[*pi],
            &Options::new(cfg.quick),
        )?;
        Ok((r, Vec::new()))
    }
    fn finish(cfg: &Config, s: &Shared, units: &mut [Run]) -> Result<(), StudyError> {
        // Serial: one solve at a time, after every parallel job is done.
        let opts = Options::new(cfg.quick);
        for r in units.iter_mut() {
            let p = s
                .problems
                .iter()
                .find(|p| p.name() == r.problem)
                .ok_or_else(|| StudyError::Plot(format!("problem {} missing", r.problem)))?;
            time_run(&cfg.catalog, r, p.as_ref(), &opts)?;
        }
        Ok(())
    }
    fn assemble(
        _cfg: &Config,
        s: &Shared,
        runs: Vec<Run>,
    ) -> Result<WorkPrecisionReport, StudyError> {
        Ok(WorkPrecisionReport {
            schema_version: SCHEMA_VERSION,
            runs,
            references: s.references.clone(),
        })
    }
    fn write(
        cfg: &Config,
        r: &WorkPrecisionReport,
        w: &mut Writer,
    ) -> Result<Vec<Section>, StudyError> {
        write(r, cfg, w)
    }
}

/// Which error a figure plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Per-component relative error at t₁ (`error_final`).
    Final,
    /// L2 over the trajectory (`error_l2`).
    L2,
}

fn measure(p: &Point, m: Measure) -> Option<f64> {
    match m {
        Measure::Final => p.error_final,
        Measure::L2 => p.error_l2,
    }
}

/// The work-precision figure of one problem and one family, as the report
/// draws it: error `m` against work (RHS evaluations) or, with `by_time`,
/// against the median wall time of the points' timings, on log-log axes;
/// fixed-step and adaptive runs in different dashes, failed points as
/// crosses on the top edge. Public so that runs of a user's own problem
/// ([`run_one`], [`analyze_problems`]) can be drawn the same way
/// ([`crate::plot::save_page`] writes it).
pub fn figure(problem: &str, family: &str, runs: &[&Run], m: Measure, by_time: bool) -> Figure {
    let x = |p: &Point| {
        if by_time {
            p.timing.map(|t| t.median.max(1e-7))
        } else {
            Some(p.rhs_evals.max(1) as f64)
        }
    };
    let xs = runs.iter().flat_map(|r| r.points.iter().filter_map(x));
    let es = runs
        .iter()
        .flat_map(|r| r.points.iter().filter_map(|p| measure(p, m)))
        .filter(|e| *e < 10.0)
        .map(|e| e.max(1e-14));
    let what = match m {
        Measure::Final => "relative error at t₁ (per component)",
        Measure::L2 => "L2 error over the trajectory (per component)",
    };
    let mut fig = Figure::new(
        format!(
            "{problem}: {}, {} error",
            family.to_lowercase(),
            if m == Measure::Final {
                "final"
            } else {
                "trajectory"
            },
        ),
        Axis::log_fit(
            if by_time {
                "wall time [s] (median of serial solves)"
            } else {
                "RHS evaluations"
            },
            xs,
        ),
        Axis::log_fit(what, es.chain([1.0])),
    );
    for (i, r) in runs.iter().enumerate() {
        let adaptive = r.mode == "adaptive";
        let label = if adaptive {
            format!("{} (adaptive)", r.method)
        } else {
            r.method.clone()
        };
        let mut s = Series::method(i, adaptive, label);
        for p in &r.points {
            let Some(xv) = x(p) else { continue };
            match measure(p, m) {
                Some(e) if e <= fig.y.max => s.points.push((xv, e.max(fig.y.min))),
                _ => s.fail(xv),
            }
        }
        fig.series.push(s);
    }
    fig.notes.push(
        "solid: fixed Δt (Δt halves per point); dashed: adaptive (rtol ÷ 10 per point)".into(),
    );
    fig
}

fn families(runs: &[&Run]) -> Vec<String> {
    let mut f: Vec<String> = Vec::new();
    for r in runs {
        if !f.contains(&r.family) {
            f.push(r.family.clone());
        }
    }
    f
}

/// Write figures, `work_precision.json` (without timings), the timings
/// file and figures under `timings/`, and the README section.
pub fn write(
    r: &WorkPrecisionReport,
    cfg: &Config,
    w: &mut Writer,
) -> Result<Vec<Section>, StudyError> {
    let mut clean = r.clone();
    for run in &mut clean.runs {
        for p in &mut run.points {
            p.timing = None;
        }
    }
    w.json("work_precision.json", Kind::Report, &clean)?;
    let timings = TimingsFile {
        schema_version: SCHEMA_VERSION,
        points: r
            .runs
            .iter()
            .flat_map(|run| {
                run.points
                    .iter()
                    .map(|p| (run.problem.clone(), run.method.clone(), p.setting, p.timing))
            })
            .collect(),
    };
    w.timings("work_precision.json", &timings)?;
    let o = Options::new(cfg.quick);
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every fixed-step method over Δt = (t₁ − t₀)/N, N = 50·2ᵏ (up to \
         N·dim ≤ {}), and every adaptive method over rtol = 10⁻³ … 10^−{} with atol = 10⁻³·rtol \
         (budget {} steps), on the non-stiff set (Van der Pol μ = 1, Lorenz, Kepler e = 0.5) and the \
         stiff set (Van der Pol μ = 1000 on [0, 2000], Robertson, Brusselator). Each run records \
         the state at {OUTPUT_TIMES} evenly spaced times (fixed steps land on them; adaptive runs \
         use their dense output) and is compared with a reference trajectory: component i is \
         measured against its own scale sᵢ = max_t |refᵢ(t)|, so a small component such as \
         Robertson's y₂ ≈ 10⁻⁵ counts as much as a large one. **Final error**: \
         maxᵢ |yᵢ(t₁) − refᵢ(t₁)|/sᵢ (`error_final`); **trajectory error**: the L2 (RMS) norm of \
         (yᵢ(tⱼ) − refᵢ(tⱼ))/sᵢ over all output times and components (`error_l2`); `error` keeps \
         the max-norm ‖y(t₁) − y_ref‖∞/‖y_ref‖∞ of earlier reports. Work is every evaluation of f \
         (finite-difference Jacobian columns and dense output included). Failed runs \
         (blow-up, Newton failure, step budget) are crosses on the top edge and break the line; \
         the sweep goes on past them.\n\n\
         Wall times are measured after all errors are computed, serially (one solve at a time, \
         nothing else running in the process): at least {} and up to {} solves per point while \
         under {} ms, median and spread (min, max). They depend on the machine and the moment, so \
         they are written to `timings/work_precision.json` with the error-vs-time figures in \
         `timings/work_precision/` (not committed); the figures below plot work as RHS \
         evaluations.\n",
        o.work_cap,
        2 + o.tol_decades,
        o.max_steps,
        o.min_runs,
        o.max_runs,
        o.timing_budget * 1e3
    );
    let present: Vec<&str> = r.references.iter().map(|x| x.problem.as_str()).collect();
    if let Some(note) =
        crate::problems::user_note(&cfg.problems, &present, "the reference the table names")
    {
        let _ = writeln!(b, "{note}");
    }
    let _ = writeln!(
        b,
        "| problem | t₁ | reference | cross-check | max rel. difference |\n|---|---|---|---|---|"
    );
    for re in &r.references {
        let (cc, d) = match &re.cross_check {
            Some(c) => (
                c.how.clone(),
                match (c.max_rel_diff, &c.failure) {
                    (Some(d), _) => format!("{d:.1e}"),
                    (None, Some(f)) => format!("failed: {f}"),
                    _ => "—".into(),
                },
            ),
            None => ("—".into(), "—".into()),
        };
        let _ = writeln!(
            b,
            "| `{}` | {} | {} | {cc} | {d} |",
            re.problem, re.t1, re.how
        );
    }
    let _ = writeln!(
        b,
        "\nThe cross-check is a second solution by another method and implementation; its \
         difference bounds how far the reference can be trusted (Lorenz is chaotic: the two \
         solutions separate at the Lyapunov rate, so its errors below that level are not \
         meaningful).\n"
    );
    for re in &r.references {
        let name = re.problem.as_str();
        let runs: Vec<&Run> = r.runs.iter().filter(|x| x.problem == name).collect();
        if runs.is_empty() {
            continue;
        }
        let stiff = runs[0].stiff;
        let fams = families(&runs);
        let mut panels = Vec::new();
        let mut time_panels = Vec::new();
        for m in [Measure::Final, Measure::L2] {
            for f in &fams {
                let mine: Vec<&Run> = runs.iter().copied().filter(|x| &x.family == f).collect();
                panels.push(figure(name, f, &mine, m, false));
                if m == Measure::Final {
                    time_panels.push(figure(name, f, &mine, m, true));
                }
            }
        }
        let cols = fams.len();
        w.page(
            &Page::grid(panels, cols, (760, 520)),
            "work_precision",
            name,
        )?;
        let tdir = "timings/work_precision";
        w.page(&Page::grid(time_panels, cols, (760, 520)), tdir, name)?;
        let failed: usize = runs
            .iter()
            .map(|x| x.points.iter().filter(|p| p.error_final.is_none()).count())
            .sum();
        let total: usize = runs.iter().map(|x| x.points.len()).sum();
        let reached = |x: &Run| {
            x.points
                .iter()
                .filter(|p| p.error_final.is_some_and(|e| e <= 1e-6))
                .map(|p| p.rhs_evals)
                .min()
        };
        let mut ranked: Vec<(u64, &str)> = runs
            .iter()
            .filter_map(|x| reached(x).map(|w| (w, x.method.as_str())))
            .collect();
        ranked.sort();
        let never: Vec<String> = runs
            .iter()
            .filter(|x| reached(x).is_none())
            .map(|x| format!("`{}`", x.method))
            .collect();
        let _ = writeln!(
            b,
            "### {name}{}\n\n![{name}](work_precision/{name}.png)\n\n{failed} of {total} sweep points failed. {}{}\n",
            if stiff { " (stiff)" } else { "" },
            if ranked.is_empty() {
                "No run reached a final error of 10⁻⁶. ".to_string()
            } else {
                format!(
                    "Cheapest runs to a final error ≤ 10⁻⁶ (RHS evaluations): {}. ",
                    ranked
                        .iter()
                        .take(4)
                        .map(|(w, m)| format!("`{m}` {w}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            },
            if never.is_empty() {
                String::new()
            } else {
                format!(
                    "Never reaching 10⁻⁶ within the sweep: {}.",
                    never.join(", ")
                )
            }
        );
    }
    let _ = writeln!(
        b,
        "**Take away:** read each problem's ranking above, which is computed from the data: on the \
         non-stiff set high-order explicit methods are cheapest once the accuracy asked for is \
         moderate (the slope of a fixed-step curve is −p: error ∝ work⁻ᵖ), and adaptive steps pay \
         off on problems with changing time scales. On the stiff set the explicit methods fail \
         until Δt is below their stability limit, however little accuracy is asked for (the \
         adaptive explicit pairs spend about the same evaluations at every tolerance: their step \
         is set by stability, not accuracy); which implicit method is cheapest, and whether any \
         reaches 10⁻⁶ at all, differs from problem to problem — the lecture's \"not always clear \
         which is better\", decided by the eigenvalues of the Jacobian against the accuracy asked \
         for."
    );
    Ok(vec![Section {
        title: "Work-precision".into(),
        body: b,
    }])
}
