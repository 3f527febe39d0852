//! # brash-dem — discrete-element brash ice (paper §2.2, §3.1, §4.1; Eq. 3–13)
//!
//! The ice as data, the physics that steps it, the channel scene, and the node around them:
//!
//! * contact laws — [`material`] (E*, R*, m*, G*), [`normal`] (Hertz with damping from the
//!   restitution coefficient, the no-tension clamp recalibrated so that the rebound still equals
//!   the target), [`tangential`] (Mindlin spring, Coulomb limit, history in the tangent plane),
//!   [`hertz_mindlin`] (the two in one evaluation, for the hot loop), [`bond`] (parallel bonds,
//!   Eq. 3–8: loads, stresses, failure);
//! * the ice — [`particles`] (spheres, rigid clumps, bonds, external loads), [`clump`] (mass
//!   properties of overlapping spheres, torque-free rotation), [`pieces`] (plate pieces and
//!   their exact-through-thickness mass properties);
//! * stepping — [`broad_phase`] (cell grid for sphere pairs, triangle grid for the hull),
//!   [`pair_list`] (the Verlet list with per-pair histories), [`mesh_contact`] (sphere–triangle
//!   contact, shared edges and vertices once), [`system`] (the stepper as a folder of stages,
//!   each timed: clumps, integration, neighbour search, walls, bonds, hull, contact forces,
//!   energy; `one_step` calls them in order), [`step_common`] (the scene's settings and the
//!   contact kernels the stages share), [`timestep`] (stable bounds and the refusal of an
//!   unsafe step), [`monitor`] (blow-ups caught and named); inside the crate, `first_half` (a
//!   sphere's half kick, drift and own loads), `force_pass` (sphere pairs scattered onto both
//!   spheres in per-thread blocks, the second half kick and the next step's first half),
//!   `team` (the stepper's threads, spinning between passes) and `chunk_claims` (who computes
//!   and who finishes each chunk, its states an enum);
//! * the scene — [`channel`] (filling by the inverse method), [`scene`] (hull, channel,
//!   level-ice edges, moving window);
//! * [`params`], [`stage`], [`node`] — the DEM node's parameters, its transport-free stage (one
//!   coupling interval at a time, the loads, the validity flag, the monitor) and the process
//!   around it (dry, or lock-step with the coupler).
//!
//! Verified against Chung & Ooi (2011) tests 1–7 (tests 4–7 in the sliding regime), bonds
//! (cantilever chain, stiffness, breaking), clumps and the hard cases of issue 4 (`tests/`).

#![warn(missing_docs)]

pub mod bond;
pub mod broad_phase;
pub mod channel;
pub(crate) mod chunk_claims;
pub mod clump;
pub(crate) mod first_half;
pub(crate) mod force_pass;
pub mod hertz_mindlin;
pub mod material;
pub mod mesh_contact;
pub mod monitor;
#[cfg(feature = "node")]
pub mod node;
pub mod normal;
pub mod pair_list;
pub mod params;
pub mod particles;
pub mod pieces;
pub mod scene;
pub mod stage;
pub mod step_common;
pub mod system;
pub mod tangential;
pub(crate) mod team;
pub mod timestep;
pub mod vec3;
