//! The explicit steppers on y' = Ay, A = tridiag(1, −2, 1) applied
//! matrix-free (`Heat1d::with_coefficient(n, 1)`), at n = 2 and n = 10⁶,
//! beside the strongest hand-written loops, per step and through the
//! documented entry point `ode::solve`.
//!
//! Floors ("hand loops", the method typed out for this one stencil):
//! - `fused`: each stage evaluates the stencil and writes the next stage's
//!   argument (and, for RK4, its derivative) in the same pass, and the last
//!   stage writes yₙ₊₁, into a second buffer that is swapped with y; forward
//!   Euler is one pass y_new = y + Δt·Ay. This is the memory-traffic floor of
//!   a stepper that sees f only through the system.
//! - `vector`: the same methods written with a separate pass per vector
//!   operation (f into k, then y += Δt·k), the way a loop over vector
//!   operations is written.
//! - `checked` (forward Euler): the fused pass that also tells whether
//!   every value it wrote is finite, which a stepper must know before it
//!   returns a state as `Ok`; the ratio checked / fused is the price of
//!   that test alone (the fused floor has none).
//!
//! The fused and checked floors run under `pulp`'s run-time dispatch, so
//! they are compiled for the CPU's widest vectors (AVX2 here), as
//! `Heat1d`'s own fused update is: the strongest loops this machine runs.
//! At n = 10⁶ the two 8 MB states stay in the 32 MB L3: an SSE2 pass there
//! is bound by arithmetic (the finiteness test cost 1.36× the unchecked
//! pass), an AVX2 pass is closer to the cache's bandwidth (the test cost
//! 0.99–1.13× in three runs). Below 64 values the floors skip the
//! dispatch, which would cost more than the loop.
//!
//! Sides: `step` (`Stepper::step`, in place), `step_into` (out of place,
//! the path `ode::solve` takes, which lets a chain tableau use the system's
//! fused `rhs_axpy`) and, at n = 10⁶, `solve` (`ode::solve` with
//! `Scheme::fixed` over 20 steps, against 20 steps of the fused loop with
//! its states and work buffers allocated in the timed closure like the
//! solve's).
//!
//! Δt = 0.1 keeps z = λΔt ∈ (−0.4, 0) for every eigenvalue, inside every
//! method's stability interval. At n = 2 each iteration steps a fresh copy
//! of y₀ (copied outside the timing) so repeated steps cannot decay the
//! state into subnormals; at n = 10⁶ the slowest mode decays by 1 − 10⁻¹²
//! per step, so stepping in place leaves y essentially y₀.
//!
//! The ratios (medians of criterion's samples) are printed at the end.
//! Run one method with `cargo bench --bench explicit -- rk4`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group};
use ode::problems::{Heat1d, Problem};
use ode::{ExplicitRk, Ivp, OdeSystem, Output, Scheme, SolveOptions, SspRk2, SspRk3, Stepper};

const DT: f64 = 0.1;
const BIG: usize = 1_000_000;
const SOLVE_STEPS: usize = 20;
const SAMPLE_SIZE: usize = 10;

thread_local! {
    static SAMPLES: RefCell<BTreeMap<String, Vec<f64>>> = const { RefCell::new(BTreeMap::new()) };
}

type Group<'a> = criterion::BenchmarkGroup<'a, criterion::measurement::WallTime>;

/// Benchmark `f` (with per-iteration setup `setup`, untimed) as `group/id`,
/// keeping the per-iteration time of every sample.
fn timed<I, T>(
    g: &mut Group<'_>,
    group: &str,
    id: String,
    mut setup: impl FnMut() -> I,
    mut f: impl FnMut(&mut I) -> T,
) {
    let key = format!("{group}/{id}");
    g.bench_function(&id, |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            for _ in 0..iters {
                let mut input = setup();
                let start = Instant::now();
                black_box(f(&mut input));
                total += start.elapsed();
            }
            SAMPLES.with(|s| {
                s.borrow_mut()
                    .entry(key.clone())
                    .or_default()
                    .push(total.as_secs_f64() / iters as f64)
            });
            total
        })
    });
}

/// f(y)ᵢ of `Heat1d::with_coefficient(n, 1)` (stencil weight 1).
#[inline(always)]
fn lap(y: &[f64], i: usize, n: usize) -> f64 {
    let left = if i > 0 { y[i - 1] } else { 0.0 };
    let right = if i + 1 < n { y[i + 1] } else { 0.0 };
    left - 2.0 * y[i] + right
}

/// `out[i] = base[i] + a·(Ay)ᵢ` (and `k[i] = (Ay)ᵢ`), one pass, with the
/// boundary rows peeled so the interior loop vectorises.
#[inline(always)]
fn fused_pass(y: &[f64], base: &[f64], a: f64, out: &mut [f64], mut k: Option<&mut [f64]>) {
    let n = y.len();
    for i in [0, n - 1] {
        let f = lap(y, i, n);
        if let Some(k) = k.as_deref_mut() {
            k[i] = f;
        }
        out[i] = base[i] + a * f;
    }
    let inner = y.windows(3).zip(&base[1..n - 1]);
    match k {
        Some(k) => {
            for ((w, b), (o, ki)) in inner.zip(out[1..n - 1].iter_mut().zip(&mut k[1..n - 1])) {
                let f = w[0] - 2.0 * w[1] + w[2];
                *ki = f;
                *o = b + a * f;
            }
        }
        None => {
            for ((w, b), o) in inner.zip(&mut out[1..n - 1]) {
                *o = b + a * (w[0] - 2.0 * w[1] + w[2]);
            }
        }
    }
}

/// Workspace of the hand-written loops.
struct Hand {
    k: [Vec<f64>; 4],
    s: [Vec<f64>; 2],
}

impl Hand {
    fn new(n: usize) -> Self {
        Hand {
            k: std::array::from_fn(|_| vec![0.0; n]),
            s: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// Only the buffers method `id`'s fused floor uses, as a program
    /// written for that method would allocate: none for forward Euler,
    /// k₁…k₃ and two stage arguments for RK4.
    fn for_method(id: &str, n: usize) -> Self {
        let (ks, ss) = match id {
            "forward_euler" => (0, 0),
            "ssp_rk2" => (0, 1),
            "ssp_rk3" => (0, 2),
            _ => (3, 2),
        };
        Hand {
            k: std::array::from_fn(|i| vec![0.0; if i < ks { n } else { 0 }]),
            s: std::array::from_fn(|i| vec![0.0; if i < ss { n } else { 0 }]),
        }
    }

    // ---- fused loops: y → y_new ----

    #[inline(always)]
    fn fused_forward_euler(&mut self, y: &[f64], dt: f64, y_new: &mut [f64]) {
        // One input stream: the centre of each window is yᵢ itself.
        let n = y.len();
        for i in [0, n - 1] {
            y_new[i] = y[i] + dt * lap(y, i, n);
        }
        for (w, o) in y.windows(3).zip(&mut y_new[1..n - 1]) {
            *o = w[1] + dt * (w[0] - 2.0 * w[1] + w[2]);
        }
    }

    /// The fused forward Euler pass that also answers whether y_new is
    /// finite (OR of the bits of v − v, +0 iff v is finite): the floor of
    /// a stepper that must report a non-finite state rather than return it.
    #[inline(always)]
    fn checked_forward_euler(&mut self, y: &[f64], dt: f64, y_new: &mut [f64]) -> bool {
        let n = y.len();
        for i in [0, n - 1] {
            y_new[i] = y[i] + dt * lap(y, i, n);
        }
        #[allow(clippy::eq_op)]
        let bits = |v: f64| (v - v).to_bits();
        let mut nonfinite = bits(y_new[0]) | bits(y_new[n - 1]);
        for (w, o) in y.windows(3).zip(&mut y_new[1..n - 1]) {
            let v = w[1] + dt * (w[0] - 2.0 * w[1] + w[2]);
            *o = v;
            nonfinite |= bits(v);
        }
        nonfinite == 0
    }

    /// ỹ₁ = y + Δt Ay, then y_new = ½y + ½(ỹ₁ + Δt Aỹ₁) in one pass.
    #[inline(always)]
    fn fused_ssp_rk2(&mut self, y: &[f64], dt: f64, y_new: &mut [f64]) {
        let y1 = &mut self.s[0];
        fused_pass(y, y, dt, y1, None);
        let n = y.len();
        for i in 0..n {
            y_new[i] = 0.5 * y[i] + 0.5 * (y1[i] + dt * lap(y1, i, n));
        }
    }

    /// ỹ₁ = y + Δt Ay; y½ = ¾y + ¼(ỹ₁ + Δt Aỹ₁); y_new = ⅓y + ⅔(y½ + Δt Ay½).
    #[inline(always)]
    fn fused_ssp_rk3(&mut self, y: &[f64], dt: f64, y_new: &mut [f64]) {
        let [y1, yh] = &mut self.s;
        fused_pass(y, y, dt, y1, None);
        let n = y.len();
        for i in 0..n {
            yh[i] = 0.75 * y[i] + 0.25 * (y1[i] + dt * lap(y1, i, n));
        }
        for i in 0..n {
            y_new[i] = y[i] / 3.0 + 2.0 / 3.0 * (yh[i] + dt * lap(yh, i, n));
        }
    }

    /// RK4 with each stage's argument written in the pass that evaluates
    /// the previous stage, and k₄ folded into the final sum.
    #[inline(always)]
    fn fused_rk4(&mut self, y: &[f64], dt: f64, y_new: &mut [f64]) {
        let [k1, k2, k3, _] = &mut self.k;
        let [s, s2] = &mut self.s;
        let h2 = 0.5 * dt;
        fused_pass(y, y, h2, s, Some(k1));
        fused_pass(s, y, h2, s2, Some(k2));
        fused_pass(s2, y, dt, s, Some(k3));
        let n = y.len();
        let h6 = dt / 6.0;
        for i in 0..n {
            y_new[i] = y[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + lap(s, i, n));
        }
    }

    // ---- vector-operation loops: in place ----

    fn vector_forward_euler(&mut self, sys: &Heat1d, y: &mut [f64]) {
        let k = &mut self.k[0];
        sys.rhs(0.0, y, k);
        for (yi, ki) in y.iter_mut().zip(k.iter()) {
            *yi += DT * ki;
        }
    }

    fn vector_rk4(&mut self, sys: &Heat1d, y: &mut [f64]) {
        let [k1, k2, k3, k4] = &mut self.k;
        let s = &mut self.s[0];
        let h2 = 0.5 * DT;
        sys.rhs(0.0, y, k1);
        for ((si, yi), ki) in s.iter_mut().zip(y.iter()).zip(k1.iter()) {
            *si = yi + h2 * ki;
        }
        sys.rhs(h2, s, k2);
        for ((si, yi), ki) in s.iter_mut().zip(y.iter()).zip(k2.iter()) {
            *si = yi + h2 * ki;
        }
        sys.rhs(h2, s, k3);
        for ((si, yi), ki) in s.iter_mut().zip(y.iter()).zip(k3.iter()) {
            *si = yi + DT * ki;
        }
        sys.rhs(DT, s, k4);
        let h6 = DT / 6.0;
        for (i, yi) in y.iter_mut().enumerate() {
            *yi += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

/// Which floor a [`Floor`] runs.
#[derive(Clone, Copy)]
enum Pass {
    ForwardEuler,
    CheckedForwardEuler,
    SspRk2,
    SspRk3,
    Rk4,
}

/// One floor step as a `pulp` operation: `with_simd` is compiled with the
/// dispatched CPU features and the floor's body is inlined into it (a
/// small closure was not: its call shim stayed a baseline function).
struct Floor<'a> {
    hand: &'a mut Hand,
    pass: Pass,
    y: &'a [f64],
    dt: f64,
    y_new: &'a mut [f64],
}

impl pulp::WithSimd for Floor<'_> {
    type Output = bool;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> bool {
        let Floor {
            hand,
            pass,
            y,
            dt,
            y_new,
        } = self;
        match pass {
            Pass::ForwardEuler => hand.fused_forward_euler(y, dt, y_new),
            Pass::CheckedForwardEuler => return hand.checked_forward_euler(y, dt, y_new),
            Pass::SspRk2 => hand.fused_ssp_rk2(y, dt, y_new),
            Pass::SspRk3 => hand.fused_ssp_rk3(y, dt, y_new),
            Pass::Rk4 => hand.fused_rk4(y, dt, y_new),
        }
        true
    }
}

impl Hand {
    /// One step of floor `pass` (the answer is `checked_forward_euler`'s;
    /// the others give `true`).
    fn run(&mut self, pass: Pass, y: &[f64], dt: f64, y_new: &mut [f64]) -> bool {
        let floor = Floor {
            hand: self,
            pass,
            y,
            dt,
            y_new,
        };
        // At n = 2 the dispatch itself would be most of the floor's time.
        if y.len() < 64 {
            return pulp::WithSimd::with_simd(floor, pulp::Scalar);
        }
        pulp::Arch::new().dispatch(floor)
    }
}

/// The methods and their fused floors.
const FUSED: [(&str, Pass); 4] = [
    ("forward_euler", Pass::ForwardEuler),
    ("ssp_rk2", Pass::SspRk2),
    ("ssp_rk3", Pass::SspRk3),
    ("rk4", Pass::Rk4),
];

/// Per-step cost at dimension n of every method, four ways.
fn per_step(g: &mut Group<'_>, group: &str, n: usize) {
    for (id, fused) in FUSED {
        match id {
            "forward_euler" => one_method(g, group, n, id, || ExplicitRk::forward_euler(n), fused),
            "ssp_rk2" => one_method(g, group, n, id, || SspRk2::new(n), fused),
            "ssp_rk3" => one_method(g, group, n, id, || SspRk3::new(n), fused),
            _ => one_method(g, group, n, id, || ExplicitRk::rk4(n), fused),
        }
    }
}

/// One stepper (its concrete type, as a solve compiles it) against its
/// fused floor and, for forward Euler and RK4, the vector-op loop.
fn one_method<St: Stepper<Heat1d>>(
    g: &mut Group<'_>,
    group: &str,
    n: usize,
    id: &str,
    make: impl Fn() -> St,
    fused: Pass,
) {
    let sys = Heat1d::with_coefficient(n, 1.0);
    let y0 = sys.y0();
    // One stepper per side, reused across iterations like a solve would.
    let (mut st, mut st2) = (make(), make());
    let mut hand = Hand::new(n);
    let small = n <= 1000;
    let fresh = |y: &mut Vec<f64>| {
        if small {
            y.copy_from_slice(&y0)
        }
    };
    // The fused stepper path and the fused floor compute the same step.
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    st2.step_into(&sys, 0.0, DT, &y0, &mut a).unwrap();
    hand.run(fused, &y0, DT, &mut b);
    let diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(
        diff < 1e-12,
        "{id}: stepper and hand loop differ by {diff:e}"
    );
    let mut y = y0.clone();
    timed(
        g,
        group,
        format!("{id}/step/{n}"),
        || (),
        |_| {
            fresh(&mut y);
            st.step(black_box(&sys), 0.0, black_box(DT), &mut y)
                .expect("stable step")
        },
    );
    let mut bufs = (y0.clone(), vec![0.0; n]);
    timed(
        g,
        group,
        format!("{id}/step_into/{n}"),
        || (),
        |_| {
            fresh(&mut bufs.0);
            let r = st2.step_into(black_box(&sys), 0.0, black_box(DT), &bufs.0, &mut bufs.1);
            std::mem::swap(&mut bufs.0, &mut bufs.1);
            r.expect("stable step")
        },
    );
    let mut hb = (y0.clone(), vec![0.0; n]);
    timed(
        g,
        group,
        format!("{id}/fused_hand/{n}"),
        || (),
        |_| {
            fresh(&mut hb.0);
            hand.run(fused, black_box(&hb.0), black_box(DT), &mut hb.1);
            std::mem::swap(&mut hb.0, &mut hb.1);
        },
    );
    if id == "forward_euler" {
        let mut hc = (y0.clone(), vec![0.0; n]);
        timed(
            g,
            group,
            format!("{id}/checked_hand/{n}"),
            || (),
            |_| {
                fresh(&mut hc.0);
                let ok = hand.run(
                    Pass::CheckedForwardEuler,
                    black_box(&hc.0),
                    black_box(DT),
                    &mut hc.1,
                );
                std::mem::swap(&mut hc.0, &mut hc.1);
                ok
            },
        );
    }
    if id == "forward_euler" || id == "rk4" {
        let mut yv = y0.clone();
        timed(
            g,
            group,
            format!("{id}/vector_hand/{n}"),
            || (),
            |_| {
                fresh(&mut yv);
                if id == "rk4" {
                    hand.vector_rk4(black_box(&sys), &mut yv)
                } else {
                    hand.vector_forward_euler(black_box(&sys), &mut yv)
                }
            },
        );
    }
}

/// 20 steps at n = 10⁶ through `ode::solve` against 20 steps of the fused
/// loop, which allocates per run its two state buffers and the buffers
/// its method needs, as the solve allocates its states and workspace.
fn through_solve(g: &mut Group<'_>, group: &str) {
    let sys = Heat1d::with_coefficient(BIG, 1.0);
    let y0 = sys.y0();
    let t1 = SOLVE_STEPS as f64 * DT;
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    for (id, fused) in FUSED {
        let sol = ode::solve(
            &Ivp::new(&sys, (0.0, t1), &y0),
            id,
            Scheme::fixed(DT),
            &opts,
        )
        .unwrap();
        assert_eq!(sol.stats.accepted, SOLVE_STEPS as u64);
        timed(
            g,
            group,
            format!("{id}/solve/{SOLVE_STEPS}"),
            || (),
            |_| {
                ode::solve(
                    &Ivp::new(black_box(&sys), (0.0, t1), black_box(&y0)),
                    id,
                    Scheme::fixed(DT),
                    &opts,
                )
                .expect("stable solve")
                .y_end[0]
            },
        );
        timed(
            g,
            group,
            format!("{id}/fused_hand/{SOLVE_STEPS}"),
            || (),
            |_| {
                // The whole program's memory, allocated per run as the
                // solve allocates its states and its stepper's workspace.
                let mut hand = Hand::for_method(id, BIG);
                let mut y = y0.clone();
                let mut y_new = vec![0.0; BIG];
                for _ in 0..SOLVE_STEPS {
                    hand.run(fused, &y, black_box(DT), &mut y_new);
                    std::mem::swap(&mut y, &mut y_new);
                }
                y[0]
            },
        );
    }
}

fn explicit(c: &mut Criterion) {
    for n in [2, BIG] {
        let group = format!("explicit_{n}");
        let mut g = c.benchmark_group(&group);
        g.sample_size(SAMPLE_SIZE);
        per_step(&mut g, &group, n);
        g.finish();
    }
    let group = "explicit_solve".to_string();
    let mut g = c.benchmark_group(&group);
    g.sample_size(SAMPLE_SIZE);
    through_solve(&mut g, &group);
    g.finish();
}

fn median(v: &[f64]) -> f64 {
    let mut m: Vec<f64> = v[v.len().saturating_sub(SAMPLE_SIZE)..].to_vec();
    m.sort_by(f64::total_cmp);
    m[m.len() / 2]
}

fn summary() {
    let samples = SAMPLES.with(|s| s.borrow().clone());
    let get = |k: &str| samples.get(k).map(|v| median(v));
    println!("\nRATIOS stepper / fused hand loop (vector-op loop), medians of criterion's samples");
    for n in [2, BIG] {
        for id in ["forward_euler", "ssp_rk2", "ssp_rk3", "rk4"] {
            let g = format!("explicit_{n}/{id}");
            let Some(fused) = get(&format!("{g}/fused_hand/{n}")) else {
                continue;
            };
            let r = |side: &str| get(&format!("{g}/{side}/{n}")).map(|t| t / fused);
            let vector = get(&format!("{g}/vector_hand/{n}")).map(|t| t / fused);
            let checked = get(&format!("{g}/checked_hand/{n}")).map(|t| t / fused);
            let f = |x: Option<f64>| x.map_or("—".into(), |x| format!("{x:.2}"));
            println!(
                "RATIOS {id:<14} n = {n:<8} step {:>5}  step_into {:>5}  (vector loop / fused {:>5}, checked loop / fused {:>5})",
                f(r("step")),
                f(r("step_into")),
                f(vector),
                f(checked)
            );
        }
    }
    for id in ["forward_euler", "ssp_rk2", "ssp_rk3", "rk4"] {
        let g = format!("explicit_solve/{id}");
        if let (Some(s), Some(h)) = (
            get(&format!("{g}/solve/{SOLVE_STEPS}")),
            get(&format!("{g}/fused_hand/{SOLVE_STEPS}")),
        ) {
            println!(
                "RATIOS {id:<14} ode::solve, {SOLVE_STEPS} steps at n = {BIG}: {:.2} of the fused loop ({:.2} ms per step)",
                s / h,
                1e3 * s / SOLVE_STEPS as f64
            );
        }
    }
}

criterion_group!(benches, explicit);

/// glibc's allocator settings for the whole run: freed memory stays in
/// the heap instead of going back to the kernel.
const HEAP_KEPT: &str =
    "glibc.malloc.trim_threshold=4294967296:glibc.malloc.mmap_threshold=1073741824";

fn main() {
    // By default glibc hands a freed block of 8 MB back to the kernel
    // (or not), depending on where the small blocks of the run happen to
    // sit, and the next run then takes ~4,000 fresh page faults (measured
    // by /proc/self/stat: 3,875 per 20-step run on both sides). Which side
    // pays them changed from run to run, and moved the solve / floor ratio
    // between 0.76 and 1.56. With the heap kept, neither side faults after
    // the warm-up and both still pay for their zeroed buffers. The
    // settings are read at start-up, so the bench runs itself again with
    // them.
    if std::env::var("GLIBC_TUNABLES").ok().as_deref() != Some(HEAP_KEPT) {
        let status = std::env::current_exe()
            .and_then(|exe| {
                std::process::Command::new(exe)
                    .args(std::env::args_os().skip(1))
                    .env("GLIBC_TUNABLES", HEAP_KEPT)
                    .status()
            })
            .expect("the bench runs itself with the allocator settings");
        std::process::exit(status.code().unwrap_or(1));
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
