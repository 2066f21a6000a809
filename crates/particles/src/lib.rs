//! # particles: F = ma particle systems on the `ode` steppers
//!
//! The lecture's slides "Particle" to "Friction" as a library: particles in
//! structure-of-arrays storage with only the attributes a scene uses;
//! dynamic and kinematic ("infinite mass") particles; forces composed as
//! tuples ([`Force`]); colliders and the lecture's collision response with
//! restitution and static/kinetic friction ([`respond`]); sphere–sphere
//! contacts with a hashed-grid broadphase ([`BallContacts`]); JSON scenes
//! ([`scene`]); runs that record invariants ([`run`]); and, with the
//! default feature `render`, pictures (`render`, `output`).
//!
//! A [`ParticleSystem`] is an [`ode::mechanical::MechanicalSystem`]; the
//! scene chooses the integrator by id and Δt: any first-order id of
//! `ode::Catalog::standard()` (run through [`ode::mechanical::FirstOrder`],
//! collisions after each step) or any mechanical id of
//! `ode::mechanical::catalog()` (collisions at the stepper's hooks; for
//! `lecture_newmark` at the lecture's steps 2 and 5).
//!
//! Shipped scenes (`crates/particles/scenes/`): `bouncing_ball`, `room`,
//! `cloth` (with `lecture_newmark`), `magnets`, `leaves`, `paddle`. Run one
//! and get its invariants (JSON), frames (SVG, PNG) and a GIF with
//! `cargo run --release -p particles --example run_scene -- SCENE.json OUT_DIR`.
#![warn(missing_docs)]

pub mod collide;
pub mod error;
pub mod force;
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

pub use collide::{
    BallContacts, Collider, ContactStats, HashGrid, Material, Shape, Side, respond, two_body,
};

pub use error::ParticleError;
pub use force::{Drag, Energy, Field, Force, Gravity, Magnets, Pairwise, Spring, Springs, Wind};
#[cfg(feature = "render")]
pub use output::{SceneOutput, run_scene};
pub use path::Path;
pub use run::{RunReport, Simulation, integrator_ids};
pub use scene::{Scene, SceneSpec};
pub use store::Particles;
pub use system::{Invariants, ParticleSystem};
