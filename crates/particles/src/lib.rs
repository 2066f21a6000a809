//! # particles: F = ma particle systems on the `ode` steppers
//!
//! The lecture's slides "Particle" to "Friction" as a library: particles in
//! structure-of-arrays storage with only the attributes a scene uses
//! ([`Particles`], attributes as runs of equal values, [`mod@column`]);
//! dynamic and kinematic ("infinite mass") particles; forces composed as
//! tuples or as an open list built from a registry ([`Force`],
//! [`ForceList`], [`force::registry`]); colliders that may move and spin,
//! with the lecture's collision response, restitution and static/kinetic
//! friction, resting-contact detection and swept tests for fast particles
//! ([`collide`]); sphere–sphere contacts with friction and a hashed-grid
//! broadphase ([`BallContacts`]); emitters ([`emitter`]); JSON scenes
//! ([`scene`], every field in `SCENES.md`); runs that record invariants and
//! an energy ledger ([`run`], [`ledger`]) and fail loudly (non-finite
//! states, impossible particle counts, out-of-range parameters, an opt-in
//! [`Guard`]); and, with the default feature `render`, pictures (`render`,
//! `output`).
//!
//! A [`ParticleSystem`] is an [`ode::mechanical::MechanicalSystem`]; the
//! scene chooses the integrator by id and Δt: any first-order id of
//! `ode::Catalog::standard()` (run through [`ode::mechanical::FirstOrder`],
//! collisions after each step) or any mechanical id of
//! `ode::mechanical::catalog()` (collisions at the stepper's hooks; for
//! `lecture_newmark` at the lecture's steps 2 and 5). `symplectic_euler`
//! over uniform forces (gravity, drag, uniform wind) runs as one fused pass
//! ([`fused`]).
//!
//! Shipped scenes (`crates/particles/scenes/`): `bouncing_ball`, `room`,
//! `cloth` (with `lecture_newmark`), `magnets`, `leaves`, `paddle`, `flock`,
//! `fountain`. Run one and get its invariants (JSON), frames (SVG, PNG) and
//! a GIF with
//! `cargo run --release -p particles --example run_scene -- SCENE.json OUT_DIR`.
#![warn(missing_docs)]

pub mod collide;
pub mod column;
pub mod emitter;
pub mod error;
pub mod force;
pub mod fused;
pub mod ledger;
#[cfg(feature = "render")]
pub mod output;
pub mod path;
#[cfg(feature = "render")]
pub mod render;
pub mod run;
pub mod scene;
pub mod store;
pub mod system;
pub mod v3;
pub mod validate;

pub use collide::{
    BallContacts, Collider, ContactStats, Frame, HashGrid, Material, Shape, Side, Spin, respond,
    two_body,
};

pub use emitter::{Emitter, EmitterSpec};
pub use error::ParticleError;
pub use force::{
    Drag, Energy, Field, Force, ForceList, Gravity, Magnets, Pairwise, Power, Propulsion, Sheet,
    Spring, Springs, Uniform, Wind,
};
pub use ledger::{EnergyBudget, EnergyLedger};
#[cfg(feature = "render")]
pub use output::{SceneOutput, run_scene};
pub use path::Path;
pub use run::{Guard, RunReport, Simulation, integrator_ids, integrator_ids_in};
pub use scene::{Scene, SceneSpec};
pub use store::Particles;
pub use system::{Invariants, ParticleSystem};
