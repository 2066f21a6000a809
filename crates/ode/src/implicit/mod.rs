//! Implicit one-step methods (lecture slides "Backward Euler" to
//! "Trapezoidal Rule").

use crate::catalog::Catalog;

/// Add the implicit methods to the catalog.
pub(crate) fn register(_catalog: &mut Catalog) {}
