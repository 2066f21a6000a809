//! Adaptive stiff solves against the `diffsol` crate, side by side in one
//! criterion run: our `trbdf2` vs its TR-BDF2, our `esdirk` (ESDIRK4(3)6L[2]SA,
//! order 4) vs its ESDIRK34, and its variable-order BDF as the stiff
//! workhorse, on Robertson over [0, 40] and Van der Pol μ = 1000 over
//! [0, 2000], at rtol 1e-4, 1e-6, 1e-8 (atol = 1e-4·rtol).
//!
//! Both sides evaluate the same right-hand side (the `ode::problems` types;
//! diffsol sees them through closures) and the same analytic Jacobian
//! (ours as a matrix, diffsol as the products J·v it colours into a
//! matrix). Before timing, a table of achieved error (max-norm relative to
//! the reference at t₁: Hairer & Wanner's published Robertson values at
//! t = 40, and for Van der Pol diffsol's own BDF at rtol = atol = 1e-12, an
//! implementation independent of ours), RHS evaluations, Jacobian work and
//! steps is printed (`grep TABLE`); the times are criterion's. There is no
//! hand-written floor here: a stiff solver's cost is its Newton and linear
//! algebra, which a fused loop does not change.

use std::cell::Cell;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use diffsol::{MatrixCommon, NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod};
use ode::adaptive::{Guarded, Tolerances, TrBdf2};
use ode::implicit::Dirk;
use ode::problems::{Problem, Robertson, VanDerPol};
use ode::solve::{Ivp, Output, SolveOptions, solve_adaptive};
use ode::{AdaptiveStepper, Counted};

type M = NalgebraMat<f64>;
type Ls = NalgebraLU<f64>;

const TOLS: [f64; 3] = [1e-4, 1e-6, 1e-8];

/// What one solve reports for the table.
struct Run {
    y: Vec<f64>,
    rhs: u64,
    jac: u64,
    steps: usize,
}

fn ours<A: for<'s> AdaptiveStepper<Guarded<'s, Counted<&'static dyn Problem>>>>(
    m: &mut A,
    p: &'static dyn Problem,
    t1: f64,
    rtol: f64,
) -> Run {
    let y0 = p.y0();
    let tol = Tolerances::new(rtol, 1e-4 * rtol, y0.len()).expect("valid tolerances");
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    let sys = Counted::new(p);
    let s = solve_adaptive(m, &Ivp::new(&sys, (0.0, t1), &y0), &tol, &opts).expect("our solve runs");
    Run {
        y: s.y_end,
        rhs: sys.rhs_evals(),
        jac: s.stats.work.jac_evals,
        steps: s.stats.accepted as usize,
    }
}

/// J·v from the problem's analytic dense Jacobian (n ≤ 4 here).
fn jvp(p: &dyn Problem, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) {
    let n = x.len();
    let mut j = [0.0; 16];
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

fn peer(which: Peer, p: &'static dyn Problem, t1: f64, rtol: f64, atol: f64) -> Run {
    let n = p.dim();
    let y0 = p.y0();
    let (rhs, jvps) = (Cell::new(0u64), Cell::new(0u64));
    let mut problem = OdeBuilder::<M>::new()
        .rtol(rtol)
        .atol([atol])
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
    // Its default budget (5000 steps) ends the tight Van der Pol runs; ours
    // is larger, so give both room.
    problem.ode_options.max_number_timesteps = 1_000_000;
    let (ys, ts) = match which {
        Peer::TrBdf2 => {
            let mut s = problem.tr_bdf2::<Ls>().expect("diffsol tr_bdf2");
            let r = s.solve(t1).expect("diffsol tr_bdf2 runs");
            (r.0, r.1)
        }
        Peer::Esdirk34 => {
            let mut s = problem.esdirk34::<Ls>().expect("diffsol esdirk34");
            let r = s.solve(t1).expect("diffsol esdirk34 runs");
            (r.0, r.1)
        }
        Peer::Bdf => {
            let mut s = problem.bdf::<Ls>().expect("diffsol bdf");
            let r = s.solve(t1).expect("diffsol bdf runs");
            (r.0, r.1)
        }
    };
    let last = ys.ncols() - 1;
    Run {
        y: (0..n).map(|i| ys[(i, last)]).collect(),
        rhs: rhs.get(),
        jac: jvps.get(),
        steps: ts.len(),
    }
}

fn rel_err(y: &[f64], r: &[f64]) -> f64 {
    let scale = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    y.iter()
        .zip(r)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

fn run(c: &mut Criterion, name: &str, p: &'static dyn Problem, t1: f64, reference: &[f64]) {
    let n = p.dim();
    let mut trbdf2 = TrBdf2::new(n);
    let mut esdirk = Dirk::esdirk(n);
    let peers = [
        ("tr_bdf2", Peer::TrBdf2),
        ("esdirk34", Peer::Esdirk34),
        ("bdf", Peer::Bdf),
    ];
    for rtol in TOLS {
        let line = |who: &str, r: &Run| {
            println!(
                "TABLE {name:<12} rtol {rtol:>7.0e} {who:<22} err {:>9.2e} rhs {:>7} jac {:>5} steps {:>6}",
                rel_err(&r.y, reference),
                r.rhs,
                r.jac,
                r.steps
            )
        };
        line("ours trbdf2", &ours(&mut trbdf2, p, t1, rtol));
        line("ours esdirk", &ours(&mut esdirk, p, t1, rtol));
        for (id, which) in peers {
            // diffsol's Jacobian work is J·v products (one per colour).
            line(
                &format!("diffsol {id} (J·v)"),
                &peer(which, p, t1, rtol, 1e-4 * rtol),
            );
        }
    }
    let mut g = c.benchmark_group(name);
    for rtol in TOLS {
        g.bench_function(format!("trbdf2/ours/{rtol:e}"), |b| {
            b.iter(|| ours(&mut trbdf2, black_box(p), t1, rtol).y)
        });
        g.bench_function(format!("esdirk/ours/{rtol:e}"), |b| {
            b.iter(|| ours(&mut esdirk, black_box(p), t1, rtol).y)
        });
        for (id, which) in peers {
            g.bench_function(format!("{id}/diffsol/{rtol:e}"), |b| {
                b.iter(|| peer(which, black_box(p), t1, rtol, 1e-4 * rtol).y)
            });
        }
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    static ROBERTSON: Robertson = Robertson;
    // Hairer & Wanner, Solving ODEs II, §IV.10, at t = 40.
    let reference = [0.7158270687, 9.185534765e-6, 0.2841637457];
    run(c, "robertson", &ROBERTSON, 40.0, &reference);

    let vdp: &'static VanDerPol = Box::leak(Box::new(VanDerPol::new(1000.0)));
    let t1 = 2000.0;
    let reference = peer(Peer::Bdf, vdp, t1, 1e-12, 1e-12).y;
    run(c, "van_der_pol_stiff", vdp, t1, &reference);
}

criterion_group! {
    name = stiff;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    targets = benches
}
criterion_main!(stiff);
