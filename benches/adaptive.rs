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
//! Cases are named `problem/method/side/tolerance-or-steps`, side = `ours`,
//! `hand_loop` (the floor: the same algorithm written out for one fixed
//! dimension) or `ode_solvers`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ode::adaptive::{EmbeddedRk, Tolerances};
use ode::problems::{Kepler, Lorenz, Problem, VanDerPol};
use ode::solve::{Ivp, Output, SolveOptions, solve_adaptive, solve_fixed};
use ode::{Counted, ExplicitRk, OdeSystem};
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
    let s = solve_adaptive(m, &Ivp::new(p, (0.0, t1), y0), &tol, &opts).expect("our dopri5 runs");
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
    let s = solve_fixed(m, &Ivp::new(p, (0.0, t1), y0), t1 / steps as f64, &opts).expect("our rk4 runs");
    (s.y_end, s.stats.work.rhs_evals)
}

/// Dormand–Prince 5(4) coefficients as plain arrays for the hand-written
/// loop, built once outside the timed region (as a hand-written solver
/// would have them as constants).
struct Dp5 {
    a: [[f64; 7]; 7],
    c: [f64; 7],
    d: [f64; 7],
}

impl Dp5 {
    fn new() -> Self {
        let tab = ode::adaptive::dopri5();
        let mut a = [[0.0; 7]; 7];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = tab.a(i, j);
            }
        }
        let c: [f64; 7] = tab.c().try_into().unwrap();
        let (bh, _) = tab.embedded().unwrap();
        let mut d = [0.0; 7];
        for j in 0..7 {
            d[j] = tab.b()[j] - bh[j];
        }
        Dp5 { a, c, d }
    }
}

/// The floor: Dormand–Prince 5(4) written out for one fixed dimension, with
/// the same error norm, PI controller (β = 0.04), FSAL reuse and a given
/// first step, and none of the library's generality (no events, dense
/// output, checks or statistics beyond the evaluation count).
fn hand_dopri5<P: OdeSystem, const N: usize>(
    dp: &Dp5,
    p: &P,
    t1: f64,
    y0: &[f64],
    tol: f64,
    h0: f64,
) -> (Vec<f64>, u64) {
    let (a, c, d) = (&dp.a, &dp.c, &dp.d);
    let mut y = [0.0; N];
    y.copy_from_slice(y0);
    let mut k = [[0.0; N]; 7];
    p.rhs(0.0, &y, &mut k[0]);
    let mut evals = 1;
    let (mut t, mut h, mut err_prev, mut rejected) = (0.0, h0, 1e-4f64, false);
    let alpha = 0.2 - 0.75 * 0.04;
    while t < t1 {
        let last = t + 1.01 * h >= t1;
        if last {
            h = t1 - t;
        }
        let mut yn = y;
        for i in 1..7 {
            let mut acc = y;
            for j in 0..i {
                for m in 0..N {
                    acc[m] += h * a[i][j] * k[j][m];
                }
            }
            p.rhs(t + c[i] * h, &acc, &mut k[i]);
            yn = acc;
        }
        evals += 6;
        let mut s = 0.0;
        for m in 0..N {
            let e: f64 = (0..7).map(|j| d[j] * k[j][m]).sum::<f64>() * h;
            let sc = tol + tol * y[m].abs().max(yn[m].abs());
            s += (e / sc) * (e / sc);
        }
        let err = (s / N as f64).sqrt();
        if err <= 1.0 {
            let mut f = (0.9 * err.max(1e-300).powf(-alpha) * err_prev.powf(0.04)).clamp(0.2, 10.0);
            if rejected {
                f = f.min(1.0);
            }
            err_prev = err.max(1e-4);
            rejected = false;
            t = if last { t1 } else { t + h };
            y = yn;
            k[0] = k[6];
            h *= f;
        } else {
            h *= (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
            rejected = true;
        }
    }
    (y.to_vec(), evals)
}

fn err(y: &[f64], r: &[f64]) -> f64 {
    y.iter()
        .zip(r)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// The first step our solver picks (Hairer's algorithm), handed to the
/// hand-written loop so both take the same step sequence.
fn first_step<P: OdeSystem>(p: &P, t1: f64, y0: &[f64], tol: f64) -> f64 {
    let n = y0.len();
    let tol_ = Tolerances::new(tol, tol, n).unwrap();
    let mut f0 = vec![0.0; n];
    p.rhs(0.0, y0, &mut f0);
    let mut work = vec![0.0; 2 * n];
    ode::adaptive::initial_step(p, 0.0, y0, &f0, 5, &tol_, &mut work).min(t1)
}

/// The floor for RK4: the classical step written out for one dimension.
fn hand_rk4<P: OdeSystem, const N: usize>(
    p: &P,
    t1: f64,
    y0: &[f64],
    steps: usize,
) -> (Vec<f64>, u64) {
    let h = t1 / steps as f64;
    let mut y = [0.0; N];
    y.copy_from_slice(y0);
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    for s in 0..steps {
        let t = s as f64 * h;
        p.rhs(t, &y, &mut k1);
        let mut st = y;
        for m in 0..N {
            st[m] = y[m] + 0.5 * h * k1[m];
        }
        p.rhs(t + 0.5 * h, &st, &mut k2);
        for m in 0..N {
            st[m] = y[m] + 0.5 * h * k2[m];
        }
        p.rhs(t + 0.5 * h, &st, &mut k3);
        for m in 0..N {
            st[m] = y[m] + h * k3[m];
        }
        p.rhs(t + h, &st, &mut k4);
        for m in 0..N {
            y[m] += h / 6.0 * (k1[m] + 2.0 * k2[m] + 2.0 * k3[m] + k4[m]);
        }
    }
    (y.to_vec(), 4 * steps as u64)
}

const TOLS: [f64; 4] = [1e-3, 1e-6, 1e-8, 1e-10];
const STEPS: [usize; 2] = [256, 2048];

fn run<P: Problem, const N: usize>(c: &mut Criterion, case: &Case<P>) {
    let (p, t1, y0) = (&case.p, case.t1, case.p.y0());
    let mut ours = EmbeddedRk::dopri5(N);
    let dp = Dp5::new();
    let mut rk4 = ExplicitRk::rk4(N);
    for tol in TOLS {
        let (yo, eo) = ours_dopri5(&mut ours, p, t1, &y0, tol);
        let (yh, eh) = hand_dopri5::<P, N>(&dp, p, t1, &y0, tol, first_step(p, t1, &y0, tol));
        println!(
            "TABLE {:<12} dopri5 tol {tol:>7.0e}  hand-written loop err {:>9.2e} rhs {:>6}",
            case.name,
            err(&yh, &case.reference),
            eh
        );
        // Both sides' evaluations counted at the system (Counted) rather than
        // trusted from each solver's own statistics; the peer's `num_eval` is
        // printed beside its counted figure.
        let counted = Counted::new(p);
        let (yp, ep_self) = peer_dopri5::<Counted<&P>, N>(&counted, t1, &y0, tol);
        let ep = counted.rhs_evals();
        let counted = Counted::new(p);
        let (_, eo_self) = ours_dopri5(&mut ours, &counted, t1, &y0, tol);
        assert_eq!(
            eo_self,
            counted.rhs_evals(),
            "our statistics count every evaluation"
        );
        println!(
            "TABLE {:<12} dopri5 tol {tol:>7.0e}  ours err {:>9.2e} rhs {:>6}  ode_solvers err {:>9.2e} rhs {:>6} (its num_eval {ep_self})",
            case.name,
            err(&yo, &case.reference),
            eo,
            err(&yp, &case.reference),
            ep
        );
    }
    for steps in STEPS {
        let (yo, eo) = ours_rk4(&mut rk4, p, t1, &y0, steps);
        let (yh, eh) = hand_rk4::<P, N>(p, t1, &y0, steps);
        println!(
            "TABLE {:<12} rk4 steps {steps:>5}  hand-written loop err {:>9.2e} rhs {:>6}",
            case.name,
            err(&yh, &case.reference),
            eh
        );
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
        let h0 = first_step(p, t1, &y0, tol);
        g.bench_function(format!("dopri5/hand_loop/{tol:e}"), |b| {
            b.iter(|| hand_dopri5::<P, N>(&dp, black_box(p), t1, black_box(&y0), tol, h0))
        });
        g.bench_function(format!("dopri5/ode_solvers/{tol:e}"), |b| {
            b.iter(|| peer_dopri5::<P, N>(black_box(p), t1, black_box(&y0), tol))
        });
    }
    for steps in STEPS {
        g.bench_function(format!("rk4/ours/{steps}"), |b| {
            b.iter(|| ours_rk4(&mut rk4, black_box(p), t1, black_box(&y0), steps))
        });
        g.bench_function(format!("rk4/hand_loop/{steps}"), |b| {
            b.iter(|| hand_rk4::<P, N>(black_box(p), t1, black_box(&y0), steps))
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
