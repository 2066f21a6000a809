//! Figures, JSON and README section of the stability study.

use std::fmt::Write as _;

use num_complex::Complex64;
use rayon::prelude::*;

use super::{MethodStability, StabilityReport, Sweep, r_abs};
use crate::output::{Kind, Writer};
use crate::plot::{
    Axis, BLACK_RGB, Figure, Fill, Legend, Marker, Outline, Page, Rgb, Series, WHITE_RGB,
};
use crate::report::{Section, opt};
use crate::{Config, StudyError};

const REGION: Rgb = Rgb(31, 119, 180);
const STAR_OUT: Rgb = Rgb(214, 39, 40);
const STAR_IN: Rgb = Rgb(44, 160, 44);

/// Panel title: the id, and the methods sharing its R(z).
fn titled(ms: &MethodStability, what: &str) -> String {
    format!("{}: {what}", ms.id)
}

fn same_note(ms: &MethodStability) -> Option<String> {
    (!ms.same_r_as.is_empty()).then(|| {
        format!(
            "same R(z) as {} (identical region)",
            ms.same_r_as.join(", ")
        )
    })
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
        titled(ms, "|R(z)| ≤ 1"),
        Axis::lin("Re z = Re λΔt", xr.0, xr.1),
        Axis::lin("Im z = Im λΔt", yr.0, yr.1),
    );
    let level = |x: f64, y: f64| r_abs(&m, Complex64::new(x, y)).map_or(f64::INFINITY, |a| a - 1.0);
    let paths = crate::contour::region(xr, yr, n, level);
    fig.fills.push(Fill {
        label: String::new(),
        color: REGION.tint(0.35),
        hole: WHITE_RGB,
        loops: paths.loops,
    });
    fig.outlines.push(Outline {
        color: REGION,
        paths: paths.outline,
    });
    fig.series
        .push(Series::line("", BLACK_RGB, vec![(xr.0, 0.0), (xr.1, 0.0)]));
    fig.series
        .push(Series::line("", BLACK_RGB, vec![(0.0, yr.0), (0.0, yr.1)]));
    if let Some(l) = ms.real_axis_left_stepped {
        let mut s = Series::line("", Rgb(214, 39, 40), vec![(l, 0.0)]);
        s.marker = Marker::Triangle;
        s.line = false;
        fig.series.push(s);
    }
    fig.legend = Legend::Hidden;
    fig.notes.push(format!(
        "real axis {} (▲ stepped {}), imag axis {}",
        opt(ms.real_axis_left, 4),
        opt(ms.real_axis_left_stepped, 4),
        match ms.imag_axis_limit {
            Some(v) => format!("{v:.4}"),
            None => "unbounded".into(),
        }
    ));
    fig.notes.extend(same_note(ms));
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
        titled(ms, "order star"),
        Axis::lin("Re z", xr.0, xr.1),
        Axis::lin("Im z", yr.0, yr.1),
    );
    // |R(z)|/|e^z| − 1 without overflowing e^z for large Re z; the set
    // painted is |R| > |e^z| (level ≤ 0).
    let level = |x: f64, y: f64| {
        r_abs(&m, Complex64::new(x, y)).map_or(-1.0, |a| {
            if a == 0.0 {
                1.0
            } else {
                1.0 - (a.ln() - x).exp()
            }
        })
    };
    let paths = crate::contour::region(xr, yr, n, level);
    let window = vec![(xr.0, yr.0), (xr.1, yr.0), (xr.1, yr.1), (xr.0, yr.1)];
    fig.fills.push(Fill {
        label: String::new(),
        color: STAR_IN.tint(0.3),
        hole: WHITE_RGB,
        loops: vec![(0, window)],
    });
    fig.fills.push(Fill {
        label: String::new(),
        color: STAR_OUT.tint(0.4),
        hole: STAR_IN.tint(0.3),
        loops: paths.loops,
    });
    fig.outlines.push(Outline {
        color: BLACK_RGB,
        paths: paths.outline,
    });
    fig.legend = Legend::Hidden;
    fig.notes
        .push("red: |R(z)| > |e^z|; green: |R(z)| < |e^z|".into());
    fig.notes.extend(same_note(ms));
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

/// The families present, in catalog order.
fn families(r: &StabilityReport) -> Vec<String> {
    let mut f: Vec<String> = Vec::new();
    for m in &r.methods {
        if !f.contains(&m.family) {
            f.push(m.family.clone());
        }
    }
    f
}

fn case_family_figure(
    case: &str,
    family: &str,
    sweeps: &[&Sweep],
    adaptive: &dyn Fn(&str) -> bool,
) -> Figure {
    let first = sweeps[0];
    let mut fig = Figure::new(
        format!(
            "{}: {} methods",
            sweep_label(case, first.lambda_re, first.lambda_im),
            family.to_lowercase()
        ),
        Axis::log(
            "Δt·|λ|  (Δt for λ = 0)",
            sx(first, first.points[0].dt).max(1e-3),
            1e3,
        ),
        Axis::log("growth per step |yₙ₊₁|/|yₙ|", 1e-4, 1e4),
    );
    let exact: Vec<(f64, f64)> = first
        .points
        .iter()
        .map(|p| (sx(first, p.dt), p.exact))
        .collect();
    fig.series
        .push(Series::line("exact |e^z|", BLACK_RGB, exact).dashed());
    for (i, sw) in sweeps.iter().enumerate() {
        let _ = adaptive;
        let mut s = Series::method(i, false, sw.method.clone());
        for p in &sw.points {
            match p.growth {
                Some(g) => s.points.push((sx(sw, p.dt), g)),
                None => s.fail(sx(sw, p.dt)),
            }
        }
        fig.series.push(s);
    }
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
                format!("yⁿ = (1 − {})ⁿ", run.dt),
                run.t.iter().copied().zip(run.y.iter().copied()).collect(),
            ));
            fig
        })
        .collect()
}

/// Write figures, `stability.json`, `stability/sweeps.json` and the README
/// section.
pub fn write(
    r: &StabilityReport,
    cfg: &Config,
    w: &mut Writer,
) -> Result<Vec<Section>, StudyError> {
    w.json("stability.json", Kind::Report, r)?;
    // Grid cells per axis of the contour tracer (paths, so resolution
    // costs no file size beyond the outline's points).
    let n = if cfg.quick { 60 } else { 240 };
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
    let figs = with_r
        .par_iter()
        .map(|m| {
            Ok((
                region_figure(cat, m, shared, n)?,
                order_star_figure(cat, m, ((-5.0, 5.0), (-5.0, 5.0)), n)?,
            ))
        })
        .collect::<Result<Vec<_>, StudyError>>()?;
    let (regions, stars): (Vec<Figure>, Vec<Figure>) = figs.into_iter().unzip();
    let cols = 4.min(regions.len().max(1));
    if !regions.is_empty() {
        w.page(
            &Page::grid(regions, cols, (430, 430)),
            "stability",
            "regions_overview",
        )?;
        w.page(
            &Page::grid(stars, cols, (430, 430)),
            "stability",
            "order_stars_overview",
        )?;
    }
    let fams = families(r);
    let adaptive = |id: &str| cat.is_adaptive(id);
    let mut case_pages = Vec::new();
    for (case, ..) in super::cases() {
        let mut panels = Vec::new();
        for fam in &fams {
            let sws: Vec<&Sweep> = r
                .sweeps
                .iter()
                .filter(|s| {
                    s.case == case
                        && r.methods
                            .iter()
                            .any(|m| m.id == s.method && &m.family == fam)
                })
                .collect();
            if !sws.is_empty() {
                panels.push(case_family_figure(case, fam, &sws, &adaptive));
            }
        }
        if !panels.is_empty() {
            let stem = format!("sweeps_{case}");
            let cols = panels.len().min(3);
            w.page(&Page::grid(panels, cols, (760, 500)), "stability", &stem)?;
            case_pages.push((case, stem));
        }
    }
    if !r.lmm.is_empty() {
        w.page(
            &Page::grid(lmm_figures(r), 2, (760, 620)),
            "stability",
            "multistep_loci",
        )?;
    }
    let fe = fe_figures(r);
    if !fe.is_empty() {
        w.page(
            &Page::grid(fe, 2, (860, 480)),
            "stability",
            "forward_euler_example",
        )?;
    }
    Ok(vec![section(r, &case_pages)])
}

/// Boundary loci z(θ) = ρ(e^{iθ})/σ(e^{iθ}) of BDF1–6 and NDF1–5, with the
/// A(α) sector of each family's order-5 formula (the one the catalog's
/// fixed-step `bdf`/`ndf` run) and the angle found by stepping it.
fn lmm_figures(r: &StabilityReport) -> Vec<Figure> {
    use ode::multistep::Lmm;
    let mut figs = Vec::new();
    for (fam, orders, title) in [("bdf", 1..=6usize, "BDF1–6"), ("ndf", 1..=5usize, "NDF1–5")] {
        let mut f = Figure::new(
            format!("{title}: boundary loci (unstable inside)"),
            Axis::lin("Re z", -12.0, 34.0),
            Axis::lin("Im z", -23.0, 23.0),
        );
        for (i, k) in orders.enumerate() {
            let l = if fam == "bdf" {
                Lmm::bdf(k)
            } else {
                Lmm::ndf(k)
            };
            let pts: Vec<(f64, f64)> = l
                .boundary_locus(721)
                .into_iter()
                .map(|z| (z.re, z.im))
                .collect();
            let alpha = r
                .lmm
                .iter()
                .find(|x| x.id == fam && x.order == k)
                .map_or(f64::NAN, |x| x.alpha_degrees);
            f.series.push(Series::indexed(
                i,
                format!("{}{k}: A({alpha:.2}°)", fam.to_uppercase()),
                pts,
            ));
        }
        // The order-5 sector |arg(−z)| < α, by the locus and by stepping.
        let facts = r
            .methods
            .iter()
            .filter_map(|m| m.multistep.as_ref().map(|f| (m, f)))
            .find(|(m, _)| m.id == fam);
        if let Some((_, fa)) = facts {
            // Both edges of the sector, ending on the window's frame.
            let ray = |deg: f64| {
                let th = std::f64::consts::PI - deg.to_radians();
                let (c, s) = (th.cos(), th.sin());
                let t = (11.9 / c.abs().max(1e-12)).min(22.9 / s.abs().max(1e-12));
                vec![(t * c, -t * s), (0.0, 0.0), (t * c, t * s)]
            };
            f.series.push(
                Series::line(
                    format!("{}: A(α) sector, locus", fa.formula),
                    BLACK_RGB,
                    ray(fa.alpha_degrees),
                )
                .dashed(),
            );
            if let Some(st) = fa.alpha_degrees_stepped {
                // A style of its own (the loci use indices 0–5).
                f.series.push(Series::indexed(
                    6,
                    format!("{}: found by stepping ({st:.2}°)", fa.formula),
                    ray(st),
                ));
            }
        }
        figs.push(f);
    }
    figs
}

fn dt_cell(s: Option<&Sweep>) -> String {
    let Some(s) = s else { return "—".into() };
    let exact = match s.dt_max_kind.as_str() {
        "limit" => format!("{:.6}", s.dt_max_exact.unwrap_or(f64::NAN)),
        "every_dt" => "every Δt".into(),
        "no_dt" => "no Δt > 0".into(),
        _ => "n/a".into(),
    };
    let stepped = match s.first_unstable_dt {
        Some(d) => format!("{d:.5}"),
        None => "none swept".into(),
    };
    format!("{exact} | {stepped}")
}

fn section(r: &StabilityReport, case_pages: &[(&str, String)]) -> Section {
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every one-step method of the catalog on the model problem \
         y' = λy (slide *Well-Posed vs. Ill-Posed ODEs*). One step gives yₙ₊₁ = R(z)yₙ with \
         z = λΔt; for a Runge–Kutta tableau (A, b) the stability function is\n\n\
         R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙,\n\n\
         so forward Euler has R(z) = 1 + z (|1 + Δtλ| < 1 ⇔ −2 < Δtλ < 0, slide *Forward \
         Euler: Stability*) and backward Euler R(z) = 1/(1 − z) (slide *Backward Euler: \
         Stability*). The stability region is {{z : |R(z)| ≤ 1}}. {} For an explicit method R is \
         a polynomial, evaluated by forward substitution (the operations of one step on \
         y' = λy), so even |R(−10⁸)| is exact to rounding.\n",
        r.method_note
    );
    let _ = writeln!(
        b,
        "| method | family | order | implicit | real-axis boundary from R(z) | measured by stepping | \
         imaginary-axis limit | A-stable | L-stable | lim abs R(−∞) | abs R(−10⁸) | same R(z) as |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for m in &r.methods {
        let claim = |meas: bool, c: Option<bool>| match c {
            Some(c) if c != meas => format!("{meas} (claimed {c}!)"),
            _ => meas.to_string(),
        };
        let none_bound = |v: Option<f64>| match v {
            Some(x) => format!("{x:.6}"),
            None if m.has_stability_function || m.multistep.is_some() => "none (unbounded)".into(),
            None => "n/a".into(),
        };
        let _ = writeln!(
            b,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            m.id,
            m.family.to_lowercase(),
            m.order,
            m.implicit,
            none_bound(m.real_axis_left),
            none_bound(m.real_axis_left_stepped),
            none_bound(m.imag_axis_limit),
            claim(m.a_stable, m.a_stable_claimed),
            claim(m.l_stable, m.l_stable_claimed),
            match (m.r_at_infinity, m.has_stability_function) {
                (Some(v), _) => format!("{v:.3}"),
                (None, true) => "∞".into(),
                (None, false) => "n/a".into(),
            },
            m.abs_r_at_minus_1e8
                .map_or("n/a".into(), |v| format!("{v:.4e}")),
            if m.same_r_as.is_empty() {
                "—".to_string()
            } else {
                m.same_r_as
                    .iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        );
    }
    let _ = writeln!(
        b,
        "\nTwo columns describe R at large negative z and mean different things: **lim abs R(−∞)** \
         (`r_at_infinity`) is the limit of |R(x)| as x → −∞ — 0 for an L-stable method (stiff \
         components are annihilated), 1 for the trapezoidal rule and implicit midpoint (they \
         survive with alternating sign, R → −1), ∞ for every explicit method (R is a polynomial); \
         **abs R(−10⁸)** (`abs_r_at_minus_1e8`) is the value at one very stiff point, z = −10⁸: \
         the per-step factor an explicit method applies there (DOPRI5: Σ_(k≤5) zᵏ/k! + z⁶/600 = \
         1.67·10⁴⁵). Theory to compare with: forward Euler −2 and imaginary limit 0; SSP RK2 \
         (Heun) −2; SSP RK3 −2.5127 and √3 ≈ 1.7321; RK4 −2.7853 and 2√2 ≈ 2.8284. \"none \
         (unbounded)\": no boundary down to −10⁶ (A-stable methods). Methods with the same R(z) \
         behave identically on every linear problem; their curves coincide in the figures below.\n"
    );
    if !r.lmm.is_empty() {
        let _ = writeln!(
            b,
            "### Multistep formulas\n\n\
             A k-step method has no single R(z): on y' = λy its step is the recurrence \
             Σ aᵢ yₙ₊₁₋ᵢ = z yₙ₊₁, stable when every root ζ of ρ(ζ) − zσ(ζ) lies in the unit \
             disk. The unstable set is bounded by the boundary locus z(θ) = ρ(e^{{iθ}})/σ(e^{{iθ}}); \
             A(α) is the widest sector |arg(−z)| < α outside it. For `bdf` and `ndf` the table \
             above reads the multistep columns from the roots (real-axis and imaginary-axis \
             limits, A- and L-stability) and stepping (growth over the last half of {} steps \
             without rescaling, since the method carries past values).\n\n\
             ![multistep loci](stability/multistep_loci.png)\n\n\
             | formula | order | A(α) from the locus | published | real-axis interval | zero-stable |\n\
             |---|---|---|---|---|---|",
            if r.method_note.contains("20 steps") {
                1000
            } else {
                200
            }
        );
        for l in &r.lmm {
            let _ = writeln!(
                b,
                "| {}{} | {} | {:.2}° | {} | {} | {} |",
                l.id.to_uppercase(),
                l.order,
                l.order,
                l.alpha_degrees,
                l.alpha_degrees_reference
                    .map_or("—".into(), |a| format!("{a}°")),
                match l.real_axis_left {
                    Some(x) => format!("[{x:.3}, 0]"),
                    None => "whole negative axis".into(),
                },
                if l.zero_stable { "yes" } else { "**no**" }
            );
        }
        for m in r.methods.iter().filter(|m| m.multistep.is_some()) {
            let f = m.multistep.as_ref().expect("filtered");
            let _ = writeln!(
                b,
                "\n`{}` at fixed steps runs {}: A({:.3}°) from the locus, A({}) found by \
                 stepping the method on rays arg λ = π − φ at |λΔt| from 0.1 to 10⁴.",
                m.id,
                f.formula.to_uppercase(),
                f.alpha_degrees,
                f.alpha_degrees_stepped
                    .map_or("none".into(), |a| format!("{a:.3}°"))
            );
        }
        let _ = writeln!(
            b,
            "\n**Take away:** only BDF1 and BDF2 are A-stable (Dahlquist's second barrier: no \
             A-stable multistep method beyond order 2); the sector shrinks with the order, to \
             17.84° for BDF6, and BDF7 fails the root condition at z = 0, which is why BDF \
             codes stop at order 5 or 6. NDF trades a little angle at orders 3–4 for a smaller \
             error constant. The whole negative real axis stays stable for orders ≤ 6: stiff \
             decay is never amplified, but a mode near the imaginary axis (an oscillation with \
             little damping) can be, at high order and large Δt.\n"
        );
    }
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
         Filled: {{|R(z)| ≤ 1}} on one shared window, drawn as contour paths of |R| = 1; the red \
         triangle is the real-axis boundary found by stepping, which sits on the outline computed \
         from R(z). **Take away:** explicit regions are bounded (higher order buys a somewhat \
         larger region, never an unbounded one), so Δt ≤ |boundary|/|λ|; A-stable implicit \
         methods contain the whole left half-plane.\n\n![order stars](stability/order_stars_overview.png)\n\n\
         Order stars: red where |R(z)| > |e^z|, green where |R(z)| < |e^z|. Near the origin \
         a method of order p shows p + 1 red and p + 1 green sectors alternating, because \
         R(z) − e^z = O(z^(p+1)). **Take away:** on the imaginary axis |e^z| = 1, so a method is \
         A-stable exactly when the red set does not reach the imaginary axis and R has no poles in \
         the left half-plane; the red fingers at the origin are where an explicit method's \
         region must end.\n"
    );
    let _ = writeln!(
        b,
        "### Δt sweeps: where each method fails\n\n\
         Per-step growth |yₙ₊₁|/|yₙ| measured by stepping, against Δt|λ|, for a stiff \
         (λ = −1000), an oscillatory (λ = 10i), a growing (λ = 1, ill posed) and a zero \
         (λ = 0, mildly ill posed) eigenvalue, one panel per family; the dashed line is the \
         exact factor |e^z|. Crosses on the top edge are runs that failed (non-finite state, \
         singular Newton matrix) or left the scale; methods with the same R(z) give the same \
         growth and are named in a note under the panel.\n"
    );
    for (case, stem) in case_pages {
        let _ = writeln!(b, "![sweeps {case}](stability/{stem}.png)\n");
    }
    let worst = r
        .sweeps
        .iter()
        .filter_map(|s| s.max_dev_from_r)
        .fold(0.0, f64::max);
    let _ = writeln!(
        b,
        "The stepped growth agrees with |R(z)| to {worst:.1e} (largest relative difference over \
         every point of every sweep). **Take away:** on the stiff case explicit methods jump \
         above 1 at their real-axis boundary while implicit ones stay below; on the \
         oscillatory case only methods with an imaginary-axis interval (or A-stability) \
         keep |growth| ≤ 1; on λ > 0 every method *under*-predicts growth for large Δt and \
         backward Euler even turns growth into decay past its pole at z = 1 — a stable \
         answer to an ill-posed problem is not a correct one; on λ = 0 every consistent \
         method keeps y exactly constant (R(0) = 1), but nothing damps a perturbation.\n"
    );
    let _ = writeln!(
        b,
        "Largest stable Δt per method: exact (the boundary of {{|R| ≤ 1}} along λ's ray, \
         bisected on R to 10⁻¹², divided by |λ|) beside the first swept Δt that grew (the sweep \
         has {} log-spaced steps per case, so the stepped value lies up to one grid step past \
         the exact one):\n",
        r.sweeps.first().map_or(0, |s| s.points.len())
    );
    let _ = writeln!(
        b,
        "| method | stiff λ = −1000: exact Δt_max | first unstable swept Δt | oscillatory λ = 10i: exact Δt_max | first unstable swept Δt |\n|---|---|---|---|---|"
    );
    for m in &r.methods {
        let f = |case: &str| dt_cell(r.sweeps.iter().find(|s| s.method == m.id && s.case == case));
        let _ = writeln!(b, "| `{}` | {} | {} |", m.id, f("stiff"), f("oscillatory"));
    }
    let _ = writeln!(
        b,
        "\n\"every Δt\": no boundary along the ray up to |z| = 10⁶ (the method is stable for any \
         step on this λ); \"no Δt > 0\": unstable for every step (forward Euler and SSP RK2 on a \
         purely imaginary λ); \"none swept\": no swept Δt grew."
    );
    Section {
        title: "Stability".into(),
        body: b,
    }
}
