//! Main dimensions and the hull surface they define.

use serde::{Deserialize, Serialize};

/// Main dimensions and shape parameters of a hull. Lengths in m, angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HullParams {
    /// Length between perpendiculars L, m.
    pub length_m: f64,
    /// Moulded breadth B, m.
    pub breadth_m: f64,
    /// Design draught T, m.
    pub draught_m: f64,
    /// Moulded depth D, m.
    pub depth_m: f64,
    /// Length of the bow run (parallel mid-body end to the forward perpendicular), m.
    pub bow_length_m: f64,
    /// Length of the stern run (aft perpendicular to the parallel mid-body start), m.
    pub stern_length_m: f64,
    /// Stem angle φ to the waterline, degrees.
    pub stem_angle_deg: f64,
    /// Waterline entrance half-angle α₀ at the stem, degrees.
    pub entrance_half_angle_deg: f64,
    /// Bow flare above the waterline, degrees from vertical.
    pub flare_deg: f64,
}

/// Dimensions that do not make a hull.
#[derive(Debug, Clone, thiserror::Error)]
#[error("hull: {0}")]
pub struct HullError(pub String);

impl HullParams {
    /// A 120 m ice-class cargo ship. The paper's Supplementary Table S1 with its main dimensions
    /// is not available, so these are stated assumptions: B = 20 m, T = 7 m, D = 10 m, bow and
    /// stern runs of 35 m (50 m parallel mid-body), stem 30°, entrance half-angle 30°, flare 10°.
    pub fn ice_class_cargo_120m() -> HullParams {
        HullParams {
            length_m: 120.0,
            breadth_m: 20.0,
            draught_m: 7.0,
            depth_m: 10.0,
            bow_length_m: 35.0,
            stern_length_m: 35.0,
            stem_angle_deg: 30.0,
            entrance_half_angle_deg: 30.0,
            flare_deg: 10.0,
        }
    }

    /// The HSVA model-test ship (IO 509/12): 250 × 44 × 21.2 × 15 m at full scale, divided by
    /// `scale` (30.66 for the model). Only the main dimensions are published; the runs and angles
    /// are assumptions of the same kind as for the 120 m ship.
    pub fn hsva_panamax_bulker(scale: f64) -> HullParams {
        let s = 1.0 / scale;
        HullParams {
            length_m: 250.0 * s,
            breadth_m: 44.0 * s,
            draught_m: 15.0 * s,
            depth_m: 21.2 * s,
            bow_length_m: 55.0 * s,
            stern_length_m: 55.0 * s,
            stem_angle_deg: 30.0,
            entrance_half_angle_deg: 35.0,
            flare_deg: 10.0,
        }
    }

    /// The preset names [`HullParams::preset`] knows.
    pub const PRESETS: [&'static str; 3] = ["cargo-120m", "hsva-full", "hsva-model"];

    /// A named preset: `cargo-120m` ([`HullParams::ice_class_cargo_120m`]), `hsva-full` and
    /// `hsva-model` ([`HullParams::hsva_panamax_bulker`] at scale 1 and 30.66).
    pub fn preset(name: &str) -> Result<HullParams, HullError> {
        match name {
            "cargo-120m" => Ok(HullParams::ice_class_cargo_120m()),
            "hsva-full" => Ok(HullParams::hsva_panamax_bulker(1.0)),
            "hsva-model" => Ok(HullParams::hsva_panamax_bulker(30.66)),
            other => Err(HullError(format!(
                "hull = {other:?} is not a preset (allowed: \"cargo-120m\", \"hsva-full\", \"hsva-model\"; or give hull_params)"
            ))),
        }
    }

    /// Checks the dimensions; errors name the key and what is allowed.
    pub fn validate(&self) -> Result<(), HullError> {
        let positive = [
            ("length_m", self.length_m),
            ("breadth_m", self.breadth_m),
            ("draught_m", self.draught_m),
            ("depth_m", self.depth_m),
            ("bow_length_m", self.bow_length_m),
            ("stern_length_m", self.stern_length_m),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(HullError(format!("{k} = {v} must be > 0")));
            }
        }
        if self.draught_m >= self.depth_m {
            return Err(HullError(format!(
                "draught_m = {} must be below depth_m = {}",
                self.draught_m, self.depth_m
            )));
        }
        if self.bow_length_m + self.stern_length_m > self.length_m {
            return Err(HullError(format!(
                "bow_length_m + stern_length_m = {} exceeds length_m = {}",
                self.bow_length_m + self.stern_length_m,
                self.length_m
            )));
        }
        if !(10.0..=90.0).contains(&self.stem_angle_deg) {
            return Err(HullError(format!(
                "stem_angle_deg = {} is out of range (allowed 10 ..= 90)",
                self.stem_angle_deg
            )));
        }
        if !(0.0..=40.0).contains(&self.flare_deg) {
            return Err(HullError(format!(
                "flare_deg = {} is out of range (allowed 0 ..= 40)",
                self.flare_deg
            )));
        }
        let p = self.bow_exponent();
        if p < 1.0 {
            return Err(HullError(format!(
                "entrance_half_angle_deg = {} is too fine for this bow: the waterline would be hollow (needs tan α₀ >= B/(2 L_bow), α₀ >= {:.2}°)",
                self.entrance_half_angle_deg,
                (self.breadth_m / (2.0 * self.bow_length_m))
                    .atan()
                    .to_degrees()
            )));
        }
        Ok(())
    }

    /// Exponent p of the bow waterline, 2 L_bow tan α₀ / B.
    pub fn bow_exponent(&self) -> f64 {
        2.0 * self.bow_length_m * self.entrance_half_angle_deg.to_radians().tan() / self.breadth_m
    }

    /// x where the parallel mid-body ends and the bow run starts, m.
    pub fn bow_start_m(&self) -> f64 {
        self.length_m - self.bow_length_m
    }

    /// x of the stem at height `z_m` above the keel (the stem line through the forward
    /// perpendicular at the waterline, at the stem angle), m.
    pub fn stem_x_m(&self, z_m: f64) -> f64 {
        self.length_m + (z_m - self.draught_m) / self.stem_angle_deg.to_radians().tan()
    }

    /// Half-breadth of the hull at (x, z) in construction coordinates, m (0 outside the hull's
    /// length at that height).
    pub fn half_breadth_m(&self, x_m: f64, z_m: f64) -> f64 {
        let half = 0.5 * self.breadth_m;
        let x_start = self.bow_start_m();
        let x_stem = self.stem_x_m(z_m);
        if x_m < 0.0 || x_m > x_stem {
            return 0.0;
        }
        if x_m < self.stern_length_m {
            let eta = (self.stern_length_m - x_m) / self.stern_length_m;
            return half * (1.0 - eta * eta);
        }
        if x_m <= x_start {
            return half;
        }
        let run = (x_stem - x_start).max(1e-9);
        let xi = ((x_m - x_start) / run).clamp(0.0, 1.0);
        let waterline = half * (1.0 - xi.powf(self.bow_exponent()));
        // Flare: grows from the mid-body and closes again at the stem line (4ξ(1 − ξ)).
        let flare = (z_m - self.draught_m).max(0.0)
            * self.flare_deg.to_radians().tan()
            * 4.0
            * xi
            * (1.0 - xi);
        waterline + flare
    }
}
