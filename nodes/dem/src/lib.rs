//! # brash-dem — discrete-element brash ice (paper §2.2, Eq. 9–13)
//!
//! Work in progress (issue 4). What exists:
//!
//! * [`broad_phase`] — candidate pairs from a cell grid, in a fixed order;
//! * [`bond`] — parallel bonds (Eq. 3–8): loads, stresses, failure;
//! * [`channel`] — the brash ice channel filled to a concentration by the inverse method;
//! * [`clump`] — multi-sphere clumps: mass properties of overlapping spheres, free rotation;
//! * [`material`] — elastic materials and the effective contact values E*, R*, m*, G*;
//! * [`mesh_contact`] — sphere–triangle contact with shared edges and vertices counted once;
//! * [`normal`] — the Hertz normal contact law with viscous damping from the coefficient of
//!   restitution, including the no-tension clamp done right (damping recalibrated so that the
//!   rebound still equals the target);
//! * [`tangential`] — the Mindlin tangential spring with Coulomb limit and history kept in the
//!   tangent plane;
//! * [`system`] — spheres stepped in time with contacts, walls and gravity (velocity Verlet);
//! * [`timestep`] — the Rayleigh time and the Hertz contact time, and the refusal of an unsafe
//!   time step with the stable bound in the message.
//!
//! Verified against Chung & Ooi (2011) tests 1–7 (tests 4–7 in the sliding regime) (`tests/chung_ooi.rs`).

#![warn(missing_docs)]

pub mod bond;
pub mod broad_phase;
pub mod channel;
pub mod clump;
pub mod material;
pub mod mesh_contact;
pub mod monitor;
pub mod node;
pub mod normal;
pub mod pair_list;
pub mod particles;
pub mod pieces;
pub mod scene;
pub mod system;
pub mod tangential;
pub mod timestep;
