//! The fatigue node: `hot_spot_stress` in, `damage` out (one summary per hot spot when the input
//! stream ends), plus a JSON report — a short loop around the transport-free [`FatigueStage`].
//!
//! Parameters: [`crate::params`]. The sub-windows of the 95 % interval cut the run's duration
//! into equal parts.

use std::collections::BTreeMap;

use brash_runtime::{NodeContext, RuntimeError, Wake};
use brash_schemas::messages::{DamageSummary, HotSpotStress};
use serde::Serialize;

use crate::damage::DESIGN_DAMAGE_LIMIT;
pub use crate::params::{FatigueParams, UserCurve};
pub use crate::stage::{FatigueStage, HotSpotResult, StageError};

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
    /// The stage's result.
    #[serde(flatten)]
    pub result: HotSpotResult,
    /// Design limit over the life damage (> 1 passes the D < 0.5 criterion).
    pub margin: f64,
    /// What the validity flags mean ("" when valid).
    pub invalid_because: String,
}

/// Errors of the node.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// The stage.
    #[error(transparent)]
    Stage(#[from] StageError),
}

/// Runs the fatigue node.
pub fn run(ctx: &mut NodeContext) -> Result<(), NodeError> {
    let params: FatigueParams = ctx.params()?;
    let blocks = params.uncertainty_blocks;
    let mut stage = FatigueStage::new(&params, blocks)?;
    let (sub_condition, _, _) = params
        .condition()
        .map_err(|e| NodeError::Stage(StageError::Settings(e)))?;
    let report_path = ctx.report_path(params.report.as_deref(), "fatigue.json");
    let mut input = ctx.input::<HotSpotStress>("hot_spot_stress")?;
    let mut output = ctx.output::<DamageSummary>("damage")?;
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    // Sub-windows of equal length over the run's duration.
    let block_s = ctx.plan().duration_s / blocks.max(1) as f64;
    let (mut last_step, mut last_time) = (0, 0.0);
    let flow = ctx.consume(&mut input, |ctx, msg| {
        let t = msg.header().sim_time_s;
        let block = (t / block_s) as usize;
        for s in msg.items() {
            stage.push(s.hot_spot_id, t, s.stress_pa, s.flags, block)?;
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
    for r in stage.finish()? {
        let a = &r.assessment;
        summaries.push(DamageSummary {
            hot_spot_id: r.hot_spot_id,
            sub_condition,
            flags: r.flags,
            reserved: 0,
            ci95_relative: r.uncertainty.map_or(0.0, |u| u.ci95_relative),
            window_damage: a.miner.damage,
            life_scale: r.life_scale,
            life_damage: r.life_damage,
            cycle_count: a.miner.cycles,
            max_range_pa: a.miner.max_range_pa,
        });
        eprintln!(
            "fatigue: HS{}: {} samples over {:.3} s, {:.1} cycles, max range {:.3} MPa, window damage {:.4e}, life damage {:.4e} (S/L = {:.4e}){}",
            r.hot_spot_id,
            a.samples,
            a.window_length_s(),
            a.miner.cycles,
            a.miner.max_range_pa * 1e-6,
            a.miner.damage,
            r.life_damage,
            r.life_scale,
            if r.flags != 0 {
                format!(
                    "; INVALID: the stress history is outside the models' validity ({})",
                    brash_schemas::validity::describe(r.flags)
                )
            } else if r.life_scale != 1.0 {
                format!(", margin to D < {DESIGN_DAMAGE_LIMIT}: {:.3}x", r.margin())
            } else {
                String::new()
            }
        );
        report.hot_spots.insert(
            r.hot_spot_id,
            HotSpotReport {
                margin: r.margin(),
                invalid_because: brash_schemas::validity::describe(r.flags),
                result: r,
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
