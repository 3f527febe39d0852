//! # brash-launch — scenes as files
//!
//! A launch file (TOML, in `launch/`) declares a run: which nodes run with which parameters, the
//! channels between them with their buffering and record policy, the seed, the duration and the
//! output recording. [`load`] parses and validates it completely before anything starts and
//! resolves it into a [`Plan`], the plain-data description every process of the run receives.
//!
//! ```toml
//! [run]
//! name = "fatigue-from-recording"
//! seed = 1
//! duration_s = 300.0          # simulated seconds
//! output = "../recordings/out/run.mcap"
//!
//! [nodes.feed]
//! kind = "player"
//! params = { recording = "../recordings/stress.mcap" }
//!
//! [nodes.gauge]
//! program = "path/to/executable"           # any program built on brash-runtime
//! inputs = { hot_spot_stress = "HotSpotStress" }
//!
//! [channels.hot_spot_stress]  # a catalogue channel: its type is known
//! from = "feed"
//! to = ["gauge"]
//! buffer = 64                 # messages a consumer may lag behind before the producer waits
//! overflow = "block"          # "block" (lossless, default) or "discard"
//! record = "exact"            # "exact", "view" (decimated 3D view) or "off"
//! decimate = 1                # keep every N-th message
//! ```

#![warn(missing_docs)]

mod error;
mod file;
mod kinds;
mod plan;
mod resolve;
pub mod study;

pub use error::LaunchError;
pub use file::{ChannelSection, LaunchFile, NodeSection, RunSection};
pub use kinds::{BUILTIN_KINDS, KindPorts, KindSpec, builtin_kind};
pub use plan::{
    ChannelPlan, NodeLaunch, NodePlan, Overflow, Plan, RECORDER_NODE, RecordMode, RecordPlan,
};
pub use resolve::{MAX_LAUNCH_FILE_BYTES, fnv1a_64, load, read_text, resolve_text};
