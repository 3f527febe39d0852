//! The built-in node kinds and the ports they declare.

use brash_schemas::MessageType;

/// How a node kind declares its ports.
#[derive(Debug, Clone, Copy)]
pub enum KindPorts {
    /// Fixed input and output channels with their types.
    Fixed {
        /// Input channel names and types.
        inputs: &'static [(&'static str, MessageType)],
        /// Output channel names and types.
        outputs: &'static [(&'static str, MessageType)],
        /// Ports that may be left unwired (the node then runs without them).
        optional: &'static [&'static str],
        /// (input, output): the output is the node's answer to the input, message for message,
        /// and nothing else depends on that input — so a replay from a recording that holds the
        /// input only as a view runs without both and checks the other outputs.
        answers: &'static [(&'static str, &'static str)],
    },
    /// Outputs are whatever channels the launch file gives it, of their declared types; no inputs.
    OutputsFromChannels,
}

/// A built-in node kind: run as `brash node KIND`.
#[derive(Debug, Clone, Copy)]
pub struct KindSpec {
    /// The name used in `kind = "…"`.
    pub name: &'static str,
    /// Its ports.
    pub ports: KindPorts,
    /// One line for `--help`.
    pub doc: &'static str,
}

/// Every built-in kind a launch file may name. (The recorder is added by the planner.)
pub const BUILTIN_KINDS: &[KindSpec] = &[
    KindSpec {
        name: "player",
        ports: KindPorts::OutputsFromChannels,
        doc: "plays channels of a recording into the run (params: recording, from_s, to_s, speed)",
    },
    KindSpec {
        name: "fatigue",
        ports: KindPorts::Fixed {
            inputs: &[("hot_spot_stress", MessageType::HotSpotStress)],
            outputs: &[("damage", MessageType::DamageSummary)],
            optional: &[],
            answers: &[],
        },
        doc: "rainflow, mean-stress correction, S-N curve, Miner damage per hot spot (params: see brash-fatigue)",
    },
    KindSpec {
        name: "dem",
        ports: KindPorts::Fixed {
            inputs: &[("hydro_forces", MessageType::HydroForce)],
            outputs: &[
                ("particle_states", MessageType::ParticleState),
                ("hull_panel_loads", MessageType::HullPanelLoad),
                ("hull_pose", MessageType::HullPose),
                ("hull_mesh", MessageType::HullTriangle),
                ("dem_energy", MessageType::DemEnergy),
                ("dem_stage_times", MessageType::DemStageTimes),
            ],
            optional: &[
                "dem_energy",
                "dem_stage_times",
                "hydro_forces",
                "particle_states",
                "hull_panel_loads",
                "hull_pose",
                "hull_mesh",
            ],
            answers: &[],
        },
        doc: "brash ice channel: plate pieces, Hertz-Mindlin contact, bonded level ice, the hull sailing through (params: see brash-dem params.rs); runs dry unless hydro_forces is wired",
    },
    KindSpec {
        name: "coupler",
        ports: KindPorts::Fixed {
            inputs: &[
                ("particle_states", MessageType::ParticleState),
                ("hull_mesh", MessageType::HullTriangle),
                ("hull_panel_loads", MessageType::HullPanelLoad),
                ("flow_field", MessageType::FlowFieldNode),
            ],
            outputs: &[
                ("hydro_forces", MessageType::HydroForce),
                ("ice_load", MessageType::IceLoad),
                ("ice_load_panels", MessageType::PanelIceLoad),
            ],
            optional: &[
                "particle_states",
                "hull_mesh",
                "hull_panel_loads",
                "flow_field",
                "hydro_forces",
                "ice_load",
                "ice_load_panels",
            ],
            answers: &[("particle_states", "hydro_forces")],
        },
        doc: "still water on the ice (buoyancy, drag) in lock-step with the DEM; the ice load on the bow and hull from the DEM's panel loads (params: see brash-coupler params.rs)",
    },
    KindSpec {
        name: "fluid",
        ports: KindPorts::Fixed {
            inputs: &[],
            outputs: &[("flow_field", MessageType::FlowFieldNode)],
            optional: &[],
            answers: &[],
        },
        doc: "the steady potential flow around the hull at the run's speed (Hess-Smith source panels, double body, Kelvin waves above a Froude number), sampled once on a ship-frame grid (params: see brash-fluid params.rs)",
    },
    KindSpec {
        name: "fem",
        ports: KindPorts::Fixed {
            inputs: &[
                ("hull_mesh", MessageType::HullTriangle),
                ("ice_load_panels", MessageType::PanelIceLoad),
            ],
            outputs: &[
                ("hot_spot_stress", MessageType::HotSpotStress),
                ("hot_spots", MessageType::HotSpotSite),
            ],
            optional: &["hot_spots"],
            answers: &[],
        },
        doc: "the ship structure (shells, offset stiffeners and frames) under the bow panels' ice load: hot-spot stresses by quasi-static, modal or direct response (params: see brash-fem params.rs)",
    },
];

/// The built-in kind of that name.
pub fn builtin_kind(name: &str) -> Option<&'static KindSpec> {
    BUILTIN_KINDS.iter().find(|k| k.name == name)
}
