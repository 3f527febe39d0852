//! The chain's last two stages in memory — the FEM stage and the fatigue assessment fed a
//! recording's bow panel loads — for studies that vary what those stages see (the load
//! interval, the integrator, the damping …) without re-running the ice: `brash converge`.
//!
//! Each hot spot's damage is computed by the fatigue node's own stage ([`FatigueStage`]: the
//! same counting, S–N curve, mean-stress correction and life scale, Eq. 20–22), and
//! besides the whole window over `blocks` equal sub-windows, whose spread gives a confidence
//! interval on the damage rate: the damage of a finite window is a random quantity.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use brash_fatigue::assessment::WindowUncertainty;
use brash_fatigue::params::FatigueParams;
use brash_fatigue::stage::FatigueStage;
use brash_fem::stage::{FemModel, FemReport, FemStage};
use brash_recording::Recording;
use brash_schemas::messages::{HullTriangle, PanelIceLoad};
use serde::Serialize;

use crate::error::CliError;

/// A recording's bow panel loads, sample by sample, and the hull mesh they act on.
#[derive(Debug, Clone)]
pub struct RecordedLoads {
    /// The hull mesh (hull frame).
    pub triangles: Vec<HullTriangle>,
    /// (simulated time at the end of the interval, s; the panels' mean loads over it).
    pub samples: Vec<(f64, Vec<PanelIceLoad>)>,
}

impl RecordedLoads {
    /// Reads `hull_mesh` and `ice_load_panels` from a recording.
    pub fn read(path: &Path) -> Result<RecordedLoads, CliError> {
        let rec = Recording::open(path)?;
        let file = path.display();
        let id = |name: &str| {
            rec.channel(name).map(|c| c.id).ok_or_else(|| {
                CliError::Input(format!(
                    "{file}: no '{name}' channel (a run of the DEM and the coupler records it)"
                ))
            })
        };
        let (mesh_id, loads_id) = (id("hull_mesh")?, id("ice_load_panels")?);
        let mut out = RecordedLoads {
            triangles: Vec::new(),
            samples: Vec::new(),
        };
        let bad =
            |e: brash_schemas::envelope::EnvelopeError| CliError::Input(format!("{file}: {e}"));
        for m in rec.messages() {
            if m.channel_id == mesh_id {
                let e = brash_schemas::envelope::decode::<HullTriangle>(&m.data).map_err(bad)?;
                out.triangles.extend(e.items);
            } else if m.channel_id == loads_id {
                let e = brash_schemas::envelope::decode::<PanelIceLoad>(&m.data).map_err(bad)?;
                if !e.header.end_of_stream {
                    out.samples.push((e.header.sim_time_s, e.items));
                }
            }
        }
        if out.samples.len() < 2 || out.triangles.is_empty() {
            return Err(CliError::Input(format!(
                "{file}: {} panel-load samples and {} hull triangles: too few to assess",
                out.samples.len(),
                out.triangles.len()
            )));
        }
        Ok(out)
    }

    /// The sample interval, s.
    pub fn interval_s(&self) -> f64 {
        self.samples[1].0 - self.samples[0].0
    }

    /// The loads over intervals `factor` times as long: each the mean of `factor` consecutive
    /// samples (the mean over the union of equal intervals is the mean of their means, so this
    /// is what the DEM publishes at that interval with the same motion, up to rounding). A last
    /// incomplete group is dropped.
    pub fn coarsened(&self, factor: usize) -> RecordedLoads {
        assert!(factor >= 1);
        if factor == 1 {
            return self.clone();
        }
        let samples = self
            .samples
            .chunks_exact(factor)
            .map(|group| {
                let mut sum: BTreeMap<u32, PanelIceLoad> = BTreeMap::new();
                for (_, items) in group {
                    for p in items {
                        let e = sum.entry(p.panel_id).or_insert(PanelIceLoad {
                            panel_id: p.panel_id,
                            ..Default::default()
                        });
                        e.flags |= p.flags;
                        for k in 0..3 {
                            e.force_n[k] += p.force_n[k];
                            e.moment_nm[k] += p.moment_nm[k];
                        }
                        e.pressure_pa += p.pressure_pa;
                    }
                }
                let n = factor as f64;
                let items = sum
                    .into_values()
                    .map(|mut p| {
                        p.force_n = p.force_n.map(|v| v / n);
                        p.moment_nm = p.moment_nm.map(|v| v / n);
                        p.pressure_pa /= n;
                        p
                    })
                    .collect();
                (group[factor - 1].0, items)
            })
            .collect();
        RecordedLoads {
            triangles: self.triangles.clone(),
            samples,
        }
    }
}

/// One hot spot's damage over the window and its spread over sub-windows.
#[derive(Debug, Clone, Serialize)]
pub struct HotSpotDamage {
    /// Hot spot (1 = HS1).
    pub hot_spot_id: u32,
    /// Damage over the ship's life in this sub-condition (Eq. 22).
    pub life_damage: f64,
    /// Largest |stress|, Pa.
    pub peak_stress_pa: f64,
    /// Largest range counted, Pa.
    pub max_range_pa: f64,
    /// Validity flags of its stress history (`brash_schemas::validity`).
    pub flags: u32,
    /// The life damage each sub-window alone gives (its own S/L).
    pub block_life_damage: Vec<f64>,
    /// The 95 % interval from the sub-windows' spread; `None` with fewer than 3.
    pub uncertainty: Option<WindowUncertainty>,
}

/// What one assessment of a load history gave.
#[derive(Debug, Clone, Serialize)]
pub struct TailResult {
    /// The load interval, s.
    pub interval_s: f64,
    /// Per hot spot.
    pub hot_spots: Vec<HotSpotDamage>,
    /// The FEM stage's report (its validity checks among it).
    pub fem: FemReport,
    /// Wall time of the FEM stage and the counting, s.
    pub wall_s: f64,
}

/// Runs the FEM stage on `setup` (its `settings.dt_s` must be the loads' interval) and the
/// fatigue assessment of `fatigue` on `loads`, counting from `from_s` on, the window also cut
/// into `blocks` sub-windows.
pub fn assess(
    setup: &FemModel,
    loads: &RecordedLoads,
    fatigue: &FatigueParams,
    from_s: f64,
    blocks: usize,
) -> Result<TailResult, CliError> {
    let clock = Instant::now();
    let failed = |e: &dyn std::fmt::Display| CliError::Failed(format!("assessment: {e}"));
    let mut stage = FemStage::new(setup).map_err(|e| failed(&e))?;
    stage.set_hull_mesh(&loads.triangles);
    let blocks = blocks.max(1);
    let mut fatigue_stage = FatigueStage::new(fatigue, if blocks >= 3 { blocks } else { 0 })
        .map_err(|e| CliError::Input(e.to_string()))?;
    let counted: Vec<f64> = loads
        .samples
        .iter()
        .map(|(t, _)| *t)
        .filter(|&t| t >= from_s - 1e-12)
        .collect();
    let (first, last) = match (counted.first(), counted.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        _ => {
            return Err(CliError::Input(format!(
                "the window from {from_s} s holds fewer than two samples"
            )));
        }
    };
    // Equal sub-windows of the counted window.
    let block_of =
        |t: f64| (((t - first) / (last - first) * blocks as f64) as usize).min(blocks - 1);
    for (t, items) in &loads.samples {
        let stresses = stage.on_loads(*t, items).map_err(|e| failed(&e))?;
        if *t < from_s - 1e-12 {
            continue;
        }
        for s in stresses {
            fatigue_stage
                .push(s.hot_spot_id, *t, s.stress_pa, s.flags, block_of(*t))
                .map_err(|e| failed(&e))?;
        }
    }
    let hot_spots = fatigue_stage
        .finish()
        .map_err(|e| failed(&e))?
        .into_iter()
        .map(|r| HotSpotDamage {
            hot_spot_id: r.hot_spot_id,
            life_damage: r.life_damage,
            peak_stress_pa: r.peak_stress_pa,
            max_range_pa: r.assessment.miner.max_range_pa,
            flags: r.flags,
            block_life_damage: r.block_life_damage,
            uncertainty: r.uncertainty,
        })
        .collect();
    Ok(TailResult {
        interval_s: setup.settings.dt_s,
        hot_spots,
        fem: stage.report(),
        wall_s: clock.elapsed().as_secs_f64(),
    })
}
