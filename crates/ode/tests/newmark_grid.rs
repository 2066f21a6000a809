//! The mass–spring grid's analytic force Jacobians against central
//! differences (proptest over random deformed states), and the lecture's
//! scheme running on it with CG.

use ode::mechanical::systems::SpringGrid;
use ode::mechanical::{LectureNewmark, MechStepper, MechanicalSystem, Newmark};
use proptest::prelude::*;

const N: usize = 4;

fn grid() -> SpringGrid {
    SpringGrid::new(N, 1.0, 300.0, 1.5, 9.81)
}

/// Central difference of F along x (or v) in direction d.
fn fd(g: &SpringGrid, x: &[f64], v: &[f64], d: &[f64], along_x: bool) -> Vec<f64> {
    let h = 1e-6;
    let n = x.len();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let shift = |s: f64| -> (Vec<f64>, Vec<f64>) {
        if along_x {
            (
                x.iter().zip(d).map(|(a, b)| a + s * b).collect(),
                v.to_vec(),
            )
        } else {
            (
                x.to_vec(),
                v.iter().zip(d).map(|(a, b)| a + s * b).collect(),
            )
        }
    };
    let (xp, vp) = shift(h);
    g.force(0.0, &xp, &vp, &mut fp);
    let (xm, vm) = shift(-h);
    g.force(0.0, &xm, &vm, &mut fm);
    fp.iter()
        .zip(&fm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

fn state() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    let m = 2 * N * N;
    (
        prop::collection::vec(-0.05..0.05f64, m),
        prop::collection::vec(-1.0..1.0f64, m),
        prop::collection::vec(-1.0..1.0f64, m),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn analytic_operators_match_finite_differences((dx, v, d) in state()) {
        let g = grid();
        let (mut x, _) = g.rest_state();
        for (xi, p) in x.iter_mut().zip(&dx) { *xi += p; }
        let m = x.len();
        for along_x in [true, false] {
            let mut out = vec![0.0; m];
            let ok = if along_x { g.force_dx(0.0, &x, &v, &d, &mut out) } else { g.force_dv(0.0, &x, &v, &d, &mut out) };
            prop_assert!(ok);
            let num = fd(&g, &x, &v, &d, along_x);
            for (a, b) in out.iter().zip(&num) {
                prop_assert!((a - b).abs() < 1e-5 * (1.0 + b.abs()), "{} vs {} (along x: {})", a, b, along_x);
            }
            // Diagonals: e_iᵀ J e_i from the operator.
            let mut diag = vec![0.0; m];
            let ok = if along_x { g.force_dx_diagonal(0.0, &x, &v, &mut diag) } else { g.force_dv_diagonal(0.0, &x, &v, &mut diag) };
            prop_assert!(ok);
            for i in (0..m).step_by(5) {
                let mut e = vec![0.0; m];
                e[i] = 1.0;
                if along_x { g.force_dx(0.0, &x, &v, &e, &mut out); } else { g.force_dv(0.0, &x, &v, &e, &mut out); }
                prop_assert!((out[i] - diag[i]).abs() < 1e-9 * (1.0 + diag[i].abs()));
            }
        }
    }
}

/// Damping only removes energy: with gravity off, the lecture's scheme and
/// average acceleration on the damped grid lose spring-plus-kinetic energy,
/// and CG is used (iterations counted) in each half-step / Newton step.
#[test]
fn damped_grid_loses_energy_under_implicit_schemes() {
    let g = SpringGrid::new(8, 1.0, 2000.0, 5.0, 0.0);
    let (x0, _) = g.rest_state();
    let mut v0 = vec![0.0; x0.len()];
    for (i, vi) in v0.iter_mut().enumerate().skip(2 * 8) {
        *vi = 0.3 * ((i as f64) * 0.7).sin();
    }
    let e0 = g.energy(&x0, &v0);
    let mut ln = LectureNewmark::new(g.dof());
    let mut aa = Newmark::average_acceleration(g.dof());
    for s in [&mut ln as &mut dyn MechStepper<SpringGrid>, &mut aa] {
        let (mut x, mut v) = (x0.clone(), v0.clone());
        let mut cg = 0;
        for k in 0..200 {
            cg += s
                .step(&g, k as f64 * 1e-3, 1e-3, &mut x, &mut v)
                .unwrap()
                .cg_iters;
        }
        let e = g.energy(&x, &v);
        assert!(e < 0.9 * e0, "{}: E {e} vs E₀ {e0}", s.id());
        assert!(cg > 200, "{}: {cg} CG iterations", s.id());
    }
}

/// The assembled sparse Jacobians equal the operators applied to unit
/// vectors, entry by entry (duplicates summed).
#[test]
fn assembled_jacobians_match_the_operators() {
    let g = SpringGrid::new(3, 1.0, 300.0, 1.5, 9.81);
    let (mut x, _) = g.rest_state();
    let m = x.len();
    let v: Vec<f64> = (0..m).map(|i| ((i * 7 % 5) as f64 - 2.0) * 0.3).collect();
    for (i, xi) in x.iter_mut().enumerate() {
        *xi += 0.02 * ((i * 3 % 7) as f64 - 3.0);
    }
    let pattern = g.force_jacobian_pattern().unwrap();
    for along_x in [true, false] {
        let mut vals = vec![0.0; pattern.len()];
        let ok = if along_x {
            g.force_dx_values(0.0, &x, &v, &mut vals)
        } else {
            g.force_dv_values(0.0, &x, &v, &mut vals)
        };
        assert!(ok);
        let mut dense = vec![0.0; m * m];
        for (&(i, j), a) in pattern.iter().zip(&vals) {
            dense[i * m + j] += a;
        }
        let mut col = vec![0.0; m];
        for j in 0..m {
            let mut e = vec![0.0; m];
            e[j] = 1.0;
            if along_x {
                g.force_dx(0.0, &x, &v, &e, &mut col);
            } else {
                g.force_dv(0.0, &x, &v, &e, &mut col);
            }
            for i in 0..m {
                let d = dense[i * m + j];
                assert!(
                    (d - col[i]).abs() < 1e-10 * (1.0 + d.abs()),
                    "({i},{j}) {d} vs {}",
                    col[i]
                );
            }
        }
    }
}

/// Sparse LU and CG solve the same Newton systems: trajectories agree to
/// the solver tolerances, and each path reports its own work.
#[test]
fn sparse_lu_and_cg_paths_agree() {
    let g = SpringGrid::new(6, 1.0, 800.0, 2.0, 9.81);
    let dof = g.dof();
    type Boxed = Box<dyn MechStepper<SpringGrid>>;
    let pairs: Vec<(Boxed, Boxed)> = vec![
        (
            Box::new(Newmark::average_acceleration(dof)),
            Box::new(
                Newmark::average_acceleration(dof)
                    .use_sparse_lu(&g)
                    .unwrap(),
            ),
        ),
        (
            Box::new(LectureNewmark::new(dof)),
            Box::new(LectureNewmark::new(dof).use_sparse_lu(&g).unwrap()),
        ),
    ];
    for (mut cg, mut lu) in pairs {
        let (mut xa, mut va) = g.rest_state();
        let (mut xb, mut vb) = g.rest_state();
        let (mut wa, mut wb) = (ode::StepStats::default(), ode::StepStats::default());
        for k in 0..40 {
            let t = k as f64 * 2e-3;
            wa += cg.step(&g, t, 2e-3, &mut xa, &mut va).unwrap();
            wb += lu.step(&g, t, 2e-3, &mut xb, &mut vb).unwrap();
        }
        let dx = xa
            .iter()
            .zip(&xb)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let dv = va
            .iter()
            .zip(&vb)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(dx < 1e-8 && dv < 1e-6, "{}: dx {dx:e}, dv {dv:e}", cg.id());
        assert!(wa.cg_iters > 0 && wa.factorizations == 0, "{wa:?}");
        assert!(wb.cg_iters == 0 && wb.factorizations > 0, "{wb:?}");
        // The grid did sag under gravity.
        assert!(xa[xa.len() - 1] < -1e-4, "{}", xa[xa.len() - 1]);
    }
}
