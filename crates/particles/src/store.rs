//! Structure-of-arrays particle storage (slide "Particle": "a point in space
//! with some attributes ... the attributes are what makes different kinds of
//! particles").
//!
//! Mass is stored as inverse mass so that a kinematic ("infinite mass",
//! slide "Particle Motion") particle is simply `inv_mass = 0`. Attributes
//! are [`Column`]s, runs of equal values, so a lattice of identical
//! particles stores one mass and one radius. Optional attributes (radius,
//! magnetic charge, kind, birth time) exist only when a scene asks for
//! them: an unused attribute is `None` and costs no memory. The per-degree-
//! of-freedom copy of the inverse mass that generic `ode` steppers read is
//! built the first time one asks for it, so a fused step never pays for it.

use std::sync::OnceLock;

use crate::column::Column;
use crate::error::ParticleError;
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
/// assert_eq!(p.inv_mass_of(a), 0.5);
/// assert_eq!(p.inv_mass_of(b), 0.0);
/// assert!(p.radius().is_none());
/// ```
#[derive(Debug, Clone, Default)]
pub struct Particles {
    inv_mass: Column<f64>,
    x0: Vec<f64>,
    v0: Vec<f64>,
    radius: Option<Column<f64>>,
    charge: Option<Column<f64>>,
    kind: Option<Column<u32>>,
    birth: Option<Column<f64>>,
    kinematic: Vec<(usize, Path)>,
    inv_mass_dof: OnceLock<Vec<f64>>,
}

/// Largest particle count: indices are stored as `u32` (grid buckets,
/// attribute runs).
pub const MAX_PARTICLES: usize = u32::MAX as usize;

impl Particles {
    /// No particles.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reserve room for `additional` more particles' state, failing with
    /// [`ParticleError::TooManyParticles`] instead of aborting when the
    /// count exceeds [`MAX_PARTICLES`] or the allocation fails.
    pub fn try_reserve(&mut self, additional: usize, field: &str) -> Result<(), ParticleError> {
        let total = self.len().checked_add(additional);
        let err = || ParticleError::TooManyParticles {
            field: field.to_string(),
            count: total.unwrap_or(usize::MAX) as u128,
            limit: MAX_PARTICLES as u128,
            reason: "the particle index limit or the memory available",
        };
        match total {
            Some(t) if t <= MAX_PARTICLES => {}
            _ => return Err(err()),
        }
        let dofs = additional.checked_mul(3).ok_or_else(err)?;
        self.x0.try_reserve_exact(dofs).map_err(|_| err())?;
        self.v0.try_reserve_exact(dofs).map_err(|_| err())?;
        Ok(())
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

    /// Add an inert particle at `x`: inverse mass 0 and no path, so it
    /// stays where it is and no force, collider or contact sees it
    /// (emitters keep unborn and dead particles so); returns its index.
    pub fn push_inert(&mut self, x: V3) -> usize {
        self.push(0.0, x, [0.0; 3])
    }

    fn push(&mut self, w: f64, x: V3, v: V3) -> usize {
        let i = self.inv_mass.len();
        self.inv_mass.push(w);
        self.x0.extend_from_slice(&x);
        self.v0.extend_from_slice(&v);
        for attr in [&mut self.radius, &mut self.charge, &mut self.birth]
            .into_iter()
            .flatten()
        {
            attr.push(0.0);
        }
        if let Some(k) = &mut self.kind {
            k.push(0);
        }
        self.inv_mass_dof = OnceLock::new();
        i
    }

    /// Set the radius of particle `i`, creating the radius attribute (0 for
    /// every other particle) on first use.
    pub fn set_radius(&mut self, i: usize, r: f64) {
        let n = self.len();
        self.radius
            .get_or_insert_with(|| Column::uniform(n, 0.0))
            .set(i, r);
    }

    /// Set the magnetic monopole charge q of particle `i` (attribute created on
    /// first use).
    pub fn set_charge(&mut self, i: usize, q: f64) {
        let n = self.len();
        self.charge
            .get_or_insert_with(|| Column::uniform(n, 0.0))
            .set(i, q);
    }

    /// Set the kind (colour / animal type) of particle `i` (attribute created
    /// on first use).
    pub fn set_kind(&mut self, i: usize, k: u32) {
        let n = self.len();
        self.kind
            .get_or_insert_with(|| Column::uniform(n, 0))
            .set(i, k);
    }

    /// Set the birth time of particle `i` (emitters; attribute created on
    /// first use).
    pub fn set_birth(&mut self, i: usize, t: f64) {
        let n = self.len();
        self.birth
            .get_or_insert_with(|| Column::uniform(n, 0.0))
            .set(i, t);
    }

    /// Store inverse masses and birth times one per particle, so that
    /// births and deaths during a run ([`Particles::set_inv_mass`],
    /// [`Particles::set_birth`]) never allocate.
    pub fn make_mutable(&mut self) {
        self.inv_mass.make_dense();
        let n = self.len();
        self.birth
            .get_or_insert_with(|| Column::uniform(n, 0.0))
            .make_dense();
    }

    /// Make particle `i` dynamic with inverse mass `w` (> 0) or inert
    /// (`w` = 0; not on any path, it stays where it is); emitters use it
    /// for births and deaths.
    pub fn set_inv_mass(&mut self, i: usize, w: f64) {
        self.inv_mass.set(i, w);
        if let Some(dof) = self.inv_mass_dof.get_mut() {
            dof[3 * i..3 * i + 3].fill(w);
        }
    }

    /// Inverse masses (0 = kinematic or inert).
    pub fn inv_mass(&self) -> &Column<f64> {
        &self.inv_mass
    }

    /// Inverse mass of particle `i`.
    #[inline]
    pub fn inv_mass_of(&self, i: usize) -> f64 {
        self.inv_mass.get(i)
    }

    /// Inverse mass per degree of freedom (each particle's value three
    /// times), built on first use (24 B per particle from then on).
    pub fn inv_mass_dof(&self) -> &[f64] {
        self.inv_mass_dof.get_or_init(|| {
            let mut out = Vec::with_capacity(3 * self.len());
            self.inv_mass
                .for_each_run(|r, w| out.extend(std::iter::repeat_n(w, 3 * r.len())));
            out
        })
    }

    /// Mass of particle `i` (∞ for a kinematic one).
    pub fn mass(&self, i: usize) -> f64 {
        1.0 / self.inv_mass.get(i)
    }

    /// Initial positions, flattened (x₀, y₀, z₀, x₁, ...); empty once a
    /// [`Simulation`](crate::Simulation) has taken them as its state.
    pub fn x0(&self) -> &[f64] {
        &self.x0
    }

    /// Initial velocities, flattened; empty once taken.
    pub fn v0(&self) -> &[f64] {
        &self.v0
    }

    /// Move the initial state out (a simulation makes it its state instead
    /// of copying it).
    pub fn take_initial_state(&mut self) -> (Vec<f64>, Vec<f64>) {
        (std::mem::take(&mut self.x0), std::mem::take(&mut self.v0))
    }

    /// Overwrite the initial state of particle `i`.
    pub fn set_initial(&mut self, i: usize, x: V3, v: V3) {
        crate::v3::set(&mut self.x0, i, x);
        crate::v3::set(&mut self.v0, i, v);
    }

    /// Radii, if the scene has them.
    pub fn radius(&self) -> Option<&Column<f64>> {
        self.radius.as_ref()
    }

    /// `true` if particles have radii.
    pub fn has_radius(&self) -> bool {
        self.radius.is_some()
    }

    /// Radius of particle `i` (0 without the attribute).
    #[inline]
    pub fn radius_of(&self, i: usize) -> f64 {
        self.radius.as_ref().map_or(0.0, |r| r.get(i))
    }

    /// Largest radius (0 without the attribute).
    pub fn max_radius(&self) -> f64 {
        let mut m: f64 = 0.0;
        if let Some(r) = &self.radius {
            r.for_each_run(|_, v| m = m.max(v));
        }
        m
    }

    /// Magnetic charges, if the scene has them.
    pub fn charge(&self) -> Option<&Column<f64>> {
        self.charge.as_ref()
    }

    /// Kinds, if the scene has them.
    pub fn kind(&self) -> Option<&Column<u32>> {
        self.kind.as_ref()
    }

    /// Birth times, if the scene has an emitter.
    pub fn birth(&self) -> Option<&Column<f64>> {
        self.birth.as_ref()
    }

    /// `true` if particle i is kinematic (on a path; not merely inert).
    pub fn is_kinematic(&self, i: usize) -> bool {
        self.kinematic.binary_search_by_key(&i, |(k, _)| *k).is_ok()
    }

    /// Kinematic particles with their paths.
    pub fn kinematic(&self) -> &[(usize, Path)] {
        &self.kinematic
    }

    /// Heap bytes held by the attributes and the initial state (the
    /// per-particle memory a scene pays; see `tests/memory.rs`).
    pub fn heap_bytes(&self) -> usize {
        let col = |c: &Option<Column<f64>>| c.as_ref().map_or(0, Column::heap_bytes);
        self.inv_mass.heap_bytes()
            + 8 * (self.x0.capacity() + self.v0.capacity())
            + col(&self.radius)
            + col(&self.charge)
            + col(&self.birth)
            + self.kind.as_ref().map_or(0, Column::heap_bytes)
            + self.inv_mass_dof.get().map_or(0, |d| 8 * d.capacity())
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
