//! Adaptive and fixed-step solves against the `ode_solvers` crate, side by
//! side in one criterion run: our `dopri5` vs its `Dopri5` over tolerances
//! 1e-3 … 1e-10, and our `rk4` vs its fixed-step `Rk4`, on Van der Pol
//! (μ = 1, [0, 8]), Lorenz ([0, 2]) and Kepler (e = 0.5, one orbit).
//!
//! Both sides evaluate the very same right-hand side (the `ode::problems`
//! types; the peer sees them through a thin `System` adapter over nalgebra's
//! stack vectors). Before timing, a table of achieved error (max-norm at t1,
//! against the exact Kepler solution or a DOP853 reference at 1e-14 from
//! the peer crate) and RHS evaluations is printed; the times are criterion's.
//! Cases are named `problem/method/side/tolerance-or-steps`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ode::adaptive::{EmbeddedRk, Tolerances};
use ode::problems::{Kepler, Lorenz, Problem, VanDerPol};
use ode::solve::{Output, SolveOptions, solve_adaptive, solve_fixed};
use ode::{ExplicitRk, OdeSystem};
use ode_solvers::{Dop853, Dopri5, OutputType, Rk4, SVector, System};

/// The peer's view of one of our problems.
struct Peer<'a, P, const N: usize>(&'a P);

impl<P: OdeSystem, const N: usize> System<f64, SVector<f64, N>> for Peer<'_, P, N> {
    fn system(&self, t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>) {
        self.0.rhs(t, y.as_slice(), dy.as_mut_slice());
    }
}

struct Case<P> {
    name: &'static str,
    p: P,
    t1: f64,
    reference: Vec<f64>,
}

fn peer_dopri5<P: OdeSystem, const N: usize>(
    p: &P,
    t1: f64,
    y0: &[f64],
    tol: f64,
) -> (Vec<f64>, u64) {
    let mut s = Dopri5::new(
        Peer::<P, N>(p),
        0.0,
        t1,
        t1,
        SVector::<f64, N>::from_column_slice(y0),
        tol,
        tol,
    );
    s.set_output(OutputType::Sparse);
    let st = s.integrate().expect("peer dopri5 runs");
    debug_assert!((s.x_out().last().copied().unwrap_or(0.0) - t1).abs() < 1e-12);
    (
        s.y_out().last().expect("output at t1").as_slice().to_vec(),
        st.num_eval as u64,
    )
}

fn peer_rk4<P: OdeSystem, const N: usize>(
    p: &P,
    t1: f64,
    y0: &[f64],
    steps: usize,
) -> (Vec<f64>, u64) {
    let mut s = Rk4::new(
        Peer::<P, N>(p),
        0.0,
        SVector::<f64, N>::from_column_slice(y0),
        t1,
        t1 / steps as f64,
    );
    let st = s.integrate().expect("peer rk4 runs");
    (
        s.y_out().last().expect("output at t1").as_slice().to_vec(),
        st.num_eval as u64,
    )
}

fn ours_dopri5<P: OdeSystem>(
    m: &mut EmbeddedRk,
    p: &P,
    t1: f64,
    y0: &[f64],
    tol: f64,
) -> (Vec<f64>, u64) {
    let tol = Tolerances::new(tol, tol, y0.len()).expect("valid tolerances");
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    let s = solve_adaptive(m, p, 0.0, t1, y0, &tol, &opts).expect("our dopri5 runs");
    (s.y_end, s.stats.work.rhs_evals)
}

fn ours_rk4<P: OdeSystem>(
    m: &mut ExplicitRk,
    p: &P,
    t1: f64,
    y0: &[f64],
    steps: usize,
) -> (Vec<f64>, u64) {
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    let s = solve_fixed(m, p, 0.0, t1, t1 / steps as f64, y0, &opts).expect("our rk4 runs");
    (s.y_end, s.stats.work.rhs_evals)
}

fn err(y: &[f64], r: &[f64]) -> f64 {
    y.iter()
        .zip(r)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

const TOLS: [f64; 4] = [1e-3, 1e-6, 1e-8, 1e-10];
const STEPS: [usize; 2] = [256, 2048];

fn run<P: Problem, const N: usize>(c: &mut Criterion, case: &Case<P>) {
    let (p, t1, y0) = (&case.p, case.t1, case.p.y0());
    let mut ours = EmbeddedRk::dopri5(N);
    let mut rk4 = ExplicitRk::rk4(N);
    for tol in TOLS {
        let (yo, eo) = ours_dopri5(&mut ours, p, t1, &y0, tol);
        let (yp, ep) = peer_dopri5::<P, N>(p, t1, &y0, tol);
        println!(
            "TABLE {:<12} dopri5 tol {tol:>7.0e}  ours err {:>9.2e} rhs {:>6}  ode_solvers err {:>9.2e} rhs {:>6}",
            case.name,
            err(&yo, &case.reference),
            eo,
            err(&yp, &case.reference),
            ep
        );
    }
    for steps in STEPS {
        let (yo, eo) = ours_rk4(&mut rk4, p, t1, &y0, steps);
        let (yp, ep) = peer_rk4::<P, N>(p, t1, &y0, steps);
        println!(
            "TABLE {:<12} rk4 steps {steps:>5}  ours err {:>9.2e} rhs {:>6}  ode_solvers err {:>9.2e} rhs {:>6}",
            case.name,
            err(&yo, &case.reference),
            eo,
            err(&yp, &case.reference),
            ep
        );
    }
    let mut g = c.benchmark_group(case.name);
    for tol in TOLS {
        g.bench_function(format!("dopri5/ours/{tol:e}"), |b| {
            b.iter(|| ours_dopri5(&mut ours, black_box(p), t1, black_box(&y0), tol))
        });
        g.bench_function(format!("dopri5/ode_solvers/{tol:e}"), |b| {
            b.iter(|| peer_dopri5::<P, N>(black_box(p), t1, black_box(&y0), tol))
        });
    }
    for steps in STEPS {
        g.bench_function(format!("rk4/ours/{steps}"), |b| {
            b.iter(|| ours_rk4(&mut rk4, black_box(p), t1, black_box(&y0), steps))
        });
        g.bench_function(format!("rk4/ode_solvers/{steps}"), |b| {
            b.iter(|| peer_rk4::<P, N>(black_box(p), t1, black_box(&y0), steps))
        });
    }
    g.finish();
}

/// A DOP853 reference at rtol = atol = 1e-14 from the peer crate.
fn reference<P: OdeSystem, const N: usize>(p: &P, t1: f64, y0: &[f64]) -> Vec<f64> {
    let mut s = Dop853::new(
        Peer::<P, N>(p),
        0.0,
        t1,
        t1,
        SVector::<f64, N>::from_column_slice(y0),
        1e-14,
        1e-14,
    );
    s.set_output(OutputType::Sparse);
    s.integrate().expect("reference solve");
    s.y_out().last().expect("output at t1").as_slice().to_vec()
}

fn benches(c: &mut Criterion) {
    let vdp = VanDerPol::new(1.0);
    let r = reference::<_, 2>(&vdp, 8.0, &vdp.y0());
    run::<_, 2>(
        c,
        &Case {
            name: "van_der_pol",
            p: vdp,
            t1: 8.0,
            reference: r,
        },
    );
    let lorenz = Lorenz::standard();
    let r = reference::<_, 3>(&lorenz, 2.0, &lorenz.y0());
    run::<_, 3>(
        c,
        &Case {
            name: "lorenz",
            p: lorenz,
            t1: 2.0,
            reference: r,
        },
    );
    let kepler = Kepler::new(0.5);
    let t1 = 2.0 * std::f64::consts::PI;
    let mut r = vec![0.0; 4];
    assert!(kepler.exact(t1, &mut r));
    run::<_, 4>(
        c,
        &Case {
            name: "kepler",
            p: kepler,
            t1,
            reference: r,
        },
    );
}

criterion_group! {
    name = adaptive;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(700));
    targets = benches
}
criterion_main!(adaptive);
