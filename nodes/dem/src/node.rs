//! The DEM node: the channel scene stepped in time, its state and hull loads published — a short
//! loop around the transport-free [`DemStage`].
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
//! | out `dem_stage_times` | `DemStageTimes` | every coupling interval: wall time per stage of the step so far |
//!
//! Coupled (`hydro_forces` wired): at each coupling step the node publishes the states, takes
//! the forces that answer them — in lock-step (`coupling = "lock_step"`, the default) at once,
//! waiting for them; pipelined (`"pipelined"`) one interval later, stepping this interval with
//! the answer to the last states while the coupler works on these — and sub-cycles the DEM
//! steps of the interval with those forces held; gravity is on. Dry (not wired): no fluid, no
//! gravity — the ice stays at its floating height unless the hull pushes it (for tests and
//! quick load estimates).
//!
//! Parameters: [`crate::params`].

use std::collections::VecDeque;

use brash_runtime::{CloseOutput, Input, NodeContext, RuntimeError, Wake, close_all};
use brash_schemas::messages::{
    DemEnergy, DemStageTimes, HullPanelLoad, HullPose, HullTriangle, HydroForce, ParticleState,
};

pub use crate::params::{DemParams, align_time_step};
pub use crate::stage::{
    DemError, DemStage, apply_hydro_forces, clump_state, energy_message, particle_states,
};

/// Errors of the DEM node.
#[derive(Debug, thiserror::Error)]
pub enum DemNodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// The stage.
    #[error(transparent)]
    Stage(#[from] DemError),
    /// The coupler's stream ended before the run did.
    #[error("hydro_forces ended before the run did")]
    InputEnded,
    /// The coupler answered something else than the states just sent.
    #[error("hydro_forces: expected the answer to step {expected}, got step {got}")]
    OutOfStep {
        /// The step sent.
        expected: u64,
        /// The step received.
        got: u64,
    },
}

/// Waits for the coupler's answer to the states of step `expected` and applies it.
fn receive_answer(
    ctx: &mut NodeContext,
    input: &mut Input<HydroForce>,
    expected: u64,
    stage: &mut DemStage,
) -> Result<Wake, DemNodeError> {
    loop {
        if let Some(msg) = input.try_recv()? {
            if msg.is_end_of_stream() {
                return Err(DemNodeError::InputEnded);
            }
            if msg.header().step != expected {
                return Err(DemNodeError::OutOfStep {
                    expected,
                    got: msg.header().step,
                });
            }
            stage.apply_hydro_forces(msg.items());
            return Ok(Wake::Woken);
        }
        if ctx.wait()? == Wake::Stop {
            return Ok(Wake::Stop);
        }
    }
}

/// Runs the DEM node.
pub fn run(ctx: &mut NodeContext) -> Result<(), DemNodeError> {
    let params: DemParams = ctx.params()?;
    let coupled = ctx.node_plan().inputs.iter().any(|i| i == "hydro_forces");
    let mut stage = DemStage::new(&params, ctx.seed(), coupled, ctx.plan().duration_s)?;
    let mut hydro: Option<Input<HydroForce>> = ctx.input_if_wired("hydro_forces")?;
    let mut states_out = ctx.output_if_wired::<ParticleState>("particle_states")?;
    let mut loads_out = ctx.output_if_wired::<HullPanelLoad>("hull_panel_loads")?;
    let mut pose_out = ctx.output_if_wired::<HullPose>("hull_pose")?;
    let mut mesh_out = ctx.output_if_wired::<HullTriangle>("hull_mesh")?;
    let mut energy_out = ctx.output_if_wired::<DemEnergy>("dem_energy")?;
    let mut times_out = ctx.output_if_wired::<DemStageTimes>("dem_stage_times")?;
    let scene = &stage.scene;
    eprintln!(
        "dem: {} spheres ({} pieces) at the start, dt = {:.4e} s (bound {:.4e} s: {}), {} steps per coupling interval, {}",
        scene.sphere_count(),
        scene.ice.particle_count(),
        stage.dt_s(),
        scene.time_step_bound.0,
        scene.time_step_bound.1,
        stage.steps_per_coupling(),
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
        out.send(0, 0.0, &stage.scene.hull_mesh.triangles)?;
        out.end_of_stream()?;
    }
    let mut states = Vec::new();
    // Steps whose states were sent and whose answer has not been taken yet.
    let mut in_flight: VecDeque<u64> = VecDeque::new();
    while !stage.is_finished() {
        if ctx.stop_requested() {
            return Ok(());
        }
        let (step, t) = (stage.step(), stage.time_s());
        if states_out.is_some() || hydro.is_some() {
            stage.particle_states(&mut states);
            if let Some(out) = states_out.as_mut() {
                out.send(step, t, &states)?;
            }
        }
        if let Some(input) = hydro.as_mut() {
            // The forces answering the states sent longest ago, until no more are outstanding
            // than the coupling allows (the first interval always waits for its own).
            in_flight.push_back(step);
            let allowed = if step == 0 {
                0
            } else {
                params.coupling.answers_in_flight()
            };
            while in_flight.len() > allowed {
                let expected = in_flight[0];
                if receive_answer(ctx, input, expected, &mut stage)? == Wake::Stop {
                    return Ok(());
                }
                in_flight.pop_front();
            }
        }
        let flags_before = stage.flags();
        let energy = stage.advance(
            |_| {},
            |step, t, loads, pose| {
                if let Some(out) = loads_out.as_mut() {
                    out.send(step, t, loads)?;
                }
                if let Some(out) = pose_out.as_mut() {
                    out.send(step, t, std::slice::from_ref(pose))?;
                }
                Ok::<(), DemNodeError>(())
            },
        )?;
        if stage.flags() & !flags_before & brash_schemas::validity::OVERLAP != 0 {
            eprintln!(
                "dem: t = {:.4} s: overlap {:.3} of a radius is beyond the contact law's validity ({}): the hull loads from here on are flagged",
                stage.scene.time_s, energy.max_overlap_ratio, params.overlap_validity_ratio
            );
        }
        if let Some(out) = energy_out.as_mut() {
            out.send(stage.step(), stage.time_s(), &[energy])?;
        }
        if let Some(out) = times_out.as_mut() {
            out.send(stage.step(), stage.time_s(), &[stage.stage_times()])?;
        }
        ctx.progress(stage.step(), stage.time_s())?;
    }
    // The answers still on their way (pipelined) are taken, so the coupler's last sends land.
    if let Some(input) = hydro.as_mut() {
        while let Some(&expected) = in_flight.front() {
            if receive_answer(ctx, input, expected, &mut stage)? == Wake::Stop {
                return Ok(());
            }
            in_flight.pop_front();
        }
    }
    close_all(&mut [
        states_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        loads_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        pose_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        energy_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        times_out.as_mut().map(|o| o as &mut dyn CloseOutput),
    ])?;
    let l = &stage.scene.stepper.ledger;
    eprintln!(
        "dem: {} steps, {} spheres at the end; hull work {:.4e} J, dissipated {:.4e} J (damping {:.4e}, friction {:.4e}, fracture {:.4e})",
        stage.total_steps(),
        stage.scene.sphere_count(),
        l.hull_work_j,
        l.dissipated_j(),
        l.damping_j,
        l.friction_j,
        l.fracture_j
    );
    Ok(())
}
