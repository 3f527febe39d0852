//! The DEM node's parameters (`[nodes.NAME.params]`), checked by the launcher before any process
//! starts.
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `coupling_interval_s` | exchange with the coupler (and state output) every … s | 0.01 |
//! | `coupling` | `"lock_step"`: each interval stepped with the water's forces on its own start states (the DEM waits for them); `"pipelined"`: with the forces on the last interval's start states, so that the coupler computes while the DEM steps ([`Coupling`]) | `"lock_step"` |
//! | `load_interval_s` | hull panel loads averaged and published every … s | 0.005 |
//! | `step_divides` | `"load_interval"`: the time step divides the load interval (and so the coupling interval) into whole steps; `"coupling_interval"`: only the coupling interval, a load interval's edge may then fall inside a step, whose loads are shared between the two intervals by the time on each side ([`StepDivides`]) | `"load_interval"` |
//! | `max_overlap_ratio` | blow-up monitor: deepest overlap / radius before the run stops | 0.5 |
//! | `overlap_validity_ratio` | deepest overlap / radius within Hertz's small-overlap validity: beyond it the loads are flagged ([`brash_schemas::validity::OVERLAP`]) from the next coupling interval on | 0.1 |
//! | `scene` | the channel scene: hull, speed, ice, level ice, window, mesh, `dt_s`, `steps_per_contact` ([`ChannelSceneConfig`]) | 120 m cargo ship, 6 kn, 0.7 m ice at 90 % |
//!
//! The DEM time step is the largest that is within the stable bound (or `scene.dt_s`) and
//! divides both intervals into whole steps ([`align_time_step`]), or — with `step_divides =
//! "coupling_interval"` — the coupling interval only ([`step_plan`]).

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
    /// Which interval the time step divides into whole steps.
    pub step_divides: StepDivides,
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

/// Which interval the DEM's time step divides into whole steps.
///
/// The stable bound is rounded down to a step that divides the interval: the shorter the
/// interval, the further it may fall. On the paper's scene (6 kn, 20 steps per contact) the
/// bound is 0.82 ms: a divisor of the 2 ms load interval is 0.667 ms (2 ms / 3), a divisor of the
/// 10 ms coupling interval 0.769 ms (10 ms / 13), 1.15× fewer steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepDivides {
    /// Whole steps per load interval (and so per coupling interval, a multiple of it — or the
    /// coupling interval's, when the load interval is the longer one): each load is the mean
    /// of whole steps.
    #[default]
    LoadInterval,
    /// Whole steps per coupling interval only. A load interval's edge may fall inside a step:
    /// the step's loads (held over the step, as its force is in the velocity-Verlet kick) are
    /// then shared between the two load intervals in proportion to the time on each side, so
    /// each load is still the mean force over its own interval.
    CouplingInterval,
}

/// The DEM's stepping against its intervals: the time step, the steps per coupling interval,
/// and where the load intervals' edges fall, counted in `units_per_step` parts of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPlan {
    /// The time step, s.
    pub dt_s: f64,
    /// Steps per coupling interval.
    pub per_coupling: u64,
    /// Parts of a step in which the load intervals' edges are counted (1 when a step divides
    /// the load interval).
    pub units_per_step: u64,
    /// Length of a load interval in those parts.
    pub units_per_load: u64,
}

impl StepPlan {
    /// Whether every load interval is a whole number of steps.
    pub fn loads_on_steps(&self) -> bool {
        self.units_per_load.is_multiple_of(self.units_per_step)
    }
}

/// The step plan of `dt_max` (the stable bound, s) and the two intervals (s): the largest dt ≤
/// `dt_max` that divides the interval `divides` names — the load interval as
/// [`align_time_step`] does, or the coupling interval alone.
pub fn step_plan(
    dt_max: f64,
    coupling_s: f64,
    load_s: f64,
    divides: StepDivides,
) -> Result<StepPlan, ParamError> {
    let (dt, per_coupling_whole, per_load) = align_time_step(dt_max, coupling_s, load_s)?;
    let whole_loads = StepPlan {
        dt_s: dt,
        per_coupling: per_coupling_whole,
        units_per_step: 1,
        units_per_load: per_load,
    };
    if divides == StepDivides::LoadInterval || load_s >= coupling_s {
        // A step dividing the load interval, or a load interval no shorter than the coupling
        // interval (which the step divides, and so it too).
        return Ok(whole_loads);
    }
    let loads_per_coupling = (coupling_s / load_s).round() as u64;
    let per_coupling = (coupling_s / dt_max).ceil().max(1.0) as u64;
    if per_coupling == loads_per_coupling * per_load {
        // The steps divide the load interval anyway: the load interval's plan, to the bit.
        return Ok(whole_loads);
    }
    Ok(StepPlan {
        dt_s: coupling_s / per_coupling as f64,
        per_coupling,
        units_per_step: loads_per_coupling,
        units_per_load: per_coupling,
    })
}

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            coupling_interval_s: 0.01,
            coupling: Coupling::LockStep,
            load_interval_s: 0.005,
            step_divides: StepDivides::LoadInterval,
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

    #[test]
    fn a_step_dividing_the_coupling_interval_counts_the_load_edges_in_parts_of_a_step() {
        // The paper's scene: a bound of 0.82 ms, loads every 2 ms, coupling every 10 ms.
        let load = step_plan(8.2e-4, 0.01, 0.002, StepDivides::LoadInterval).unwrap();
        assert_eq!(
            (load.per_coupling, load.units_per_step, load.units_per_load),
            (15, 1, 3)
        );
        assert!(load.loads_on_steps());
        let coupling = step_plan(8.2e-4, 0.01, 0.002, StepDivides::CouplingInterval).unwrap();
        // 10 ms / 0.82 ms = 12.2: 13 steps of 0.769 ms; a load interval is 2.6 steps, 13
        // fifths of a step.
        assert_eq!(
            (
                coupling.per_coupling,
                coupling.units_per_step,
                coupling.units_per_load
            ),
            (13, 5, 13)
        );
        assert!((coupling.dt_s * 13.0 - 0.01).abs() < 1e-15 && coupling.dt_s <= 8.2e-4);
        assert!(!coupling.loads_on_steps());
        // Where the bound divides the load interval anyway, or the load interval is the
        // longer one, both plans are the same steps.
        let a = step_plan(4.1e-4, 0.01, 0.002, StepDivides::CouplingInterval).unwrap();
        assert_eq!(
            (a.per_coupling, a.units_per_step, a.units_per_load),
            (25, 1, 5)
        );
        assert!(a.loads_on_steps());
        let a_load = step_plan(4.1e-4, 0.01, 0.002, StepDivides::LoadInterval).unwrap();
        assert_eq!((a_load.per_coupling, a_load.units_per_load), (25, 5));
        assert_eq!(a.dt_s.to_bits(), a_load.dt_s.to_bits());
        let b = step_plan(8.2e-4, 0.01, 0.02, StepDivides::CouplingInterval).unwrap();
        assert_eq!(
            b,
            step_plan(8.2e-4, 0.01, 0.02, StepDivides::LoadInterval).unwrap()
        );
        assert_eq!(
            (b.per_coupling, b.units_per_step, b.units_per_load),
            (13, 1, 26)
        );
    }
}
