//! Adaptive stiff solves against the `diffsol` crate, side by side in one
//! run: our `bdf` and `ndf` (variable order 1–5) against diffsol's BDF (the
//! same quasi-constant-step NDF/BDF design), and our `trbdf2` and `esdirk`
//! against its TR-BDF2 and ESDIRK34, on Robertson over [0, 40] and
//! [0, 10⁵], Van der Pol μ = 1000 over [0, 2000] and HIRES over
//! [0, 321.8122] (atol = 10⁻⁴·rtol on Robertson and HIRES, = rtol on
//! Van der Pol).
//!
//! Both sides evaluate the same right-hand side (the `ode::problems` types;
//! diffsol sees them through closures) and the same analytic Jacobian
//! (ours as a matrix, diffsol as the products J·v it colours into a
//! matrix); diffsol is stepped to its stop time, so neither side stores a
//! trajectory. Errors are the largest relative error of a component
//! against SciPy's Radau at rtol 10⁻¹³ (cross-checked with LSODA; see
//! `crates/ode/tests/stiff_refs`).
//!
//! Printed before the criterion groups (`grep TABLE` / `grep RATIO`):
//! - `TABLE`: per tolerance, the error, RHS evaluations, Jacobian work
//!   and steps of every solver, and its time (the fastest of repeated
//!   solves within 50 ms);
//! - `RATIO`: time at matched error, ours / diffsol's BDF, interpolating
//!   log time against log error along each solver's tolerance sweep
//!   (rtol 10⁻³ … 10⁻⁹), geometric mean over the common error range, and
//!   the same for RHS evaluations and Jacobians.
//!
//! The criterion groups time the grid (rtol 10⁻⁴, 10⁻⁶, 10⁻⁸).

#[path = "../crates/ode/tests/stiff_refs/mod.rs"]
mod stiff_refs;

use std::cell::Cell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason};
use ode::adaptive::{Guarded, Tolerances, TrBdf2};
use ode::implicit::Dirk;
use ode::multistep::Bdf;
use ode::problems::{Hires, Problem, Robertson, VanDerPol};
use ode::solve::{Ivp, Output, SolveOptions, solve_adaptive};
use ode::{AdaptiveStepper, Counted};

type M = NalgebraMat<f64>;
type Ls = NalgebraLU<f64>;

/// The criterion grid.
const TOLS: [f64; 3] = [1e-4, 1e-6, 1e-8];
/// The sweep behind the matched-error ratios.
const SWEEP: [f64; 7] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9];

/// What one solve reports.
struct Run {
    y: Vec<f64>,
    rhs: u64,
    jac: u64,
    steps: usize,
}

/// One test problem of the bench.
struct Case {
    name: &'static str,
    p: &'static dyn Problem,
    t1: f64,
    atol_factor: f64,
    reference: &'static [f64],
}

fn ours<A: for<'s> AdaptiveStepper<Guarded<'s, Counted<&'static dyn Problem>>>>(
    m: &mut A,
    c: &Case,
    rtol: f64,
) -> Run {
    let y0 = c.p.y0();
    let tol = Tolerances::new(rtol, c.atol_factor * rtol, y0.len()).expect("valid tolerances");
    let opts = SolveOptions {
        output: Output::Final,
        max_steps: 1_000_000,
        ..Default::default()
    };
    let sys = Counted::new(c.p);
    let s =
        solve_adaptive(m, &Ivp::new(&sys, (0.0, c.t1), &y0), &tol, &opts).expect("our solve runs");
    Run {
        y: s.y_end,
        rhs: sys.rhs_evals(),
        jac: s.stats.work.jac_evals,
        steps: s.stats.accepted as usize,
    }
}

/// J·v from the problem's analytic dense Jacobian (n ≤ 8 here).
fn jvp(p: &dyn Problem, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) {
    let n = x.len();
    let mut j = [0.0; 64];
    assert!(p.jacobian(t, x, &mut j[..n * n]), "analytic Jacobian");
    for (i, o) in out.iter_mut().enumerate() {
        *o = (0..n).map(|k| j[i + k * n] * v[k]).sum();
    }
}

#[derive(Clone, Copy)]
enum Peer {
    TrBdf2,
    Esdirk34,
    Bdf,
}

fn peer(which: Peer, c: &Case, rtol: f64) -> Run {
    let p = c.p;
    let n = p.dim();
    let y0 = p.y0();
    let (rhs, jvps) = (Cell::new(0u64), Cell::new(0u64));
    let mut problem = OdeBuilder::<M>::new()
        .rtol(rtol)
        .atol([c.atol_factor * rtol])
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                rhs.set(rhs.get() + 1);
                p.rhs(t, x, y);
            },
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                jvps.set(jvps.get() + 1);
                jvp(p, t, x, v, y);
            },
        )
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0),
            n,
        )
        .build()
        .expect("diffsol problem");
    // Its default budget (5000 steps) ends the tight Van der Pol runs.
    problem.ode_options.max_number_timesteps = 1_000_000;
    macro_rules! run_to_end {
        ($s:expr) => {{
            let mut s = $s;
            s.set_stop_time(c.t1).expect("stop time");
            let mut steps = 0usize;
            loop {
                steps += 1;
                match s.step().expect("diffsol steps") {
                    OdeSolverStopReason::TstopReached => break,
                    _ => {}
                }
            }
            let y: Vec<f64> = (0..n).map(|i| s.state().y[i]).collect();
            (y, steps)
        }};
    }
    let (y, steps) = match which {
        Peer::TrBdf2 => run_to_end!(problem.tr_bdf2::<Ls>().expect("diffsol tr_bdf2")),
        Peer::Esdirk34 => run_to_end!(problem.esdirk34::<Ls>().expect("diffsol esdirk34")),
        Peer::Bdf => run_to_end!(problem.bdf::<Ls>().expect("diffsol bdf")),
    };
    Run {
        y,
        rhs: rhs.get(),
        jac: jvps.get(),
        steps,
    }
}

/// Largest relative error of a component.
fn rel_err(y: &[f64], r: &[f64]) -> f64 {
    y.iter()
        .zip(r)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / b.abs()))
}

/// The fastest of repeated runs within a budget (at least 3 runs).
fn best_time(mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    let mut runs = 0;
    while runs < 3 || (start.elapsed() < Duration::from_millis(50) && runs < 200) {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
        runs += 1;
    }
    best
}

/// (error, seconds, rhs, jac) along the sweep.
type Curve = Vec<(f64, f64, f64, f64)>;

/// log y at log-error `e` on a curve sorted by error, or `None` outside it.
fn interp(curve: &Curve, e: f64, pick: impl Fn(&(f64, f64, f64, f64)) -> f64) -> Option<f64> {
    let pts: Vec<(f64, f64)> = curve.iter().map(|c| (c.0.ln(), pick(c).ln())).collect();
    let x = e.ln();
    pts.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let (lo, hi) = if x0 < x1 { (x0, x1) } else { (x1, x0) };
        (x >= lo && x <= hi && x1 != x0).then(|| y0 + (y1 - y0) * (x - x0) / (x1 - x0))
    })
}

/// Geometric mean of ours/peer for the chosen quantity at matched error over
/// the common error range (sampled at ours's errors that the peer covers).
fn matched_ratio(
    ours: &Curve,
    peer: &Curve,
    pick: impl Fn(&(f64, f64, f64, f64)) -> f64 + Copy,
) -> Option<f64> {
    let mut logs = Vec::new();
    for c in ours {
        if let Some(lp) = interp(peer, c.0, pick) {
            logs.push(pick(c).ln() - lp);
        }
    }
    (!logs.is_empty()).then(|| (logs.iter().sum::<f64>() / logs.len() as f64).exp())
}

fn sweep_ours<A: for<'s> AdaptiveStepper<Guarded<'s, Counted<&'static dyn Problem>>>>(
    m: &mut A,
    c: &Case,
) -> Curve {
    SWEEP
        .iter()
        .map(|&rtol| {
            let r = ours(m, c, rtol);
            let t = best_time(|| {
                black_box(ours(m, c, rtol));
            });
            (
                rel_err(&r.y, c.reference),
                t,
                r.rhs as f64,
                r.jac.max(1) as f64,
            )
        })
        .collect()
}

fn sweep_peer(which: Peer, c: &Case) -> Curve {
    SWEEP
        .iter()
        .map(|&rtol| {
            let r = peer(which, c, rtol);
            let t = best_time(|| {
                black_box(peer(which, c, rtol));
            });
            (
                rel_err(&r.y, c.reference),
                t,
                r.rhs as f64,
                r.jac.max(1) as f64,
            )
        })
        .collect()
}

fn run(cr: &mut Criterion, c: &Case) {
    let n = c.p.dim();
    let mut bdf = Bdf::bdf(n);
    let mut ndf = Bdf::ndf(n);
    let mut trbdf2 = TrBdf2::new(n);
    let mut esdirk = Dirk::esdirk(n);
    let name = c.name;
    for rtol in TOLS {
        let line = |who: &str, r: &Run| {
            println!(
                "TABLE {name:<14} rtol {rtol:>7.0e} {who:<22} err {:>9.2e} rhs {:>7} jac {:>5} steps {:>6}",
                rel_err(&r.y, c.reference),
                r.rhs,
                r.jac,
                r.steps
            )
        };
        line("ours bdf", &ours(&mut bdf, c, rtol));
        line("ours ndf", &ours(&mut ndf, c, rtol));
        line("ours trbdf2", &ours(&mut trbdf2, c, rtol));
        line("ours esdirk", &ours(&mut esdirk, c, rtol));
        // diffsol's Jacobian work is J·v products (one per colour).
        line("diffsol bdf (J·v)", &peer(Peer::Bdf, c, rtol));
        line("diffsol tr_bdf2 (J·v)", &peer(Peer::TrBdf2, c, rtol));
        line("diffsol esdirk34 (J·v)", &peer(Peer::Esdirk34, c, rtol));
    }
    let peer_bdf = sweep_peer(Peer::Bdf, c);
    let curves: [(&str, Curve); 4] = [
        ("bdf", sweep_ours(&mut bdf, c)),
        ("ndf", sweep_ours(&mut ndf, c)),
        ("trbdf2", sweep_ours(&mut trbdf2, c)),
        ("esdirk", sweep_ours(&mut esdirk, c)),
    ];
    for (id, curve) in &curves {
        let fmt = |r: Option<f64>| r.map_or("   —".to_string(), |v| format!("{v:5.2}"));
        println!(
            "RATIO {name:<14} {id:<7} / diffsol bdf at matched error: time {} rhs {} jac {}",
            fmt(matched_ratio(curve, &peer_bdf, |p| p.1)),
            fmt(matched_ratio(curve, &peer_bdf, |p| p.2)),
            fmt(matched_ratio(curve, &peer_bdf, |p| p.3)),
        );
    }
    let mut g = cr.benchmark_group(name);
    for rtol in TOLS {
        g.bench_function(format!("bdf/ours/{rtol:e}"), |b| {
            b.iter(|| ours(&mut bdf, black_box(c), rtol).y)
        });
        g.bench_function(format!("ndf/ours/{rtol:e}"), |b| {
            b.iter(|| ours(&mut ndf, black_box(c), rtol).y)
        });
        g.bench_function(format!("trbdf2/ours/{rtol:e}"), |b| {
            b.iter(|| ours(&mut trbdf2, black_box(c), rtol).y)
        });
        g.bench_function(format!("esdirk/ours/{rtol:e}"), |b| {
            b.iter(|| ours(&mut esdirk, black_box(c), rtol).y)
        });
        for (id, which) in [
            ("bdf", Peer::Bdf),
            ("tr_bdf2", Peer::TrBdf2),
            ("esdirk34", Peer::Esdirk34),
        ] {
            g.bench_function(format!("{id}/diffsol/{rtol:e}"), |b| {
                b.iter(|| peer(which, black_box(c), rtol).y)
            });
        }
    }
    g.finish();
}

fn benches(cr: &mut Criterion) {
    static ROBERTSON: Robertson = Robertson;
    static HIRES: Hires = Hires;
    let vdp: &'static VanDerPol = Box::leak(Box::new(VanDerPol::new(1000.0)));
    let cases = [
        Case {
            name: "robertson",
            p: &ROBERTSON,
            t1: 40.0,
            atol_factor: 1e-4,
            reference: &stiff_refs::ROBERTSON_40,
        },
        Case {
            name: "robertson_1e5",
            p: &ROBERTSON,
            t1: 1e5,
            atol_factor: 1e-4,
            reference: &stiff_refs::ROBERTSON_1E5,
        },
        Case {
            name: "van_der_pol_stiff",
            p: vdp,
            t1: 2000.0,
            atol_factor: 1.0,
            reference: &stiff_refs::VDP_1000_T2000,
        },
        Case {
            name: "hires",
            p: &HIRES,
            t1: 321.8122,
            atol_factor: 1e-4,
            reference: &stiff_refs::HIRES,
        },
    ];
    for c in &cases {
        run(cr, c);
    }
}

criterion_group! {
    name = stiff;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_millis(600));
    targets = benches
}
criterion_main!(stiff);
