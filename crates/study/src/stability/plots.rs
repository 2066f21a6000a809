//! Figures, JSON and README section of the stability study.

use std::fmt::Write as _;

use num_complex::Complex64;

use super::{MethodStability, StabilityReport, Sweep, r_abs};
use crate::plot::{
    Axis, BLACK_RGB, Figure, Fill, Legend, Page, Rgb, Segments, Series, region, save_page,
};
use crate::report::{Section, opt};
use crate::{Config, StudyError};

const REGION: Rgb = Rgb(31, 119, 180);
const STAR_OUT: Rgb = Rgb(214, 39, 40);
const STAR_IN: Rgb = Rgb(44, 160, 44);

/// Chart window (x range, y range) around a method's stability region.
fn window(ms: &MethodStability) -> ((f64, f64), (f64, f64)) {
    match ms.real_axis_left {
        Some(l) => {
            let r = l.abs().max(ms.imag_axis_limit.unwrap_or(0.0)).max(1.0);
            ((-1.3 * r, 0.7 * r), (-1.15 * r, 1.15 * r))
        }
        None => ((-4.0, 4.0), (-4.0, 4.0)),
    }
}

fn region_figure(
    cat: &ode::Catalog,
    ms: &MethodStability,
    win: ((f64, f64), (f64, f64)),
    n: usize,
) -> Result<Figure, StudyError> {
    let m = cat.build(&ms.id, 1)?;
    let (xr, yr) = win;
    let mut fig = Figure::new(
        format!("{}: |R(z)| ≤ 1", ms.id),
        Axis::lin("Re z = Re λΔt", xr.0, xr.1),
        Axis::lin("Im z = Im λΔt", yr.0, yr.1),
    );
    let level = |x: f64, y: f64| r_abs(&m, Complex64::new(x, y)).map_or(f64::INFINITY, |a| a - 1.0);
    let (rects, segs) = region(xr, yr, n, level);
    fig.fills.push(Fill {
        label: "stable |R| ≤ 1".into(),
        color: REGION,
        alpha: 0.35,
        rects,
    });
    fig.outlines.push(Segments {
        color: REGION,
        segs,
    });
    let axes = [
        Series::line("", BLACK_RGB, vec![(xr.0, 0.0), (xr.1, 0.0)]),
        Series::line("", BLACK_RGB, vec![(0.0, yr.0), (0.0, yr.1)]),
    ];
    fig.series.extend(axes);
    if let Some(l) = ms.real_axis_left_stepped {
        let mut s = Series::line("boundary by stepping", Rgb(214, 39, 40), vec![(l, 0.0)]);
        s.marker = crate::plot::Marker::Triangle;
        s.line = false;
        fig.series.push(s);
    }
    fig.legend = Legend::UpperLeft;
    fig.notes.push(format!(
        "real axis {} (stepped {}), imag axis {}",
        opt(ms.real_axis_left, 4),
        opt(ms.real_axis_left_stepped, 4),
        opt(ms.imag_axis_limit, 4)
    ));
    Ok(fig)
}

fn order_star_figure(
    cat: &ode::Catalog,
    ms: &MethodStability,
    win: ((f64, f64), (f64, f64)),
    n: usize,
) -> Result<Figure, StudyError> {
    let m = cat.build(&ms.id, 1)?;
    let (xr, yr) = win;
    let mut fig = Figure::new(
        format!("{}: order star", ms.id),
        Axis::lin("Re z", xr.0, xr.1),
        Axis::lin("Im z", yr.0, yr.1),
    );
    // |R(z)| / |e^z| − 1 without overflowing e^z for large Re z.
    let ratio = |x: f64, y: f64| {
        r_abs(&m, Complex64::new(x, y)).map_or(f64::INFINITY, |a| {
            if a == 0.0 {
                -1.0
            } else {
                (a.ln() - x).exp() - 1.0
            }
        })
    };
    let (out_rects, segs) = region(xr, yr, n, |x, y| -ratio(x, y));
    let (in_rects, _) = region(xr, yr, n, ratio);
    fig.fills.push(Fill {
        label: "|R(z)| > |e^z|".into(),
        color: STAR_OUT,
        alpha: 0.35,
        rects: out_rects,
    });
    fig.fills.push(Fill {
        label: "|R(z)| < |e^z|".into(),
        color: STAR_IN,
        alpha: 0.25,
        rects: in_rects,
    });
    fig.outlines.push(Segments {
        color: BLACK_RGB,
        segs,
    });
    Ok(fig)
}

fn sweep_label(case: &str, lre: f64, lim: f64) -> String {
    let l = if lim != 0.0 {
        format!("λ = {lim}i")
    } else {
        format!("λ = {lre}")
    };
    format!("{case} ({l})")
}

/// x of a sweep point: |z| = Δt|λ|, or Δt when λ = 0.
fn sx(sw: &Sweep, dt: f64) -> f64 {
    let l = Complex64::new(sw.lambda_re, sw.lambda_im).norm();
    if l == 0.0 { dt } else { dt * l }
}

fn growth_axis() -> Axis {
    Axis::log("growth per step |yₙ₊₁|/|yₙ|", 1e-4, 1e4)
}

fn method_sweep_figure(id: &str, sweeps: &[&Sweep]) -> Figure {
    let mut fig = Figure::new(
        format!("{id}: growth factor vs Δt|λ|"),
        Axis::log("Δt·|λ|  (Δt for λ = 0)", 1e-2, 1e3),
        growth_axis(),
    );
    for (i, sw) in sweeps.iter().enumerate() {
        let (color, marker) = crate::plot::style_for(i);
        let mut meas =
            Series::indexed(i, sweep_label(&sw.case, sw.lambda_re, sw.lambda_im), vec![]);
        meas.color = color;
        meas.marker = marker;
        meas.line = false;
        let mut theory = Series::line("", color, vec![]);
        let mut exact = Series::line("", color, vec![]).dashed();
        for p in &sw.points {
            let x = sx(sw, p.dt);
            match p.growth {
                Some(g) => meas.points.push((x, g)),
                None => meas.failed.push(x),
            }
            if let Some(r) = p.r_abs {
                theory.points.push((x, r));
            }
            exact.points.push((x, p.exact));
        }
        fig.series.extend([theory, exact, meas]);
    }
    fig.legend = Legend::UpperLeft;
    fig.notes
        .push("markers: stepped; solid: |R(z)|; dashed: exact |e^z|".into());
    fig
}

fn case_overview_figure(case: &str, sweeps: &[&Sweep]) -> Figure {
    let first = sweeps[0];
    let mut fig = Figure::new(
        format!(
            "Δt sweep, {}",
            sweep_label(case, first.lambda_re, first.lambda_im)
        ),
        Axis::log(
            "Δt·|λ|  (Δt for λ = 0)",
            sx(first, first.points[0].dt).max(1e-3),
            1e3,
        ),
        growth_axis(),
    );
    let exact: Vec<(f64, f64)> = first
        .points
        .iter()
        .map(|p| (sx(first, p.dt), p.exact))
        .collect();
    fig.series
        .push(Series::line("exact |e^z|", BLACK_RGB, exact).dashed());
    for (i, sw) in sweeps.iter().enumerate() {
        let mut s = Series::indexed(i, sw.method.clone(), vec![]);
        for p in &sw.points {
            match p.growth {
                Some(g) => s.points.push((sx(sw, p.dt), g)),
                None => s.failed.push(sx(sw, p.dt)),
            }
        }
        fig.series.push(s);
    }
    fig.legend = Legend::UpperLeft;
    fig
}

fn fe_figures(r: &StabilityReport) -> Vec<Figure> {
    r.forward_euler_example
        .iter()
        .map(|run| {
            let fine: Vec<(f64, f64)> = (0..=240)
                .map(|k| {
                    let t = 12.0 * k as f64 / 240.0;
                    (t, (-t).exp())
                })
                .collect();
            let mut fig = Figure::new(
                format!(
                    "forward Euler on y' = −y, Δt = {} ({})",
                    run.dt,
                    if run.dt < 2.0 { "stable" } else { "unstable" }
                ),
                Axis::lin("t", 0.0, 12.0),
                Axis::lin_fit("y", run.y.iter().copied().chain([0.0, 1.0])),
            );
            fig.series
                .push(Series::line("exact e^(−t)", BLACK_RGB, fine).dashed());
            fig.series.push(Series::indexed(
                0,
                format!("forward Euler, yⁿ = (1 − {})ⁿ", run.dt),
                run.t.iter().copied().zip(run.y.iter().copied()).collect(),
            ));
            fig
        })
        .collect()
}

/// Write figures, `stability.json` and the README section.
pub fn write(r: &StabilityReport, cfg: &Config) -> Result<Section, StudyError> {
    let dir = cfg.out.join("stability");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(
        cfg.out.join("stability.json"),
        serde_json::to_string_pretty(r)?,
    )?;
    // Grid cells per axis: fine enough for smooth outlines, coarse enough
    // to keep the SVGs (row strips of rectangles) small.
    let n = if cfg.quick { 60 } else { 200 };
    let n_overview = if cfg.quick { 60 } else { 140 };
    let cat = &cfg.catalog;
    let with_r: Vec<&MethodStability> = r
        .methods
        .iter()
        .filter(|m| m.has_stability_function)
        .collect();

    // Overview: one shared window around every bounded region.
    let big = with_r
        .iter()
        .filter_map(|m| {
            m.real_axis_left
                .map(|l| l.abs().max(m.imag_axis_limit.unwrap_or(0.0)))
        })
        .fold(3.0, f64::max);
    let shared = ((-1.3 * big, 0.7 * big), (-1.15 * big, 1.15 * big));
    let pb = crate::progress::bar(cfg.progress, with_r.len() * 2 + 3, "stability plots");
    let mut regions = Vec::new();
    let mut stars = Vec::new();
    for m in &with_r {
        regions.push(region_figure(cat, m, shared, n_overview)?);
        stars.push(order_star_figure(
            cat,
            m,
            ((-5.0, 5.0), (-5.0, 5.0)),
            n_overview,
        )?);
    }
    let cols = 3.min(regions.len().max(1));
    if !regions.is_empty() {
        save_page(
            &Page::grid(regions, cols, (520, 480)),
            &dir,
            "regions_overview",
        )?;
        save_page(
            &Page::grid(stars, cols, (520, 480)),
            &dir,
            "order_stars_overview",
        )?;
    }
    pb.inc(2);
    for m in &r.methods {
        let mut panels = Vec::new();
        if m.has_stability_function {
            let w = window(m);
            panels.push(region_figure(cat, m, w, n)?);
            panels.push(order_star_figure(cat, m, ((-5.0, 5.0), (-5.0, 5.0)), n)?);
        }
        let sws: Vec<&Sweep> = r.sweeps.iter().filter(|s| s.method == m.id).collect();
        if !sws.is_empty() {
            panels.push(method_sweep_figure(&m.id, &sws));
        }
        let cols = panels.len();
        save_page(&Page::grid(panels, cols, (560, 520)), &dir, &m.id)?;
        pb.inc(2);
    }
    let mut case_figs = Vec::new();
    for (case, ..) in super::cases() {
        let sws: Vec<&Sweep> = r.sweeps.iter().filter(|s| s.case == case).collect();
        if !sws.is_empty() {
            case_figs.push(case_overview_figure(case, &sws));
        }
    }
    save_page(
        &Page::grid(case_figs, 2, (720, 560)),
        &dir,
        "sweeps_overview",
    )?;
    let fe = fe_figures(r);
    if !fe.is_empty() {
        save_page(
            &Page::grid(fe, 2, (680, 480)),
            &dir,
            "forward_euler_example",
        )?;
    }
    pb.finish_and_clear();
    Ok(section(r))
}

fn section(r: &StabilityReport) -> Section {
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every one-step method of the catalog on the model problem \
         y' = λy (slide *Well-Posed vs. Ill-Posed ODEs*). One step gives yₙ₊₁ = R(z)yₙ with \
         z = λΔt; for a Runge–Kutta tableau (A, b) the stability function is\n\n\
         R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙,\n\n\
         so forward Euler has R(z) = 1 + z (|1 + Δtλ| < 1 ⇔ −2 < Δtλ < 0, slide *Forward \
         Euler: Stability*) and backward Euler R(z) = 1/(1 − z) (slide *Backward Euler: \
         Stability*). The stability region is {{z : |R(z)| ≤ 1}}. {}\n",
        r.method_note
    );
    let _ = writeln!(
        b,
        "| method | order | implicit | real-axis boundary from R(z) | measured by stepping | \
         imaginary-axis limit | A-stable | L-stable | abs R(−10⁸) |\n|---|---|---|---|---|---|---|---|---|"
    );
    for m in &r.methods {
        let claim = |meas: bool, c: Option<bool>| match c {
            Some(c) if c != meas => format!("{meas} (claimed {c}!)"),
            _ => meas.to_string(),
        };
        let _ = writeln!(
            b,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
            m.id,
            m.order,
            m.implicit,
            opt(m.real_axis_left, 6),
            opt(m.real_axis_left_stepped, 6),
            opt(m.imag_axis_limit, 6),
            claim(m.a_stable, m.a_stable_claimed),
            claim(m.l_stable, m.l_stable_claimed),
            m.r_at_infinity.map_or("—".into(), |v| format!("{v:.2e}")),
        );
    }
    let _ = writeln!(
        b,
        "\nTheory to compare with: forward Euler −2 and imaginary limit 0; SSP RK2 (Heun) −2; \
         SSP RK3 −2.5127 and √3 ≈ 1.7321; RK4 −2.7853 and 2√2 ≈ 2.8284; A-stable methods \
         have no boundary (—). \"—\" means no boundary down to −10⁶.\n"
    );
    if !r.forward_euler_example.is_empty() {
        let _ = writeln!(
            b,
            "### The lecture's example\n\n![forward Euler example](stability/forward_euler_example.png)\n\n\
             Forward Euler on y' = −y, y⁰ = 1 (slide *Example*): with Δt = 0.5 the iterates \
             yⁿ = 0.5ⁿ decay like e^(−t); with Δt = 3 they are yⁿ = (−2)ⁿ and blow up with \
             alternating sign (final value {:.0}). **Take away:** the same method on the same \
             well-posed problem is stable or not depending only on Δtλ.\n",
            r.forward_euler_example
                .iter()
                .find(|f| f.dt == 3.0)
                .and_then(|f| f.y.last())
                .copied()
                .unwrap_or(f64::NAN)
        );
    }
    let _ = writeln!(
        b,
        "### Stability regions and order stars\n\n![regions](stability/regions_overview.png)\n\n\
         Filled: {{|R(z)| ≤ 1}} on one shared window; the red triangle is the real-axis boundary \
         found by stepping, which sits on the outline computed from R(z). **Take away:** \
         explicit regions are bounded (higher order buys a somewhat larger region, never an \
         unbounded one), so Δt ≤ |boundary|/|λ|; A-stable implicit methods contain the whole \
         left half-plane.\n\n![order stars](stability/order_stars_overview.png)\n\n\
         Order stars: red where |R(z)| > |e^z|, green where |R(z)| < |e^z|. Near the origin \
         a method of order p shows p + 1 red and p + 1 green sectors alternating, because \
         R(z) − e^z = O(z^(p+1)). **Take away:** on the imaginary axis |e^z| = 1, so a method is \
         A-stable exactly when the red set does not reach the imaginary axis and R has no poles in \
         the left half-plane; the red fingers at the origin are where an explicit method's \
         region must end.\n"
    );
    let _ = writeln!(
        b,
        "### Δt sweeps: where each method fails\n\n![sweeps](stability/sweeps_overview.png)\n\n\
         Per-step growth |yₙ₊₁|/|yₙ| measured by stepping, against Δt|λ|, for a stiff \
         (λ = −1000), an oscillatory (λ = 10i), a growing (λ = 1, ill posed) and a zero \
         (λ = 0, mildly ill posed) eigenvalue; the dashed line is the exact factor |e^z|. \
         Crosses on the top edge are runs that failed (non-finite state, singular Newton \
         matrix) or left the scale. **Take away:** on the stiff case explicit methods jump \
         above 1 at their real-axis boundary while implicit ones stay below; on the \
         oscillatory case only methods with an imaginary-axis interval (or A-stability) \
         keep |growth| ≤ 1; on λ > 0 every method *under*-predicts growth for large Δt and \
         backward Euler even turns growth into decay past its pole at z = 1 — a stable \
         answer to an ill-posed problem is not a correct one; on λ = 0 every consistent \
         method keeps y exactly constant (R(0) = 1), but nothing damps a perturbation.\n"
    );
    let _ = writeln!(
        b,
        "First swept Δt at which each method grows though the exact solution does not:\n"
    );
    let _ = writeln!(
        b,
        "| method | stiff λ = −1000 | oscillatory λ = 10i |\n|---|---|---|"
    );
    let mut ids: Vec<&str> = r.methods.iter().map(|m| m.id.as_str()).collect();
    ids.dedup();
    for id in ids {
        let f = |case: &str| {
            r.sweeps
                .iter()
                .find(|s| s.method == id && s.case == case)
                .map_or("—".into(), |s| opt(s.first_unstable_dt, 5))
        };
        let _ = writeln!(b, "| `{id}` | {} | {} |", f("stiff"), f("oscillatory"));
    }
    let _ = writeln!(
        b,
        "\nPer method (region, order star and sweep side by side):\n"
    );
    for m in &r.methods {
        let _ = writeln!(b, "- [`{0}`](stability/{0}.png)", m.id);
    }
    Section {
        title: "Stability".into(),
        body: b,
    }
}
