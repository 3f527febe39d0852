//! The DEM node's parameters (`[nodes.NAME.params]`), checked by the launcher before any process
//! starts.
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `coupling_interval_s` | exchange with the coupler (and state output) every … s | 0.01 |
//! | `coupling` | `"lock_step"`: each interval stepped with the water's forces on its own start states (the DEM waits for them); `"pipelined"`: with the forces on the last interval's start states, so that the coupler computes while the DEM steps ([`Coupling`]) | `"lock_step"` |
//! | `load_interval_s` | hull panel loads averaged and published every … s | 0.005 |
//! | `max_overlap_ratio` | blow-up monitor: deepest overlap / radius before the run stops | 0.5 |
//! | `overlap_validity_ratio` | deepest overlap / radius within Hertz's small-overlap validity: beyond it the loads are flagged ([`brash_schemas::validity::OVERLAP`]) from the next coupling interval on | 0.1 |
//! | `scene` | the channel scene: hull, speed, ice, level ice, window, mesh, `dt_s`, `steps_per_contact` ([`ChannelSceneConfig`]) | 120 m cargo ship, 6 kn, 0.7 m ice at 90 % |
//!
//! The DEM time step is the largest that is within the stable bound (or `scene.dt_s`) and
//! divides both intervals into whole steps ([`align_time_step`]).

use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::scene::ChannelSceneConfig;

/// Parameters of the DEM node.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemParams {
    /// Coupling (and state output) interval, s.
    pub coupling_interval_s: f64,
    /// Which states the water's forces over an interval answer.
    pub coupling: Coupling,
    /// Hull panel load interval, s.
    pub load_interval_s: f64,
    /// Deepest overlap over radius the monitor allows.
    pub max_overlap_ratio: f64,
    /// Deepest overlap over radius within the contact law's validity (Hertz's theory assumes
    /// the contact radius √(R δ) small against R: δ/R = 0.1 gives a = 0.32 R); beyond it the
    /// hull loads are flagged.
    pub overlap_validity_ratio: f64,
    /// The scene.
    pub scene: ChannelSceneConfig,
}

/// The DEM–coupler exchange: which states the water's forces held over a coupling interval
/// were computed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// The interval's own start states: the DEM sends them and waits for the answer (the
    /// forces are a zero-order hold of the states at the interval's start).
    LockStep,
    /// The previous interval's start states (the first interval's own): the DEM sends its
    /// states and steps on at once with the answer to the last ones, so the coupler's work
    /// runs beside the DEM's instead of between its intervals. The forces lag the ice by one
    /// interval more than in lock-step; its cost in error is measured (BENCHMARKS.md).
    Pipelined,
}

impl Coupling {
    /// Answers the DEM may leave outstanding after sending an interval's states: 0 in
    /// lock-step, 1 pipelined.
    pub fn answers_in_flight(self) -> usize {
        match self {
            Coupling::LockStep => 0,
            Coupling::Pipelined => 1,
        }
    }
}

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            coupling_interval_s: 0.01,
            coupling: Coupling::LockStep,
            load_interval_s: 0.005,
            max_overlap_ratio: 0.5,
            overlap_validity_ratio: 0.1,
            scene: ChannelSceneConfig::default(),
        }
    }
}

impl DemParams {
    /// Checks every value (the scene's, the intervals', the overlap limits'), naming the key and
    /// what is allowed.
    pub fn check(&self) -> Result<(), ParamError> {
        self.scene
            .check()
            .map_err(|e| ParamError::new("scene", e.to_string()))?;
        self.scene
            .hull_params()
            .map_err(|e| ParamError::new("scene", e.to_string()))?;
        align_time_step(1.0, self.coupling_interval_s, self.load_interval_s)?;
        if !(self.max_overlap_ratio > 0.0 && self.max_overlap_ratio.is_finite()) {
            return Err(ParamError::value(
                "max_overlap_ratio",
                self.max_overlap_ratio,
                "must be > 0",
            ));
        }
        if !(self.overlap_validity_ratio > 0.0
            && self.overlap_validity_ratio <= self.max_overlap_ratio)
        {
            return Err(ParamError::value(
                "overlap_validity_ratio",
                self.overlap_validity_ratio,
                &format!(
                    "must lie in (0, max_overlap_ratio = {}]",
                    self.max_overlap_ratio
                ),
            ));
        }
        Ok(())
    }
}

/// Time step and step counts per interval: the largest dt ≤ `dt_max` that divides both the
/// coupling and the load interval into whole steps (one of them must be a whole multiple of the
/// other), and the number of such steps per coupling and per load interval.
pub fn align_time_step(
    dt_max: f64,
    coupling_s: f64,
    load_s: f64,
) -> Result<(f64, u64, u64), ParamError> {
    for (key, v) in [
        ("coupling_interval_s", coupling_s),
        ("load_interval_s", load_s),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(ParamError::value(key, v, "must be > 0"));
        }
    }
    if dt_max.is_nan() || dt_max <= 0.0 {
        return Err(ParamError::value("scene.dt_s", dt_max, "must be > 0"));
    }
    let whole = |x: f64| (x - x.round()).abs() < 1e-9 * x.max(1.0) && x.round() >= 1.0;
    let (short, ratio) = if whole(coupling_s / load_s) {
        (load_s, coupling_s / load_s)
    } else if whole(load_s / coupling_s) {
        (coupling_s, load_s / coupling_s)
    } else {
        return Err(ParamError::value(
            "load_interval_s",
            load_s,
            &format!(
                "and coupling_interval_s = {coupling_s}: one must be a whole multiple of the other"
            ),
        ));
    };
    let per_short = (short / dt_max).ceil().max(1.0) as u64;
    let dt = short / per_short as f64;
    let per_long = per_short * ratio.round() as u64;
    Ok(if short == load_s {
        (dt, per_long, per_short)
    } else {
        (dt, per_short, per_long)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_step_divides_both_intervals() {
        let (dt, n, m) = align_time_step(3e-4, 0.01, 0.005).unwrap();
        assert_eq!((n, m), (34, 17));
        assert!((dt * 34.0 - 0.01).abs() < 1e-15 && dt <= 3e-4);
        // 0.01 / 4.9e-4 = 20.4: 21 steps would not halve; 22 do.
        let (dt, n, m) = align_time_step(4.9e-4, 0.01, 0.005).unwrap();
        assert_eq!((n, m), (22, 11));
        assert!(dt <= 4.9e-4);
        let (_, n, m) = align_time_step(1e-3, 0.01, 0.02).unwrap();
        assert_eq!((n, m), (10, 20));
        let e = align_time_step(3e-4, 0.01, 0.0033).unwrap_err();
        assert_eq!(e.key, "load_interval_s");
        assert!(e.to_string().contains("load_interval_s = 0.0033"), "{e}");
    }
}
