//! Per-step cost of the explicit steppers on y' = Ay, A = tridiag(1, −2, 1)
//! applied matrix-free (`Heat1d::with_coefficient(n, 1)`), at n = 2 and
//! n = 10⁶, each beside a hand-written loop doing the same arithmetic.
//!
//! The hand-written loop ("floor") is the method typed out for this one
//! case: the same right-hand-side calls on the same system (so the stencil
//! is identical and inlined in both), with each stage's vector update and
//! the final weighted sum fused into a single pass, no dispatch, no checks.
//! The stepper is benchmarked through its generic `Stepper<Heat1d>` impl,
//! i.e. monomorphised as a study with a concrete system would run it.
//!
//! Δt = 0.1 keeps z = λΔt ∈ (−0.4, 0) for every eigenvalue, inside every
//! method's stability interval. At n = 2 each iteration steps a fresh copy
//! of y₀ (`iter_batched_ref`, copy outside the timing) so repeated steps
//! cannot decay the state into subnormal numbers; at n = 10⁶ the state is
//! stepped in place (its mode decays by a factor 1 − 10⁻¹² per step).
//!
//! Run briefly: `cargo bench --bench explicit -- --warm-up-time 1 --measurement-time 3`.
//!
//! Measured 2026-12-12 09:34 UTC on the 2-core machine at load average ≈ 1.2
//! (criterion medians, one run, `--warm-up-time 1 --measurement-time 3`),
//! stepper/hand: at n = 10⁶ forward_euler 1.36/1.29 ms = 1.05, ssp_rk2
//! 3.11/3.10 ms = 1.00, ssp_rk3 4.72/4.85 ms = 0.97, rk4 7.16/7.46 ms = 0.96;
//! at n = 2 forward_euler 15.0/5.2 ns = 2.9, ssp_rk2 12.9/10.6 ns = 1.22,
//! ssp_rk3 21.0/23.8 ns ≈ 0.9 (noisy), rk4 49.5/22.1 ns = 2.24. The rk4 n = 2
//! gap is a store-to-load forwarding stall in the fixed-size kernel (see
//! its doc comment); it was kept because removing it slowed the small
//! adaptive-bench problems, where the RHS inlines.

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ode::problems::{Heat1d, Problem};
use ode::{ExplicitRk, OdeSystem, SspRk2, SspRk3, Stepper};

const DT: f64 = 0.1;
const SIZES: [usize; 2] = [2, 1_000_000];

/// Workspace of the hand-written loops: four stage vectors and a scratch.
struct Hand {
    k: [Vec<f64>; 4],
    s: Vec<f64>,
}

impl Hand {
    fn new(n: usize) -> Self {
        Hand {
            k: std::array::from_fn(|_| vec![0.0; n]),
            s: vec![0.0; n],
        }
    }

    /// yₙ₊₁ = yₙ + Δt f(tₙ, yₙ).
    fn forward_euler(&mut self, sys: &Heat1d, t: f64, dt: f64, y: &mut [f64]) {
        let k = &mut self.k[0];
        sys.rhs(t, y, k);
        for (yi, ki) in y.iter_mut().zip(k.iter()) {
            *yi += dt * ki;
        }
    }

    /// The lecture's SSP RK2: ỹ₁ = y + Δt f(y), y ← ½y + ½(ỹ₁ + Δt f(ỹ₁)).
    fn ssp_rk2(&mut self, sys: &Heat1d, t: f64, dt: f64, y: &mut [f64]) {
        let [f, ..] = &mut self.k;
        let y1 = &mut self.s;
        sys.rhs(t, y, f);
        for ((a, yi), fi) in y1.iter_mut().zip(y.iter()).zip(f.iter()) {
            *a = yi + dt * fi;
        }
        sys.rhs(t + dt, y1, f);
        for ((yi, a), fi) in y.iter_mut().zip(y1.iter()).zip(f.iter()) {
            *yi = 0.5 * *yi + 0.5 * (a + dt * fi);
        }
    }

    /// The lecture's SSP RK3 with the averages fused into the Euler passes.
    fn ssp_rk3(&mut self, sys: &Heat1d, t: f64, dt: f64, y: &mut [f64]) {
        let [f, ..] = &mut self.k;
        let y1 = &mut self.s;
        sys.rhs(t, y, f);
        for ((a, yi), fi) in y1.iter_mut().zip(y.iter()).zip(f.iter()) {
            *a = yi + dt * fi;
        }
        sys.rhs(t + dt, y1, f);
        for ((a, yi), fi) in y1.iter_mut().zip(y.iter()).zip(f.iter()) {
            *a = 0.75 * yi + 0.25 * (*a + dt * fi);
        }
        sys.rhs(t + 0.5 * dt, y1, f);
        for ((yi, a), fi) in y.iter_mut().zip(y1.iter()).zip(f.iter()) {
            *yi = *yi / 3.0 + 2.0 / 3.0 * (a + dt * fi);
        }
    }

    /// Classic RK4 with one pass per stage and one for the weighted sum.
    fn rk4(&mut self, sys: &Heat1d, t: f64, dt: f64, y: &mut [f64]) {
        let [k1, k2, k3, k4] = &mut self.k;
        let s = &mut self.s;
        let h2 = 0.5 * dt;
        sys.rhs(t, y, k1);
        for ((si, yi), ki) in s.iter_mut().zip(y.iter()).zip(k1.iter()) {
            *si = yi + h2 * ki;
        }
        sys.rhs(t + h2, s, k2);
        for ((si, yi), ki) in s.iter_mut().zip(y.iter()).zip(k2.iter()) {
            *si = yi + h2 * ki;
        }
        sys.rhs(t + h2, s, k3);
        for ((si, yi), ki) in s.iter_mut().zip(y.iter()).zip(k3.iter()) {
            *si = yi + dt * ki;
        }
        sys.rhs(t + dt, s, k4);
        let h6 = dt / 6.0;
        for (i, yi) in y.iter_mut().enumerate() {
            *yi += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

type HandStep = fn(&mut Hand, &Heat1d, f64, f64, &mut [f64]);
type Group<'a> = criterion::BenchmarkGroup<'a, criterion::measurement::WallTime>;

fn explicit(c: &mut Criterion) {
    let mut g = c.benchmark_group("explicit");
    g.sample_size(20);
    for n in SIZES {
        let sys = Heat1d::with_coefficient(n, 1.0);
        g.throughput(Throughput::Elements(n as u64));
        pair(
            &mut g,
            "forward_euler",
            ExplicitRk::forward_euler(n),
            Hand::forward_euler,
            &sys,
        );
        pair(&mut g, "ssp_rk2", SspRk2::new(n), Hand::ssp_rk2, &sys);
        pair(&mut g, "ssp_rk3", SspRk3::new(n), Hand::ssp_rk3, &sys);
        pair(&mut g, "rk4", ExplicitRk::rk4(n), Hand::rk4, &sys);
    }
    g.finish();
}

/// Benchmarks `stepper` as `id/n` and the hand-written loop as `id_hand/n`.
fn pair<St: Stepper<Heat1d>>(
    g: &mut Group<'_>,
    id: &str,
    mut stepper: St,
    hand_step: HandStep,
    sys: &Heat1d,
) {
    let n = sys.dim();
    let y0 = sys.y0();
    let mut hand = Hand::new(n);
    if n <= 1000 {
        g.bench_function(BenchmarkId::new(id, n), |b| {
            b.iter_batched_ref(
                || y0.clone(),
                |y| {
                    // The stats are discarded, as the hand loop has none:
                    // criterion would otherwise store one per iteration.
                    stepper
                        .step(black_box(sys), 0.0, black_box(DT), y)
                        .expect("stable step");
                },
                BatchSize::SmallInput,
            )
        });
        g.bench_function(BenchmarkId::new(format!("{id}_hand"), n), |b| {
            b.iter_batched_ref(
                || y0.clone(),
                |y| hand_step(&mut hand, black_box(sys), 0.0, black_box(DT), y),
                BatchSize::SmallInput,
            )
        });
    } else {
        // y₀ = sin(πxᵢ) is the slowest mode, |R(μΔt)| = 1 − O(10⁻¹²) per
        // step: stepping in place for the whole run leaves y essentially y₀,
        // and saves an 8 MB copy per iteration.
        let mut y = y0.clone();
        g.bench_function(BenchmarkId::new(id, n), |b| {
            b.iter(|| {
                stepper
                    .step(black_box(sys), 0.0, black_box(DT), black_box(&mut y))
                    .expect("stable step");
            })
        });
        let mut y = y0;
        g.bench_function(BenchmarkId::new(format!("{id}_hand"), n), |b| {
            b.iter(|| {
                hand_step(
                    &mut hand,
                    black_box(sys),
                    0.0,
                    black_box(DT),
                    black_box(&mut y),
                )
            })
        });
    }
}

criterion_group!(benches, explicit);
criterion_main!(benches);
