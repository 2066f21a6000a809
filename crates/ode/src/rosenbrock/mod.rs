//! Rosenbrock (linearly implicit Runge–Kutta) methods: the lecture's "one
//! linearize and solve cycle" of slide "Backward Euler", made high order.
//!
//! Every stage is one linear solve with W = I − hγJ, J = ∂f/∂y at the
//! step's start; there is no Newton iteration, so no convergence test and
//! no failure to converge, at the price of a fresh J and one factorization
//! per step. J, the factorization and the solves are the one implicit
//! core's ([`crate::nonlinear::Newton`]: `linearize`, `factor`, `solve_w`),
//! so the dense, sparse-LU and CG stores and the finite-difference
//! Jacobian are the same as every implicit family's.
//!
//! | id | order | embedded | stages | R(∞) | A-stable | L-stable | W-order | dense |
//! |---|---|---|---|---|---|---|---|---|
//! | `rodas5p` | 5 | 4 | 8 | 0 | yes | yes | 2 | order 4, own |
//! | `rodas4` | 4 | 3 | 6 | 0 | yes | yes | 1 | order 3, own |
//! | [`ros3p`] (not registered) | 3 | 2 | 3 | 1 − √3 | yes | no | 1 | cubic Hermite |
//!
//! **Why `rodas4` is the low-order member, not `ros3p`** (both measured here,
//! `crates/ode/tests/rosenbrock.rs`): ROS3P's three stages (three solves per
//! step against Rodas4's six) and its design for parabolic problems with
//! time-dependent boundary data are its case, but (1) it is not L-stable,
//! |R(∞)| = √3 − 1 ≈ 0.73, and on the Oregonator its error estimate does
//! not see the error it makes in the stiff phases: every run from rtol
//! 10⁻³ to 10⁻¹⁰ returned `Ok` between 10³ and 10⁵ times the tolerance off
//! the reference (4 % relative at rtol 10⁻⁶), where Rodas4 stays within
//! 1.7·tol; (2) on the 1-D Brusselator, the PDE semi-discretization of
//! the test set, it needed 1.5–3.3 times Rodas4's steps (and
//! factorizations, which dominate with a direct solver) at rtol 10⁻² …
//! 10⁻⁶. Rodas4 is stiffly accurate and L-stable like Rodas5P, cheaper per
//! step (6 stages against 8), with its own order-3 dense output, and on the
//! Brusselator at rtol 10⁻² … 10⁻³ it spends 20 % fewer evaluations than
//! Rodas5P. ROS3P stays available as a validated tableau.

mod stepper;
mod tableau;

pub use stepper::Rosenbrock;
pub use tableau::{RosenbrockTableau, TransformedCoefficients, rodas4, rodas5p, ros3p};

/// The catalog entries `rodas5p` and `rodas4`, fixed-step and adaptive
/// (dense LU; build [`Rosenbrock::with_linear`] and add an
/// [`Entry`](crate::Entry) of your own for sparse LU or CG).
pub fn catalog_entries() -> Vec<crate::Entry> {
    vec![
        crate::Entry::adaptive("rodas5p", |n| Ok(Rosenbrock::rodas5p(n))).expect("rodas5p builds"),
        crate::Entry::adaptive("rodas4", |n| Ok(Rosenbrock::rodas4(n))).expect("rodas4 builds"),
    ]
}
