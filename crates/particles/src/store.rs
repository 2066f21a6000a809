//! Structure-of-arrays particle storage (slide "Particle": "a point in space
//! with some attributes ... the attributes are what makes different kinds of
//! particles").
//!
//! Mass is stored as inverse mass so that a kinematic ("infinite mass",
//! slide "Particle Motion") particle is simply `inv_mass = 0`. Optional
//! attributes (radius, magnetic charge, kind) exist only when a scene asks for
//! them: an unused attribute is `None` and costs no memory.

use crate::path::Path;
use crate::v3::V3;

/// Particle attributes and initial state, one entry per particle.
///
/// ```
/// use particles::{Particles, Path};
/// let mut p = Particles::new();
/// let a = p.push_dynamic(2.0, [0.0; 3], [1.0, 0.0, 0.0]);
/// let b = p.push_kinematic(Path::Static { at: [1.0, 0.0, 0.0] });
/// assert_eq!(p.len(), 2);
/// assert_eq!(p.inv_mass()[a], 0.5);
/// assert_eq!(p.inv_mass()[b], 0.0);
/// assert!(p.radius().is_none());
/// ```
#[derive(Debug, Clone, Default)]
pub struct Particles {
    inv_mass: Vec<f64>,
    inv_mass_dof: Vec<f64>,
    x0: Vec<f64>,
    v0: Vec<f64>,
    radius: Option<Vec<f64>>,
    charge: Option<Vec<f64>>,
    kind: Option<Vec<u32>>,
    kinematic: Vec<(usize, Path)>,
}

impl Particles {
    /// No particles.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.inv_mass.len()
    }

    /// `true` if there are none.
    pub fn is_empty(&self) -> bool {
        self.inv_mass.is_empty()
    }

    /// Add a dynamic particle of mass `mass` (> 0, checked by the scene
    /// loader; asserted here) and return its index.
    #[track_caller]
    pub fn push_dynamic(&mut self, mass: f64, x: V3, v: V3) -> usize {
        assert!(mass > 0.0 && mass.is_finite(), "dynamic mass must be > 0");
        self.push(1.0 / mass, x, v)
    }

    /// Add a kinematic particle on `path` (infinite mass) and return its index.
    pub fn push_kinematic(&mut self, path: Path) -> usize {
        let (x, v) = path.eval(0.0);
        let i = self.push(0.0, x, v);
        self.kinematic.push((i, path));
        i
    }

    fn push(&mut self, w: f64, x: V3, v: V3) -> usize {
        let i = self.inv_mass.len();
        self.inv_mass.push(w);
        self.inv_mass_dof.extend_from_slice(&[w; 3]);
        self.x0.extend_from_slice(&x);
        self.v0.extend_from_slice(&v);
        for attr in [&mut self.radius, &mut self.charge].into_iter().flatten() {
            attr.push(0.0);
        }
        if let Some(k) = &mut self.kind {
            k.push(0);
        }
        i
    }

    /// Set the radius of particle `i`, creating the radius attribute (0 for
    /// every other particle) on first use.
    pub fn set_radius(&mut self, i: usize, r: f64) {
        let n = self.len();
        self.radius.get_or_insert_with(|| vec![0.0; n])[i] = r;
    }

    /// Set the magnetic monopole charge q of particle `i` (attribute created on
    /// first use).
    pub fn set_charge(&mut self, i: usize, q: f64) {
        let n = self.len();
        self.charge.get_or_insert_with(|| vec![0.0; n])[i] = q;
    }

    /// Set the kind (colour / animal type) of particle `i` (attribute created
    /// on first use).
    pub fn set_kind(&mut self, i: usize, k: u32) {
        let n = self.len();
        self.kind.get_or_insert_with(|| vec![0; n])[i] = k;
    }

    /// Inverse mass per particle (0 = kinematic).
    pub fn inv_mass(&self) -> &[f64] {
        &self.inv_mass
    }

    /// Inverse mass per degree of freedom (each particle's value three times).
    pub fn inv_mass_dof(&self) -> &[f64] {
        &self.inv_mass_dof
    }

    /// Mass of particle `i` (∞ for a kinematic one).
    pub fn mass(&self, i: usize) -> f64 {
        1.0 / self.inv_mass[i]
    }

    /// Initial positions, flattened (x₀, y₀, z₀, x₁, ...).
    pub fn x0(&self) -> &[f64] {
        &self.x0
    }

    /// Initial velocities, flattened.
    pub fn v0(&self) -> &[f64] {
        &self.v0
    }

    /// Radii, if the scene has them.
    pub fn radius(&self) -> Option<&[f64]> {
        self.radius.as_deref()
    }

    /// Magnetic charges, if the scene has them.
    pub fn charge(&self) -> Option<&[f64]> {
        self.charge.as_deref()
    }

    /// Kinds, if the scene has them.
    pub fn kind(&self) -> Option<&[u32]> {
        self.kind.as_deref()
    }

    /// Kinematic particles with their paths.
    pub fn kinematic(&self) -> &[(usize, Path)] {
        &self.kinematic
    }

    /// Overwrite the kinematic particles' positions and velocities with their
    /// paths at time `t`.
    pub fn prescribe(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        for (i, path) in &self.kinematic {
            let (p, w) = path.eval(t);
            crate::v3::set(x, *i, p);
            crate::v3::set(v, *i, w);
        }
    }
}
