//! The resolved run plan: what every process of a run is told.

use std::path::PathBuf;

use brash_schemas::MessageType;
use serde::{Deserialize, Serialize};

/// Name of the recorder node the planner adds when any channel is recorded.
pub const RECORDER_NODE: &str = "recorder";

/// A validated, resolved launch file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plan {
    /// The launch file it came from.
    pub launch_path: PathBuf,
    /// The launch file's text, as read (recorded in the MCAP metadata).
    pub launch_text: String,
    /// Scene name.
    pub name: String,
    /// Seed.
    pub seed: u64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Output recording path (absolute), if anything is recorded.
    pub output: Option<PathBuf>,
    /// Run id: a hash of the resolved plan, the same for the same scene and seed.
    pub run_id: u64,
    /// The nodes, in a fixed order; the index is the node's id in status messages.
    pub nodes: Vec<NodePlan>,
    /// The channels, sorted by name.
    pub channels: Vec<ChannelPlan>,
    /// The scene the nodes share (hull, speed, track, ice, load interval), resolved by the
    /// launcher from the node that owns it (the DEM node), absent in a run without one. Every
    /// node reads it here instead of another node's parameters; it is recorded with the plan.
    #[serde(default)]
    pub scene: Option<brash_hull::ShipScene>,
    /// The directory relative paths of the launch file are anchored to (absolute): the file's
    /// own directory, or `run.base_dir` where given (a study's resolved runs live in the study's
    /// directory but refer to their base scene's files). Empty in plans recorded before it
    /// existed: then the launch file's directory ([`Plan::base_dir`]).
    #[serde(default)]
    pub base_dir: PathBuf,
}

/// How a node process is started.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum NodeLaunch {
    /// `brash node KIND`.
    Builtin(String),
    /// An external program (absolute path).
    Program(PathBuf),
}

/// One node of the plan.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NodePlan {
    /// Instance name.
    pub name: String,
    /// How it is started.
    pub launch: NodeLaunch,
    /// Channels it consumes.
    pub inputs: Vec<String>,
    /// Channels it produces.
    pub outputs: Vec<String>,
    /// Its parameters (from the launch file's `params` table), as JSON.
    pub params: serde_json::Value,
}

/// Overflow policy of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Overflow {
    /// Lossless: a producer waits for its slowest consumer.
    Block,
    /// A full consumer misses messages.
    Discard,
}

/// What the recorder keeps of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RecordMode {
    /// Every kept message exactly, as JSON.
    Exact,
    /// A Foxglove 3D view of it (SceneUpdate / FrameTransform).
    View,
    /// Every kept message exactly and, besides, as a Foxglove 3D view.
    ExactAndView,
    /// Nothing.
    Off,
}

/// Record policy of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordPlan {
    /// Exact, view or off.
    pub mode: RecordMode,
    /// Keep every N-th message (1 = all).
    pub decimate: u32,
    /// For views: at most this many objects per message.
    pub view_max_objects: u32,
    /// With [`RecordMode::ExactAndView`]: keep every N-th message as a view (`decimate` is the
    /// exact record's). 1 in plans recorded before it existed.
    #[serde(default = "one")]
    pub view_decimate: u32,
}

fn one() -> u32 {
    1
}

impl RecordPlan {
    /// True when every message is kept exactly, so a replay can use this channel.
    pub fn is_complete(&self) -> bool {
        self.keeps_exact() && self.decimate == 1
    }

    /// True when messages are recorded exactly (every `decimate`-th).
    pub fn keeps_exact(&self) -> bool {
        matches!(self.mode, RecordMode::Exact | RecordMode::ExactAndView)
    }

    /// Every how many messages one is recorded as a 3D view, if any is.
    pub fn view_every(&self) -> Option<u32> {
        match self.mode {
            RecordMode::View => Some(self.decimate),
            RecordMode::ExactAndView => Some(self.view_decimate),
            RecordMode::Exact | RecordMode::Off => None,
        }
    }
}

/// One channel of the plan.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChannelPlan {
    /// Channel name.
    pub name: String,
    /// Element type.
    #[serde(with = "message_type_by_name")]
    pub message: MessageType,
    /// Producing node.
    pub producer: String,
    /// Consuming nodes (the recorder included when recorded).
    pub consumers: Vec<String>,
    /// Consumer buffer, messages.
    pub buffer: u32,
    /// History kept for late consumers, messages.
    pub history: u32,
    /// Overflow policy.
    pub overflow: Overflow,
    /// Record policy.
    pub record: RecordPlan,
    /// Items per message reserved up front.
    pub max_items: u32,
}

impl Plan {
    /// The directory relative paths in the launch file are anchored to.
    pub fn base_dir(&self) -> &std::path::Path {
        if self.base_dir.as_os_str().is_empty() {
            self.launch_path
                .parent()
                .unwrap_or(std::path::Path::new("."))
        } else {
            &self.base_dir
        }
    }

    /// The node of that name.
    pub fn node(&self, name: &str) -> Option<&NodePlan> {
        self.nodes.iter().find(|n| n.name == name)
    }

    /// Index of the node of that name.
    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// The channel of that name.
    pub fn channel(&self, name: &str) -> Option<&ChannelPlan> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// The nodes downstream of the run's feedback loops, in plan order: where channels close
    /// a loop (the DEM and the coupler answering each other every coupling interval), every
    /// node whose outputs reach no node of a loop — the FEM, the fatigue node, the recorder —
    /// so that nothing the loop waits for is theirs. The launcher runs them at a lower CPU
    /// priority once the run starts: on a machine with fewer cores than busy threads they then
    /// take the cores the loop leaves idle instead of preempting its threads, while lossless
    /// backpressure still holds the loop to their pace should they fall behind. Empty where no
    /// channels form a loop (every stage of a pipeline sets its pace alike).
    pub fn downstream_of_loops(&self) -> Vec<&str> {
        let n = self.nodes.len();
        let index = |name: &str| self.node_index(name);
        let mut next: Vec<Vec<usize>> = vec![Vec::new(); n];
        for c in &self.channels {
            if let Some(from) = index(&c.producer) {
                next[from].extend(c.consumers.iter().filter_map(|to| index(to)));
            }
        }
        // The nodes each node reaches through one or more channels.
        let reach: Vec<Vec<bool>> = (0..n)
            .map(|start| {
                let mut seen = vec![false; n];
                let mut stack = next[start].clone();
                while let Some(k) = stack.pop() {
                    if !std::mem::replace(&mut seen[k], true) {
                        stack.extend(&next[k]);
                    }
                }
                seen
            })
            .collect();
        let in_loop: Vec<bool> = (0..n).map(|k| reach[k][k]).collect();
        if !in_loop.iter().any(|&l| l) {
            return Vec::new();
        }
        (0..n)
            .filter(|&k| !in_loop[k] && !(0..n).any(|j| reach[k][j] && in_loop[j]))
            .map(|k| self.nodes[k].name.as_str())
            .collect()
    }
}

mod message_type_by_name {
    use brash_schemas::MessageType;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(t: &MessageType, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(t.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<MessageType, D::Error> {
        let name = String::deserialize(d)?;
        MessageType::from_name(&name).map_err(serde::de::Error::custom)
    }
}
