//! Each stage of the step timed: wall seconds spent in it since the stepper was made, for the
//! node to publish (`dem_stage_times`) and the benchmarks to print. Reading the clock costs
//! tens of nanoseconds per stage, against milliseconds per step at the paper's scale.

use std::time::Instant;

/// Wall time spent in each stage of the step so far, s (running sums).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// The clumps: half kicks, drift and turn, their members placed, their members' loads
    /// gathered (and the hull moved).
    pub clumps_s: f64,
    /// The first half of the integration: the free spheres' half kick and drift and every
    /// sphere's own loads (gravity, external loads, walls) — when the last step's force pass
    /// did not already do them.
    pub integration_s: f64,
    /// The neighbour search: the pair list checked, and rebuilt when a sphere moved half its
    /// skin.
    pub neighbour_search_s: f64,
    /// The walls each sphere may touch (at each pair-list rebuild).
    pub walls_s: f64,
    /// The bonds' loads and failures.
    pub bonds_s: f64,
    /// The hull's contacts and panel loads.
    pub hull_s: f64,
    /// The force pass: sphere pairs, the second half kick (and the next step's first half).
    pub contact_forces_s: f64,
    /// The energies and the ledger.
    pub energy_s: f64,
    /// Steps timed.
    pub steps: u64,
}

impl StageTimes {
    /// Their sum, s.
    pub fn total_s(&self) -> f64 {
        self.clumps_s
            + self.integration_s
            + self.neighbour_search_s
            + self.walls_s
            + self.bonds_s
            + self.hull_s
            + self.contact_forces_s
            + self.energy_s
    }
}

/// A stopwatch read at the end of each stage.
pub(super) struct StageClock(Instant);

impl StageClock {
    /// Started now.
    pub(super) fn start() -> StageClock {
        StageClock(Instant::now())
    }

    /// Adds the time since the last lap to `into` and starts the next lap.
    pub(super) fn lap(&mut self, into: &mut f64) {
        let now = Instant::now();
        *into += (now - self.0).as_secs_f64();
        self.0 = now;
    }
}
