//! # brash-hull — the parametric hull every stage shares (issue 4)
//!
//! One ship from its main dimensions, so the DEM, fluid and FEM nodes see the same hull:
//! [`HullParams`] (length, breadth, draught, depth, parallel mid-body, bow and stern lengths, stem
//! angle, waterline entrance half-angle, bow flare) gives the half-breadth anywhere
//! ([`HullParams::half_breadth_m`]) and a closed triangle mesh with hull panels
//! ([`HullParams::mesh`]).
//!
//! Frames: construction coordinates x from the aft perpendicular forward, y to port, z up from
//! the keel; the waterline is z = T and the forward perpendicular is where the design waterline
//! meets the stem. The *hull frame* of `HullTriangle` vertices has its origin at midship
//! (x = L/2), on the keel, on the centreline.
//!
//! Waterline shape: in the bow, y = (B/2)(1 − ξ^p) with ξ running from the end of the parallel
//! mid-body to the stem, and p = 2 L_bow tan α₀ / B so that the waterline meets the stem at the
//! entrance half-angle α₀. The stem is a straight line at angle φ to the waterline. Above the
//! waterline the bow flares out by up to tan(flare) per metre of height, most at mid-run and
//! closing at the stem. The stern is a parabolic run, y = (B/2)(1 − η²), with vertical sides.

#![warn(missing_docs)]

mod mesh;
mod params;
pub mod scene;

pub use mesh::{HullMesh, Panel, PanelGeometry, panel_geometry};
pub use params::{HullError, HullParams};
pub use scene::{KNOT_M_S, ShipScene};
