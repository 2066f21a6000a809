//! The lecture's claims, each shown by an experiment, a figure and a number
//! (`lecture.json`): stiff behaviour side by side ([`stiff`]), the SSP
//! averaging forms and what they buy ([`ssp`]), Newton against one
//! linearize-and-solve ([`newton`]), and why the cloth needs an implicit
//! method ([`cloth`]). These studies name the lecture's own methods
//! (forward and backward Euler, the trapezoidal rule, SSP RK2/RK3, the
//! lecture's Newmark scheme); every other method they use is found in the
//! catalogs by its properties (the first L-stable method of order ≥ 2, the
//! unconditionally stable Newmark member with γ = ½).

pub mod cloth;
pub mod newton;
pub mod ssp;
pub mod stiff;

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::output::{FileEntry, Kind, Writer};
use crate::plot::{Axis, BLACK_RGB, Figure, Page, Series};
use crate::report::{Section, opt};
use crate::sweep::Sweep;
use crate::{Config, SCHEMA_VERSION, StudyError};

/// Everything the lecture studies measured (`lecture.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LectureReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Stiff behaviour side by side.
    pub stiff: Option<stiff::StiffComparison>,
    /// The SSP forms.
    pub ssp: Option<ssp::SspDemo>,
    /// Newton against one linearization.
    pub newton: Option<newton::NewtonStudy>,
    /// The cloth.
    pub cloth: Option<cloth::ClothStudy>,
}

/// One unit of the lecture study.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// [`stiff`].
    Stiff(Option<stiff::StiffComparison>),
    /// [`ssp`].
    Ssp(Option<ssp::SspDemo>),
    /// [`newton`].
    Newton(Option<newton::NewtonStudy>),
    /// [`cloth`].
    Cloth(Option<cloth::ClothStudy>),
}

const UNITS: [&str; 4] = ["stiff", "ssp", "newton", "cloth"];

/// Compute one unit (each skips itself when the catalogs lack what it
/// needs).
pub fn unit(cfg: &Config, i: usize) -> Result<Unit, StudyError> {
    let has = |id: &str| cfg.catalog.ids().any(|i| i == id);
    let mech = |id: &str| cfg.mechanical.iter().any(|e| e.id == id);
    Ok(match UNITS[i] {
        "stiff" => Unit::Stiff(
            (has("forward_euler")
                || has("backward_euler")
                || has("trapezoidal")
                || mech("lecture_newmark"))
            .then(|| stiff::compare(&cfg.catalog, &cfg.mechanical))
            .transpose()?,
        ),
        "ssp" => Unit::Ssp(Some(ssp::demo(&cfg.catalog)?)),
        "newton" => Unit::Newton(
            has("backward_euler")
                .then(|| newton::study(cfg.quick))
                .transpose()?,
        ),
        _ => Unit::Cloth(
            (mech("central_difference") || mech("lecture_newmark"))
                .then(|| cloth::study(cfg))
                .transpose()?,
        ),
    })
}

/// The lecture study as a sweep of its four experiments.
pub struct LectureStudy;

impl Sweep for LectureStudy {
    const ID: &'static str = "lecture";
    type Shared = ();
    type Unit = Unit;
    type Report = LectureReport;

    fn prepare(_cfg: &Config) -> Result<(), StudyError> {
        Ok(())
    }
    fn keys(_cfg: &Config, _: &()) -> Vec<String> {
        UNITS.iter().map(|s| s.to_string()).collect()
    }
    fn run_unit(
        cfg: &Config,
        _: &(),
        index: usize,
        _out: &std::path::Path,
    ) -> Result<(Unit, Vec<FileEntry>), StudyError> {
        Ok((unit(cfg, index)?, Vec::new()))
    }
    fn assemble(_cfg: &Config, _: &(), units: Vec<Unit>) -> Result<LectureReport, StudyError> {
        let mut r = LectureReport {
            schema_version: SCHEMA_VERSION,
            stiff: None,
            ssp: None,
            newton: None,
            cloth: None,
        };
        for u in units {
            match u {
                Unit::Stiff(s) => r.stiff = s,
                Unit::Ssp(s) => r.ssp = s,
                Unit::Newton(s) => r.newton = s,
                Unit::Cloth(s) => r.cloth = s,
            }
        }
        Ok(r)
    }
    fn write(cfg: &Config, r: &LectureReport, w: &mut Writer) -> Result<Vec<Section>, StudyError> {
        write(r, cfg, w)
    }
}

fn cplx(z: (f64, f64)) -> String {
    if z.1.abs() < 1e-14 {
        format!("{:.4}", z.0)
    } else {
        format!("{:.4}{:+.4}i", z.0, z.1)
    }
}

fn cabs(z: (f64, f64)) -> f64 {
    z.0.hypot(z.1)
}

fn stiff_section(s: &stiff::StiffComparison, w: &mut Writer) -> Result<Section, StudyError> {
    let mut panels = Vec::new();
    for (row, (what, pick)) in [("x₁(t)", 1usize), ("stiff mode x₁ − x₂ (signed)", 2usize)]
        .iter()
        .enumerate()
    {
        for (i, r) in s.runs.iter().enumerate() {
            let _ = row;
            let ylim = (-1.2, 1.2);
            let mut f = Figure::new(
                format!("{}: {what}", r.method),
                Axis::lin("t [s]", 0.0, stiff::T_END),
                Axis::lin(*what, ylim.0, ylim.1),
            );
            let exact: Vec<(f64, f64)> = s
                .exact
                .iter()
                .map(|e| (e.0, if *pick == 1 { e.1 } else { e.2 }))
                .collect();
            f.series
                .push(Series::line("exact", BLACK_RGB, exact).dashed());
            let mut ser = Series::method(i, false, format!("{} (Δt = {:.2})", r.method, s.dt));
            ser.points = r
                .trajectory
                .iter()
                .map(|p| (p.0, if *pick == 1 { p.1 } else { p.2 }))
                .collect();
            if r.failure.is_some()
                && let Some(last) = r.trajectory.last()
            {
                ser.failed.push(last.0);
            }
            f.series.push(ser);
            f.legend = crate::plot::Legend::Hidden;
            f.notes.push(r.role.clone());
            panels.push(f);
        }
    }
    let cols = s.runs.len().max(1);
    w.page(&Page::grid(panels, cols, (520, 400)), "lecture", "stiff")?;
    let mut b = String::new();
    let _ = writeln!(
        b,
        "Two unit masses, each on a soft spring to its wall (k = {} N/m, damper {} kg/s), coupled \
         by a stiff, strongly damped spring (k = {} N/m, damper {} kg/s). The modes decouple: a \
         slow oscillation λ = {} (ω = 1, ζ = 0.1) and a stiff overdamped pair λ = {}, {}. Forward \
         Euler's limit from its R(z) along these eigenvalues is Δt = {:.4} s; every method runs \
         at **Δt = {:.3} s, ten times that**, from x = (1, 0) at rest, against the exact \
         solution (dashed). Top row: x₁(t); bottom row: the stiff coordinate x₁ − x₂, signed.\n\n\
         ![stiff side by side](lecture/stiff.png)\n",
        stiff::K_W,
        stiff::C_W,
        stiff::K_C,
        stiff::C_C,
        cplx(s.eigenvalues[0]),
        cplx(s.eigenvalues[1]),
        cplx(s.eigenvalues[2]),
        s.dt_limit,
        s.dt
    );
    let _ = writeln!(
        b,
        "Per-step factors in each mode's eigen-coordinate, measured from the trajectory (median \
         of wₙ₊₁/wₙ), against R(z) and the exact e^z (z = λΔt). For the slow oscillation the \
         table gives |factor| and the amplitude lost per step, 1 − |factor|:\n\n\
         | method | slow: measured abs | abs R(z) | exact abs e^z | amplitude lost per step (exact) | stiff λ₁: measured | R(z) | e^z | stiff λ₂: measured | R(z) | max abs(x₁ − exact) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &s.runs {
        if r.factors.len() == 3 {
            let f = &r.factors;
            let m = |i: usize| f[i].measured.map_or("blew up".into(), cplx);
            let ma = f[0].measured.map(cabs);
            let _ = writeln!(
                b,
                "| `{}` | {} | {} | {:.4} | {} ({:.4}) | {} | {} | {:.2e} | {} | {} | {} |",
                r.method,
                ma.map_or("blew up".into(), |v| format!("{v:.4}")),
                f[0].r.map_or("—".into(), |z| format!("{:.4}", cabs(z))),
                cabs(f[0].exact),
                ma.map_or("—".into(), |v| format!("{:.4}", 1.0 - v)),
                1.0 - cabs(f[0].exact),
                m(1),
                f[1].r.map_or("—".into(), cplx),
                f[1].exact.0,
                m(2),
                f[2].r.map_or("—".into(), cplx),
                r.max_error.map_or_else(
                    || r.failure.clone().unwrap_or_default(),
                    |e| format!("{e:.3}")
                ),
            );
        } else if let Some((rs, rf)) = r.mode_spectral_radius {
            let _ = writeln!(
                b,
                "| `{}` | — | ρ(A) = {rs:.4} | {:.4} | — | — | ρ(A) = {rf:.4} (fast mode) | — | — | — | {} |",
                r.method,
                s.runs
                    .first()
                    .and_then(|q| q.factors.first())
                    .map_or(f64::NAN, |f| cabs(f.exact)),
                r.max_error.map_or_else(
                    || r.failure.clone().unwrap_or_default(),
                    |e| format!("{e:.3}")
                ),
            );
        }
    }
    let lecture = s.runs.iter().find(|r| r.mode_spectral_radius.is_some());
    let lecture_text = match lecture {
        Some(r) if r.failure.is_some() => format!(
            "The lecture's Newmark scheme treats v implicitly but x explicitly, so in the stiff \
             mode (Ω = ωΔt ≈ {:.1}, ζ ≈ 1) its amplification matrix has spectral radius {:.2} > 1 \
             and it blows up ({}): the velocity solve tames stiff damping, not stiff springs.",
            stiff::modes()[1].0 * s.dt,
            r.mode_spectral_radius.map_or(f64::NAN, |m| m.1),
            r.failure.clone().unwrap_or_default()
        ),
        Some(r) => format!(
            "The lecture's Newmark scheme stays stable here (spectral radii {:.3} and {:.3} in the \
             slow and the stiff mode).",
            r.mode_spectral_radius.map_or(f64::NAN, |m| m.0),
            r.mode_spectral_radius.map_or(f64::NAN, |m| m.1)
        ),
        None => String::new(),
    };
    let _ = writeln!(
        b,
        "\n**Take away:** at ten times its limit forward Euler's stiff factor is |1 + z| ≫ 1 and it \
         blows up within a few steps. Backward Euler is stable but its |R| on the slow \
         oscillation is below the exact |e^z|: it loses more amplitude per step than the physics \
         does — the lecture's \"B.E. might excessively damp out the solution\". The trapezoidal \
         rule keeps the slow amplitude (|R| ≈ |e^z|) but its stiff factors are negative and close \
         to R(−∞) = −1: the stiff coordinate flips sign every step and decays slowly instead of \
         vanishing at once — \"bad oscillatory behavior if Δt is too big\". The L-stable method \
         damps the stiff mode strongly in one step (R(z) → 0 as z → −∞) and follows the slow one. \
         The measured factors equal R(z) to rounding: on a linear problem a Runge–Kutta method is \
         its stability function. {lecture_text}\n"
    );
    Ok(Section {
        title: "Stiff behaviour side by side".into(),
        body: b,
    })
}

fn ssp_takeaway(d: &ssp::SspDemo) -> String {
    let clean =
        |r: &&ssp::SspRun| r.tv_increase < 1e-12 && r.undershoot < 1e-12 && r.overshoot < 1e-12;
    let ssp: Vec<&ssp::SspRun> = d
        .runs
        .iter()
        .filter(|r| r.ssp_coefficient >= 1.0 - 1e-9)
        .collect();
    let bad: Vec<String> = d
        .runs
        .iter()
        .filter(|r| !clean(r))
        .map(|r| format!("`{}`", r.method))
        .collect();
    let ok_non_ssp: Vec<String> = d
        .runs
        .iter()
        .filter(|r| r.ssp_coefficient < 1.0 - 1e-9 && clean(r))
        .map(|r| format!("`{}`", r.method))
        .collect();
    let mut t = if ssp.iter().all(clean) {
        "at forward Euler's own TVD limit every method with C ≥ 1 adds no total variation, no \
         overshoot and no negative value — what the averaging buys."
            .to_string()
    } else {
        "an SSP method violated the TVD bound here (see the table).".to_string()
    };
    if !bad.is_empty() {
        t.push_str(&format!(
            " The non-SSP {} (of the same orders; Gottlieb & Shu's method has the same R(z) as \
             SSP RK2) increased the total variation or lost positivity on the same problem at the \
             same Δt: linear stability is not enough once the spatial operator is nonlinear (the \
             limiter, the flux).",
            bad.join(", ")
        ));
    }
    if !ok_non_ssp.is_empty() {
        t.push_str(&format!(
            " {} happen to stay TVD on this test although their SSP coefficient is 0: the SSP \
             property is a guarantee for every problem forward Euler handles, not a prediction that \
             other methods fail.",
            ok_non_ssp.join(", ")
        ));
    }
    t
}

fn ssp_section(d: &ssp::SspDemo, w: &mut Writer) -> Result<Section, StudyError> {
    let mut panels = Vec::new();
    for (group, title) in [
        (true, "SSP coefficient ≥ 1"),
        (false, "not SSP (coefficient 0)"),
    ] {
        let mut f = Figure::new(
            format!(
                "Burgers, square wave, t = {}, ν = {}: {title}",
                d.t_end, d.cfl
            ),
            Axis::lin("x", 0.0, 1.0),
            Axis::lin("u", -0.3, 1.3),
        );
        f.series
            .push(Series::line("exact", BLACK_RGB, d.exact.clone()).dashed());
        for (i, r) in d
            .runs
            .iter()
            .filter(|r| (r.ssp_coefficient >= 1.0 - 1e-9) == group)
            .enumerate()
        {
            let mut s = Series::method(i, false, format!("{} (order {})", r.method, r.order));
            s.points = r.profile.clone();
            s.marker_every = 5;
            f.series.push(s);
        }
        panels.push(f);
    }
    w.page(&Page::grid(panels, 2, (860, 500)), "lecture", "ssp")?;
    let mut b = String::new();
    let _ = writeln!(
        b,
        "The lecture builds RK2 and RK3 from forward-Euler steps and averages (the Shu–Osher \
         forms): RK2 is yⁿ⁺¹ = ½yⁿ + ½y⁽²⁾ with y⁽²⁾ two Euler steps from yⁿ; RK3 averages \
         y^(n+½) = ¾yⁿ + ¼y⁽²⁾, takes a third Euler step and averages yⁿ⁺¹ = ⅓yⁿ + ⅔y^(n+3/2). \
         Written out here and stepped beside the catalog's tableaus:\n\n| method | averaging form | max difference over 50 steps |\n|---|---|---|"
    );
    for f in &d.forms {
        let _ = writeln!(
            b,
            "| `{}` | {} | {:.1e} |",
            f.method, f.form, f.max_difference
        );
    }
    let _ = writeln!(
        b,
        "\nEvery stage is a convex combination of Euler steps of size Δt, so any property forward \
         Euler has for Δt ≤ Δt_FE — a total variation that does not grow, values that stay in \
         [0, 1] — the method keeps for Δt ≤ C·Δt_FE. C, the SSP coefficient, is computed here \
         from each Butcher tableau as its radius of absolute monotonicity (Kraaijevanger): the \
         largest r with K(I + rK)⁻¹ ≥ 0 and (I + rK)⁻¹𝟙 ≥ 0, K = [[A, 0], [bᵀ, 0]].\n\n\
         **Demonstration** (Gottlieb & Shu's test). A square wave under inviscid Burgers \
         u_t + (u²/2)_x = 0 — a rarefaction at its left edge, a shock at its right — on {} cells \
         with upwind fluxes of minmod-limited (MUSCL) states, a discretisation that is TVD under \
         forward Euler for ν = Δt·max u/h ≤ ½; every method at ν = {} for t = {}, against the \
         exact solution (dashed). The comparators of the same \
         order that are not SSP: Gottlieb & Shu's second-order example (stage u⁽¹⁾ = uⁿ − 20ΔtL(uⁿ); \
         same R(z) as SSP RK2, so on a linear problem it would be identical), Kutta's third-order \
         method (a₃₁ = −1) and classical RK4.\n\n![ssp](lecture/ssp.png)\n\n\
         | method | order | SSP coefficient C | TV increase | overshoot above 1 | negative values (min u) | cells < 0 at the end | new extrema |\n|---|---|---|---|---|---|---|---|",
        d.cells, d.cfl, d.t_end
    );
    for r in &d.runs {
        let _ = writeln!(
            b,
            "| `{}`{} | {} | {:.4} | {:.2e} | {:.2e} | {:.2e} | {} | {} |",
            r.method,
            if r.origin == "comparator" {
                " (built here)"
            } else {
                ""
            },
            r.order,
            r.ssp_coefficient,
            r.tv_increase,
            r.overshoot,
            -r.undershoot,
            r.negative_cells,
            r.new_extrema
        );
    }
    let _ = writeln!(b, "\n**Take away:** {}\n", ssp_takeaway(d));
    Ok(Section {
        title: "The SSP averaging forms".into(),
        body: b,
    })
}

fn newton_figures(n: &newton::NewtonProblem) -> [Figure; 2] {
    let modes = ["full", "modified", "linearized"];
    let mut e = Figure::new(
        format!("backward Euler, {}: error at t₁ = {}", n.problem, n.t_end),
        Axis::log_fit("Δt", n.points.iter().map(|p| p.dt)),
        Axis::log_fit(
            "relative error at t₁ (per component)",
            n.points.iter().filter_map(|p| p.error).chain([1e-3]),
        ),
    );
    let top = 1.0
        + n.points
            .iter()
            .filter_map(|p| p.iters_max)
            .max()
            .unwrap_or(4) as f64;
    let mut it = Figure::new(
        format!("{}: Newton iterations per step", n.problem),
        Axis::log_fit("Δt", n.points.iter().map(|p| p.dt)),
        Axis::lin("iterations per step", 0.0, top),
    );
    for (i, m) in modes.iter().enumerate() {
        let mut s = Series::method(i, false, m.to_string());
        let mut mean = Series::method(i, false, format!("{m}: mean"));
        let mut max = Series::method(i, false, format!("{m}: worst step")).markers_only();
        max.marker = crate::plot::Marker::Box;
        for p in n.points.iter().filter(|p| p.mode == *m) {
            match p.error {
                Some(v) => s.points.push((p.dt, v)),
                None => s.fail(p.dt),
            }
            match (p.iters_mean, p.iters_max) {
                (Some(a), Some(b)) => {
                    mean.points.push((p.dt, a));
                    max.points.push((p.dt, b as f64));
                }
                _ => mean.fail(p.dt),
            }
        }
        e.series.push(s);
        it.series.extend([mean, max]);
    }
    [e, it]
}

fn newton_section(n: &newton::NewtonStudy, w: &mut Writer) -> Result<Section, StudyError> {
    let panels: Vec<Figure> = n.problems.iter().flat_map(newton_figures).collect();
    w.page(&Page::grid(panels, 2, (860, 520)), "lecture", "newton")?;
    let mut b = String::new();
    let _ = writeln!(
        b,
        "Backward Euler through the crate's one Newton solver, three ways: **full** Newton (new \
         Jacobian and factorization every iteration), **modified** Newton (the default: J and the \
         factorization kept while the iteration contracts, to a scaled increment of 10⁻¹⁰) and \
         **linearized** — the lecture's \"only one linearize and solve cycle\" per step (the \
         linearly implicit Euler method). Two nonlinear stiff problems: Van der Pol μ = 1000 on \
         its slow branch up to just before the fold (where μ(1 − x²) changes sign) and Robertson's \
         kinetics through its fast initial transient. Errors are relative per component at t₁.\n\n\
         ![newton](lecture/newton.png)\n"
    );
    for pr in &n.problems {
        let _ = writeln!(
            b,
            "**{}** on [0, {}], reference {}.\n\n\
             | Δt | mode | Newton iterations per step (mean / worst) | Jacobians | factorizations | error at t₁ | difference from full Newton |\n|---|---|---|---|---|---|---|",
            pr.problem, pr.t_end, pr.reference_how
        );
        let mut dts: Vec<f64> = pr.points.iter().map(|p| p.dt).collect();
        dts.sort_by(|a, b| b.total_cmp(a));
        dts.dedup();
        for dt in dts {
            for p in pr.points.iter().filter(|p| p.dt == dt) {
                let _ = writeln!(
                    b,
                    "| {:.4} | {} | {} / {} | {} | {} | {} | {} |",
                    p.dt,
                    p.mode,
                    opt(p.iters_mean, 2),
                    p.iters_max.map_or("—".into(), |v| v.to_string()),
                    p.jacobians.map_or("—".into(), |v| v.to_string()),
                    p.factorizations.map_or("—".into(), |v| v.to_string()),
                    p.error.map_or_else(
                        || format!("**failed**: {}", p.failure.clone().unwrap_or_default()),
                        |v| format!("{v:.3e}")
                    ),
                    p.diff_from_newton
                        .map_or("—".into(), |v| format!("{v:.2e}"))
                );
            }
        }
        b.push('\n');
    }
    // Data-driven take-away.
    let mut ratio: f64 = 0.0;
    let mut newton_failed: Vec<String> = Vec::new();
    let mut lin_failed = Vec::new();
    for pr in &n.problems {
        for mode in ["full", "modified"] {
            let bad: Vec<&newton::NewtonPoint> = pr
                .points
                .iter()
                .filter(|p| p.mode == mode && p.failure.is_some())
                .collect();
            if !bad.is_empty() {
                let lo = bad.iter().map(|p| p.dt).fold(f64::INFINITY, f64::min);
                let hi = bad.iter().map(|p| p.dt).fold(0.0, f64::max);
                let capped = bad
                    .iter()
                    .filter(|p| {
                        p.failure
                            .as_ref()
                            .is_some_and(|f| f.contains("did not converge"))
                    })
                    .count();
                newton_failed.push(format!(
                    "{} ({mode}) at {} of the steps from Δt = {lo:.4} to {hi:.4} ({} by the \
                     iteration cap, {} diverging)",
                    pr.problem,
                    bad.len(),
                    capped,
                    bad.len() - capped
                ));
            }
        }
        for p in &pr.points {
            if p.mode == "linearized" {
                if p.failure.is_some() {
                    lin_failed.push(format!("{} at Δt = {:.3}", pr.problem, p.dt));
                }
                if let (Some(d), Some(full)) = (
                    p.diff_from_newton,
                    pr.points
                        .iter()
                        .find(|q| q.mode == "full" && q.dt == p.dt)
                        .and_then(|q| q.error),
                ) {
                    ratio = ratio.max(d / full);
                }
            }
        }
    }
    let _ = writeln!(
        b,
        "**Take away:** the single linearization costs one Jacobian, one factorization and one \
         solve per step, against several iterations for Newton, and where both run it differs \
         from the Newton solution by at most {ratio:.2} times Newton's own discretization error \
         (backward Euler's O(Δt) error plus an O(Δt²) linearization error per step): where an \
         application accepts backward Euler's error, one linearize-and-solve is the cheaper \
         choice.{}{}\n",
        if newton_failed.is_empty() {
            String::new()
        } else {
            format!(
                " Newton itself failed in the first step: {}. The tables give each message: \
                 some stop at the 12-iteration cap with a residual already near 10⁻¹⁰ that its \
                 scaled-increment test does not accept. The single linearization, which tests no \
                 convergence, went through everywhere.",
                newton_failed.join("; ")
            )
        },
        if lin_failed.is_empty() {
            String::new()
        } else {
            format!(" The linearization failed at {}.", lin_failed.join(", "))
        }
    );
    Ok(Section {
        title: "Newton and the one-linearization variant".into(),
        body: b,
    })
}

fn cloth_section(c: &cloth::ClothStudy, w: &mut Writer) -> Result<Section, StudyError> {
    let mut multiples: Vec<f64> = c.runs.iter().map(|r| r.multiple).collect();
    multiples.sort_by(f64::total_cmp);
    multiples.dedup();
    let mut panels = Vec::new();
    for &m in &multiples {
        let runs: Vec<&cloth::ClothRun> = c.runs.iter().filter(|r| r.multiple == m).collect();
        let mut f = Figure::new(
            format!("cloth at Δt = {m:.3} × 2/ω_max = {:.5} s", m * c.dt_cd),
            Axis::lin("t [s]", 0.0, c.t_end),
            Axis::log("largest particle speed [m/s]", 1e-2, 1e3),
        );
        for (i, r) in runs.iter().enumerate() {
            let mut s = Series::method(i, false, r.integrator.clone());
            s.points = r.max_speed.iter().copied().filter(|p| p.1 > 0.0).collect();
            if !r.survived
                && let Some(l) = r.max_speed.last()
            {
                s.failed.push(l.0);
            }
            f.series.push(s);
        }
        f.series.push(
            Series::line(
                "blow-up threshold 2|g|·t_end",
                BLACK_RGB,
                vec![(0.0, c.max_speed), (c.t_end, c.max_speed)],
            )
            .dashed(),
        );
        panels.push(f);
    }
    let cols = panels.len().min(3);
    w.page(&Page::grid(panels, cols, (760, 480)), "lecture", "cloth")?;
    let mut b = String::new();
    let _ = writeln!(
        b,
        "The shipped cloth ({} dynamic degrees of freedom, pinned at two corners, falling onto a \
         sphere). At the start the fastest mode of −M⁻¹∂F/∂x has ω_max = {:.1} rad/s (power \
         iteration; damping ratio ζ = {:.3} from −∂F/∂v), so central difference is stable for \
         Δt < 2/ω_max = {:.5} s (the scene itself uses Δt = {}). The lecture's scheme treats the \
         damping implicitly: its critical Ω at that ζ is {}. Each integrator runs {} s at a Δt \
         between the two limits and at 5 and 10 times central difference's; a run blows up when \
         a step fails or a particle exceeds {:.1} m/s, twice the free-fall speed |g|·t_end \
         (nothing but gravity drives the cloth).\n\n\
         ![cloth](lecture/cloth.png)\n\n\
         | integrator | Δt / (2/ω_max) | result | steps | linear solves per step | CG iterations per solve | Newton iterations per step |\n|---|---|---|---|---|---|---|",
        c.dof,
        c.omega_max,
        c.zeta_max,
        c.dt_cd,
        c.scene_dt,
        c.lecture_critical_omega
            .map_or("unknown".into(), |o| format!(
                "{o:.3}, a limit of Δt < {:.5} s ({:.2} × central difference's)",
                o / c.omega_max,
                o / 2.0
            )),
        c.t_end,
        c.max_speed
    );
    for r in &c.runs {
        let _ = writeln!(
            b,
            "| `{}` | {:.3} | {} | {} | {:.1} | {} | {:.1} |",
            r.integrator,
            r.multiple,
            if r.survived {
                "stable".to_string()
            } else {
                format!("**blew up**: {}", r.failure.clone().unwrap_or_default())
            },
            r.steps,
            r.solves_per_step,
            opt(r.cg_per_solve, 1),
            r.newton_per_step
        );
    }
    let _ = writeln!(
        b,
        "\nThe implicit solves use Jacobi-preconditioned CG to a relative residual of {:e}. The \
         matrices they solve, assembled from the system's ∂F/∂v and ∂F/∂x products:\n\n\
         | integrator | Δt / (2/ω_max) | state | matrix | n | asymmetry | smallest eigenvalue | largest | SPD |\n|---|---|---|---|---|---|---|---|---|",
        c.cg_rel_tol
    );
    for r in &c.runs {
        for s in &r.spd {
            let _ = writeln!(
                b,
                "| `{}` | {:.3} | {} | {} | {} | {:.1e} | {:.4e} | {:.4e} | {} |",
                r.integrator,
                r.multiple,
                s.state,
                s.matrix,
                s.n,
                s.asymmetry,
                s.min_eigenvalue,
                s.max_eigenvalue,
                if s.spd { "yes" } else { "**no**" }
            );
        }
    }
    // Data-driven take-away.
    let at = |id: &str, m: f64| {
        c.runs
            .iter()
            .find(|r| r.integrator == id && r.multiple == m)
    };
    let mut t = Vec::new();
    if let Some(m) = multiples.first().copied().filter(|m| *m < 5.0)
        && let (Some(cd), Some(ln)) = (at("central_difference", m), at("lecture_newmark", m))
    {
        {
            t.push(format!(
                "At Δt = {m:.2} × 2/ω_max central difference {} and the lecture's scheme {}: \
                 treating the damping implicitly buys the margin its critical Ω predicts.",
                if cd.survived { "survives" } else { "blows up" },
                if ln.survived {
                    "runs stably"
                } else {
                    "blows up too"
                }
            ));
        }
    }
    let ln_big: Vec<bool> = c
        .runs
        .iter()
        .filter(|r| r.integrator == "lecture_newmark" && r.multiple >= 5.0)
        .map(|r| r.survived)
        .collect();
    if !ln_big.is_empty() && ln_big.iter().all(|s| !s) {
        t.push(
            "At 5 and 10 times the limit the lecture's scheme blows up as well: it is implicit in v \
             but explicit in x, so stiff springs (not damping) still limit its step."
                .into(),
        );
    }
    let lec_spd = c
        .runs
        .iter()
        .filter(|r| r.integrator == "lecture_newmark")
        .flat_map(|r| r.spd.iter())
        .all(|s| s.spd);
    if lec_spd {
        t.push(
            "Its velocity solve, M − (Δt/2)∂F/∂v, is symmetric positive definite at every state \
             checked — M plus a multiple of the damping, which is negative semidefinite — so CG \
             applies, as the lecture says, and converges in a few tens of iterations."
                .into(),
        );
    }
    let full: Vec<&cloth::ClothRun> = c
        .runs
        .iter()
        .filter(|r| r.integrator != "central_difference" && r.integrator != "lecture_newmark")
        .collect();
    if let Some(f) = full.first() {
        let asym = full
            .iter()
            .flat_map(|r| r.spd.iter())
            .map(|s| s.asymmetry)
            .fold(0.0, f64::max);
        let negative = full
            .iter()
            .flat_map(|r| r.spd.iter())
            .any(|s| s.min_eigenvalue <= 0.0);
        let failures: Vec<String> = full
            .iter()
            .filter(|r| !r.survived)
            .map(|r| format!("{:.2}×", r.multiple))
            .collect();
        t.push(format!(
            "The fully implicit `{}` (implicit in x and v, unconditionally stable on a linear \
             spring) {} Its Newton matrix M − βΔt²∂F/∂x − γΔt∂F/∂v is symmetric at rest but not \
             once the cloth moves (asymmetry up to {asym:.1e}: the damping force depends on x \
             through the spring directions, so ∂F/∂x is not symmetric at non-zero velocity){}.",
            f.integrator,
            if failures.is_empty() {
                "runs at every Δt tried.".to_string()
            } else {
                format!(
                    "fails at {} once the cloth reaches the sphere: CG, which needs a symmetric \
                     positive definite matrix, meets pᵀAp < 0 inside a Newton iteration — the \
                     lecture's \"generally SPD\" is not \"always\".",
                    failures.join(", ")
                )
            },
            if negative {
                "; at a checked state its symmetric part is indefinite"
            } else {
                "; its symmetric part stays positive definite at every accepted state checked, so the \
                 indefinite matrix CG met belongs to a Newton iterate"
            }
        ));
    }
    let _ = writeln!(b, "\n**Take away:** {}\n", t.join(" "));
    Ok(Section {
        title: "Why implicit: the cloth".into(),
        body: b,
    })
}

/// Write `lecture.json`, the figures and the sections.
pub fn write(r: &LectureReport, _cfg: &Config, w: &mut Writer) -> Result<Vec<Section>, StudyError> {
    // The time series and profiles are in the figures' JSON; the headline
    // file keeps the numbers.
    let mut lean = r.clone();
    if let Some(s) = &mut lean.stiff {
        s.exact.clear();
        for run in &mut s.runs {
            run.trajectory.clear();
        }
    }
    if let Some(s) = &mut lean.ssp {
        s.exact.clear();
        for run in &mut s.runs {
            run.profile.clear();
        }
    }
    if let Some(c) = &mut lean.cloth {
        for run in &mut c.runs {
            run.max_speed.clear();
        }
    }
    w.json("lecture.json", Kind::Report, &lean)?;
    let mut out = Vec::new();
    if let Some(s) = &r.stiff {
        out.push(stiff_section(s, w)?);
    }
    if let Some(s) = &r.ssp {
        out.push(ssp_section(s, w)?);
    }
    if let Some(s) = &r.newton {
        out.push(newton_section(s, w)?);
    }
    if let Some(s) = &r.cloth {
        out.push(cloth_section(s, w)?);
    }
    Ok(out)
}
