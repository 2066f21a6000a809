//! The one error type of the `ode` crate.
//!
//! Every failure a caller can cause or a numerical method can meet is a variant
//! with enough context to act on: the time, the component, the iteration count,
//! the residual. The library never panics on bad input, never prints and never
//! exits; it returns one of these.

use thiserror::Error;

/// Errors of the linear solvers (dense LU, sparse direct, conjugate gradients).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LinearError {
    /// The matrix is singular to working precision (a zero or non-finite pivot).
    #[error("matrix is singular: pivot {pivot} has magnitude {magnitude:e}")]
    Singular {
        /// Index of the failing pivot.
        pivot: usize,
        /// Its magnitude.
        magnitude: f64,
    },
    /// CG met a search direction p with pᵀAp ≤ 0: the operator is not symmetric positive definite.
    #[error("operator is not SPD: pᵀAp = {curvature:e} at CG iteration {iteration}")]
    NotSpd {
        /// CG iteration at which the curvature was found.
        iteration: usize,
        /// The offending value of pᵀAp.
        curvature: f64,
    },
    /// An iterative solver hit its iteration cap before reaching its tolerance.
    #[error(
        "{solver} did not converge: {iterations} iterations, residual {residual:e} > tolerance {tolerance:e}"
    )]
    NotConverged {
        /// Name of the solver ("cg").
        solver: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// Final (relative) residual norm.
        residual: f64,
        /// The tolerance that was asked for.
        tolerance: f64,
    },
    /// A preconditioner could not be built (e.g. a non-positive diagonal for Jacobi).
    #[error("preconditioner failed: {reason}")]
    Preconditioner {
        /// What went wrong.
        reason: String,
    },
    /// A vector or matrix had the wrong size.
    #[error("linear solve dimension mismatch: expected {expected}, found {found}")]
    Dimension {
        /// Expected size.
        expected: usize,
        /// Size found.
        found: usize,
    },
    /// The sparse factorization failed in the backend.
    #[error("sparse factorization failed: {reason}")]
    Sparse {
        /// Backend message.
        reason: String,
    },
    /// The operator cannot give what this solver needs (e.g. dense entries
    /// for dense LU, sparse values for sparse LU).
    #[error("{solver} cannot use this operator: {reason}")]
    Unsupported {
        /// Name of the solver.
        solver: &'static str,
        /// What is missing.
        reason: &'static str,
    },
}

/// Errors of steppers, drivers, solvers and option validation.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OdeError {
    /// The step size was zero, negative, NaN or infinite.
    #[error("invalid step size Δt = {dt}: it must be finite and > 0")]
    InvalidStep {
        /// The rejected step size.
        dt: f64,
    },
    /// The integration interval runs backwards or is not finite.
    #[error("invalid interval [{t0}, {t1}]: need finite t0 ≤ t1")]
    InvalidInterval {
        /// Start time.
        t0: f64,
        /// End time.
        t1: f64,
    },
    /// A slice or matrix had the wrong length for the system.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument was wrong ("y", "x", "output times", ...).
        what: &'static str,
        /// The system's dimension.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// The state became NaN or infinite: the method blew up (or the problem did).
    #[error("state became non-finite at t = {t}: component {index} = {value}")]
    NonFinite {
        /// Time at the end of the failing step.
        t: f64,
        /// First non-finite component.
        index: usize,
        /// Its value (NaN or ±∞).
        value: f64,
    },
    /// A finite-difference Jacobian entry came out NaN or infinite: f is not
    /// finite at a point perturbed from the linearization point.
    #[error(
        "finite-difference Jacobian is non-finite at t = {t}: entry ({row}, {column}) = {value}"
    )]
    NonFiniteJacobian {
        /// Time of the linearization.
        t: f64,
        /// Row (component of f).
        row: usize,
        /// Column (perturbed component of y).
        column: usize,
        /// The entry (NaN or ±∞).
        value: f64,
    },
    /// A Butcher tableau failed validation.
    #[error("invalid tableau `{id}`: {reason}")]
    InvalidTableau {
        /// Id of the tableau.
        id: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Newton's increments grew: the iteration diverges at this step size.
    #[error("Newton diverged at t = {t}: {iterations} iterations, residual {residual:e}")]
    NewtonDiverged {
        /// Time at the start of the step.
        t: f64,
        /// Iterations performed.
        iterations: usize,
        /// Norm of the last residual.
        residual: f64,
    },
    /// Newton hit its iteration cap.
    #[error("Newton did not converge at t = {t}: {iterations} iterations, residual {residual:e}")]
    NewtonNotConverged {
        /// Time at the start of the step.
        t: f64,
        /// Iterations performed.
        iterations: usize,
        /// Norm of the last residual.
        residual: f64,
    },
    /// A linear solve inside a step failed.
    #[error("linear solve failed at t = {t}: {source}")]
    Linear {
        /// Time at the start of the step.
        t: f64,
        /// The solver's error.
        #[source]
        source: LinearError,
    },
    /// An adaptive step size fell below what the arithmetic can resolve.
    #[error("step size underflow at t = {t}: Δt = {dt:e}")]
    StepSizeUnderflow {
        /// Time at which the step could not be taken.
        t: f64,
        /// The step size that underflowed.
        dt: f64,
    },
    /// The step budget of a solve ran out.
    #[error("too many steps: {max_steps} taken, stopped at t = {t}")]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The budget.
        max_steps: usize,
    },
    /// An option (tolerance, parameter) is outside its allowed range.
    #[error("invalid option `{name}` = {value}: {allowed}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Its value, formatted.
        value: String,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// The method needs something the system does not provide.
    #[error("method `{method}` cannot run this system: {reason}")]
    Unsupported {
        /// Method id.
        method: String,
        /// Why.
        reason: String,
    },
    /// Requested output times must be non-decreasing.
    #[error("output times not sorted: times[{index}] = {t} < previous {previous}")]
    UnsortedOutputTimes {
        /// Index of the first out-of-order time.
        index: usize,
        /// The time before it.
        previous: f64,
        /// The offending time.
        t: f64,
    },
    /// A requested output time lies outside the integration interval (or is NaN).
    #[error("output time times[{index}] = {t} outside [{t0}, {t1}]")]
    OutputTimeOutOfRange {
        /// Index of the offending time.
        index: usize,
        /// The offending time.
        t: f64,
        /// Start of the interval.
        t0: f64,
        /// End of the interval.
        t1: f64,
    },
    /// No method with this id is in the catalog.
    #[error("unknown method id `{id}`")]
    UnknownMethod {
        /// The id asked for.
        id: String,
    },
    /// An event function returned NaN.
    #[error("event function {index} returned {value} at t = {t}")]
    EventNotFinite {
        /// Index of the event in the options' list.
        index: usize,
        /// Time at which it was evaluated.
        t: f64,
        /// The value it returned.
        value: f64,
    },
    /// The solution was asked for its dense output, which the solve did
    /// not keep.
    #[error("the solve kept no dense output: set SolveOptions::dense to true")]
    NoDenseOutput,
    /// A time outside the interval a solution covers.
    #[error("t = {t} is outside the solution's interval [{t0}, {t_end}]")]
    TimeOutOfRange {
        /// The time asked for.
        t: f64,
        /// Start of the solution.
        t0: f64,
        /// End of the solution.
        t_end: f64,
    },
}

impl OdeError {
    /// Attach a step time to a linear-solver error.
    pub fn linear(t: f64, source: LinearError) -> Self {
        OdeError::Linear { t, source }
    }

    /// `true` for a failure of an implicit stage at this Δt that a smaller
    /// Δt may avoid (Newton diverging or not converging, non-finite values,
    /// a singular or non-SPD W, CG not converging): an adaptive method
    /// rejects the step. Any other error is a set-up error that ends the solve.
    pub(crate) fn may_pass_with_smaller_step(&self) -> bool {
        match self {
            OdeError::NewtonDiverged { .. }
            | OdeError::NewtonNotConverged { .. }
            | OdeError::NonFinite { .. }
            | OdeError::NonFiniteJacobian { .. } => true,
            OdeError::Linear { source, .. } => matches!(
                source,
                LinearError::Singular { .. }
                    | LinearError::NotSpd { .. }
                    | LinearError::NotConverged { .. }
                    | LinearError::Preconditioner { .. }
            ),
            _ => false,
        }
    }
}

/// Check a step size: finite and strictly positive.
#[inline]
pub fn check_dt(dt: f64) -> Result<(), OdeError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(OdeError::InvalidStep { dt })
    }
}

/// Check a slice length against the expected dimension.
#[inline]
pub fn check_dim(what: &'static str, expected: usize, found: usize) -> Result<(), OdeError> {
    if expected == found {
        Ok(())
    } else {
        Err(OdeError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

/// Check that every component is finite; report the first that is not.
///
/// Called once per step on the new state, so a blow-up surfaces as an error at
/// the step where it happened instead of as NaNs further down.
pub fn check_finite(t: f64, y: &[f64]) -> Result<(), OdeError> {
    // v·0 is 0 for finite v and NaN otherwise; the lane-wise sum vectorises,
    // and only on failure do we search for the culprit.
    if crate::explicit::kernels::all_finite(y) {
        return Ok(());
    }
    let index = y.iter().position(|v| !v.is_finite()).unwrap_or(0);
    Err(OdeError::NonFinite {
        t,
        index,
        value: y.get(index).copied().unwrap_or(f64::NAN),
    })
}
