//! Implicit steppers per step on the 2-D heat equation y' = Ay, A the 5-point
//! Laplacian on an m×m grid (h = 1/(m + 1), Dirichlet boundaries), with
//! n = m² = 10⁴ and ≈10⁵ unknowns: dense LU (n = 10⁴ only), sparse LU and
//! Jacobi-preconditioned CG side by side, for backward Euler and the
//! trapezoidal rule, plus a hand-written fused backward-Euler CG step on the
//! stencil as the floor.
//!
//! The system declares itself linear, so each step is one linear solve per
//! implicit stage with W = I − Δt·aᵢᵢ·A factored once. Timings are per step
//! with that factorization kept: the one-time set-up (for dense LU an
//! O(n³) = 10¹² flop factorization of a 10⁴×10⁴ matrix, 800 MB) runs in a
//! warm-up step outside the timed loop and is not measured here. The sparse
//! case also has a `refactor` entry timing a numeric refactorization plus
//! solve (symbolic analysis kept). CG iterations per step are printed.
//!
//! Δt = 10⁻³ (Δt·|λ_max| ≈ 80 for m = 100, ≈ 800 for m = 316); CG relative
//! tolerance 10⁻⁸.
//!
//! A second group, `trbdf2_solve`, times whole adaptive `trbdf2` solves
//! (rtol 10⁻⁶, atol 10⁻⁹) with each store for W: the 1-D Brusselator over
//! [0, 10] with dense vs sparse LU at n = 200, sparse only at n = 4000
//! (dense would hold two 4000² matrices and factor each in ≈ 4·10¹⁰ flop),
//! and the 2-D heat equation at n = 10⁴ over [0, 10⁻²] with sparse LU vs CG.
//! Run short:
//! `cargo bench --bench implicit -- --warm-up-time 1 --measurement-time 2`.

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use ode::adaptive::{Tolerances, TrBdf2};
use ode::implicit::{Dirk, ImplicitConfig};
use ode::linear::CgParams;
use ode::nonlinear::{LinearChoice, NewtonParams};
use ode::problems::{Brusselator1d, Problem};
use ode::solve::{Ivp, Output, SolveOptions, solve_adaptive};
use ode::{OdeSystem, Stepper};

const DT: f64 = 1e-3;
const CG_TOL: f64 = 1e-8;

/// y' = A y, A = Δ_h (negative definite), as a matrix-free stencil with its
/// sparse pattern for the sparse solver.
struct Heat2d {
    m: usize,
    inv_h2: f64,
}

impl Heat2d {
    fn new(m: usize) -> Self {
        Heat2d {
            m,
            inv_h2: ((m + 1) as f64).powi(2),
        }
    }
    fn y0(&self) -> Vec<f64> {
        // A smooth mode plus deterministic high-frequency content, so CG sees
        // the whole spectrum.
        let m = self.m;
        (0..m * m)
            .map(|k| {
                let (x, y) = ((k % m) as f64, (k / m) as f64);
                (x * 0.03).sin() * (y * 0.05).cos()
                    + 0.1 * (((k * 2654435761) % 1000) as f64 / 500.0 - 1.0)
            })
            .collect()
    }
}

impl OdeSystem for Heat2d {
    fn dim(&self) -> usize {
        self.m * self.m
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        laplacian(self.m, self.inv_h2, y, d);
    }
    fn jvp(&self, _t: f64, _y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        laplacian(self.m, self.inv_h2, v, out);
        true
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        let m = self.m;
        let mut p = Vec::with_capacity(5 * m * m);
        for i in 0..m * m {
            let (gx, gy) = (i % m, i / m);
            p.push((i, i));
            if gx > 0 {
                p.push((i, i - 1));
            }
            if gx + 1 < m {
                p.push((i, i + 1));
            }
            if gy > 0 {
                p.push((i, i - m));
            }
            if gy + 1 < m {
                p.push((i, i + m));
            }
        }
        Some(p)
    }
    fn jacobian_sparse_values(&self, _t: f64, _y: &[f64], values: &mut [f64]) -> bool {
        // Same order as the pattern: the diagonal first in each row.
        let m = self.m;
        let mut k = 0;
        for i in 0..m * m {
            let (gx, gy) = (i % m, i / m);
            values[k] = -4.0 * self.inv_h2;
            k += 1;
            for has in [gx > 0, gx + 1 < m, gy > 0, gy + 1 < m] {
                if has {
                    values[k] = self.inv_h2;
                    k += 1;
                }
            }
        }
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

fn laplacian(m: usize, s: f64, y: &[f64], d: &mut [f64]) {
    for gy in 0..m {
        for gx in 0..m {
            let i = gy * m + gx;
            let mut acc = -4.0 * y[i];
            if gx > 0 {
                acc += y[i - 1];
            }
            if gx + 1 < m {
                acc += y[i + 1];
            }
            if gy > 0 {
                acc += y[i - m];
            }
            if gy + 1 < m {
                acc += y[i + m];
            }
            d[i] = s * acc;
        }
    }
}

/// The floor: one backward-Euler step written out by hand — fused
/// Jacobi-preconditioned CG on (I − ΔtA)δ = ΔtAy from δ = 0, stencil inline,
/// same tolerance, preallocated vectors. Returns the CG iterations.
struct HandBe {
    m: usize,
    s: f64,
    r: Vec<f64>,
    p: Vec<f64>,
    ap: Vec<f64>,
    x: Vec<f64>,
}

impl HandBe {
    fn new(m: usize) -> Self {
        let n = m * m;
        HandBe {
            m,
            s: ((m + 1) as f64).powi(2),
            r: vec![0.0; n],
            p: vec![0.0; n],
            ap: vec![0.0; n],
            x: vec![0.0; n],
        }
    }
    fn step(&mut self, y: &mut [f64]) -> usize {
        let (m, dt) = (self.m, DT);
        laplacian(m, self.s, y, &mut self.r);
        let diag = 1.0 + 4.0 * dt * self.s; // W's constant diagonal: Jacobi = scaling
        let mut rz = 0.0;
        let mut bb = 0.0;
        for i in 0..m * m {
            self.r[i] *= dt;
            self.x[i] = 0.0;
            self.p[i] = self.r[i] / diag;
            rz += self.r[i] * self.p[i];
            bb += self.r[i] * self.r[i];
        }
        let tol2 = CG_TOL * CG_TOL * bb;
        let mut rr = bb;
        let mut k = 0;
        while rr > tol2 && k < 10_000 {
            laplacian(m, self.s, &self.p, &mut self.ap);
            let mut pap = 0.0;
            for i in 0..m * m {
                self.ap[i] = self.p[i] - dt * self.ap[i];
                pap += self.p[i] * self.ap[i];
            }
            let alpha = rz / pap;
            let (mut rz_new, mut rr_new) = (0.0, 0.0);
            for i in 0..m * m {
                self.x[i] += alpha * self.p[i];
                self.r[i] -= alpha * self.ap[i];
                rz_new += self.r[i] * self.r[i] / diag;
                rr_new += self.r[i] * self.r[i];
            }
            let beta = rz_new / rz;
            for i in 0..m * m {
                self.p[i] = self.r[i] / diag + beta * self.p[i];
            }
            rz = rz_new;
            rr = rr_new;
            k += 1;
        }
        for (yi, xi) in y.iter_mut().zip(&self.x) {
            *yi += xi;
        }
        k
    }
}

fn config(linear: LinearChoice) -> ImplicitConfig {
    ImplicitConfig {
        newton: NewtonParams {
            linear,
            ..NewtonParams::default()
        },
    }
}

fn choices(n: usize) -> Vec<(&'static str, LinearChoice)> {
    let mut v = vec![];
    if n <= 10_000 {
        v.push(("dense_lu", LinearChoice::DenseLu));
    }
    v.push(("sparse_lu", LinearChoice::SparseLu));
    v.push((
        "cg",
        LinearChoice::Cg(CgParams {
            rel_tol: CG_TOL,
            ..CgParams::default()
        }),
    ));
    v
}

/// The stepper of one case, built and warmed up on first use, so a
/// criterion filter skips the set-up (the dense 10⁴ factorization) too.
fn ready<'a>(
    slot: &'a mut Option<Dirk>,
    id: &str,
    name: &str,
    linear: LinearChoice,
    sys: &Heat2d,
    y0: &[f64],
) -> &'a mut Dirk {
    slot.get_or_insert_with(|| {
        let n = sys.dim();
        let mut s = Dirk::by_id(id, n, config(linear)).unwrap();
        // Warm-up step: J, factorization / preconditioner.
        let mut y = y0.to_vec();
        let first = s.step(sys, 0.0, DT, &mut y).unwrap();
        // The timed step: from y₀ again, everything kept.
        let mut y = y0.to_vec();
        let kept = s.step(sys, 0.0, DT, &mut y).unwrap();
        eprintln!(
            "{id}/{name}/{n}: set-up step {first:?}; timed step: {} solves, {} CG iterations, {} factorizations",
            kept.linear_solves, kept.cg_iters, kept.factorizations
        );
        s
    })
}

fn bench_heat(c: &mut Criterion) {
    let mut g = c.benchmark_group("implicit_heat2d");
    g.sample_size(10);
    for m in [100usize, 316] {
        let sys = Heat2d::new(m);
        let n = sys.dim();
        let y0 = sys.y0();
        for id in ["backward_euler", "trapezoidal"] {
            for (name, linear) in choices(n) {
                // Built and warmed up on first use, so a criterion filter
                // skips the set-up (the dense 10⁴ factorization) too.
                let mut stepper: Option<Dirk> = None;
                g.bench_function(BenchmarkId::new(format!("{id}/{name}"), n), |b| {
                    let s = ready(&mut stepper, id, name, linear, &sys, &y0);
                    b.iter_batched_ref(
                        || y0.clone(),
                        |y| black_box(s.step(&sys, 0.0, DT, black_box(y)).unwrap()),
                        BatchSize::LargeInput,
                    )
                });
                if name == "sparse_lu" && id == "backward_euler" {
                    g.bench_function(BenchmarkId::new(format!("{id}/{name}/refactor"), n), |b| {
                        let s = ready(&mut stepper, id, name, linear, &sys, &y0);
                        b.iter_batched_ref(
                            || y0.clone(),
                            |y| {
                                // Forget J and W: numeric refactorization + solve.
                                Stepper::<Heat2d>::reset(s);
                                black_box(s.step(&sys, 0.0, DT, black_box(y)).unwrap())
                            },
                            BatchSize::LargeInput,
                        )
                    });
                }
            }
        }
        let mut hand = HandBe::new(m);
        let mut y = y0.clone();
        eprintln!(
            "hand_be_cg/{n}: {} CG iterations per step",
            hand.step(&mut y)
        );
        g.bench_function(BenchmarkId::new("hand_be_cg", n), |b| {
            b.iter_batched_ref(
                || y0.clone(),
                |y| black_box(hand.step(black_box(y))),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

/// One adaptive trbdf2 solve; returns the statistics for the printed line.
fn trbdf2_solve<S: OdeSystem + ?Sized>(
    m: &mut TrBdf2,
    sys: &S,
    t1: f64,
    y0: &[f64],
) -> ode::solve::SolveStats {
    let tol = Tolerances::new(1e-6, 1e-9, y0.len()).expect("valid tolerances");
    let opts = SolveOptions {
        output: Output::Final,
        ..Default::default()
    };
    solve_adaptive(m, &Ivp::new(sys, (0.0, t1), y0), &tol, &opts)
        .expect("trbdf2 solves")
        .stats
}

fn bench_trbdf2(c: &mut Criterion) {
    let mut g = c.benchmark_group("trbdf2_solve");
    g.sample_size(10);
    let cg = LinearChoice::Cg(CgParams {
        rel_tol: CG_TOL,
        ..CgParams::default()
    });
    let bruss = |grid: usize| {
        let p = Brusselator1d::new(grid);
        let y0 = p.y0();
        (p, y0)
    };
    // (problem, grid points, linear stores to time)
    type Case = (&'static str, usize, Vec<(&'static str, LinearChoice)>);
    let cases: Vec<Case> = vec![
        (
            "brusselator_1d",
            100,
            vec![
                ("dense_lu", LinearChoice::DenseLu),
                ("sparse_lu", LinearChoice::SparseLu),
            ],
        ),
        (
            "brusselator_1d",
            2000,
            vec![("sparse_lu", LinearChoice::SparseLu)],
        ),
    ];
    for (name, grid, choices) in cases {
        let (p, y0) = bruss(grid);
        let n = p.dim();
        for (lname, linear) in choices {
            let mut m = TrBdf2::with_linear(n, linear).expect("valid linear choice");
            let st = trbdf2_solve(&mut m, &p, p.t1(), &y0);
            eprintln!("trbdf2_solve/{name}/{lname}/{n}: {st:?}");
            g.bench_function(BenchmarkId::new(format!("{name}/{lname}"), n), |b| {
                b.iter(|| trbdf2_solve(&mut m, black_box(&p), p.t1(), black_box(&y0)))
            });
        }
    }
    let heat = Heat2d::new(100);
    let n = heat.dim();
    let y0 = heat.y0();
    for (lname, linear) in [("sparse_lu", LinearChoice::SparseLu), ("cg", cg)] {
        let mut m = TrBdf2::with_linear(n, linear).expect("valid linear choice");
        let st = trbdf2_solve(&mut m, &heat, 1e-2, &y0);
        eprintln!("trbdf2_solve/heat2d/{lname}/{n}: {st:?}");
        g.bench_function(BenchmarkId::new(format!("heat2d/{lname}"), n), |b| {
            b.iter(|| trbdf2_solve(&mut m, black_box(&heat), 1e-2, black_box(&y0)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_heat, bench_trbdf2);
criterion_main!(benches);
