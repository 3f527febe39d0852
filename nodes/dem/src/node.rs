//! The DEM node: the channel scene stepped in time, its state and hull loads published.
//!
//! Ports (each output only where the launch file wires it):
//!
//! | port | type | when |
//! |---|---|---|
//! | in `hydro_forces` | `HydroForce` per piece | one answer to each `particle_states` message; wired = coupled run |
//! | out `particle_states` | `ParticleState` per piece | every coupling interval |
//! | out `hull_panel_loads` | `HullPanelLoad` per loaded panel | every load interval: the mean load over it |
//! | out `hull_pose` | `HullPose` | every load interval |
//! | out `hull_mesh` | `HullTriangle` (hull frame) | once, at the start |
//! | out `dem_energy` | `DemEnergy` | every coupling interval: energies now, dissipated and supplied so far |
//!
//! Coupled (`hydro_forces` wired): lock-step. At each coupling step the node publishes the
//! states, waits for the forces that answer them, and sub-cycles the DEM steps of the interval
//! with those forces held; gravity is on. Dry (not wired): no fluid, no gravity — the ice stays
//! at its floating height unless the hull pushes it (for tests and quick load estimates).
//!
//! Parameters (`[nodes.NAME.params]`):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `coupling_interval_s` | exchange with the coupler (and state output) every … s | 0.01 |
//! | `load_interval_s` | hull panel loads averaged and published every … s | 0.005 |
//! | `max_overlap_ratio` | blow-up monitor: deepest overlap / radius before the run stops | 0.5 |
//! | `overlap_validity_ratio` | deepest overlap / radius within Hertz's small-overlap validity: beyond it the loads are flagged ([`brash_schemas::validity::OVERLAP`]) from the next coupling interval on | 0.1 |
//! | `scene` | the channel scene: hull, speed, ice, level ice, window, mesh, `dt_s` ([`ChannelSceneConfig`]) | 120 m cargo ship, 6 kn, 0.7 m ice at 90 % |
//!
//! The DEM time step is the largest that is within the stable bound (or `scene.dt_s`) and
//! divides both intervals into whole steps.

use std::collections::HashMap;

use brash_runtime::{CloseOutput, Input, NodeContext, RuntimeError, Wake, close_all};
use brash_schemas::messages::{
    DemEnergy, HullPanelLoad, HullPose, HullTriangle, HydroForce, ParticleState,
};
use serde::{Deserialize, Serialize};

use crate::monitor::{Blowup, Monitor};
use crate::particles::{FREE, Vec3};
use crate::pieces::SPHERE_SHAPE;
use crate::scene::{ChannelScene, ChannelSceneConfig, SceneError};

/// Parameters of the DEM node.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemParams {
    /// Coupling (and state output) interval, s.
    pub coupling_interval_s: f64,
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

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            coupling_interval_s: 0.01,
            load_interval_s: 0.005,
            max_overlap_ratio: 0.5,
            overlap_validity_ratio: 0.1,
            scene: ChannelSceneConfig::default(),
        }
    }
}

/// Errors of the DEM node.
#[derive(Debug, thiserror::Error)]
pub enum DemNodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A parameter.
    #[error("params: {0}")]
    Params(String),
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
    /// The coupler answered something else than the states just sent.
    #[error("hydro_forces: expected the answer to step {expected}, got step {got}")]
    OutOfStep {
        /// The step sent.
        expected: u64,
        /// The step received.
        got: u64,
    },
}

/// Time step and step counts per interval: the largest dt ≤ `dt_max` that divides both the
/// coupling and the load interval into whole steps (one of them must be a whole multiple of the
/// other), and the number of such steps per coupling and per load interval.
pub fn align_time_step(
    dt_max: f64,
    coupling_s: f64,
    load_s: f64,
) -> Result<(f64, u64, u64), String> {
    if !(coupling_s > 0.0 && load_s > 0.0 && dt_max > 0.0) {
        return Err(format!(
            "coupling_interval_s = {coupling_s} and load_interval_s = {load_s} must be > 0"
        ));
    }
    let whole = |x: f64| (x - x.round()).abs() < 1e-9 * x.max(1.0) && x.round() >= 1.0;
    let (short, ratio) = if whole(coupling_s / load_s) {
        (load_s, coupling_s / load_s)
    } else if whole(load_s / coupling_s) {
        (coupling_s, load_s / coupling_s)
    } else {
        return Err(format!(
            "load_interval_s = {load_s} and coupling_interval_s = {coupling_s}: one must be a whole multiple of the other"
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

/// Accumulates the per-step panel loads over an interval (impulse), to publish their mean.
#[derive(Debug, Default)]
struct PanelAccumulator {
    sums: std::collections::BTreeMap<u32, (u32, Vec3, Vec3)>,
    steps: u64,
}

impl PanelAccumulator {
    fn add(&mut self, loads: &[crate::system::PanelLoad]) {
        for l in loads {
            let e = self.sums.entry(l.panel_id).or_default();
            e.0 = e.0.max(l.contacts);
            for k in 0..3 {
                e.1[k] += l.force_n[k];
                e.2[k] += l.moment_nm[k];
            }
        }
        self.steps += 1;
    }

    fn drain(&mut self, out: &mut Vec<HullPanelLoad>, flags: u32) {
        out.clear();
        let n = self.steps.max(1) as f64;
        out.extend(self.sums.iter().map(|(&id, &(c, f, m))| HullPanelLoad {
            panel_id: id,
            contact_count: c,
            flags,
            reserved: 0,
            force_n: f.map(|v| v / n),
            moment_nm: m.map(|v| v / n),
        }));
        self.sums.clear();
        self.steps = 0;
    }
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

/// Runs the DEM node.
pub fn run(ctx: &mut NodeContext) -> Result<(), DemNodeError> {
    let params: DemParams = ctx.params()?;
    let coupled = ctx.node_plan().inputs.iter().any(|i| i == "hydro_forces");
    let mut scene = ChannelScene::new(params.scene.clone(), ctx.seed(), coupled)?;
    let (dt, per_coupling, per_load) = align_time_step(
        scene.settings.dt_s,
        params.coupling_interval_s,
        params.load_interval_s,
    )
    .map_err(DemNodeError::Params)?;
    scene.settings.dt_s = dt;
    // Energies are published (and checked) once per coupling interval.
    scene.stepper.energy_interval = per_coupling;
    let mut monitor = Monitor::default();
    monitor.max_overlap_ratio = params.max_overlap_ratio;
    if !(params.overlap_validity_ratio > 0.0
        && params.overlap_validity_ratio <= params.max_overlap_ratio)
    {
        return Err(DemNodeError::Params(format!(
            "overlap_validity_ratio = {} must lie in (0, max_overlap_ratio = {}]",
            params.overlap_validity_ratio, params.max_overlap_ratio
        )));
    }
    // Set once the deepest overlap of a coupling interval has passed the contact law's validity:
    // the loads from then on are flagged (the pieces' motion after it is suspect too).
    let mut flags = 0u32;
    let mut hydro: Option<Input<HydroForce>> = ctx.input_if_wired("hydro_forces")?;
    let mut states_out = ctx.output_if_wired::<ParticleState>("particle_states")?;
    let mut loads_out = ctx.output_if_wired::<HullPanelLoad>("hull_panel_loads")?;
    let mut pose_out = ctx.output_if_wired::<HullPose>("hull_pose")?;
    let mut mesh_out = ctx.output_if_wired::<HullTriangle>("hull_mesh")?;
    let mut energy_out = ctx.output_if_wired::<DemEnergy>("dem_energy")?;
    eprintln!(
        "dem: {} spheres ({} pieces) at the start, dt = {dt:.4e} s (bound {:.4e} s: {}), {per_coupling} steps per coupling interval, {}",
        scene.sphere_count(),
        scene.ice.particle_count(),
        scene.time_step_bound.0,
        scene.time_step_bound.1,
        if coupled {
            "coupled"
        } else {
            "dry (no fluid, no gravity)"
        }
    );
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    if let Some(out) = mesh_out.as_mut() {
        out.send(0, 0.0, &scene.hull_mesh.triangles)?;
        out.end_of_stream()?;
    }
    let duration = ctx.plan().duration_s;
    let total_steps = (duration / dt).round() as u64;
    let mut states = Vec::new();
    let mut panel_msg = Vec::new();
    let mut acc = PanelAccumulator::default();
    let mut step = 0u64;
    while step < total_steps {
        if ctx.stop_requested() {
            return Ok(());
        }
        let t = step as f64 * dt;
        if states_out.is_some() || hydro.is_some() {
            particle_states(&scene, &mut states);
            if let Some(out) = states_out.as_mut() {
                out.send(step, t, &states)?;
            }
        }
        if let Some(input) = hydro.as_mut() {
            // Lock-step: the forces answering these states.
            loop {
                if let Some(msg) = input.try_recv()? {
                    if msg.is_end_of_stream() {
                        return Err(DemNodeError::Params(
                            "hydro_forces ended before the run did".into(),
                        ));
                    }
                    if msg.header().step != step {
                        return Err(DemNodeError::OutOfStep {
                            expected: step,
                            got: msg.header().step,
                        });
                    }
                    apply_hydro_forces(&mut scene, msg.items());
                    break;
                }
                if ctx.wait()? == Wake::Stop {
                    return Ok(());
                }
            }
        }
        let interval_end = step + per_coupling.min(total_steps - step);
        while step < interval_end {
            // The steps up to the next load output, on the thread pool in one go (the stepper's
            // parallel loops then run without a hand-over to the pool each).
            let burst = (per_load - step % per_load).min(interval_end - step);
            rayon::scope(|_| scene.steps(burst as usize, |stepper| acc.add(&stepper.panel_loads)));
            step += burst;
            if step.is_multiple_of(per_load) {
                let t = step as f64 * dt;
                if let Some(out) = loads_out.as_mut() {
                    acc.drain(&mut panel_msg, flags);
                    out.send(step, t, &panel_msg)?;
                } else {
                    acc.drain(&mut panel_msg, flags);
                }
                if let Some(out) = pose_out.as_mut() {
                    out.send(
                        step,
                        t,
                        &[HullPose {
                            position_m: scene.hull_origin_m(),
                            orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
                            velocity_m_s: scene.mesh.velocity_m_s,
                        }],
                    )?;
                }
            }
        }
        if scene.stepper.energy.max_overlap_ratio > params.overlap_validity_ratio
            && flags & brash_schemas::validity::OVERLAP == 0
        {
            flags |= brash_schemas::validity::OVERLAP;
            eprintln!(
                "dem: t = {:.4} s: overlap {:.3} of a radius is beyond the contact law's validity ({}): the hull loads from here on are flagged",
                scene.time_s, scene.stepper.energy.max_overlap_ratio, params.overlap_validity_ratio
            );
        }
        monitor
            .check(&scene.stepper, &scene.ice)
            .map_err(|blowup| DemNodeError::Blowup {
                time_s: scene.time_s,
                blowup,
            })?;
        if let Some(out) = energy_out.as_mut() {
            out.send(step, step as f64 * dt, &[energy_message(&scene)])?;
        }
        scene.maintain_window()?;
        ctx.progress(step, step as f64 * dt)?;
    }
    close_all(&mut [
        states_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        loads_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        pose_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        energy_out.as_mut().map(|o| o as &mut dyn CloseOutput),
    ])?;
    let l = &scene.stepper.ledger;
    eprintln!(
        "dem: {total_steps} steps, {} spheres at the end; hull work {:.4e} J, dissipated {:.4e} J (damping {:.4e}, friction {:.4e}, fracture {:.4e})",
        scene.sphere_count(),
        l.hull_work_j,
        l.dissipated_j(),
        l.damping_j,
        l.friction_j,
        l.fracture_j
    );
    Ok(())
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
        assert!(e.contains("load_interval_s = 0.0033"), "{e}");
    }
}
