//! The closed list of message element types, with their stable names and versions.

use core::fmt::Debug;

use schemars::JsonSchema;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::messages::*;

/// What the transport needs of an element type: iceoryx2's `ZeroCopySend` with the `zero-copy`
/// feature (the transport's build), nothing without it (the physics crates' build).
#[cfg(feature = "zero-copy")]
pub trait Shareable: iceoryx2::prelude::ZeroCopySend {}
#[cfg(feature = "zero-copy")]
impl<T: iceoryx2::prelude::ZeroCopySend> Shareable for T {}
/// What the transport needs of an element type: iceoryx2's `ZeroCopySend` with the `zero-copy`
/// feature (the transport's build), nothing without it (the physics crates' build).
#[cfg(not(feature = "zero-copy"))]
pub trait Shareable {}
#[cfg(not(feature = "zero-copy"))]
impl<T> Shareable for T {}

/// A channel element type: plain `#[repr(C)]` data that can be shared, recorded and replayed.
pub trait Message:
    Shareable + Copy + Debug + PartialEq + Serialize + DeserializeOwned + JsonSchema + Send + 'static
{
    /// The entry of this type in [`MessageType`].
    const TYPE: MessageType;
}

macro_rules! message_types {
    ($( $(#[$doc:meta])* $variant:ident = $ty:ty, $name:literal, $version:literal; )*) => {
        /// Every element type a brash channel can carry.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum MessageType {
            $( $(#[$doc])* $variant, )*
        }

        impl MessageType {
            /// All message types, in a fixed order.
            pub const ALL: &'static [MessageType] = &[$(MessageType::$variant,)*];

            /// The short name used in launch files (`"IceLoad"`).
            pub fn name(self) -> &'static str {
                match self { $(MessageType::$variant => stringify!($variant),)* }
            }

            /// The stable, versioned schema name used on the wire and in recordings
            /// (`"brash.IceLoad"`); see [`MessageType::version`].
            pub fn schema_name(self) -> &'static str {
                match self { $(MessageType::$variant => $name,)* }
            }

            /// Version of the element layout; bumped whenever a field changes.
            pub fn version(self) -> u32 {
                match self { $(MessageType::$variant => $version,)* }
            }

            /// Looks a type up by its short name (as written in launch files) or schema name.
            pub fn from_name(name: &str) -> Result<MessageType, UnknownMessageType> {
                $( if name == stringify!($variant) || name == $name { return Ok(MessageType::$variant); } )*
                Err(UnknownMessageType(name.to_string()))
            }
        }

        $( impl Message for $ty { const TYPE: MessageType = MessageType::$variant; } )*

    };
}

/// Calls `$body` with the type alias `$T` bound to the Rust type of the [`MessageType`] value.
///
/// This is how transport code that only knows a channel's type at run time (the recorder, the
/// player) reaches the generic, typed API. The match is exhaustive: adding a type without adding
/// it here does not compile.
#[macro_export]
macro_rules! with_message_type {
    ($message_type:expr, $T:ident => $body:expr) => {{
        use $crate::messages as m;
        match $message_type {
            $crate::MessageType::FlowFieldNode => {
                type $T = m::FlowFieldNode;
                $body
            }
            $crate::MessageType::ParticleState => {
                type $T = m::ParticleState;
                $body
            }
            $crate::MessageType::HydroForce => {
                type $T = m::HydroForce;
                $body
            }
            $crate::MessageType::HullPanelLoad => {
                type $T = m::HullPanelLoad;
                $body
            }
            $crate::MessageType::IceLoad => {
                type $T = m::IceLoad;
                $body
            }
            $crate::MessageType::PanelIceLoad => {
                type $T = m::PanelIceLoad;
                $body
            }
            $crate::MessageType::HotSpotStress => {
                type $T = m::HotSpotStress;
                $body
            }
            $crate::MessageType::HotSpotSite => {
                type $T = m::HotSpotSite;
                $body
            }
            $crate::MessageType::DamageSummary => {
                type $T = m::DamageSummary;
                $body
            }
            $crate::MessageType::HullPose => {
                type $T = m::HullPose;
                $body
            }
            $crate::MessageType::HullTriangle => {
                type $T = m::HullTriangle;
                $body
            }
            $crate::MessageType::DemEnergy => {
                type $T = m::DemEnergy;
                $body
            }
            $crate::MessageType::DemStageTimes => {
                type $T = m::DemStageTimes;
                $body
            }
            $crate::MessageType::RunControl => {
                type $T = m::RunControl;
                $body
            }
            $crate::MessageType::NodeStatus => {
                type $T = m::NodeStatus;
                $body
            }
        }
    }};
}

message_types! {
    /// Flow field sample on the fluid node's grid.
    FlowFieldNode = FlowFieldNode, "brash.FlowFieldNode", 1;
    /// State of one ice piece (rigid clump).
    ParticleState = ParticleState, "brash.ParticleState", 1;
    /// Hydrodynamic force and torque on one ice piece.
    HydroForce = HydroForce, "brash.HydroForce", 2;
    /// Ice contact load summed over one hull panel.
    HullPanelLoad = HullPanelLoad, "brash.HullPanelLoad", 2;
    /// Total ice load on the bow area and on the whole hull.
    IceLoad = IceLoad, "brash.IceLoad", 1;
    /// Ice load on one panel of the bow area, as the FEM node maps it.
    PanelIceLoad = PanelIceLoad, "brash.PanelIceLoad", 2;
    /// Stress at one structural hot spot.
    HotSpotStress = HotSpotStress, "brash.HotSpotStress", 2;
    /// Where a structural hot spot is.
    HotSpotSite = HotSpotSite, "brash.HotSpotSite", 1;
    /// Fatigue damage of one hot spot in one sub-condition.
    DamageSummary = DamageSummary, "brash.DamageSummary", 2;
    /// Pose of the hull in the world frame.
    HullPose = HullPose, "brash.HullPose", 1;
    /// One triangle of the hull surface mesh.
    HullTriangle = HullTriangle, "brash.HullTriangle", 1;
    /// DEM energy bookkeeping.
    DemEnergy = DemEnergy, "brash.DemEnergy", 1;
    /// DEM wall time per stage of its step.
    DemStageTimes = DemStageTimes, "brash.DemStageTimes", 1;
    /// A command from the launcher to the nodes.
    RunControl = RunControl, "brash.RunControl", 1;
    /// A node's state and progress, to the launcher.
    NodeStatus = NodeStatus, "brash.NodeStatus", 1;
}

impl MessageType {
    /// Whether the messages are wall-clock measurements (timings), which differ from run to
    /// run: recorded, but not compared by a replay's check.
    pub fn is_wall_clock(self) -> bool {
        matches!(self, MessageType::DemStageTimes)
    }
}

/// A message type name that is not in [`MessageType`].
#[derive(Debug, Clone, thiserror::Error)]
#[error("unknown message type '{0}' (known: {known})", known = known_type_names())]
pub struct UnknownMessageType(pub String);

fn known_type_names() -> String {
    MessageType::ALL
        .iter()
        .map(|t| t.name())
        .collect::<Vec<_>>()
        .join(", ")
}

impl core::fmt::Display for MessageType {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}
