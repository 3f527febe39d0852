//! The fatigue node: `hot_spot_stress` in, `damage` out (one summary per hot spot when the input
//! stream ends), plus a JSON report.
//!
//! Parameters (`[nodes.NAME.params]`, all optional):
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

use std::collections::BTreeMap;
use std::path::PathBuf;

use brash_runtime::{NodeContext, RuntimeError, Wake};
use brash_schemas::messages::{DamageSummary, HotSpotStress};
use serde::{Deserialize, Serialize};

use crate::FatigueError;
use crate::assessment::{
    Assessment, HotSpotAssessment, MatrixSettings, WindowUncertainty, window_uncertainty,
};
use crate::damage::{DESIGN_DAMAGE_LIMIT, DamageModel, life_scale, table1};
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
            return Err(FatigueError::Settings(format!(
                "thickness_mm = {} must be > 0",
                self.thickness_mm
            )));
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
                    FatigueError::Settings(format!(
                        "sub_condition = {n} is not in Table 1 (allowed 1 ..= 12)"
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
}

/// The report the node writes: settings and, per hot spot, the assessment and its life damage.
#[derive(Debug, Serialize)]
pub struct Report {
    /// The parameters used.
    pub params: FatigueParams,
    /// Sub-condition number (0 = none).
    pub sub_condition: u32,
    /// Per hot spot.
    pub hot_spots: BTreeMap<u32, HotSpotReport>,
}

/// One hot spot in the report.
#[derive(Debug, Serialize)]
pub struct HotSpotReport {
    /// The assessment over the window.
    pub assessment: Assessment,
    /// S/L (Eq. 22).
    pub life_scale: f64,
    /// Life damage in this sub-condition (Eq. 22).
    pub life_damage: f64,
    /// Design limit over the life damage (> 1 passes the D < 0.5 criterion).
    pub margin: f64,
    /// Validity flags of the stress history (`brash_schemas::validity`; 0: valid).
    pub flags: u32,
    /// What they mean ("" when valid).
    pub invalid_because: String,
    /// The life damage of each sub-window alone (its own S/L).
    pub block_life_damage: Vec<f64>,
    /// The 95 % interval from their spread (none with fewer than three).
    pub uncertainty: Option<WindowUncertainty>,
}

/// Errors of the node.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// Fatigue (names the hot spot).
    #[error("hot spot {hot_spot}: {error}")]
    Fatigue {
        /// Hot spot id.
        hot_spot: u32,
        /// The error.
        error: FatigueError,
    },
    /// Settings.
    #[error("params: {0}")]
    Settings(FatigueError),
}

/// Runs the fatigue node.
pub fn run(ctx: &mut NodeContext) -> Result<(), NodeError> {
    let params: FatigueParams = ctx.params()?;
    let model = params.model().map_err(NodeError::Settings)?;
    let (sub_condition, speed, distance) = params.condition().map_err(NodeError::Settings)?;
    let report_path = ctx.report_path(params.report.as_deref(), "fatigue.json");
    let mut input = ctx.input::<HotSpotStress>("hot_spot_stress")?;
    let mut output = ctx.output::<DamageSummary>("damage")?;
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }

    let mut spots: BTreeMap<u32, HotSpotAssessment> = BTreeMap::new();
    let mut flags: BTreeMap<u32, u32> = BTreeMap::new();
    if params.uncertainty_blocks == 1 || params.uncertainty_blocks == 2 {
        return Err(NodeError::Settings(FatigueError::Settings(format!(
            "uncertainty_blocks = {}: use 0 (none) or at least 3",
            params.uncertainty_blocks
        ))));
    }
    // Sub-windows of equal length over the run's duration, each assessed alone.
    let block_s = ctx.plan().duration_s / params.uncertainty_blocks.max(1) as f64;
    let mut blocks: BTreeMap<(u32, usize), HotSpotAssessment> = BTreeMap::new();
    let (mut last_step, mut last_time) = (0, 0.0);
    let flow = ctx.consume(&mut input, |ctx, msg| {
        let t = msg.header().sim_time_s;
        for s in msg.items() {
            let spot = match spots.get_mut(&s.hot_spot_id) {
                Some(a) => a,
                None => {
                    let a = HotSpotAssessment::new(
                        params.counting,
                        model.clone(),
                        &MatrixSettings::default(),
                    )
                    .map_err(NodeError::Settings)?;
                    spots.entry(s.hot_spot_id).or_insert(a)
                }
            };
            spot.push(t, s.stress_pa)
                .map_err(|error| NodeError::Fatigue {
                    hot_spot: s.hot_spot_id,
                    error,
                })?;
            *flags.entry(s.hot_spot_id).or_insert(0) |= s.flags;
            if params.uncertainty_blocks >= 3 {
                let b = ((t / block_s) as usize).min(params.uncertainty_blocks - 1);
                let block = match blocks.get_mut(&(s.hot_spot_id, b)) {
                    Some(a) => a,
                    None => blocks.entry((s.hot_spot_id, b)).or_insert(
                        HotSpotAssessment::new(
                            params.counting,
                            model.clone(),
                            &MatrixSettings::default(),
                        )
                        .map_err(NodeError::Settings)?,
                    ),
                };
                block
                    .push(t, s.stress_pa)
                    .map_err(|error| NodeError::Fatigue {
                        hot_spot: s.hot_spot_id,
                        error,
                    })?;
            }
        }
        (last_step, last_time) = (msg.header().step, t);
        ctx.progress(last_step, last_time)?;
        Ok::<_, NodeError>(())
    })?;
    if flow == Wake::Stop {
        return Ok(());
    }

    let mut report = Report {
        params: params.clone(),
        sub_condition,
        hot_spots: BTreeMap::new(),
    };
    let mut summaries = Vec::new();
    for (id, spot) in spots {
        let a = spot.finish().map_err(|error| NodeError::Fatigue {
            hot_spot: id,
            error,
        })?;
        let scale = match (speed, distance) {
            (Some(v), Some(s)) => {
                life_scale(s, v, a.window_length_s()).map_err(|error| NodeError::Fatigue {
                    hot_spot: id,
                    error,
                })?
            }
            _ => 1.0,
        };
        let life_damage = a.miner.damage * scale;
        let spot_flags = flags.get(&id).copied().unwrap_or(0);
        let mut block_life_damage = Vec::new();
        for b in 0..params.uncertainty_blocks {
            // A sub-window with fewer than two samples has no length: it gives no rate.
            if let Some(part) = blocks.remove(&(id, b))
                && let Ok(r) = part.finish()
                && r.window_length_s() > 0.0
            {
                let s = match (speed, distance) {
                    (Some(v), Some(d)) => life_scale(d, v, r.window_length_s()).unwrap_or(1.0),
                    _ => 1.0,
                };
                block_life_damage.push(r.miner.damage * s);
            }
        }
        let uncertainty = window_uncertainty(life_damage, a.window_length_s(), &block_life_damage);
        summaries.push(DamageSummary {
            hot_spot_id: id,
            sub_condition,
            flags: spot_flags,
            reserved: 0,
            ci95_relative: uncertainty.map_or(0.0, |u| u.ci95_relative),
            window_damage: a.miner.damage,
            life_scale: scale,
            life_damage,
            cycle_count: a.miner.cycles,
            max_range_pa: a.miner.max_range_pa,
        });
        eprintln!(
            "fatigue: HS{id}: {} samples over {:.3} s, {:.1} cycles, max range {:.3} MPa, window damage {:.4e}, life damage {:.4e} (S/L = {scale:.4e}){}",
            a.samples,
            a.window_length_s(),
            a.miner.cycles,
            a.miner.max_range_pa * 1e-6,
            a.miner.damage,
            life_damage,
            if spot_flags != 0 {
                format!(
                    "; INVALID: the stress history is outside the models' validity ({})",
                    brash_schemas::validity::describe(spot_flags)
                )
            } else if scale != 1.0 {
                format!(
                    ", margin to D < {DESIGN_DAMAGE_LIMIT}: {:.3}x",
                    DESIGN_DAMAGE_LIMIT / life_damage
                )
            } else {
                String::new()
            }
        );
        report.hot_spots.insert(
            id,
            HotSpotReport {
                margin: DESIGN_DAMAGE_LIMIT / life_damage,
                assessment: a,
                life_scale: scale,
                life_damage,
                flags: spot_flags,
                invalid_because: brash_schemas::validity::describe(spot_flags),
                block_life_damage,
                uncertainty,
            },
        );
    }
    output.send(last_step, last_time, &summaries)?;
    output.end_of_stream()?;
    if let Some(path) = report_path {
        brash_runtime::write_report(&path, &report)?;
    }
    Ok(())
}
