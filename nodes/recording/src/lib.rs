//! # brash-recording — the MCAP side of brash
//!
//! A run's recording is one MCAP file (zstd chunks, message and chunk indexes, statistics):
//!
//! * one MCAP channel per recorded brash channel, topic `/<channel>`, message encoding `json`,
//!   schema encoding `jsonschema` with the schema named after the message type
//!   (`brash.IceLoad`) — decoded by Foxglove and any MCAP reader without plugins;
//! * `log_time` = simulated time (ns), `publish_time` = wall time (ns), `sequence` = step
//!   (modulo 2³², the width of the MCAP field);
//! * 3D views for Foxglove (`foxglove.SceneUpdate` of the ice pieces and the hull mesh,
//!   `foxglove.FrameTransform` of the hull pose), decimated;
//! * a `brash.run` metadata record: the resolved plan, the launch file, seed, run id, git
//!   revision and crate versions.
//!
//! [`RecordingWriter`] writes such a file (to `NAME.mcap.partial`, renamed only once complete, so
//! a failed run never overwrites a good recording); [`Recording`] reads one back.

#![warn(missing_docs)]

mod layout;
mod reader;
pub mod recover;
pub mod views;
mod writer;

pub use reader::{ChannelInfo, RecordedMessage, Recording, RecordingError};
pub use writer::{Completion, RecordingWriter, WriterError};

/// Name of the metadata record that describes the run.
pub const RUN_METADATA: &str = "brash.run";
/// Channel metadata key holding the record mode (`exact` or `view`).
pub const RECORD_MODE_KEY: &str = "brash.record";
/// Channel metadata key holding the decimation (every N-th message kept).
pub const DECIMATE_KEY: &str = "brash.decimate";
/// Channel metadata key holding the brash channel a view was made from.
pub const SOURCE_CHANNEL_KEY: &str = "brash.source_channel";

/// Converts simulated seconds to MCAP nanoseconds (negative times clamp to 0).
pub fn sim_time_ns(sim_time_s: f64) -> u64 {
    if sim_time_s <= 0.0 {
        0
    } else {
        (sim_time_s * 1e9).round() as u64
    }
}
