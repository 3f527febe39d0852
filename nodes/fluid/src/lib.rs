//! # brash-fluid — the water around the ship (paper §2.1)
//!
//! The launch file picks the model: `still` water (no node needed: the coupler's hydrostatics
//! and drag against water at rest) or `potential`, the steady flow around the hull in the
//! ship's frame that this crate computes and the fluid node publishes once per run (the speed is
//! constant within a run; each sub-condition of speed is its own run):
//!
//! * [`panel`] — a flat source panel (Hess & Smith): its induced velocity, exact near it, a
//!   point source far away; velocity gradients;
//! * [`flow`] — the panel method: source densities from the no-flux condition, dense LU
//!   (faer), the double body's images in z = 0;
//! * [`body`] — panel meshes: the sphere of the verification case, the wetted hull of
//!   [`brash_hull`] (the same ship the DEM and FEM see);
//! * [`waves`] — the ship's Kelvin wave pattern from its sources (linear theory): elevation,
//!   orbital velocity, gradient;
//! * [`grid`] — the flow sampled on a ship-frame grid and interpolated (the compact form on the
//!   `flow_field` channel);
//! * [`ship`] — the hull's flow at one speed put together, and the grid's interpolation error;
//! * [`params`], [`stage`], [`node`] — the fluid node's parameters, the flow solved and sampled
//!   on its grid without transport, and the node that publishes it.

#![warn(missing_docs)]

pub mod body;
pub mod flow;
pub mod grid;
#[cfg(feature = "node")]
pub mod node;
pub mod panel;
pub mod params;
pub mod ship;
pub mod stage;
pub mod waves;
