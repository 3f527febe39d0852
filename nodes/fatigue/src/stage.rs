//! The fatigue stage without transport: hot-spot stresses in, sample by sample; at the end, per
//! hot spot, the rainflow count, the Miner damage over the window and over the life (Eq. 20–22),
//! the validity flags of its history and the 95 % interval of its damage from equal sub-windows.
//! The node ([`crate::node`]) feeds it from its port; `brash converge` feeds it in memory.

use brash_schemas::ParamError;
use std::collections::BTreeMap;

use serde::Serialize;

use crate::FatigueError;
use crate::assessment::{
    Assessment, HotSpotAssessment, MatrixSettings, WindowUncertainty, window_uncertainty,
};
use crate::damage::{DESIGN_DAMAGE_LIMIT, DamageModel, life_scale};
use crate::params::FatigueParams;

/// An error of the stage, naming the hot spot where it has one.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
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

/// One hot spot's result.
#[derive(Debug, Serialize)]
pub struct HotSpotResult {
    /// Hot spot id (HS1 = 1 …).
    pub hot_spot_id: u32,
    /// The assessment over the window.
    pub assessment: Assessment,
    /// S/L (Eq. 22; 1 without a speed and a life distance).
    pub life_scale: f64,
    /// Life damage in this sub-condition (Eq. 22).
    pub life_damage: f64,
    /// Largest |stress| over the window, Pa.
    pub peak_stress_pa: f64,
    /// Validity flags of the stress history (`brash_schemas::validity`; 0: valid).
    pub flags: u32,
    /// The life damage of each sub-window alone (its own S/L).
    pub block_life_damage: Vec<f64>,
    /// The 95 % interval from their spread (none with fewer than three).
    pub uncertainty: Option<WindowUncertainty>,
}

impl HotSpotResult {
    /// Design limit over the life damage (> 1 passes the D < 0.5 criterion).
    pub fn margin(&self) -> f64 {
        DESIGN_DAMAGE_LIMIT / self.life_damage
    }
}

/// Per hot spot: the whole window and its sub-windows.
struct HotSpotState {
    whole: HotSpotAssessment,
    blocks: BTreeMap<usize, HotSpotAssessment>,
    peak_stress_pa: f64,
    flags: u32,
}

/// The fatigue stage.
pub struct FatigueStage {
    model: DamageModel,
    counting: crate::rainflow::CountSettings,
    blocks: usize,
    speed_kn: Option<f64>,
    life_distance_nmile: Option<f64>,
    spots: BTreeMap<u32, HotSpotState>,
}

impl FatigueStage {
    /// A stage for `params` (checked here) with `blocks` sub-windows (0: none, else ≥ 3).
    pub fn new(params: &FatigueParams, blocks: usize) -> Result<FatigueStage, StageError> {
        params.check().map_err(StageError::Settings)?;
        if blocks == 1 || blocks == 2 {
            return Err(StageError::Settings(
                ParamError::value(
                    "uncertainty_blocks",
                    format!("{blocks}:"),
                    "use 0 (none) or at least 3",
                )
                .into(),
            ));
        }
        let model = params.model().map_err(StageError::Settings)?;
        let (_, speed_kn, life_distance_nmile) =
            params.condition().map_err(StageError::Settings)?;
        Ok(FatigueStage {
            model,
            counting: params.counting,
            blocks,
            speed_kn,
            life_distance_nmile,
            spots: BTreeMap::new(),
        })
    }

    /// One hot spot's stress `stress_pa` at `time_s` with its validity `flags`, in sub-window
    /// `block` (< the stage's count; ignored without sub-windows).
    pub fn push(
        &mut self,
        hot_spot_id: u32,
        time_s: f64,
        stress_pa: f64,
        flags: u32,
        block: usize,
    ) -> Result<(), StageError> {
        use std::collections::btree_map::Entry;
        let (counting, model) = (self.counting, &self.model);
        let fresh = || {
            HotSpotAssessment::new(counting, model.clone(), &MatrixSettings::default())
                .map_err(StageError::Settings)
        };
        let fatigue = |error| StageError::Fatigue {
            hot_spot: hot_spot_id,
            error,
        };
        let spot = match self.spots.entry(hot_spot_id) {
            Entry::Occupied(e) => e.into_mut(),
            Entry::Vacant(e) => e.insert(HotSpotState {
                whole: fresh()?,
                blocks: BTreeMap::new(),
                peak_stress_pa: 0.0,
                flags: 0,
            }),
        };
        spot.whole.push(time_s, stress_pa).map_err(fatigue)?;
        spot.flags |= flags;
        spot.peak_stress_pa = spot.peak_stress_pa.max(stress_pa.abs());
        if self.blocks >= 3 {
            let part = match spot.blocks.entry(block.min(self.blocks - 1)) {
                Entry::Occupied(e) => e.into_mut(),
                Entry::Vacant(e) => e.insert(fresh()?),
            };
            part.push(time_s, stress_pa).map_err(fatigue)?;
        }
        Ok(())
    }

    fn scale(&self, window_s: f64) -> Result<f64, FatigueError> {
        match (self.speed_kn, self.life_distance_nmile) {
            (Some(v), Some(s)) => life_scale(s, v, window_s),
            _ => Ok(1.0),
        }
    }

    /// Every hot spot's result, in the order of their ids.
    pub fn finish(mut self) -> Result<Vec<HotSpotResult>, StageError> {
        let spots = std::mem::take(&mut self.spots);
        let mut out = Vec::with_capacity(spots.len());
        for (id, spot) in spots {
            let fatigue = |error| StageError::Fatigue {
                hot_spot: id,
                error,
            };
            let a = spot.whole.finish().map_err(fatigue)?;
            let scale = self.scale(a.window_length_s()).map_err(fatigue)?;
            let life_damage = a.miner.damage * scale;
            let mut block_life_damage = Vec::new();
            for part in spot.blocks.into_values() {
                // A sub-window with fewer than two samples has no length: it gives no rate.
                if let Ok(r) = part.finish()
                    && r.window_length_s() > 0.0
                {
                    let s = self.scale(r.window_length_s()).unwrap_or(1.0);
                    block_life_damage.push(r.miner.damage * s);
                }
            }
            let uncertainty =
                window_uncertainty(life_damage, a.window_length_s(), &block_life_damage);
            out.push(HotSpotResult {
                hot_spot_id: id,
                assessment: a,
                life_scale: scale,
                life_damage,
                peak_stress_pa: spot.peak_stress_pa,
                flags: spot.flags,
                block_life_damage,
                uncertainty,
            });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> FatigueParams {
        serde_json::from_value(serde_json::json!({ "sub_condition": 5 })).unwrap()
    }

    #[test]
    fn the_stage_gives_the_assessments_damage_scaled_to_the_life_with_the_flags_ored() {
        // Two hot spots of a 4 s sine history (1 Hz, 80 MPa range about 20 MPa), four sub-windows.
        let p = params();
        let mut stage = FatigueStage::new(&p, 4).unwrap();
        let mut direct =
            HotSpotAssessment::new(p.counting, p.model().unwrap(), &MatrixSettings::default())
                .unwrap();
        for i in 0..=400 {
            let t = i as f64 * 0.01;
            let s = 20e6 + 40e6 * (2.0 * std::f64::consts::PI * t).sin();
            let block = (t / 1.0) as usize;
            stage.push(1, t, s, 0, block).unwrap();
            stage
                .push(2, t, 0.5 * s, if i == 300 { 4 } else { 0 }, block)
                .unwrap();
            direct.push(t, s).unwrap();
        }
        let results = stage.finish().unwrap();
        assert_eq!(results.len(), 2);
        let a = direct.finish().unwrap();
        let (_, v, d) = p.condition().unwrap();
        let scale = life_scale(d.unwrap(), v.unwrap(), a.window_length_s()).unwrap();
        assert!(a.miner.damage > 0.0);
        assert_eq!(results[0].life_damage, a.miner.damage * scale);
        assert_eq!(results[0].flags, 0);
        assert_eq!(results[1].flags, 4);
        assert!((results[0].peak_stress_pa - 60e6).abs() < 1e3);
        // A stationary history: the four sub-windows agree closely, so the interval is narrow.
        assert_eq!(results[0].block_life_damage.len(), 4);
        assert!(results[0].uncertainty.unwrap().ci95_relative < 0.2);
    }

    #[test]
    fn one_or_two_sub_windows_are_refused() {
        for blocks in [1, 2] {
            let e = FatigueStage::new(&params(), blocks).err().unwrap();
            assert!(e.to_string().contains("at least 3"), "{e}");
        }
    }
}
