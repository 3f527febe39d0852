//! The scene several nodes of a run must agree on: the ship, its track and speed, the ice it
//! meets and the interval of the ice loads.
//!
//! It is resolved once, by the launcher, from the parameters of the node that owns it (the DEM
//! node, whose scene it is) and handed to every node with the run's plan — so it is recorded
//! with the plan, and a replay of any node sees exactly the scene of the recorded run. No node
//! reads another node's parameters.

use serde::{Deserialize, Serialize};

use crate::HullParams;

/// One knot, m/s.
pub const KNOT_M_S: f64 = 1852.0 / 3600.0;

/// What the DEM, fluid, coupler and FEM nodes share about the run's ship and ice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShipScene {
    /// The node whose parameters this scene was resolved from (the DEM node).
    pub owner: String,
    /// The hull, shared by every stage.
    pub hull: HullParams,
    /// Ship speed, kn (it sails along +x of the world at this speed).
    pub speed_kn: f64,
    /// World x of the hull frame's origin (midship, keel, centreline) at t = 0, m; y = 0 and
    /// z = −draught (the waterline is the world's z = 0).
    pub origin_x0_m: f64,
    /// Thickness of the ice pieces, m.
    pub ice_thickness_m: f64,
    /// Interval of the ice-load samples the owner publishes (`hull_panel_loads`), s.
    pub load_interval_s: f64,
    /// Interval of the exchange of states and forces with the coupler, s.
    pub coupling_interval_s: f64,
}

impl ShipScene {
    /// Ship speed, m/s.
    pub fn speed_m_s(&self) -> f64 {
        self.speed_kn * KNOT_M_S
    }

    /// World position of the hull frame's origin (midship, keel, centreline) at `time_s`, m.
    pub fn hull_origin_m(&self, time_s: f64) -> [f64; 3] {
        [
            self.origin_x0_m + self.speed_kn * KNOT_M_S * time_s,
            0.0,
            -self.hull.draught_m,
        ]
    }

    /// World position of the ship's waterline origin (midship, centreline, z = 0) at `time_s`, m.
    pub fn waterline_origin_m(&self, time_s: f64) -> [f64; 3] {
        let o = self.hull_origin_m(time_s);
        [o[0], o[1], o[2] + self.hull.draught_m]
    }
}
