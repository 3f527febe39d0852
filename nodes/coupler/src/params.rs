//! The coupler node's parameters (`[nodes.NAME.params]`, all optional), checked by the launcher
//! before any process starts.
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `fluid` | `"still"` (calm water, z = 0) or `"potential"` (the fluid node's flow around the hull, on `flow_field`) | `"potential"` if `flow_field` is wired, else `"still"` |
//! | `water` | `{ density_kg_m3, gravity_m_s2, drag_coefficient, rotation_damping, added_mass_coefficient, lift, lift_coefficient, viscosity_pa_s }` | 1025, 9.81, 1.0, 1.0, 0.5, false, 1.615, 1.88e-3 |
//! | `ice_thickness_m` | thickness of the plate pieces | the run's scene (the DEM node's ice) |
//! | `bow` | `{ panels = [...] }` or `{ x_from_m, z_range_m }` (hull frame: x from midship, z from the keel) | the forward quarter of the hull, from the keel to the deck |
//! | `jam` | `{ speed_loss, ship_mass_kg }`: the jam check ([`crate::jam`]) | 0.1; ρ_w × the hull's displacement |
//! | `report` | JSON report path (relative to the launch file) | beside the recording, `NAME.coupler.json` |

use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::ice_load::BowArea;
use crate::piece_forces::WaterModel;

/// The water the pieces float in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FluidModel {
    /// Calm water, the free surface at z = 0.
    Still,
    /// The fluid node's potential flow around the hull, received on `flow_field`.
    Potential,
}

impl FluidModel {
    /// The name used in launch files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            FluidModel::Still => "still",
            FluidModel::Potential => "potential",
        }
    }
}

/// Parameters of the coupler node.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct CouplerParams {
    /// The water model (default: what the wiring says, see the table above).
    pub fluid: Option<FluidModel>,
    /// Water and coefficients.
    pub water: WaterModel,
    /// Ice thickness, m (default: the run's scene).
    pub ice_thickness_m: Option<f64>,
    /// The bow high-pressure area.
    pub bow: Option<BowArea>,
    /// The jam check ([`crate::jam`]): the fraction of the ship's speed whose loss to resistance
    /// above the mean flags the loads (0.1), and the ship's mass, kg (its displacement in water).
    pub jam: JamParams,
    /// Report path.
    pub report: Option<std::path::PathBuf>,
}

/// The jam check's parameters.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JamParams {
    /// The fraction of the ship's speed whose loss flags a jam.
    pub speed_loss: f64,
    /// The ship's mass, kg (default: ρ_w × its displacement).
    pub ship_mass_kg: Option<f64>,
}

impl Default for JamParams {
    fn default() -> Self {
        JamParams {
            speed_loss: 0.1,
            ship_mass_kg: None,
        }
    }
}

impl CouplerParams {
    /// Checks every value, naming the key and what is allowed.
    pub fn check(&self) -> Result<(), ParamError> {
        if !(self.jam.speed_loss > 0.0 && self.jam.speed_loss.is_finite()) {
            return Err(ParamError::value(
                "jam.speed_loss",
                self.jam.speed_loss,
                "must be > 0",
            ));
        }
        if let Some(m) = self.jam.ship_mass_kg
            && !(m > 0.0 && m.is_finite())
        {
            return Err(ParamError::value("jam.ship_mass_kg", m, "must be > 0"));
        }
        if let Some(h) = self.ice_thickness_m
            && !(h > 0.0 && h.is_finite())
        {
            return Err(ParamError::value("ice_thickness_m", h, "must be > 0"));
        }
        Ok(())
    }

    /// The water model: the parameter, else `potential` exactly when `flow_field` is wired; an
    /// error when the parameter and the wiring disagree.
    pub fn fluid_model(&self, flow_field_wired: bool) -> Result<FluidModel, ParamError> {
        match (self.fluid, flow_field_wired) {
            (None, false) | (Some(FluidModel::Still), false) => Ok(FluidModel::Still),
            (None, true) | (Some(FluidModel::Potential), true) => Ok(FluidModel::Potential),
            (Some(FluidModel::Still), true) => Err(ParamError::value(
                "fluid",
                "\"still\"",
                "but flow_field is wired to this node: give fluid = \"potential\" or unwire it",
            )),
            (Some(FluidModel::Potential), false) => Err(ParamError::value(
                "fluid",
                "\"potential\"",
                "needs the flow_field channel from a fluid node wired to this node",
            )),
        }
    }
}
