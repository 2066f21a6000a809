//! Adaptive and fixed-step solves against the `ode_solvers` crate, side by
//! side in one criterion run, through the entry point users call.
//!
//! Problems: Van der Pol (μ = 1, [0, 8]), Lorenz ([0, 2]), Kepler
//! (e = 0.6, one orbit), the 1-D Brusselator (n = 64, [0, 10]), a chain of
//! 10 unit masses and springs with fixed ends (n = 20, [0, 20]) and
//! y' = −y (n = 1, [0, 2]), at tolerances rtol = atol = 1e-3 … 1e-10, and
//! our `solve` and `generic` sides also at 1e-2 (see `OURS_LOOSE`).
//! Sides, named `problem/method/side/tolerance`:
//! - `solve`: the documented entry point `ode::solve(&Ivp, id, Scheme,
//!   &opts)` (id looked up, stepper built, solved);
//! - `generic`: `solve_adaptive` on a concrete `EmbeddedRk` built in the
//!   timed closure (the layer under `solve`);
//! - `ode_solvers`: the peer's `Dopri5` and `Dop853` (built and run);
//! - `hand_loop` (dopri5 only): the floor, Dormand–Prince 5(4) written out
//!   for one dimension with the same norm, controller and first step.
//!
//! Both sides evaluate the very same right-hand side (the peer sees it
//! through a thin adapter over nalgebra's stack vectors). Errors are
//! max-norm at t1 against independent references: the closed forms
//! (Kepler, the linear chain, y' = −y) or the peer's DOP853 at 1e-14
//! cross-checked against ours at 1e-14 (the discrepancy is printed).
//!
//! After the run the bench prints, from criterion's own samples (median of
//! the per-iteration times of the measured samples), the time ratios at
//! matched error: log time interpolated against log error between
//! tolerance points, geometric mean over the common error range, for our
//! best explicit method (dopri5 or dop853 through `solve`, whichever is
//! faster at that error) against each peer method, and method against
//! method. Run one group with `cargo bench --bench adaptive -- lorenz`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use ode::adaptive::{EmbeddedRk, Tolerances};
use ode::problems::{Brusselator1d, Kepler, LinearScalar, Lorenz, Problem, VanDerPol};
use ode::{Counted, Ivp, OdeSystem, Output, Scheme, SolveOptions, solve, solve_adaptive};
use ode_solvers::{Dop853, Dopri5, OutputType, Rk4, SVector, System};

/// Measured samples of the current run: case name → per-iteration seconds.
type Samples = BTreeMap<String, Vec<f64>>;
thread_local! {
    static SAMPLES: RefCell<Samples> = const { RefCell::new(BTreeMap::new()) };
    static TABLE: RefCell<Vec<Point>> = const { RefCell::new(Vec::new()) };
}
const SAMPLE_SIZE: usize = 10;

/// One accuracy point: (problem, method, side, tolerance) → error, evals.
#[derive(Clone)]
struct Point {
    problem: &'static str,
    method: &'static str,
    side: &'static str,
    tol: f64,
    err: f64,
}

/// Benchmark `f` as `group/id`, keeping the per-iteration time of each
/// sample under that name.
fn timed<T>(g: &mut Group<'_>, group: &str, id: String, mut f: impl FnMut() -> T) {
    let key = format!("{group}/{id}");
    g.bench_function(&id, |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                black_box(f());
            }
            let el = start.elapsed();
            SAMPLES.with(|s| {
                s.borrow_mut()
                    .entry(key.clone())
                    .or_default()
                    .push(el.as_secs_f64() / iters as f64)
            });
            el
        })
    });
}

type Group<'a> = criterion::BenchmarkGroup<'a, criterion::measurement::WallTime>;

/// The peer's view of one of our problems.
struct Peer<'a, P: ?Sized, const N: usize>(&'a P);

impl<P: OdeSystem + ?Sized, const N: usize> System<f64, SVector<f64, N>> for Peer<'_, P, N> {
    fn system(&self, t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>) {
        self.0.rhs(t, y.as_slice(), dy.as_mut_slice());
    }
}

/// A chain of m unit masses joined by unit springs between two fixed
/// walls: x'' = L x with L = tridiag(1, −2, 1), y = (x, v), n = 2m.
/// Closed form by modes φₖ(i) = sin(ikπ/(m+1)), ωₖ = 2 sin(kπ/(2(m+1))).
struct Chain {
    m: usize,
}

impl OdeSystem for Chain {
    fn dim(&self) -> usize {
        2 * self.m
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let m = self.m;
        let (x, v) = y.split_at(m);
        let (dx, dv) = d.split_at_mut(m);
        dx.copy_from_slice(v);
        if m == 1 {
            dv[0] = -2.0 * x[0];
            return;
        }
        dv[0] = x[1] - 2.0 * x[0];
        for (di, w) in dv[1..m - 1].iter_mut().zip(x.windows(3)) {
            *di = w[0] - 2.0 * w[1] + w[2];
        }
        dv[m - 1] = x[m - 2] - 2.0 * x[m - 1];
    }
}

impl Chain {
    fn mode(&self, k: usize, i: usize) -> f64 {
        ((i + 1) as f64 * k as f64 * std::f64::consts::PI / (self.m + 1) as f64).sin()
    }
    fn omega(&self, k: usize) -> f64 {
        2.0 * (k as f64 * std::f64::consts::PI / (2 * (self.m + 1)) as f64).sin()
    }
    /// Modes 1 and 3 with amplitudes 1 and ½, at rest.
    fn state(&self, t: f64) -> Vec<f64> {
        let m = self.m;
        let mut y = vec![0.0; 2 * m];
        for (k, a) in [(1, 1.0), (3, 0.5)] {
            let w = self.omega(k);
            for i in 0..m {
                y[i] += a * (w * t).cos() * self.mode(k, i);
                y[m + i] -= a * w * (w * t).sin() * self.mode(k, i);
            }
        }
        y
    }
}

/// One problem; generic over the system so every side is compiled for it.
struct Case<'a, P> {
    name: &'static str,
    p: &'a P,
    t1: f64,
    y0: Vec<f64>,
    reference: Vec<f64>,
}

fn err(y: &[f64], r: &[f64]) -> f64 {
    y.iter()
        .zip(r)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

fn opts() -> SolveOptions<'static> {
    SolveOptions {
        output: Output::Final,
        ..Default::default()
    }
}

fn via_solve<S: OdeSystem + ?Sized>(
    p: &S,
    t1: f64,
    y0: &[f64],
    id: &str,
    tol: f64,
) -> (Vec<f64>, u64) {
    let s = solve(
        &Ivp::new(p, (0.0, t1), y0),
        id,
        Scheme::adaptive(tol, tol),
        &opts(),
    )
    .expect("our solve runs");
    (s.y_end, s.stats.work.rhs_evals)
}

fn via_generic<S: OdeSystem + ?Sized>(
    p: &S,
    t1: f64,
    y0: &[f64],
    id: &str,
    tol: f64,
) -> (Vec<f64>, u64) {
    let n = y0.len();
    let mut m = if id == "dopri5" {
        EmbeddedRk::dopri5(n)
    } else {
        EmbeddedRk::dop853(n)
    };
    let tol = Tolerances::new(tol, tol, n).expect("valid tolerances");
    let s =
        solve_adaptive(&mut m, &Ivp::new(p, (0.0, t1), y0), &tol, &opts()).expect("our solve runs");
    (s.y_end, s.stats.work.rhs_evals)
}

fn peer<P: OdeSystem + ?Sized, const N: usize>(
    p: &P,
    t1: f64,
    y0: &[f64],
    eight: bool,
    tol: f64,
) -> (Vec<f64>, u64) {
    let y = SVector::<f64, N>::from_column_slice(y0);
    if eight {
        let mut s = Dop853::new(Peer::<P, N>(p), 0.0, t1, t1, y, tol, tol);
        s.set_output(OutputType::Sparse);
        let st = s.integrate().expect("peer dop853 runs");
        (
            s.y_out().last().expect("output").as_slice().to_vec(),
            st.num_eval as u64,
        )
    } else {
        let mut s = Dopri5::new(Peer::<P, N>(p), 0.0, t1, t1, y, tol, tol);
        s.set_output(OutputType::Sparse);
        let st = s.integrate().expect("peer dopri5 runs");
        (
            s.y_out().last().expect("output").as_slice().to_vec(),
            st.num_eval as u64,
        )
    }
}

/// Dormand–Prince 5(4) coefficients as plain arrays for the hand-written
/// loop, built once outside the timed region.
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

/// The floor: Dormand–Prince 5(4) written out for one fixed dimension,
/// with the same error norm, PI controller (β = 0.04), FSAL reuse and a
/// given first step, and none of the library's generality (no events,
/// dense output, checks or statistics beyond the evaluation count).
fn hand_dopri5<P: OdeSystem + ?Sized, const N: usize>(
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

/// The first step our solver picks (Hairer's algorithm), handed to the
/// hand-written loop so both take the same step sequence.
fn first_step<P: OdeSystem + ?Sized>(p: &P, t1: f64, y0: &[f64], tol: f64) -> f64 {
    let n = y0.len();
    let tol_ = Tolerances::new(tol, tol, n).unwrap();
    let mut f0 = vec![0.0; n];
    p.rhs(0.0, y0, &mut f0);
    let mut work = vec![0.0; 2 * n];
    ode::adaptive::initial_step(p, 0.0, y0, &f0, 5, &tol_, &mut work).min(t1)
}

/// The classical RK4 step written out for one dimension.
fn hand_rk4<P: OdeSystem + ?Sized, const N: usize>(
    p: &P,
    t1: f64,
    y0: &[f64],
    steps: usize,
) -> Vec<f64> {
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
    y.to_vec()
}

const TOLS: [f64; 5] = [1e-3, 1e-5, 1e-7, 1e-9, 1e-10];
/// One looser tolerance for our two sides only. At equal tolerance our
/// pairs land well below the peer's error (dop853 on the chain: 2.7e-4
/// against 2.2e-3 at 1e-3), so without it our dop853 curve stops short of
/// the peer's loosest errors, and there the matched-error ratio would
/// compare the peer's Dop853 with our dopri5 alone. The common error
/// range is still capped by the peer's own curve, so this adds no error
/// level the peer was not measured at.
const OURS_LOOSE: [f64; 1] = [1e-2];

fn record(
    problem: &'static str,
    method: &'static str,
    side: &'static str,
    tol: f64,
    e: f64,
    evals: u64,
) {
    println!(
        "TABLE {problem:<14} {method:<6} {side:<11} tol {tol:>7.0e}  err {e:>9.2e}  rhs {evals:>7}"
    );
    TABLE.with(|t| {
        t.borrow_mut().push(Point {
            problem,
            method,
            side,
            tol,
            err: e,
        })
    });
}

fn run<P: OdeSystem, const N: usize>(c: &mut Criterion, case: &Case<'_, P>) {
    let (p, t1, y0, r) = (case.p, case.t1, &case.y0[..], &case.reference[..]);
    let name = case.name;
    let dp = Dp5::new();
    for tol in OURS_LOOSE.into_iter().chain(TOLS) {
        // The peer and the hand loop only at the shared tolerances.
        let shared = TOLS.contains(&tol);
        for (id, eight) in [("dopri5", false), ("dop853", true)] {
            // Evaluations counted at the system, not trusted from either
            // solver's statistics.
            let counted = Counted::new(p);
            let (y, e) = via_solve(&counted, t1, y0, id, tol);
            assert_eq!(
                e,
                counted.rhs_evals(),
                "our statistics count every evaluation"
            );
            record(name, id, "solve", tol, err(&y, r), e);
            let (y, e) = via_generic(p, t1, y0, id, tol);
            record(name, id, "generic", tol, err(&y, r), e);
            if shared {
                let counted = Counted::new(p);
                let (y, _) = peer::<_, N>(&counted, t1, y0, eight, tol);
                record(
                    name,
                    id,
                    "ode_solvers",
                    tol,
                    err(&y, r),
                    counted.rhs_evals(),
                );
            }
        }
        if shared {
            let (y, e) = hand_dopri5::<_, N>(&dp, p, t1, y0, tol, first_step(p, t1, y0, tol));
            record(name, "dopri5", "hand_loop", tol, err(&y, r), e);
        }
    }
    let group = name.to_string();
    let mut g = c.benchmark_group(name);
    g.sample_size(SAMPLE_SIZE);
    for tol in OURS_LOOSE.into_iter().chain(TOLS) {
        let shared = TOLS.contains(&tol);
        for (id, eight) in [("dopri5", false), ("dop853", true)] {
            timed(&mut g, &group, format!("{id}/solve/{tol:e}"), || {
                via_solve(black_box(p), t1, black_box(y0), id, tol)
            });
            timed(&mut g, &group, format!("{id}/generic/{tol:e}"), || {
                via_generic(black_box(p), t1, black_box(y0), id, tol)
            });
            if shared {
                timed(&mut g, &group, format!("{id}/ode_solvers/{tol:e}"), || {
                    peer::<_, N>(black_box(p), t1, black_box(y0), eight, tol)
                });
            }
        }
        if shared {
            let h0 = first_step(p, t1, y0, tol);
            timed(&mut g, &group, format!("dopri5/hand_loop/{tol:e}"), || {
                hand_dopri5::<_, N>(&dp, black_box(p), t1, black_box(y0), tol, h0)
            });
        }
    }
    g.finish();
}

/// Fixed steps through the entry point: `rk4` by `ode::solve` with
/// `Scheme::fixed` against the peer's `Rk4` and the hand-written step.
fn run_rk4<P: OdeSystem, const N: usize>(c: &mut Criterion, case: &Case<'_, P>) {
    let (p, t1, y0) = (case.p, case.t1, &case.y0[..]);
    let group = format!("{}_rk4", case.name);
    let mut g = c.benchmark_group(&group);
    g.sample_size(SAMPLE_SIZE);
    for steps in [256usize, 2048] {
        let dt = t1 / steps as f64;
        let ours = || {
            solve(
                &Ivp::new(p, (0.0, t1), y0),
                "rk4",
                Scheme::fixed(dt),
                &opts(),
            )
            .expect("rk4 runs")
            .y_end
        };
        let hand = hand_rk4::<_, N>(p, t1, y0, steps);
        let e = err(&ours(), &hand);
        println!(
            "TABLE {:<14} rk4 steps {steps}: |ours − hand loop| = {e:.1e}",
            case.name
        );
        timed(&mut g, &group, format!("rk4/solve/{steps}"), || {
            solve(
                &Ivp::new(black_box(p), (0.0, t1), black_box(y0)),
                "rk4",
                Scheme::fixed(dt),
                &opts(),
            )
            .expect("rk4 runs")
            .y_end
        });
        timed(&mut g, &group, format!("rk4/hand_loop/{steps}"), || {
            hand_rk4::<_, N>(black_box(p), t1, black_box(y0), steps)
        });
        timed(&mut g, &group, format!("rk4/ode_solvers/{steps}"), || {
            let mut s = Rk4::new(
                Peer::<_, N>(black_box(p)),
                0.0,
                SVector::<f64, N>::from_column_slice(y0),
                t1,
                dt,
            );
            s.integrate().expect("peer rk4 runs");
            s.y_out().last().expect("output")[0]
        });
    }
    g.finish();
}

/// A reference at 1e-14 from the peer's DOP853, cross-checked against our
/// dop853 at 1e-14 (two independent implementations).
fn reference<P: OdeSystem, const N: usize>(name: &str, p: &P, t1: f64, y0: &[f64]) -> Vec<f64> {
    let (r, _) = peer::<_, N>(p, t1, y0, true, 1e-14);
    let (o, _) = via_solve(p, t1, y0, "dop853", 1e-14);
    println!(
        "REFERENCE {name}: |ode_solvers − ours| at 1e-14 = {:.1e}",
        err(&r, &o)
    );
    r
}

/// One bench group, registered on the shared criterion instance.
type BenchCase<'a> = Box<dyn Fn(&mut Criterion) + 'a>;

fn benches(c: &mut Criterion) {
    let vdp = VanDerPol::new(1.0);
    let lorenz = Lorenz::standard();
    let kepler = Kepler::new(0.6);
    let bruss = Brusselator1d::new(32);
    let chain = Chain { m: 10 };
    let decay = LinearScalar::new(-1.0);
    let orbit = 2.0 * std::f64::consts::PI;
    let mut kep_ref = vec![0.0; 4];
    assert!(kepler.exact(orbit, &mut kep_ref));
    let cases: Vec<BenchCase<'_>> = vec![
        Box::new(|c| {
            let case = Case {
                name: "van_der_pol",
                p: &vdp,
                t1: 8.0,
                y0: vdp.y0(),
                reference: reference::<_, 2>("van_der_pol", &vdp, 8.0, &vdp.y0()),
            };
            run::<_, 2>(c, &case);
            run_rk4::<_, 2>(c, &case);
        }),
        Box::new(|c| {
            let case = Case {
                name: "lorenz",
                p: &lorenz,
                t1: 2.0,
                y0: lorenz.y0(),
                reference: reference::<_, 3>("lorenz", &lorenz, 2.0, &lorenz.y0()),
            };
            run::<_, 3>(c, &case);
            run_rk4::<_, 3>(c, &case);
        }),
        Box::new(|c| {
            let case = Case {
                name: "kepler",
                p: &kepler,
                t1: orbit,
                y0: kepler.y0(),
                reference: kep_ref.clone(),
            };
            run::<_, 4>(c, &case);
            run_rk4::<_, 4>(c, &case);
        }),
        Box::new(|c| {
            let case = Case {
                name: "brusselator",
                p: &bruss,
                t1: 10.0,
                y0: bruss.y0(),
                reference: reference::<_, 64>("brusselator", &bruss, 10.0, &bruss.y0()),
            };
            run::<_, 64>(c, &case);
        }),
        Box::new(|c| {
            let case = Case {
                name: "chain",
                p: &chain,
                t1: 20.0,
                y0: chain.state(0.0),
                reference: chain.state(20.0),
            };
            run::<_, 20>(c, &case);
        }),
        Box::new(|c| {
            let case = Case {
                name: "decay",
                p: &decay,
                t1: 2.0,
                y0: vec![1.0],
                reference: vec![(-2.0f64).exp()],
            };
            run::<_, 1>(c, &case);
        }),
    ];
    for f in cases {
        f(c);
    }
}

/// Median of the measured samples (criterion's warm-up calls come first).
fn median_time(samples: &Samples, id: &str) -> Option<f64> {
    let v = samples.get(id)?;
    let mut m: Vec<f64> = v[v.len().saturating_sub(SAMPLE_SIZE)..].to_vec();
    m.sort_by(f64::total_cmp);
    Some(m[m.len() / 2])
}

/// (log err, log time) of one side of one problem, sorted by error.
fn curve(
    samples: &Samples,
    table: &[Point],
    problem: &str,
    method: &str,
    side: &str,
) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = table
        .iter()
        .filter(|p| p.problem == problem && p.method == method && p.side == side)
        .filter_map(|p| {
            let t = median_time(samples, &format!("{problem}/{method}/{side}/{:e}", p.tol))?;
            (p.err > 0.0).then(|| (p.err.ln(), t.ln()))
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

/// log time at log error `x` by linear interpolation; `None` outside.
fn interp(c: &[(f64, f64)], x: f64) -> Option<f64> {
    let (first, last) = (c.first()?, c.last()?);
    if x < first.0 || x > last.0 {
        return None;
    }
    c.windows(2)
        .find(|w| x >= w[0].0 && x <= w[1].0)
        .map(|w| {
            if w[1].0 == w[0].0 {
                w[0].1.min(w[1].1)
            } else {
                w[0].1 + (w[1].1 - w[0].1) * (x - w[0].0) / (w[1].0 - w[0].0)
            }
        })
        .or(Some(first.1))
}

/// Geometric mean of t_a(e)/t_b(e) over 25 errors spread over the common
/// range, `a` the pointwise best of the given curves.
fn matched_ratio(a: &[Vec<(f64, f64)>], b: &[(f64, f64)]) -> Option<f64> {
    let lo_a = a
        .iter()
        .filter_map(|c| c.first().map(|p| p.0))
        .fold(f64::INFINITY, f64::min);
    let hi_a = a
        .iter()
        .filter_map(|c| c.last().map(|p| p.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let lo = lo_a.max(b.first()?.0);
    let hi = hi_a.min(b.last()?.0);
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let (mut acc, mut k) = (0.0, 0);
    for i in 0..25 {
        let x = lo + (hi - lo) * i as f64 / 24.0;
        let best = a
            .iter()
            .filter_map(|c| interp(c, x))
            .fold(f64::INFINITY, f64::min);
        if let (true, Some(tb)) = (best.is_finite(), interp(b, x)) {
            acc += best - tb;
            k += 1;
        }
    }
    (k > 0).then(|| (acc / k as f64).exp())
}

fn summary() {
    let samples = SAMPLES.with(|s| s.borrow().clone());
    let table = TABLE.with(|t| t.borrow().clone());
    let mut problems: Vec<&str> = table.iter().map(|p| p.problem).collect();
    problems.dedup();
    println!("\nRATIOS time ratio at matched error (geometric mean over the common error range)");
    println!(
        "RATIOS {:<14} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "problem",
        "best/Dopri5",
        "best/Dop853",
        "dp5/Dopri5",
        "853/Dop853",
        "solve/gen",
        "hand/dp5"
    );
    for prob in problems {
        let c = |m: &str, s: &str| curve(&samples, &table, prob, m, s);
        let (d5, d8) = (c("dopri5", "solve"), c("dop853", "solve"));
        let (p5, p8) = (c("dopri5", "ode_solvers"), c("dop853", "ode_solvers"));
        let g8 = c("dop853", "generic");
        let hand = c("dopri5", "hand_loop");
        let f = |r: Option<f64>| r.map_or("—".to_string(), |r| format!("{r:.2}"));
        if d5.is_empty() {
            continue;
        }
        println!(
            "RATIOS {:<14} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
            prob,
            f(matched_ratio(&[d5.clone(), d8.clone()], &p5)),
            f(matched_ratio(&[d5.clone(), d8.clone()], &p8)),
            f(matched_ratio(std::slice::from_ref(&d5), &p5)),
            f(matched_ratio(std::slice::from_ref(&d8), &p8)),
            f(matched_ratio(std::slice::from_ref(&d8), &g8)),
            f(matched_ratio(std::slice::from_ref(&hand), &d5)),
        );
    }
    // Fixed steps: same step count, so the plain time ratio.
    for (key, _) in samples.iter().filter(|(k, _)| k.contains("/rk4/solve/")) {
        let hand = key.replace("/solve/", "/hand_loop/");
        let peer = key.replace("/solve/", "/ode_solvers/");
        if let (Some(o), Some(h), Some(p)) = (
            median_time(&samples, key),
            median_time(&samples, &hand),
            median_time(&samples, &peer),
        ) {
            println!(
                "RATIOS {key:<28} ours/hand {:.2}  ours/ode_solvers {:.2}",
                o / h,
                o / p
            );
        }
    }
}

criterion_group! {
    name = adaptive;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(700));
    targets = benches
}

fn main() {
    adaptive();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
