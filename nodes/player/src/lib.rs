//! # brash-player — the player node
//!
//! Publishes channels of a recording on the same channel names, message by message, with the
//! recorded headers: a node fed by the player cannot tell a replay from a live run. It is what
//! `brash replay` runs in front of the node under test, and what a launch file uses to feed a
//! stage from a recording (a recorded ice load into FEM, a measured stress into fatigue).
//!
//! Parameters (`[nodes.NAME.params]`):
//! * `recording` — the MCAP file (relative to the launch file);
//! * `from_s`, `to_s` — only messages with simulated time in `[from_s, to_s]`;
//! * `speed` — `0` (default): as fast as the consumers take them, lossless; `X > 0`: X times real
//!   time, paced by the recorded simulated time.
//!
//! Each output channel must be in the recording, recorded exactly and completely
//! (`record = "exact"`, `decimate = 1`), with the same message type.

#![warn(missing_docs)]

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use brash_recording::Recording;
use brash_runtime::{NodeContext, Output, RuntimeError, Wake};
use brash_schemas::{Message, MessageType, envelope, with_message_type};
use serde::Deserialize;

/// Parameters of the player node.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlayerParams {
    /// The recording to play.
    pub recording: PathBuf,
    /// Start of the played window, simulated s.
    #[serde(default)]
    pub from_s: Option<f64>,
    /// End of the played window, simulated s.
    #[serde(default)]
    pub to_s: Option<f64>,
    /// 0 = as fast as possible; X = X times real time.
    #[serde(default)]
    pub speed: f64,
}

/// Errors of the player.
#[derive(Debug, thiserror::Error)]
pub enum PlayerError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// The recording.
    #[error(transparent)]
    Recording(#[from] brash_recording::RecordingError),
    /// The recording cannot feed this channel.
    #[error("{recording}: channel '{channel}': {message}")]
    Channel {
        /// The recording.
        recording: String,
        /// The channel.
        channel: String,
        /// Why.
        message: String,
    },
    /// Bad parameters.
    #[error("params: {0}")]
    Params(#[from] brash_schemas::ParamError),
}

/// Why a recorded message could not be played.
#[derive(Debug, thiserror::Error)]
enum FeedError {
    /// Its bytes do not decode as the channel's type.
    #[error(transparent)]
    Decode(#[from] envelope::EnvelopeError),
    /// The transport refused it.
    #[error(transparent)]
    Transport(#[from] RuntimeError),
}

trait Feed {
    fn publish(&mut self, data: &[u8]) -> Result<(u64, f64), FeedError>;
    fn close(&mut self) -> Result<(), RuntimeError>;
}

struct TypedFeed<T: Message> {
    output: Output<T>,
}

impl<T: Message> Feed for TypedFeed<T> {
    fn publish(&mut self, data: &[u8]) -> Result<(u64, f64), FeedError> {
        let msg = envelope::decode::<T>(data)?;
        self.output.forward(&msg.header, &msg.items)?;
        Ok((msg.header.step, msg.header.sim_time_s))
    }

    fn close(&mut self) -> Result<(), RuntimeError> {
        self.output.end_of_stream()
    }
}

fn feed_for<T: Message>(ctx: &NodeContext, channel: &str) -> Result<Box<dyn Feed>, RuntimeError> {
    Ok(Box::new(TypedFeed {
        output: ctx.output::<T>(channel)?,
    }))
}

/// Runs the player node.
pub fn run(ctx: &mut NodeContext) -> Result<(), PlayerError> {
    let params: PlayerParams = ctx.params()?;
    if !(params.speed.is_finite() && params.speed >= 0.0) {
        return Err(PlayerError::Params(brash_schemas::ParamError::value(
            "speed",
            params.speed,
            "is out of range (0 = as fast as possible, or > 0)",
        )));
    }
    let base = ctx.plan().base_dir().to_path_buf();
    let path = base.join(&params.recording);
    let recording = Recording::open(&path)?;
    let name = path.display().to_string();

    let mut feeds: BTreeMap<u16, (String, Box<dyn Feed>)> = BTreeMap::new();
    for channel in ctx.node_plan().outputs.clone() {
        let err = |message: String| PlayerError::Channel {
            recording: name.clone(),
            channel: channel.clone(),
            message,
        };
        let info = recording
            .channel(&channel)
            .ok_or_else(|| err("not in the recording".into()))?;
        if !info.is_complete() {
            return Err(err("not recorded exactly and completely (record = \"exact\", decimate = 1), so it cannot be replayed".into()));
        }
        let message = ctx
            .plan()
            .channel(&channel)
            .expect("output is in the plan")
            .message;
        let recorded = MessageType::from_name(&info.schema_name).map_err(|e| err(e.to_string()))?;
        if recorded != message {
            return Err(err(format!(
                "recorded as {recorded}, but the run expects {message}"
            )));
        }
        let feed = with_message_type!(message, T => feed_for::<T>(ctx, &channel))?;
        feeds.insert(info.id, (channel.clone(), feed));
    }

    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    let from_ns = params.from_s.map(brash_recording::sim_time_ns).unwrap_or(0);
    let to_ns = params
        .to_s
        .map(brash_recording::sim_time_ns)
        .unwrap_or(u64::MAX);
    let started = Instant::now();
    let mut first_ns = None;
    for msg in recording.messages() {
        let Some((channel, feed)) = feeds.get_mut(&msg.channel_id) else {
            continue;
        };
        if msg.log_time_ns < from_ns || msg.log_time_ns > to_ns {
            continue;
        }
        if params.speed > 0.0 {
            let t0 = *first_ns.get_or_insert(msg.log_time_ns);
            let due = Duration::from_secs_f64((msg.log_time_ns - t0) as f64 * 1e-9 / params.speed);
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        if ctx.stop_requested() {
            // Stopped: no end-of-stream markers, the streams did not end.
            return Ok(());
        }
        let (step, time) = feed.publish(&msg.data).map_err(|e| PlayerError::Channel {
            recording: name.clone(),
            channel: channel.clone(),
            message: e.to_string(),
        })?;
        ctx.progress(step, time)?;
    }
    for (_, feed) in feeds.values_mut() {
        feed.close()?;
    }
    ctx.finish()?;
    Ok(())
}
