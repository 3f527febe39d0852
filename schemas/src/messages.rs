//! Element types of the pipeline's channels.
//!
//! Each is `#[repr(C)]` plain data (fixed-size arrays, no pointers), so that a message — header plus
//! a slice of these — can be written straight into iceoryx2 shared memory. Vectors are `[x, y, z]`
//! in the world frame (x forward along the channel, y to port, z up, origin on the undisturbed water
//! surface) unless a field says otherwise; quaternions are `[w, x, y, z]`.
//!
//! The `#[type_name]` of each is `"<schema name>.v<version>"` and must match
//! [`MessageType`](crate::MessageType) — a unit test checks it.

#[cfg(feature = "zero-copy")]
use iceoryx2::prelude::ZeroCopySend;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Flow at one point of the fluid node's evaluation grid (§2.1): what the coupler interpolates.
/// The grid is regular and moves with the ship: positions are in the *ship frame* (origin
/// midship on the centreline at the waterline, x forward, y to port, z up), nodes x fastest,
/// then y, then z. Velocities and gradients are the water's own, earth-fixed (zero far from the
/// ship).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.FlowFieldNode.v1")
)]
#[serde(deny_unknown_fields)]
pub struct FlowFieldNode {
    /// Grid point (ship frame), m.
    pub position_m: [f64; 3],
    /// Water velocity (earth-fixed frame), m/s.
    pub velocity_m_s: [f64; 3],
    /// Velocity gradient ∂u_i/∂x_j (row i, column j), 1/s.
    pub velocity_gradient_1_s: [[f64; 3]; 3],
    /// Free-surface elevation above z = 0 at this (x, y), m.
    pub surface_elevation_m: f64,
}

/// State of one ice piece (a rigid clump of spheres) at a coupling step.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.ParticleState.v1")
)]
#[serde(deny_unknown_fields)]
pub struct ParticleState {
    /// Stable id of the piece for its whole life in the run.
    pub particle_id: u64,
    /// Index of the piece's shape in the DEM shape table.
    pub shape_id: u32,
    /// Reserved, zero (keeps the layout free of implicit padding).
    pub reserved: u32,
    /// Centre of mass, m.
    pub position_m: [f64; 3],
    /// Orientation, unit quaternion [w, x, y, z].
    pub orientation_wxyz: [f64; 4],
    /// Centre-of-mass velocity, m/s.
    pub velocity_m_s: [f64; 3],
    /// Angular velocity (world frame), rad/s.
    pub angular_velocity_rad_s: [f64; 3],
    /// Radius of the sphere of equal volume (for display and quick estimates), m.
    pub equivalent_radius_m: f64,
}

/// Hydrodynamic force and torque on one ice piece for one coupling step (§2.3, Eq. 14–16).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.HydroForce.v2")
)]
#[serde(deny_unknown_fields)]
pub struct HydroForce {
    /// The piece this force acts on.
    pub particle_id: u64,
    /// Force at the centre of mass (buoyancy, drag, lift, and of the added mass the part that
    /// does not depend on the piece's own acceleration: C_vm ρ V Du/Dt), N.
    pub force_n: [f64; 3],
    /// Torque about the centre of mass, N·m.
    pub torque_nm: [f64; 3],
    /// Added mass C_vm ρ V_sub (Eq. 16), kg: the DEM integrates the piece's translation with
    /// its mass plus this (implicitly, so that it stays stable however light the ice is).
    pub added_mass_kg: f64,
}

/// Ice contact load summed over one hull panel during one DEM step.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.HullPanelLoad.v2")
)]
#[serde(deny_unknown_fields)]
pub struct HullPanelLoad {
    /// Panel index in the hull geometry.
    pub panel_id: u32,
    /// Number of ice contacts on the panel.
    pub contact_count: u32,
    /// Validity flags of the interval ([`crate::validity`]; 0: within the DEM's validity).
    #[serde(default)]
    pub flags: u32,
    /// Reserved, zero.
    #[serde(default)]
    pub reserved: u32,
    /// Contact force on the hull, N.
    pub force_n: [f64; 3],
    /// Moment of the contact forces about the panel centroid, N·m.
    pub moment_nm: [f64; 3],
}

/// Total ice load at one step (§4.3): on the bow high-pressure area and on the whole hull.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.IceLoad.v1")
)]
#[serde(deny_unknown_fields)]
pub struct IceLoad {
    /// Force on the bow area, N.
    pub bow_force_n: [f64; 3],
    /// |bow_force_n| — the paper's synthesized x, y, z load, N.
    pub bow_resultant_n: f64,
    /// Force on the whole hull, N.
    pub hull_force_n: [f64; 3],
    /// |hull_force_n|, N.
    pub hull_resultant_n: f64,
    /// Moment of the hull force about the hull reference point, N·m.
    pub hull_moment_nm: [f64; 3],
}

/// Ice load on one panel of the bow area at one step: the FEM node's load input.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.PanelIceLoad.v2")
)]
#[serde(deny_unknown_fields)]
pub struct PanelIceLoad {
    /// Panel index in the hull geometry.
    pub panel_id: u32,
    /// Validity flags of the sample ([`crate::validity`]; 0: within the models' validity).
    #[serde(alias = "reserved")]
    pub flags: u32,
    /// Force on the panel, N.
    pub force_n: [f64; 3],
    /// Moment about the panel centroid, N·m.
    pub moment_nm: [f64; 3],
    /// Mean normal pressure on the panel (force normal component / panel area), Pa.
    pub pressure_pa: f64,
}

/// Stress at one structural hot spot at one time (§5.2): FEM output, fatigue input.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.HotSpotStress.v2")
)]
#[serde(deny_unknown_fields)]
pub struct HotSpotStress {
    /// Hot-spot index (HS1 = 1 …).
    pub hot_spot_id: u32,
    /// Validity flags of the sample ([`crate::validity`]; 0: within the models' validity).
    #[serde(alias = "reserved")]
    pub flags: u32,
    /// Hot-spot stress (structural stress extrapolated to the weld toe), Pa.
    pub stress_pa: f64,
}

/// Where a structural hot spot is (§5.2, Fig. 8): FEM output, once, for the 3D view of its
/// stress and for a reader who wants to know which weld each stress is at.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.HotSpotSite.v1")
)]
#[serde(deny_unknown_fields)]
pub struct HotSpotSite {
    /// Hot-spot index (HS1 = 1 …), as in `hot_spot_stress`.
    pub hot_spot_id: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// The weld toe, in the hull frame, m.
    pub position_m: [f64; 3],
    /// The direction across the weld along which the stress is read (unit), hull frame.
    pub direction: [f64; 3],
}

/// Fatigue damage of one hot spot in one sub-condition (§6, Eq. 20–23).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.DamageSummary.v2")
)]
#[serde(deny_unknown_fields)]
pub struct DamageSummary {
    /// Hot-spot index.
    pub hot_spot_id: u32,
    /// Sub-condition number (Table 1), 0 when not part of a study plan.
    pub sub_condition: u32,
    /// Validity flags OR-ed over the counted samples ([`crate::validity`]): a damage computed
    /// from a stress history outside the models' validity is marked, never a plain number.
    #[serde(default)]
    pub flags: u32,
    /// Reserved, zero.
    #[serde(default)]
    pub reserved: u32,
    /// Miner sum over the counted window, Eq. 21.
    pub window_damage: f64,
    /// Life scale factor S/L of Eq. 22.
    pub life_scale: f64,
    /// Damage over the ship's life in this sub-condition, Eq. 22.
    pub life_damage: f64,
    /// Number of cycles counted (half cycles count ½).
    pub cycle_count: f64,
    /// Largest stress range counted, Pa.
    pub max_range_pa: f64,
    /// Half-width of the life damage's 95 % interval from the spread of equal sub-windows,
    /// relative to it (0: not computed — fewer than three sub-windows, or no damage).
    #[serde(default)]
    pub ci95_relative: f64,
}

/// Pose of the hull (rigid body) in the world frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.HullPose.v1")
)]
#[serde(deny_unknown_fields)]
pub struct HullPose {
    /// Position of the hull reference point (midship, keel, centreline), m.
    pub position_m: [f64; 3],
    /// Orientation, unit quaternion [w, x, y, z].
    pub orientation_wxyz: [f64; 4],
    /// Velocity of the reference point, m/s.
    pub velocity_m_s: [f64; 3],
}

/// One triangle of the hull surface, in the hull frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.HullTriangle.v1")
)]
#[serde(deny_unknown_fields)]
pub struct HullTriangle {
    /// Panel this triangle belongs to.
    pub panel_id: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// Vertices, m, counter-clockwise seen from outside the hull.
    pub vertices_m: [[f64; 3]; 3],
}

/// Energy bookkeeping of the DEM at one coupling step: what the ice holds now and what has left
/// or entered it since the start, J. Exact conservation would keep
/// kinetic + rotational + potential + elastic + bond + damping + friction + fracture
/// − hull_work − external_work − kinematic_work + removed constant.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.DemEnergy.v1")
)]
#[serde(deny_unknown_fields)]
pub struct DemEnergy {
    /// Translational kinetic energy, J.
    pub kinetic_j: f64,
    /// Rotational kinetic energy, J.
    pub rotational_j: f64,
    /// Gravitational potential energy (relative to z = 0), J.
    pub potential_j: f64,
    /// Elastic energy in the normal contacts, J.
    pub elastic_j: f64,
    /// Elastic energy in the bonds, J.
    pub bond_j: f64,
    /// Dissipated by the contact dashpots so far, J.
    pub damping_j: f64,
    /// Dissipated by sliding friction so far, J.
    pub friction_j: f64,
    /// Released by broken bonds so far, J.
    pub fracture_j: f64,
    /// Work done on the ice by the hull so far, J.
    pub hull_work_j: f64,
    /// Work done on the ice by the hydrodynamic forces so far, J.
    pub external_work_j: f64,
    /// Work done by prescribed (kinematic) spheres so far, J.
    pub kinematic_work_j: f64,
    /// Mechanical energy of particles removed by the moving window so far, J.
    pub removed_j: f64,
    /// Largest overlap over radius in the last step.
    pub max_overlap_ratio: f64,
    /// Spheres in the window.
    pub spheres: u64,
    /// Contacts in the last step.
    pub contacts: u64,
}

/// Wall time the DEM has spent in each stage of its step since the run started, s (running
/// sums, every coupling interval). Wall-clock measurements: they differ from run to run, so
/// `brash replay --check` does not compare them ([`crate::MessageType::is_wall_clock`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.DemStageTimes.v1")
)]
#[serde(deny_unknown_fields)]
pub struct DemStageTimes {
    /// Clumps: half kicks, drift and turn, members placed, members' loads gathered, s.
    pub clumps_s: f64,
    /// Integration, first half: the free spheres' half kick and drift, own loads, s.
    pub integration_s: f64,
    /// Neighbour search: the pair list checked and rebuilt, s.
    pub neighbour_search_s: f64,
    /// Walls: which walls each sphere may touch, s.
    pub walls_s: f64,
    /// Bonds: loads and failures, s.
    pub bonds_s: f64,
    /// Hull: contacts and panel loads, s.
    pub hull_s: f64,
    /// Contact forces: the sphere pairs and the second half kick, s.
    pub contact_forces_s: f64,
    /// Energy: the energies and the ledger, s.
    pub energy_s: f64,
    /// Outside the step but inside the DEM's interval: the scene's moving window (seeding and
    /// removing strips), the loads accumulated and handed out — including any wait for a
    /// consumer whose queue is full (a slower FEM holds the DEM back here), s.
    pub outside_step_s: f64,
    /// DEM steps taken.
    pub steps: u64,
}

/// Launcher command: start the run, or stop it early.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.RunControl.v1")
)]
#[serde(deny_unknown_fields)]
pub struct RunControl {
    /// [`RunControl::CONNECT`], [`RunControl::START`], [`RunControl::STOP`] or [`RunControl::EXIT`].
    pub command: u32,
    /// Reserved, zero.
    pub reserved: u32,
}

impl RunControl {
    /// Every node has opened its ports: connect to every peer (iceoryx2 connects lazily, and a
    /// producer could otherwise fill a buffer that its consumer has not connected to yet).
    pub const CONNECT: u32 = 3;
    /// Every node is connected: producers may start sending.
    pub const START: u32 = 1;
    /// Every node has finished: drop the ports and exit. (A producer keeps its shared memory until
    /// then, so that no consumer loses a message that is still in flight.)
    pub const EXIT: u32 = 4;
    /// Stop now: finish the current step, close outputs, exit.
    pub const STOP: u32 = 2;
}

/// A node's state and progress, published to the launcher.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.NodeStatus.v1")
)]
#[serde(deny_unknown_fields)]
pub struct NodeStatus {
    /// Index of the node in the run plan.
    pub node_index: u32,
    /// [`NodeStatus::READY`], [`NodeStatus::CONNECTED`], [`NodeStatus::RUNNING`] or
    /// [`NodeStatus::FINISHED`] (increasing).
    pub state: u32,
    /// Last step the node produced or consumed.
    pub step: u64,
    /// Simulated time reached, s.
    pub sim_time_s: f64,
}

impl NodeStatus {
    /// All ports are open; waiting for the connect command.
    pub const READY: u32 = 1;
    /// Connected to every peer; waiting for the start command.
    pub const CONNECTED: u32 = 2;
    /// Working; `sim_time_s` is its progress.
    pub const RUNNING: u32 = 3;
    /// Done: every output closed with an end-of-stream marker.
    pub const FINISHED: u32 = 4;
}

/// Shape id of a free sphere in `particle_states` (its radius is the equivalent radius).
pub const SPHERE_SHAPE: u32 = 0;

/// Shape id of a plate of `nx × ny` spheres (of the ice's half thickness, one radius apart):
/// `nx << 16 | ny`. Self-describing, so that a consumer that knows the ice thickness rebuilds
/// the plate (the coupler's buoyancy, the recorder's 3D view).
pub fn plate_shape_id(nx: u32, ny: u32) -> u32 {
    (nx << 16) | ny
}

/// (nx, ny) of a plate shape id (None for [`SPHERE_SHAPE`]).
pub fn plate_counts(shape_id: u32) -> Option<(u32, u32)> {
    let (nx, ny) = (shape_id >> 16, shape_id & 0xffff);
    (nx > 0 && ny > 0).then_some((nx, ny))
}
