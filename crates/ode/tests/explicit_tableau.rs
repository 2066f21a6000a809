//! Tableau validation: order conditions (rooted trees) verify the known
//! tableaus up to order 6 and catch mistyped coefficients; bad shapes,
//! c ≠ A·𝟙 and implicit tableaus for `ExplicitRk` are errors.

use ode::order_conditions::satisfied_order;
use ode::tableau::{Tableau, known};
use ode::{Catalog, ExplicitRk, OdeError};

fn rows(t: &Tableau) -> Vec<Vec<f64>> {
    let s = t.stages();
    (0..s)
        .map(|i| (0..s).map(|j| t.a(i, j)).collect())
        .collect()
}

#[test]
fn known_tableaus_have_exactly_their_order() {
    // Each satisfies all conditions of its order and fails one of the next.
    let cases = [
        (known::forward_euler(), 1),
        (known::ssp_rk2(), 2),
        (known::ssp_rk3(), 3),
        (known::rk4(), 4),
        (known::butcher6(), 6),
    ];
    for (t, p) in cases {
        assert_eq!(t.order(), p);
        let got = satisfied_order(t.a_flat(), t.b(), 8, 1e-12);
        assert_eq!(got, p, "{}", t.id());
        // Claiming one order more is rejected at construction.
        let e = Tableau::new(t.id(), p + 1, rows(&t), t.b().to_vec(), t.c().to_vec());
        assert!(
            matches!(e, Err(OdeError::InvalidTableau { .. })),
            "{}",
            t.id()
        );
    }
}

#[test]
fn butcher6_runs_from_the_catalog() {
    let mut cat = Catalog::empty();
    cat.register_tableau(known::butcher6()).unwrap();
    let m = cat.build("butcher6", 3).unwrap();
    assert_eq!((m.id(), m.order()), ("butcher6", 6));
}

#[test]
fn mistyped_coefficients_are_caught() {
    // Perturb every non-zero coefficient of RK4 and of Butcher's method by
    // δ (keeping c = A·𝟙 so the order check, not the consistency check, must
    // catch it): every perturbation breaks some order condition.
    for base in [known::rk4(), known::butcher6()] {
        let p = base.order();
        for delta in [1e-3, 1e-9] {
            for i in 0..base.stages() {
                let mut b = base.b().to_vec();
                if b[i] == 0.0 {
                    continue;
                }
                b[i] += delta;
                let r = Tableau::new("typo", p, rows(&base), b, base.c().to_vec());
                assert!(r.is_err(), "{}: b[{i}] + {delta} accepted", base.id());
            }
            for i in 0..base.stages() {
                for j in 0..i {
                    let mut a = rows(&base);
                    if a[i][j] == 0.0 {
                        continue;
                    }
                    a[i][j] += delta;
                    let mut c = base.c().to_vec();
                    c[i] += delta;
                    let r = Tableau::new("typo", p, a, base.b().to_vec(), c);
                    match r {
                        Err(OdeError::InvalidTableau { reason, .. }) => {
                            assert!(reason.contains("order"), "{reason}")
                        }
                        other => panic!("{}: a[{i}][{j}] + {delta}: {other:?}", base.id()),
                    }
                }
            }
        }
    }
}

#[test]
fn bad_shapes_and_inconsistent_nodes_are_errors() {
    let a2 = || vec![vec![0.0, 0.0], vec![1.0, 0.0]];
    let bad = |r: Result<Tableau, OdeError>| matches!(r, Err(OdeError::InvalidTableau { .. }));
    assert!(bad(Tableau::new("e", 1, vec![], vec![], vec![])));
    assert!(bad(Tableau::new("c", 2, a2(), vec![0.5, 0.5], vec![0.0])));
    assert!(bad(Tableau::new(
        "rows",
        2,
        vec![vec![0.0, 0.0]],
        vec![0.5, 0.5],
        vec![0.0, 1.0]
    )));
    assert!(bad(Tableau::new(
        "cols",
        2,
        vec![vec![0.0], vec![1.0, 0.0]],
        vec![0.5, 0.5],
        vec![0.0, 1.0]
    )));
    assert!(bad(Tableau::new(
        "nan",
        2,
        a2(),
        vec![f64::NAN, 0.5],
        vec![0.0, 1.0]
    )));
    // c ≠ A·𝟙: Heun with c₂ = ½.
    let r = Tableau::new("c_sum", 2, a2(), vec![0.5, 0.5], vec![0.0, 0.5]);
    assert!(
        matches!(&r, Err(OdeError::InvalidTableau { reason, .. }) if reason.contains("c = A·1"))
    );
    assert!(bad(Tableau::new(
        "order0",
        0,
        a2(),
        vec![0.5, 0.5],
        vec![0.0, 1.0]
    )));
    // A valid but implicit tableau (implicit midpoint, order 2) is refused by
    // the explicit stepper.
    let midpoint = Tableau::new(
        "implicit_midpoint",
        2,
        vec![vec![0.5]],
        vec![1.0],
        vec![0.5],
    )
    .unwrap();
    assert!(matches!(
        ExplicitRk::new(midpoint.clone(), 3),
        Err(OdeError::InvalidTableau { .. })
    ));
    assert!(Catalog::empty().register_tableau(midpoint).is_err());
    // A non-zero entry above the diagonal also makes a tableau implicit.
    let upper = Tableau::new(
        "upper",
        1,
        vec![vec![0.0, 0.5], vec![0.5, 0.0]],
        vec![0.5, 0.5],
        vec![0.5, 0.5],
    )
    .unwrap();
    assert!(ExplicitRk::new(upper, 2).is_err());
}
