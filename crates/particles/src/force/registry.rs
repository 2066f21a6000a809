//! The registry of forces a JSON scene can name under `forces`: one
//! [`ForceEntry`] per force, each defined next to its force.

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::Force;
use crate::error::ParticleError;
use crate::store::Particles;

/// What a force builder may look at: the particles built so far (all of
/// them: `forces` is read after `particles`, `lattices`, `cloths` and
/// `emitters`), the step size (for ranges that depend on Δt) and the JSON
/// path of its entry (for error messages).
#[derive(Debug)]
pub struct BuildCtx<'a> {
    /// The scene's particles.
    pub particles: &'a Particles,
    /// Step size Δt (s).
    pub dt: f64,
    /// JSON path of the entry, e.g. `forces.drag`.
    pub at: String,
}

impl BuildCtx<'_> {
    /// Parse the entry's JSON into its spec type, reporting the path of a
    /// bad value below the entry.
    pub fn parse<T: DeserializeOwned>(&self, v: &serde_json::Value) -> Result<T, ParticleError> {
        serde_path_to_error::deserialize(v).map_err(|e| {
            let inner = e.path().to_string();
            ParticleError::Parse {
                path: if inner == "." {
                    self.at.clone()
                } else {
                    format!("{}.{inner}", self.at)
                },
                message: e.inner().to_string(),
            }
        })
    }

    /// JSON path of a field of the entry.
    pub fn field(&self, name: &str) -> String {
        format!("{}.{name}", self.at)
    }

    /// Smallest mass among dynamic particles (∞ if there are none).
    pub fn min_mass(&self) -> f64 {
        let mut w: f64 = 0.0;
        self.particles
            .inv_mass()
            .for_each_run(|_, wi| w = w.max(wi));
        1.0 / w
    }
}

/// A builder of a force from its JSON value.
pub type Builder =
    fn(&serde_json::Value, &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError>;

/// A check that parses the value and serialises it back with every default
/// filled in (the scene-format page is tested against it).
pub type Canonical = fn(&serde_json::Value, &BuildCtx) -> Result<serde_json::Value, ParticleError>;

/// One force a scene can switch on.
#[derive(Debug, Clone, Copy)]
pub struct ForceEntry {
    /// The key under `forces` (stable: scene files name it).
    pub key: &'static str,
    /// One line for listings and the scene-format page.
    pub summary: &'static str,
    /// Build the force (validating every field).
    pub build: Builder,
    /// Parse and re-serialise with defaults.
    pub canonical: Canonical,
}

/// [`Canonical`] for a spec type.
pub fn canonical<T: Serialize + DeserializeOwned>(
    v: &serde_json::Value,
    ctx: &BuildCtx,
) -> Result<serde_json::Value, ParticleError> {
    let spec: T = ctx.parse(v)?;
    serde_json::to_value(spec).map_err(|e| ParticleError::Parse {
        path: ctx.at.clone(),
        message: e.to_string(),
    })
}

/// Every force, in the order a scene sums them. Adding a force: a file
/// with the type, its spec and a `pub(crate) const ENTRY: ForceEntry`, and
/// one line here.
pub fn registry() -> &'static [ForceEntry] {
    &[
        super::gravity::ENTRY,
        super::wind::ENTRY,
        super::drag::ENTRY,
        super::magnet::ENTRY,
        super::spring::ENTRY,
        super::pairwise::ENTRY,
        super::propulsion::ENTRY,
    ]
}
