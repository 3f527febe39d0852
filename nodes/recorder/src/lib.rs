//! # brash-recorder — the recorder node
//!
//! Its own process, so that a crashing physics node cannot corrupt the log. It subscribes to every
//! channel the plan marks for recording and writes them into one MCAP file
//! ([`brash_recording::RecordingWriter`]): `exact` channels message by message (every N-th with
//! `decimate`), `view` channels as decimated Foxglove 3D views, `exact+view` channels both (two
//! MCAP channels). Views of loads and stresses draw on the hull and the hot spots' sites, which
//! the recorder remembers from their channels ([`brash_recording::views::ViewMemory`]). It ends when every recorded stream
//! has ended (the file becomes `NAME.mcap`) or when the run is stopped (`NAME.incomplete.mcap`,
//! complete and readable up to the stop).

#![warn(missing_docs)]

mod taps;

use std::collections::BTreeMap;

use brash_launch::{Plan, RecordMode};
use brash_recording::views::ViewMemory;
use brash_recording::{Completion, RUN_METADATA, RecordingWriter};
use brash_runtime::{NodeContext, RuntimeError, Wake};

use crate::taps::{Tap, open_tap};

/// Where the recorder's build came from, written into the run metadata.
#[derive(Debug, Clone, Default)]
pub struct Provenance {
    /// `git describe`-style revision of the build.
    pub git_revision: String,
    /// Versions of the crates the build used (`name version`, one per line).
    pub crate_versions: String,
}

/// Errors of the recorder node.
#[derive(Debug, thiserror::Error)]
pub enum RecorderError {
    /// Transport or run control.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// Writing the file.
    #[error(transparent)]
    Writer(#[from] brash_recording::WriterError),
    /// A message that cannot be recorded.
    #[error("channel '{channel}', step {step}: {message}")]
    Encode {
        /// The channel.
        channel: String,
        /// The message's step.
        step: u64,
        /// What is wrong with it.
        message: String,
    },
    /// Nothing to do.
    #[error("the plan records nothing, or has no output path")]
    NothingToRecord,
}

/// Runs the recorder node until every recorded stream ends or the run stops.
pub fn run(ctx: &mut NodeContext, provenance: &Provenance) -> Result<(), RecorderError> {
    let plan = ctx.plan().clone();
    let output = plan.output.clone().ok_or(RecorderError::NothingToRecord)?;
    let mut writer = RecordingWriter::create(&output)?;
    writer.write_metadata(RUN_METADATA, run_metadata(&plan, provenance))?;
    let mut taps: Vec<Box<dyn Tap>> = Vec::new();
    for channel in plan
        .channels
        .iter()
        .filter(|c| c.record.mode != RecordMode::Off)
    {
        taps.push(open_tap(ctx, channel, &mut writer)?);
    }
    if taps.is_empty() {
        return Err(RecorderError::NothingToRecord);
    }
    // The hull and the hot spots' sites first: the views of loads and stresses draw on them.
    taps.sort_by_key(|t| !t.feeds_views());
    let mut memory = ViewMemory::new(
        plan.scene.as_ref().map(|s| s.ice_thickness_m),
        plan.scene.as_ref().map(|s| s.hull.length_m),
    );

    let mut completion = Completion::Complete;
    if ctx.start()? == Wake::Stop {
        completion = Completion::Incomplete;
    } else {
        loop {
            let wake = ctx.wait()?;
            let mut newest = (0u64, 0.0f64);
            for tap in taps.iter_mut() {
                if let Some(at) = tap.drain(&mut writer, &mut memory)? {
                    newest = newest.max_by_time(at);
                }
            }
            ctx.progress(newest.0, newest.1)?;
            if taps.iter().all(|t| t.is_finished()) {
                break;
            }
            if wake == Wake::Stop {
                // Take what is already in the buffers, then close the file.
                for tap in taps.iter_mut() {
                    tap.drain(&mut writer, &mut memory)?;
                }
                completion = Completion::Incomplete;
                break;
            }
        }
    }
    let path = writer.finish(completion)?;
    if completion == Completion::Incomplete {
        eprintln!(
            "brash recorder: run stopped before its end; recording kept as {}",
            path.display()
        );
    }
    ctx.finish()?;
    Ok(())
}

trait MaxByTime {
    fn max_by_time(self, other: (u64, f64)) -> (u64, f64);
}

impl MaxByTime for (u64, f64) {
    fn max_by_time(self, other: (u64, f64)) -> (u64, f64) {
        if other.1 > self.1 { other } else { self }
    }
}

fn run_metadata(plan: &Plan, provenance: &Provenance) -> BTreeMap<String, String> {
    BTreeMap::from([
        (
            "plan".to_string(),
            serde_json::to_string(plan).expect("plan serializes"),
        ),
        ("launch_file".to_string(), plan.launch_text.clone()),
        (
            "launch_path".to_string(),
            plan.launch_path.display().to_string(),
        ),
        ("scene".to_string(), plan.name.clone()),
        ("seed".to_string(), plan.seed.to_string()),
        ("run_id".to_string(), plan.run_id.to_string()),
        ("duration_s".to_string(), plan.duration_s.to_string()),
        ("git_revision".to_string(), provenance.git_revision.clone()),
        (
            "crate_versions".to_string(),
            provenance.crate_versions.clone(),
        ),
    ])
}
