//! The mechanical (Newmark-family) steppers a scene can name by id.
//!
//! They come from `ode`'s mechanical catalog; until that exists in this
//! build no mechanical id is known and scenes use first-order ids.

use crate::error::ParticleError;
use crate::run::MechanicalStepper;

/// Ids of the mechanical steppers available.
pub fn ids() -> Vec<&'static str> {
    Vec::new()
}

/// Build the mechanical stepper `id` for `dof` degrees of freedom, or
/// `Ok(None)` if `id` is not a mechanical id.
pub fn build(id: &str, dof: usize) -> Result<Option<Box<dyn MechanicalStepper>>, ParticleError> {
    let _ = (id, dof);
    Ok(None)
}
