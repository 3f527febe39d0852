//! # brash-coupler — water on the ice, ice on the hull (paper §2.3, §4.3–4.4)
//!
//! Issue 6, in part: still water and the ice load exist; the potential-flow model does not yet.
//!
//! * [`hydrostatics`] — the submerged spherical cap of a sphere at the free surface: volume,
//!   centroid, waterplane area, and the equilibrium draft of a floating sphere;
//! * [`floating`] — a sphere heaving in still water: buoyancy, drag, implicit added mass;
//! * [`drag`] — Morison drag (Eq. 14) and the terminal velocity it gives;
//! * [`piece_forces`] — buoyancy, drag and rotational damping on whole pieces (plates of
//!   overlapping spheres by column quadrature of their union) in still water;
//! * [`ice_load`] — the DEM's panel loads summed over the bow area and the hull (the ice-load
//!   channel), and the mean ice resistance;
//! * [`in_process`] — DEM and still water stepped together in one process (benchmarks, tests);
//! * [`node`] — the coupler as a process: lock-step answers to the DEM, ice load out;
//! * [`resistance`] — reference formulas for the ice resistance in a brash channel: the
//!   Finnish-Swedish Ice Class Rules R_CH (with its ship data measured on the parametric hull)
//!   and the paper's Dubrovin load (Eq. 17–19).

#![warn(missing_docs)]

pub mod drag;
pub mod floating;
pub mod hydrostatics;
pub mod ice_load;
pub mod in_process;
pub mod node;
pub mod piece_forces;
pub mod resistance;
