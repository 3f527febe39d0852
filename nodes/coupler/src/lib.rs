//! # brash-coupler — water on the ice, ice on the hull (paper §2.3, §4.3–4.4)
//!
//! Work in progress (issue 6). What exists:
//!
//! * [`hydrostatics`] — the submerged spherical cap of a sphere at the free surface: volume,
//!   centroid, waterplane area, and the equilibrium draft of a floating sphere;
//! * [`floating`] — a sphere heaving in still water: buoyancy, drag, implicit added mass;
//! * [`drag`] — Morison drag (Eq. 14) and the terminal velocity it gives;
//! * [`resistance`] — reference formulas for the ice resistance in a brash channel: the
//!   Finnish-Swedish Ice Class Rules R_CH and the paper's Dubrovin load (Eq. 17–19).

#![warn(missing_docs)]

pub mod drag;
pub mod floating;
pub mod hydrostatics;
pub mod resistance;
