//! Convergence orders (lecture slide "Forward Euler: Accuracy": O(Δt²) local
//! error × O(1/Δt) steps = O(Δt) global error; a method of order p has global
//! error C·Δtᵖ).
//!
//! Every method of the catalog runs every problem of
//! [`ode::problems::standard`] that has an exact solution, with fixed steps
//! Δt = (t₁ − t₀)/N over N growing by √2. The error is
//! ‖y_N − y(t₁)‖∞ / max(1, ‖y(t₁)‖∞). The order is the least-squares slope of
//! log error against log Δt over the points in the asymptotic window
//! [`WINDOW`] (above round-off and Newton-tolerance floors, below the
//! pre-asymptotic regime), and only if at least five points fall in it.

use std::fmt::Write as _;

use rayon::prelude::*;
use serde::Serialize;

use crate::fit::loglog_slope;
use crate::plot::{Axis, Figure, Legend, Page, Series, save_page};
use crate::report::{Section, opt};
use crate::{Config, StudyError};
use ode::problems::Problem;
use ode::{Catalog, integrate_fixed};

/// Error window used for the fit: (floor, ceiling).
pub const WINDOW: (f64, f64) = (1e-12, 1e-4);

/// Largest difference of the half-window slopes of an asymptotic fit.
pub const ASYMPTOTIC_TOL: f64 = 0.15;

/// Minimum number of points for a fitted order (the project rule: ≥ 5 step sizes).
pub const MIN_POINTS: usize = 5;

/// One method on one problem.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    /// Method id.
    pub method: String,
    /// Problem name.
    pub problem: String,
    /// Step sizes, decreasing.
    pub dts: Vec<f64>,
    /// Errors at t₁ (`null` where the run failed).
    pub errors: Vec<Option<f64>>,
    /// Why runs failed, parallel to `dts` (`null` where they succeeded).
    pub failures: Vec<Option<String>>,
    /// Least-squares slope over the points inside [`WINDOW`]; `null` with
    /// fewer than [`MIN_POINTS`] there.
    pub fitted_order: Option<f64>,
    /// The method's classical order.
    pub expected_order: u32,
    /// Indices into `dts` used for the fit.
    pub fit_points: Vec<usize>,
    /// Least-squares slopes over the coarse and the fine half of the fit
    /// points (with at least 6 points).
    pub half_slopes: Option<(f64, f64)>,
    /// The fit window is a straight line: both half slopes agree within
    /// [`ASYMPTOTIC_TOL`]. Where they do not, the errors are not yet in the
    /// asymptotic regime (a small leading error constant, as for DOPRI5) or
    /// sit on a solver-tolerance floor, and the fitted order is not the
    /// method's order.
    pub asymptotic: bool,
    /// The problem is stiff (order reduction and explicit blow-ups expected).
    pub stiff: bool,
}

/// The whole convergence study.
#[derive(Debug, Clone, Serialize)]
pub struct ConvergenceReport {
    /// Every (method, problem) pair.
    pub runs: Vec<Run>,
    /// The error window of the fit.
    pub window: (f64, f64),
}

/// Sizes of the sweep.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Coarsest number of steps.
    pub n0: usize,
    /// Cap on steps × dimension per run (keeps the sweep bounded and its
    /// results independent of machine speed).
    pub work_cap: usize,
    /// Leave out the stiff problems (tests of the non-stiff orders).
    pub skip_stiff: bool,
}

impl Options {
    /// Full or CI-sized.
    pub fn new(quick: bool) -> Self {
        if quick {
            Options {
                n0: 2,
                work_cap: 40_000,
                skip_stiff: false,
            }
        } else {
            Options {
                n0: 2,
                work_cap: 500_000,
                skip_stiff: false,
            }
        }
    }
}

/// The problems of the standard set with an exact solution at t₁.
pub fn problems() -> Vec<Box<dyn Problem>> {
    ode::problems::standard()
        .into_iter()
        .filter(|p| {
            let mut y = vec![0.0; p.dim()];
            p.exact(p.t1(), &mut y)
        })
        .collect()
}

/// Error of `method` on `p` with `n` fixed steps.
fn error_at(
    catalog: &Catalog,
    method: &str,
    p: &(dyn Problem + 'static),
    n: usize,
) -> Result<f64, String> {
    let mut st = catalog.build(method, p.dim()).map_err(|e| e.to_string())?;
    let (t0, t1) = (p.t0(), p.t1());
    let dt = (t1 - t0) / n as f64;
    let mut y = p.y0();
    let sys: &dyn ode::OdeSystem = p;
    integrate_fixed(st.as_mut(), sys, t0, t1, dt, &mut y, |_, _| {}).map_err(|e| e.to_string())?;
    let mut exact = vec![0.0; p.dim()];
    p.exact(t1, &mut exact);
    let scale = exact.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let err = y
        .iter()
        .zip(&exact)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale;
    if err.is_finite() {
        Ok(err)
    } else {
        Err("non-finite error".into())
    }
}

/// Sweep one method on one problem.
pub fn run_one(
    catalog: &Catalog,
    method: &str,
    p: &(dyn Problem + 'static),
    opts: &Options,
) -> Result<Run, StudyError> {
    let order = catalog.build(method, p.dim())?.order();
    let mut dts = Vec::new();
    let mut errors = Vec::new();
    let mut failures = Vec::new();
    // Error falls by 2^(p/m) per point: about a factor 4 for high orders,
    // so the fit window holds enough points whatever the order.
    let per_octave = (order as f64 / 2.0).max(2.0);
    let mut k = 0;
    let mut last_n = 0;
    loop {
        let n = (opts.n0 as f64 * 2f64.powf(k as f64 / per_octave)).round() as usize;
        k += 1;
        if n == last_n {
            continue;
        }
        last_n = n;
        if n * p.dim() > opts.work_cap {
            break;
        }
        dts.push((p.t1() - p.t0()) / n as f64);
        match error_at(catalog, method, p, n) {
            Ok(e) => {
                errors.push(Some(e));
                failures.push(None);
                // Past the floor nothing more is learnt.
                if e < WINDOW.0 {
                    break;
                }
            }
            Err(e) => {
                errors.push(None);
                failures.push(Some(e));
            }
        }
    }
    let fit_points = crate::fit::falling_window(&dts, &errors, WINDOW.1, WINDOW.0, order as f64);
    let fitted_order = if fit_points.len() >= MIN_POINTS {
        let x: Vec<f64> = fit_points.iter().map(|&i| dts[i]).collect();
        let y: Vec<f64> = fit_points.iter().filter_map(|&i| errors[i]).collect();
        loglog_slope(&x, &y)
    } else {
        None
    };
    let slope_of = |idx: &[usize]| {
        let x: Vec<f64> = idx.iter().map(|&i| dts[i]).collect();
        let y: Vec<f64> = idx.iter().filter_map(|&i| errors[i]).collect();
        loglog_slope(&x, &y)
    };
    let half_slopes = if fit_points.len() >= 6 {
        let h = fit_points.len() / 2;
        slope_of(&fit_points[..h]).zip(slope_of(&fit_points[h..]))
    } else {
        None
    };
    let asymptotic =
        fitted_order.is_some() && half_slopes.is_some_and(|(a, b)| (a - b).abs() <= ASYMPTOTIC_TOL);
    Ok(Run {
        half_slopes,
        asymptotic,
        method: method.to_string(),
        problem: p.name().to_string(),
        dts,
        errors,
        failures,
        fitted_order,
        expected_order: order,
        fit_points,
        stiff: p.is_stiff(),
    })
}

/// Run every method on every problem with an exact solution.
pub fn analyze(
    catalog: &Catalog,
    opts: &Options,
    progress: bool,
) -> Result<ConvergenceReport, StudyError> {
    let probs: Vec<_> = problems()
        .into_iter()
        .filter(|p| !(opts.skip_stiff && p.is_stiff()))
        .collect();
    let ids: Vec<String> = catalog.ids().map(String::from).collect();
    let jobs: Vec<(usize, usize)> = (0..probs.len())
        .flat_map(|p| (0..ids.len()).map(move |m| (p, m)))
        .collect();
    let pb = crate::progress::bar(progress, jobs.len(), "convergence");
    let runs = jobs
        .par_iter()
        .map(|&(p, m)| {
            let r = run_one(catalog, &ids[m], probs[p].as_ref(), opts);
            pb.inc(1);
            r
        })
        .collect::<Result<Vec<_>, _>>()?;
    pb.finish_and_clear();
    Ok(ConvergenceReport {
        runs,
        window: WINDOW,
    })
}

/// Analyse `cfg.catalog`.
pub fn run(cfg: &Config) -> Result<ConvergenceReport, StudyError> {
    analyze(&cfg.catalog, &Options::new(cfg.quick), cfg.progress)
}

fn problem_figure(problem: &str, runs: &[&Run]) -> Figure {
    let all_dt = runs.iter().flat_map(|r| r.dts.iter().copied());
    let all_err = runs
        .iter()
        .flat_map(|r| r.errors.iter().flatten().copied())
        .filter(|e| *e < 1e3)
        .chain([1e-13]);
    let mut fig = Figure::new(
        format!("convergence on {problem}"),
        Axis::log_fit("Δt", all_dt),
        Axis::log_fit("error at t₁ (max norm, relative)", all_err),
    );
    for (i, r) in runs.iter().enumerate() {
        let label = format!(
            "{}: {} (p = {})",
            r.method,
            opt(r.fitted_order, 2),
            r.expected_order
        );
        let mut s = Series::indexed(i, label, vec![]);
        for (dt, e) in r.dts.iter().zip(&r.errors) {
            match e {
                Some(e) => s.points.push((*dt, *e)),
                None => s.failed.push(*dt),
            }
        }
        let color = s.color;
        fig.series.push(s);
        // Theoretical slope p, anchored at the finest point of the fit window.
        if let Some(&last) = r.fit_points.last()
            && let Some(e_last) = r.errors[last]
        {
            let first = r.fit_points[0];
            let p = r.expected_order as f64;
            let line = [first, last]
                .iter()
                // A factor 4 below the data, so it runs beside the curve.
                .map(|&j| (r.dts[j], 0.25 * e_last * (r.dts[j] / r.dts[last]).powf(p)))
                .collect();
            fig.series.push(Series::line("", color, line).dashed());
        }
    }
    fig.legend = Legend::Outside;
    fig.notes
        .push("dashed: slope of the theoretical order p".into());
    fig
}

/// Write figures, `convergence.json` and the README section.
pub fn write(r: &ConvergenceReport, cfg: &Config) -> Result<Section, StudyError> {
    let dir = cfg.out.join("convergence");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(
        cfg.out.join("convergence.json"),
        serde_json::to_string_pretty(r)?,
    )?;
    let mut problems: Vec<&str> = Vec::new();
    for run in &r.runs {
        if !problems.contains(&run.problem.as_str()) {
            problems.push(&run.problem);
        }
    }
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every method on every problem of the standard set that has an exact \
         solution, with fixed steps Δt = (t₁ − t₀)/N, N = 2·2^(k/m), m = max(2, p/2) (so the error falls by about 2^(p/m) ≤ 4 per point whatever the order), up to N·dim ≤ 5·10⁵. A method of order p has \
         global error ≈ C·Δtᵖ (slide *Forward Euler: Accuracy*: O(Δt²) per step × O(1/Δt) \
         steps), a straight line of slope p on log-log axes. The fitted order is the \
         least-squares slope over the points from the first with error ≤ {1:e} on, as long as the \
         error keeps falling at least at half the expected rate and stays ≥ {0:e} (at least \
         {MIN_POINTS} points): the window ends at round-off or at an implicit method's Newton \
         tolerance floor; the dashed line beside each curve has the theoretical slope. A fit counts as \
         asymptotic when the slopes of its coarse and fine halves agree within {ASYMPTOTIC_TOL}; \
         otherwise the fitted number is reported but is not the method's order (DOPRI5's \
         principal error constant is so small that its error falls like Δt⁶ down to round-off \
         on some problems; RK4 on Kepler's e = 0.5 orbit is still pre-asymptotic at 1e-9).\n",
        WINDOW.0, WINDOW.1
    );
    for prob in &problems {
        let runs: Vec<&Run> = r.runs.iter().filter(|x| x.problem == *prob).collect();
        let stem = prob.to_string();
        save_page(
            &Page::grid(vec![problem_figure(prob, &runs)], 1, (1150, 700)),
            &dir,
            &stem,
        )?;
        let stiff = runs.first().is_some_and(|x| x.stiff);
        let _ = writeln!(
            b,
            "### {prob}{}\n\n![{prob}](convergence/{stem}.png)\n",
            if stiff { " (stiff)" } else { "" }
        );
        let _ = writeln!(
            b,
            "| method | expected p | fitted | half-window slopes | asymptotic | points in fit | failed runs |\n|---|---|---|---|---|---|---|"
        );
        for x in &runs {
            let _ = writeln!(
                b,
                "| `{}` | {} | {} | {} | {} | {} | {} |",
                x.method,
                x.expected_order,
                opt(x.fitted_order, 3),
                x.half_slopes
                    .map_or("—".into(), |(a, c)| format!("{a:.2} / {c:.2}")),
                if x.asymptotic { "yes" } else { "no" },
                x.fit_points.len(),
                x.failures.iter().filter(|f| f.is_some()).count()
            );
        }
        b.push('\n');
    }
    let _ = writeln!(
        b,
        "**Take away:** on smooth non-stiff problems each curve is a straight line whose slope is \
         the method's order, so halving Δt divides the error by 2ᵖ; the curves flatten at the \
         round-off floor. Every fit marked asymptotic lies within ±0.1 of the theoretical order \
         (checked by the test suite). Where no order is given, the sweep never produced five \
         points between the pre-asymptotic regime and the floor: first-order methods on the \
         oscillators stay above 1e-4 within the work cap, high-order methods jump from large \
         errors straight to round-off, and on the stiff heat equation explicit methods are \
         unstable (error off-scale) until Δt is inside their stability interval."
    );
    Ok(Section {
        title: "Convergence".into(),
        body: b,
    })
}
