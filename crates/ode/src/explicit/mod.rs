//! Explicit one-step methods (lecture slides "Time discretization" to
//! "3rd Order (Accurate) Runge Kutta").
//!
//! [`ExplicitRk`] runs any validated explicit Butcher tableau; the classic
//! methods are constructors of it. [`SspRk2`] and [`SspRk3`] are the lecture's
//! own formulation, averages of forward-Euler steps, kept as separate types
//! because that is the form the lecture teaches and whose agreement with the
//! tableau form is a test.

/// `Method` for an explicit stepper that keeps its tableau in
/// `self.tableau`: id, order and R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙 come from the
/// tableau (so the lecture's SSP forms report exactly their tableau forms'
/// R(z)), and no explicit method is A-stable (R is a polynomial).
macro_rules! explicit_tableau_method {
    ($ty:ty) => {
        $crate::explicit::explicit_tableau_method!($ty, tableau);
    };
    ($ty:ty, $($field:ident).+) => {
        impl $crate::stepper::Method for $ty {
            fn id(&self) -> &str {
                self.$($field).+.id()
            }
            fn order(&self) -> u32 {
                self.$($field).+.order()
            }
            fn is_implicit(&self) -> bool {
                false
            }
            fn stability(&self, z: num_complex::Complex64) -> Option<num_complex::Complex64> {
                self.$($field).+.stability(z)
            }
            fn stability_properties(&self) -> Option<$crate::stepper::StabilityProperties> {
                Some($crate::stepper::StabilityProperties {
                    a_stable: false,
                    l_stable: false,
                })
            }
        }
    };
}
pub(crate) use explicit_tableau_method;

pub(crate) mod kernels;
mod rk;
mod ssp;

pub(crate) use rk::ExplicitCoefficients;
pub use rk::ExplicitRk;
pub use ssp::{SspRk2, SspRk3};

/// The explicit methods' catalog entries, in the order studies list them:
/// `forward_euler`, `ssp_rk2`, `ssp_rk3` (the lecture's forms) and `rk4`.
pub fn catalog_entries() -> Vec<crate::Entry> {
    use crate::tableau::known;
    let tableau = |t| crate::Entry::tableau(t).expect("built-in tableaus are explicit");
    vec![
        tableau(known::forward_euler()),
        crate::Entry::ssp(2),
        crate::Entry::ssp(3),
        tableau(known::rk4()),
    ]
}
