//! Helpers shared by the explicit-method test binaries.
#![allow(dead_code)]

use ode::tableau::known;
use ode::{Catalog, DynStepper, ExplicitRk, Family};

/// Every explicit method under test: the catalog's explicit entries, the
/// tableau forms of the lecture's SSP methods, and Butcher's order-6 method.
/// Each comes with a label (catalog id, or id + "_tableau").
pub fn explicit_methods(n: usize) -> Vec<(String, DynStepper)> {
    let cat = Catalog::standard();
    let mut v: Vec<(String, DynStepper)> = cat
        .entries()
        .iter()
        .filter(|e| e.family == Family::Explicit)
        .map(|e| (e.id.clone(), (e.build)(n).expect("catalog builds")))
        .collect();
    v.push((
        "ssp_rk2_tableau".into(),
        Box::new(ExplicitRk::ssp_rk2_tableau(n)),
    ));
    v.push((
        "ssp_rk3_tableau".into(),
        Box::new(ExplicitRk::ssp_rk3_tableau(n)),
    ));
    v.push((
        "butcher6".into(),
        Box::new(ExplicitRk::new(known::butcher6(), n).unwrap()),
    ));
    v
}

/// The ids the issue makes a contract, with their theoretical orders.
pub const CONTRACT: [(&str, u32); 4] = [
    ("forward_euler", 1),
    ("ssp_rk2", 2),
    ("ssp_rk3", 3),
    ("rk4", 4),
];

/// Least-squares slope of ln(err) against ln(dt).
// Not every binary that includes this module fits an order.
#[allow(unused_imports)]
pub use ode::fit::loglog_slope as fitted_order;

/// Sanity of the labels: every contract id is present.
pub fn assert_contract_ids_present(methods: &[(String, DynStepper)]) {
    for (id, order) in CONTRACT {
        let m = methods
            .iter()
            .find(|(l, _)| l == id)
            .unwrap_or_else(|| panic!("{id} missing from the catalog"));
        assert_eq!(m.1.order(), order, "{id}");
        assert_eq!(m.1.id(), id);
    }
}
