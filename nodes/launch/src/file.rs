//! The launch file as written (TOML), before validation. Unknown keys are refused.

use std::collections::BTreeMap;

use serde::Deserialize;

/// A whole launch file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    /// Run-wide settings.
    pub run: RunSection,
    /// The nodes, by instance name.
    #[serde(default)]
    pub nodes: BTreeMap<String, NodeSection>,
    /// The channels, by channel name.
    #[serde(default)]
    pub channels: BTreeMap<String, ChannelSection>,
}

/// `[run]`: run-wide settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Name of the scene.
    pub name: String,
    /// Seed of every random choice in the run.
    #[serde(default)]
    pub seed: u64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Output recording (relative to the launch file). Default: `recordings/out/<name>.mcap` under
    /// the current directory.
    pub output: Option<String>,
    /// The directory that relative paths in this file (output, programs, node files) are
    /// relative to, itself relative to this file. Default: the file's own directory.
    pub base_dir: Option<String>,
}

/// `[nodes.NAME]`: one node process.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSection {
    /// A built-in node kind (see `brash run --help`).
    pub kind: Option<String>,
    /// Or: an external program built on brash-runtime (relative to the launch file).
    pub program: Option<String>,
    /// For a program: its input channels and their types, `{ channel = "Type" }`.
    #[serde(default)]
    pub inputs: BTreeMap<String, String>,
    /// For a program: its output channels and their types.
    #[serde(default)]
    pub outputs: BTreeMap<String, String>,
    /// Node parameters, passed to the node as they are.
    #[serde(default)]
    pub params: toml::Table,
}

/// `[channels.NAME]`: one channel between nodes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSection {
    /// Element type; optional for catalogue channels, whose type is fixed.
    #[serde(rename = "type")]
    pub message_type: Option<String>,
    /// Producing node.
    pub from: String,
    /// Consuming nodes.
    #[serde(default)]
    pub to: Vec<String>,
    /// Messages a consumer may hold unread before the producer waits (or drops, with `discard`).
    pub buffer: Option<i64>,
    /// Messages kept for a consumer that connects late.
    pub history: Option<i64>,
    /// `"block"` (lossless backpressure, default) or `"discard"`.
    pub overflow: Option<String>,
    /// `"exact"`, `"view"`, `"exact+view"` or `"off"`; default from the catalogue.
    pub record: Option<String>,
    /// Record every N-th message.
    pub decimate: Option<i64>,
    /// With `record = "exact+view"`: every N-th message also as a 3D view.
    pub view_decimate: Option<i64>,
    /// For `record = "view"`: at most this many 3D objects per recorded message.
    pub view_max_objects: Option<i64>,
    /// Expected largest number of items per message (memory is reserved for it; grows if needed).
    pub max_items: Option<i64>,
}
