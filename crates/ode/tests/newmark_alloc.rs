//! No heap allocation inside `step` after construction and one warm-up step,
//! for every mechanical scheme: explicit, Newton with analytic operators and
//! CG, Newton with finite-difference operators. Counted by a counting global
//! allocator (per thread, so the test harness's own threads do not count);
//! this file is its own test binary for that reason.

mod counting_alloc;

use counting_alloc::allocs;
use ode::mechanical::systems::{DampedOscillator, SpringGrid};
use ode::mechanical::{DynMechStepper, LectureNewmark, MechanicalSystem, Newmark, catalog};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

/// Quadratic drag without analytic operators: Newton on finite differences.
struct Drag([f64; 2]);
impl MechanicalSystem for Drag {
    fn dof(&self) -> usize {
        2
    }
    fn inv_mass(&self) -> &[f64] {
        &self.0
    }
    fn force(&self, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        for i in 0..2 {
            f[i] = -x[i] - 0.2 * v[i] * v[i].abs();
        }
    }
}

fn schemes(n: usize) -> Vec<DynMechStepper> {
    let mut v: Vec<DynMechStepper> = catalog().iter().map(|e| (e.build)(n).unwrap()).collect();
    v.push(Box::new(Newmark::new(0.5, 1.0, n).unwrap()));
    v
}

fn check(sys: &(dyn MechanicalSystem + 'static), x0: &[f64], v0: &[f64], dt: f64) {
    for mut s in schemes(sys.dof()) {
        let (mut x, mut v) = (x0.to_vec(), v0.to_vec());
        s.step(sys, 0.0, dt, &mut x, &mut v).unwrap();
        let before = allocs();
        let mut work = 0;
        for k in 1..11 {
            let st = s.step(sys, k as f64 * dt, dt, &mut x, &mut v).unwrap();
            work += st.rhs_evals;
        }
        let n = allocs() - before;
        assert_eq!(n, 0, "{}: {n} allocations in 10 steps", s.id());
        assert!(work >= 10, "{}", s.id());
    }
}

#[test]
fn steps_do_not_allocate() {
    // The counter sees allocations at all: building the workspaces allocates.
    let before = allocs();
    let ids: Vec<String> = schemes(3).iter().map(|s| s.id().to_string()).collect();
    assert!(allocs() > before);
    // The α-schemes (carried aₙ, weighted residual) are among them.
    for id in ["hht_alpha", "wbz_alpha", "generalized_alpha"] {
        assert!(ids.iter().any(|i| i == id), "{id}");
    }

    let osc = DampedOscillator::new(2.0, 0.1, 1.0);
    check(&osc, &[1.0], &[0.5], 0.05);

    check(&Drag([1.0, 2.0]), &[1.0, -0.5], &[0.3, 1.0], 0.05);

    let grid = SpringGrid::new(5, 1.0, 500.0, 2.0, 9.81);
    let (x, mut v) = grid.rest_state();
    v.iter_mut()
        .enumerate()
        .for_each(|(i, vi)| *vi = 0.01 * (i % 3) as f64);
    // The pinned top row must stay at rest.
    v[..10].fill(0.0);
    check(&grid, &x, &v, 1e-3);

    // Sparse LU paths: faer's numeric storage is sized by the warm-up step.
    let sparse: Vec<DynMechStepper> = vec![
        Box::new(
            Newmark::average_acceleration(grid.dof())
                .use_sparse_lu(&grid)
                .unwrap(),
        ),
        Box::new(
            LectureNewmark::new(grid.dof())
                .use_sparse_lu(&grid)
                .unwrap(),
        ),
        // An α-scheme: its residual (weighted state, ψ = −αm aₙ/(1 − αm))
        // on the same sparse path.
        Box::new(
            Newmark::generalized_alpha(0.5, grid.dof())
                .unwrap()
                .use_sparse_lu(&grid)
                .unwrap(),
        ),
    ];
    let sys: &(dyn MechanicalSystem + 'static) = &grid;
    for mut s in sparse {
        let (mut xs, mut vs) = (x.clone(), v.clone());
        s.step(sys, 0.0, 1e-3, &mut xs, &mut vs).unwrap();
        let before = allocs();
        for k in 1..11 {
            s.step(sys, k as f64 * 1e-3, 1e-3, &mut xs, &mut vs)
                .unwrap();
        }
        assert_eq!(allocs() - before, 0, "{} with sparse LU", s.id());
    }
}
