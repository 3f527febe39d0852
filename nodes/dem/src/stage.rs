//! The DEM's run without transport: the channel scene stepped one coupling interval at a time,
//! the mean hull panel loads of each load interval handed out, the validity of the contact law
//! watched (the overlap flag) and the blow-up monitor checked. The node ([`crate::node`]) feeds
//! it the coupler's forces and publishes what it hands out; the in-process coupled run
//! (`brash_coupler::in_process`) drives the same stage.

use std::collections::HashMap;

use brash_schemas::messages::{
    DemEnergy, DemStageTimes, HullPanelLoad, HullPose, HydroForce, ParticleState,
};

use crate::monitor::{Blowup, Monitor};
use crate::params::{DemParams, StepPlan, step_plan};
use crate::particles::{FREE, Vec3};
use crate::pieces::SPHERE_SHAPE;
use crate::scene::{ChannelScene, SceneError};
use crate::system::Stepper;

/// Errors of the DEM stage.
#[derive(Debug, thiserror::Error)]
pub enum DemError {
    /// A parameter.
    #[error("params: {0}")]
    Params(#[from] brash_schemas::ParamError),
    /// The scene.
    #[error("params.scene: {0}")]
    Scene(#[from] SceneError),
    /// The run blew up.
    #[error("blow-up at t = {time_s:.4} s: {blowup}")]
    Blowup {
        /// Simulated time, s.
        time_s: f64,
        /// What happened.
        blowup: Blowup,
    },
}

/// Accumulates the per-step panel loads over a load interval (their impulse), to publish their
/// mean. Each step counts with the share of it that lies in the interval (1 but for a step an
/// interval's edge falls inside: [`crate::params::StepDivides::CouplingInterval`]).
#[derive(Debug, Default)]
struct PanelAccumulator {
    sums: std::collections::BTreeMap<u32, (u32, Vec3, Vec3)>,
    /// The steps' shares summed: the interval's length in steps.
    steps: f64,
}

impl PanelAccumulator {
    /// Adds one step's loads, weighted by `share` (the part of the step inside the interval).
    fn add(&mut self, loads: &[crate::system::PanelLoad], share: f64) {
        for l in loads {
            let e = self.sums.entry(l.panel_id).or_default();
            e.0 = e.0.max(l.contacts);
            for k in 0..3 {
                e.1[k] += share * l.force_n[k];
                e.2[k] += share * l.moment_nm[k];
            }
        }
        self.steps += share;
    }

    fn drain(&mut self, out: &mut Vec<HullPanelLoad>, flags: u32) {
        out.clear();
        let n = if self.steps > 0.0 { self.steps } else { 1.0 };
        out.extend(self.sums.iter().map(|(&id, &(c, f, m))| HullPanelLoad {
            panel_id: id,
            contact_count: c,
            flags,
            reserved: 0,
            force_n: f.map(|v| v / n),
            moment_nm: m.map(|v| v / n),
        }));
        self.sums.clear();
        self.steps = 0.0;
    }
}

/// The steps up to the next load interval's edge from step `step` of plan `plan`: how many,
/// and — when the edge falls inside the last of them — the share of that step before the edge
/// (else 1).
fn steps_to_load_edge(plan: &StepPlan, step: u64) -> (u64, f64) {
    let at = step * plan.units_per_step;
    let edge = (at / plan.units_per_load + 1) * plan.units_per_load;
    let steps = (edge - at).div_ceil(plan.units_per_step);
    let before_edge = edge - (at + (steps - 1) * plan.units_per_step);
    let share = if before_edge == plan.units_per_step {
        1.0
    } else {
        before_edge as f64 / plan.units_per_step as f64
    };
    (steps, share)
}

/// The state of every particle (free spheres, then clumps), for `particle_states`.
pub fn particle_states(scene: &ChannelScene, out: &mut Vec<ParticleState>) {
    out.clear();
    let s = &scene.ice.spheres;
    for i in 0..s.len() {
        if s.clump_of[i] != FREE {
            continue;
        }
        out.push(ParticleState {
            particle_id: s.particle_id[i],
            shape_id: SPHERE_SHAPE,
            reserved: 0,
            position_m: s.position_m[i],
            orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
            velocity_m_s: s.velocity_m_s[i],
            angular_velocity_rad_s: s.angular_velocity_rad_s[i],
            equivalent_radius_m: s.radius_m[i],
        });
    }
    out.extend(scene.ice.clumps.iter().map(clump_state));
}

/// The `particle_states` entry of one clump (its orientation that of its shape frame).
pub fn clump_state(c: &crate::particles::Clump) -> ParticleState {
    let q = c.shape_orientation();
    ParticleState {
        particle_id: c.particle_id,
        shape_id: c.shape_id,
        reserved: 0,
        position_m: c.position_m,
        orientation_wxyz: [q.w, q.i, q.j, q.k],
        velocity_m_s: c.velocity_m_s,
        angular_velocity_rad_s: c.angular_velocity_rad_s(),
        equivalent_radius_m: c.equivalent_radius_m,
    }
}

/// The energy bookkeeping of the scene now, for `dem_energy`.
pub fn energy_message(scene: &ChannelScene) -> DemEnergy {
    let (e, l) = (&scene.stepper.energy, &scene.stepper.ledger);
    DemEnergy {
        kinetic_j: e.kinetic,
        rotational_j: e.rotational,
        potential_j: e.potential,
        elastic_j: e.elastic,
        bond_j: e.bond,
        damping_j: l.damping_j,
        friction_j: l.friction_j,
        fracture_j: l.fracture_j,
        hull_work_j: l.hull_work_j,
        external_work_j: l.external_work_j,
        kinematic_work_j: l.kinematic_work_j,
        removed_j: l.removed_j,
        max_overlap_ratio: e.max_overlap_ratio,
        spheres: scene.sphere_count() as u64,
        contacts: scene.stepper.contact_count() as u64,
    }
}

/// Sets the scene's external loads from the coupler's forces (pieces not in the answer, e.g.
/// seeded since, get none).
pub fn apply_hydro_forces(scene: &mut ChannelScene, forces: &[HydroForce]) {
    let by_id: HashMap<u64, &HydroForce> = forces.iter().map(|f| (f.particle_id, f)).collect();
    let ice = &mut scene.ice;
    let n = ice.spheres.len();
    let ext = &mut ice.external;
    ext.sphere_force_n.clear();
    ext.sphere_force_n.resize(n, [0.0; 3]);
    ext.sphere_torque_nm.clear();
    ext.sphere_torque_nm.resize(n, [0.0; 3]);
    ext.sphere_added_mass_kg.clear();
    ext.sphere_added_mass_kg.resize(n, 0.0);
    for i in 0..n {
        if ice.spheres.clump_of[i] == FREE
            && let Some(f) = by_id.get(&ice.spheres.particle_id[i])
        {
            ext.sphere_force_n[i] = f.force_n;
            ext.sphere_torque_nm[i] = f.torque_nm;
            ext.sphere_added_mass_kg[i] = f.added_mass_kg;
        }
    }
    ext.clump_force_n.clear();
    ext.clump_torque_nm.clear();
    ext.clump_added_mass_kg.clear();
    for c in &ice.clumps {
        let f = by_id.get(&c.particle_id);
        ext.clump_force_n
            .push(f.map(|f| f.force_n).unwrap_or_default());
        ext.clump_torque_nm
            .push(f.map(|f| f.torque_nm).unwrap_or_default());
        ext.clump_added_mass_kg
            .push(f.map(|f| f.added_mass_kg).unwrap_or_default());
    }
}

/// The DEM stage: the scene and the run's bookkeeping between coupling intervals.
pub struct DemStage {
    /// The scene (ice, hull, window).
    pub scene: ChannelScene,
    overlap_validity_ratio: f64,
    monitor: Monitor,
    flags: u32,
    accumulator: PanelAccumulator,
    panel_buffer: Vec<HullPanelLoad>,
    plan: StepPlan,
    total_steps: u64,
    step: u64,
    /// Wall time spent in [`DemStage::advance`] so far, s.
    advance_s: f64,
}

impl DemStage {
    /// The scene of `params` (checked here) with `seed`, coupled to a fluid (gravity on) or dry,
    /// to run for `duration_s`.
    pub fn new(
        params: &DemParams,
        seed: u64,
        coupled: bool,
        duration_s: f64,
    ) -> Result<DemStage, DemError> {
        params.check()?;
        let mut scene = ChannelScene::new(params.scene.clone(), seed, coupled)?;
        let plan = step_plan(
            scene.settings.dt_s,
            params.coupling_interval_s,
            params.load_interval_s,
            params.step_divides,
        )?;
        let dt = plan.dt_s;
        scene.settings.dt_s = dt;
        // Energies are published (and checked) once per coupling interval.
        scene.stepper.energy_interval = plan.per_coupling;
        let mut monitor = Monitor::default();
        monitor.max_overlap_ratio = params.max_overlap_ratio;
        Ok(DemStage {
            scene,
            overlap_validity_ratio: params.overlap_validity_ratio,
            monitor,
            flags: 0,
            accumulator: PanelAccumulator::default(),
            panel_buffer: Vec::new(),
            plan,
            total_steps: (duration_s / dt).round() as u64,
            step: 0,
            advance_s: 0.0,
        })
    }

    /// The DEM time step, s.
    pub fn dt_s(&self) -> f64 {
        self.plan.dt_s
    }

    /// DEM steps per coupling interval.
    pub fn steps_per_coupling(&self) -> u64 {
        self.plan.per_coupling
    }

    /// Steps done.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Steps of the whole run.
    pub fn total_steps(&self) -> u64 {
        self.total_steps
    }

    /// Simulated time now, s.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.plan.dt_s
    }

    /// Whether the run is done.
    pub fn is_finished(&self) -> bool {
        self.step >= self.total_steps
    }

    /// The validity flags the loads carry now ([`brash_schemas::validity`]).
    pub fn flags(&self) -> u32 {
        self.flags
    }

    /// Every piece's state now, into `out`.
    pub fn particle_states(&self, out: &mut Vec<ParticleState>) {
        particle_states(&self.scene, out);
    }

    /// The coupler's answer to the states just given.
    pub fn apply_hydro_forces(&mut self, forces: &[HydroForce]) {
        apply_hydro_forces(&mut self.scene, forces);
    }

    /// One coupling interval (or what is left of the run): the DEM steps, `after_step` after each,
    /// and at each load interval's end the mean panel loads and the hull pose handed to `on_load`
    /// (step, time, loads, pose). Then the contact law's validity (beyond it the loads from the
    /// next interval on are flagged), the blow-up monitor and the window. Gives the energies at
    /// the interval's end.
    pub fn advance<E: From<DemError>>(
        &mut self,
        mut after_step: impl FnMut(&Stepper) + Send,
        mut on_load: impl FnMut(u64, f64, &[HullPanelLoad], &HullPose) -> Result<(), E>,
    ) -> Result<DemEnergy, E> {
        let started = std::time::Instant::now();
        let interval_end = self.step + self.plan.per_coupling.min(self.total_steps - self.step);
        while self.step < interval_end {
            // The steps up to the next load output, on the thread pool in one go (the stepper's
            // parallel loops then run without a hand-over to the pool each).
            let (to_edge, last_share) = steps_to_load_edge(&self.plan, self.step);
            let burst = to_edge.min(interval_end - self.step);
            let reaches_edge = burst == to_edge;
            let last_share = if reaches_edge { last_share } else { 1.0 };
            let (scene, accumulator) = (&mut self.scene, &mut self.accumulator);
            let mut edge_load_n = [0.0f64; 3];
            let mut stepped = 0u64;
            rayon::scope(|_| {
                scene.steps(burst as usize, |stepper| {
                    stepped += 1;
                    let share = if stepped == burst { last_share } else { 1.0 };
                    accumulator.add(&stepper.panel_loads, share);
                    let load = stepper.energy.max_kinematic_load_n;
                    for k in 0..3 {
                        edge_load_n[k] = edge_load_n[k].max(load[k]);
                    }
                    after_step(stepper);
                })
            });
            // A rigid edge loaded past what its bonds would carry: invalid from this step on.
            if self.scene.rigid_edge_overloaded(edge_load_n) {
                self.flags |= brash_schemas::validity::RIGID_EDGE;
            }
            self.step += burst;
            if reaches_edge {
                let mut t = self.step as f64 * self.plan.dt_s;
                let mut position_m = self.scene.hull_origin_m();
                let velocity_m_s = self.scene.mesh.velocity_m_s;
                if last_share < 1.0 {
                    // The edge falls inside the last step: the loads and the pose at the edge.
                    let after_edge_s = (1.0 - last_share) * self.plan.dt_s;
                    t -= after_edge_s;
                    for k in 0..3 {
                        position_m[k] -= velocity_m_s[k] * after_edge_s;
                    }
                }
                self.accumulator.drain(&mut self.panel_buffer, self.flags);
                let pose = HullPose {
                    position_m,
                    orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
                    velocity_m_s,
                };
                on_load(self.step, t, &self.panel_buffer, &pose)?;
                if last_share < 1.0 {
                    // The rest of that step belongs to the next interval.
                    self.accumulator
                        .add(&self.scene.stepper.panel_loads, 1.0 - last_share);
                }
            }
        }
        if self.scene.stepper.energy.max_overlap_ratio > self.overlap_validity_ratio {
            self.flags |= brash_schemas::validity::OVERLAP;
        }
        self.monitor
            .check(&self.scene.stepper, &self.scene.ice)
            .map_err(|blowup| DemError::Blowup {
                time_s: self.scene.time_s,
                blowup,
            })?;
        let energy = energy_message(&self.scene);
        self.scene.maintain_window().map_err(DemError::from)?;
        self.advance_s += started.elapsed().as_secs_f64();
        Ok(energy)
    }

    /// Wall time per stage of the step so far, and what [`DemStage::advance`] spent outside
    /// the step (the window, the loads accumulated and handed out — with any wait for a full
    /// consumer queue), for `dem_stage_times`.
    pub fn stage_times(&self) -> DemStageTimes {
        let t = self.scene.stepper.stage_times();
        DemStageTimes {
            clumps_s: t.clumps_s,
            integration_s: t.integration_s,
            neighbour_search_s: t.neighbour_search_s,
            walls_s: t.walls_s,
            bonds_s: t.bonds_s,
            hull_s: t.hull_s,
            contact_forces_s: t.contact_forces_s,
            energy_s: t.energy_s,
            outside_step_s: (self.advance_s - t.total_s()).max(0.0),
            steps: t.steps,
        }
    }
}
