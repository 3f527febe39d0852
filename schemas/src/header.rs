//! The header every message carries.

#[cfg(feature = "zero-copy")]
use iceoryx2::prelude::ZeroCopySend;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Header of every brash message, sent as the iceoryx2 user header and recorded as `header`.
///
/// `step` counts the producer's messages on that channel's time base (a DEM step, a coupling step, a
/// stress sample); `sim_time_s` is the simulated time the message belongs to. A message with
/// `end_of_stream = true` carries no items and tells the consumer its input is complete.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(
    feature = "zero-copy",
    derive(ZeroCopySend),
    type_name("brash.MessageHeader.v1")
)]
#[serde(deny_unknown_fields)]
pub struct MessageHeader {
    /// Identifies the run: a hash of the resolved launch file (seed included), so that two runs of
    /// the same scene carry the same id and replays reproduce it.
    pub run_id: u64,
    /// Step index of this message on its channel.
    pub step: u64,
    /// Simulated time of this message, seconds.
    pub sim_time_s: f64,
    /// True on the last message of a stream (which then carries no items).
    pub end_of_stream: bool,
}
