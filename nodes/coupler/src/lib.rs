//! # brash-coupler — water on the ice, ice on the hull (paper §2.3, §4.3–4.4)
//!
//! The water is still, or the potential flow around the ship that the fluid node computes
//! ([`brash_fluid`]) and publishes as a grid; the coupler samples it at every piece.
//!
//! * [`hydrostatics`] — the submerged spherical cap of a sphere at the free surface: volume,
//!   centroid, waterplane area, and the equilibrium draft of a floating sphere;
//! * [`floating`] — a sphere heaving in still water: buoyancy, drag, implicit added mass (the
//!   analytic reference of the piece model's heave);
//! * [`drag`] — Morison drag (Eq. 14) and the terminal velocity it gives;
//! * [`piece_forces`] — buoyancy, drag, added mass, lift and rotational damping on whole
//!   pieces (plates of overlapping spheres by column quadrature of their union), in still water
//!   or in the flow;
//! * [`ice_load`] — the DEM's panel loads summed over the bow area and the hull (the ice-load
//!   channel), and the mean ice resistance;
//! * [`in_process`] — DEM and coupler stepped together in one process (benchmarks, tests);
//! * [`params`] — the node's parameters and their checks;
//! * [`stage`] — the coupler's physics without transport, fed message by message;
//! * [`node`] — the coupler as a process: the stage on its ports;
//! * [`resistance`] — reference formulas for the ice resistance in a brash channel: the
//!   Finnish-Swedish Ice Class Rules R_CH (with its ship data measured on the parametric hull)
//!   and the paper's Dubrovin load (Eq. 17–19).

#![warn(missing_docs)]

pub mod drag;
pub mod floating;
pub mod hydrostatics;
pub mod ice_load;
pub mod in_process;
pub mod jam;
#[cfg(feature = "node")]
pub mod node;
pub mod params;
pub mod piece_forces;
pub mod resistance;
pub mod stage;
