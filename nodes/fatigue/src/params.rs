//! The fatigue node's parameters (`[nodes.NAME.params]`, all optional), checked by the launcher
//! before any process starts.
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `curve` | S–N curve name (`D-air`, `F-seawater-cp`, `FAT90` …) | `"D-air"` |
//! | `user_curve` | `{ name, slopes, log_a, knees_n }` instead of `curve` | — |
//! | `knee` | `"tabulated"` or `"continuous"` | `"tabulated"` |
//! | `mean_stress` | `{ rule = "goodman", ultimate_pa = … }`, `gerber`, `soderberg { yield_pa }`, `none` | Goodman, S_u = 490 MPa (AH36 minimum) |
//! | `compressive_mean` | `"zero"` or `"apply"` | `"zero"` |
//! | `counting` | `{ method, residue, gate }` | four-point, residue repeated, no gate |
//! | `thickness_mm` | plate thickness for the thickness correction | 25 (no correction) |
//! | `sub_condition` | Table 1 number: gives speed and life distance | — |
//! | `speed_kn`, `life_distance_nmile` | instead of (or overriding) `sub_condition` | — |
//! | `uncertainty_blocks` | the window is also cut into this many equal sub-windows, each assessed alone: their spread gives each damage's 95 % interval (≥ 3; 0: none) | 4 |
//! | `report` | report path (relative to the launch file) | beside the recording, `NAME.fatigue.json` |
//!
//! Without a speed, the damage is given for the window only (life scale 1).

use brash_schemas::ParamError;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::FatigueError;
use crate::damage::{DamageModel, table1};
use crate::mean_stress::{CompressiveMean, MeanStressCorrection};
use crate::rainflow::CountSettings;
use crate::sn_curve::{KneeConvention, SnCurve};

/// A user-defined S–N curve in a launch file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct UserCurve {
    /// Its name.
    pub name: String,
    /// Inverse slopes m.
    pub slopes: Vec<f64>,
    /// log₁₀ a per segment (S in MPa).
    pub log_a: Vec<f64>,
    /// Knees (cycle numbers) between segments.
    #[serde(default)]
    pub knees_n: Vec<f64>,
}

/// Parameters of the fatigue node.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FatigueParams {
    /// Tabulated S–N curve name.
    #[serde(default = "default_curve")]
    pub curve: String,
    /// A user curve (replaces `curve`).
    #[serde(default)]
    pub user_curve: Option<UserCurve>,
    /// Knee convention.
    #[serde(default)]
    pub knee: KneeConvention,
    /// Mean-stress correction.
    #[serde(default = "default_correction")]
    pub mean_stress: MeanStressCorrection,
    /// Compressive-mean rule.
    #[serde(default)]
    pub compressive_mean: CompressiveMean,
    /// Counting settings.
    #[serde(default)]
    pub counting: CountSettings,
    /// Plate thickness, mm.
    #[serde(default = "default_thickness")]
    pub thickness_mm: f64,
    /// Table 1 sub-condition.
    #[serde(default)]
    pub sub_condition: Option<u32>,
    /// Ship speed, kn.
    #[serde(default)]
    pub speed_kn: Option<f64>,
    /// Life distance of the sub-condition, nmile.
    #[serde(default)]
    pub life_distance_nmile: Option<f64>,
    /// Sub-windows for the 95 % interval of each damage (0: none).
    #[serde(default = "default_blocks")]
    pub uncertainty_blocks: usize,
    /// Report path.
    #[serde(default)]
    pub report: Option<PathBuf>,
}

fn default_blocks() -> usize {
    4
}

fn default_curve() -> String {
    "D-air".into()
}
fn default_correction() -> MeanStressCorrection {
    MeanStressCorrection::Goodman { ultimate_pa: 490e6 }
}
fn default_thickness() -> f64 {
    25.0
}

impl Default for FatigueParams {
    fn default() -> Self {
        serde_json::from_value(serde_json::json!({})).expect("all fields have defaults")
    }
}

impl FatigueParams {
    /// The damage model the parameters describe.
    pub fn model(&self) -> Result<DamageModel, FatigueError> {
        let curve = match &self.user_curve {
            Some(u) => SnCurve::user(&u.name, &u.slopes, &u.log_a, &u.knees_n)?,
            None => SnCurve::by_name(&self.curve, self.knee)?,
        };
        if !(self.thickness_mm.is_finite() && self.thickness_mm > 0.0) {
            return Err(ParamError::value("thickness_mm", self.thickness_mm, "must be > 0").into());
        }
        self.mean_stress.validate()?;
        Ok(DamageModel {
            thickness_factor: curve.thickness_factor(self.thickness_mm),
            curve,
            correction: self.mean_stress,
            compressive: self.compressive_mean,
        })
    }

    /// (sub-condition number, speed kn, life distance nmile), where given.
    pub fn condition(&self) -> Result<(u32, Option<f64>, Option<f64>), FatigueError> {
        let (mut number, mut speed, mut distance) = (0, None, None);
        if let Some(n) = self.sub_condition {
            let c = table1()
                .into_iter()
                .find(|c| c.number == n)
                .ok_or_else(|| {
                    FatigueError::from(ParamError::value(
                        "sub_condition",
                        n,
                        "is not in Table 1 (allowed 1 ..= 12)",
                    ))
                })?;
            number = n;
            speed = Some(c.speed_kn);
            distance = Some(c.life_distance_nmile);
        }
        speed = self.speed_kn.or(speed);
        distance = self.life_distance_nmile.or(distance);
        Ok((number, speed, distance))
    }

    /// Checks every value (the model, the sub-condition, the sub-windows), naming the key and
    /// what is allowed.
    pub fn check(&self) -> Result<(), FatigueError> {
        self.model()?;
        self.condition()?;
        if self.uncertainty_blocks == 1 || self.uncertainty_blocks == 2 {
            return Err(ParamError::value(
                "uncertainty_blocks",
                format!("{}:", self.uncertainty_blocks),
                "use 0 (none) or at least 3",
            )
            .into());
        }
        Ok(())
    }
}
