//! Reading a recording back.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use brash_launch::Plan;

use crate::{DECIMATE_KEY, RECORD_MODE_KEY, RUN_METADATA};

/// Errors while reading a recording. Each names the file.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a complete MCAP file.
    #[error(
        "{path}: not a complete MCAP recording ({message}); a run that crashed leaves NAME.incomplete.mcap, which is complete"
    )]
    Malformed {
        /// The file.
        path: String,
        /// What the MCAP reader said.
        message: String,
    },
    /// The file has no brash run metadata (so it cannot be replayed).
    #[error("{path}: {message}")]
    NotBrash {
        /// The file.
        path: String,
        /// What is missing.
        message: String,
    },
}

/// One channel of a recording.
#[derive(Debug, Clone)]
pub struct ChannelInfo {
    /// MCAP channel id.
    pub id: u16,
    /// Topic (`/ice_load`).
    pub topic: String,
    /// Schema name (`brash.IceLoad`, `foxglove.SceneUpdate`).
    pub schema_name: String,
    /// Message encoding.
    pub message_encoding: String,
    /// Channel metadata.
    pub metadata: BTreeMap<String, String>,
    /// Number of messages.
    pub message_count: u64,
    /// First and last log time, ns.
    pub time_range_ns: Option<(u64, u64)>,
}

impl ChannelInfo {
    /// The brash channel name (topic without the leading `/`).
    pub fn name(&self) -> &str {
        self.topic.trim_start_matches('/')
    }

    /// True when every message of the channel was recorded exactly (replayable).
    pub fn is_complete(&self) -> bool {
        self.metadata.get(RECORD_MODE_KEY).map(String::as_str) == Some("exact")
            && self.metadata.get(DECIMATE_KEY).map(String::as_str) == Some("1")
    }
}

/// One message read from a recording.
#[derive(Debug, Clone)]
pub struct RecordedMessage<'a> {
    /// MCAP channel id.
    pub channel_id: u16,
    /// Log time (simulated), ns.
    pub log_time_ns: u64,
    /// Sequence (step modulo 2³²).
    pub sequence: u32,
    /// The JSON payload.
    pub data: std::borrow::Cow<'a, [u8]>,
}

/// A recording loaded in memory.
pub struct Recording {
    path: PathBuf,
    bytes: Vec<u8>,
    channels: Vec<ChannelInfo>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl Recording {
    /// Opens and checks a recording: it must be a complete MCAP file with a summary.
    pub fn open(path: &Path) -> Result<Recording, RecordingError> {
        let p = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| RecordingError::Io {
            path: p.clone(),
            source,
        })?;
        let malformed = |message: String| RecordingError::Malformed {
            path: p.clone(),
            message,
        };
        // Every chunk bounded, decompressed and checked against its CRC before anything else
        // reads it (a damaged file is refused with what is wrong, never an abort); the same
        // walk gives per-channel time ranges.
        let mut ranges: BTreeMap<u16, (u64, u64)> = BTreeMap::new();
        let walked = crate::recover::walk(&bytes, |r| {
            if let mcap::records::Record::Message { header, .. } = r {
                let t = header.log_time;
                let e = ranges.entry(header.channel_id).or_insert((t, t));
                e.0 = e.0.min(t);
                e.1 = e.1.max(t);
            }
        });
        if let Some((chunk, why)) = walked.damaged_chunks.first() {
            return Err(malformed(format!(
                "chunk {chunk} is damaged: {why} ({} of {} chunks damaged; `brash recover` salvages the messages of the intact ones)",
                walked.damaged_chunks.len(),
                walked.damaged_chunks.len() as u64 + walked.intact_chunks
            )));
        }
        if let Some(why) = &walked.stopped {
            return Err(malformed(format!(
                "cannot be read {why}; `brash recover` salvages the messages before it"
            )));
        }
        if walked.data_section_damaged {
            return Err(malformed(
                "is damaged: its data section's CRC does not match (a metadata record or an index changed; every chunk is intact); `brash recover` salvages the messages".into(),
            ));
        }
        let summary = mcap::Summary::read(&bytes)
            .map_err(|e| malformed(e.to_string()))?
            .ok_or_else(|| malformed("no summary section".into()))?;
        let stats = summary
            .stats
            .clone()
            .ok_or_else(|| malformed("no statistics record".into()))?;
        // The message stream's own checks (schemas and channels defined before use).
        for msg in mcap::MessageStream::new(&bytes).map_err(|e| malformed(e.to_string()))? {
            msg.map_err(|e| malformed(e.to_string()))?;
        }
        let mut channels: Vec<ChannelInfo> = summary
            .channels
            .values()
            .map(|c| ChannelInfo {
                id: c.id,
                topic: c.topic.clone(),
                schema_name: c
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default(),
                message_encoding: c.message_encoding.clone(),
                metadata: c.metadata.clone(),
                message_count: stats
                    .channel_message_counts
                    .get(&c.id)
                    .copied()
                    .unwrap_or(0),
                time_range_ns: ranges.get(&c.id).copied(),
            })
            .collect();
        channels.sort_by(|a, b| a.topic.cmp(&b.topic));
        let mut metadata = BTreeMap::new();
        for index in &summary.metadata_indexes {
            let m = mcap::read::metadata(&bytes, index).map_err(|e| malformed(e.to_string()))?;
            metadata.insert(m.name, m.metadata);
        }
        Ok(Recording {
            path: path.to_path_buf(),
            bytes,
            channels,
            metadata,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every channel, sorted by topic.
    pub fn channels(&self) -> &[ChannelInfo] {
        &self.channels
    }

    /// The channel recording brash channel `name`.
    pub fn channel(&self, name: &str) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.name() == name)
    }

    /// Every metadata record, by name.
    pub fn metadata(&self) -> &BTreeMap<String, BTreeMap<String, String>> {
        &self.metadata
    }

    /// The run plan the recording was made with.
    pub fn plan(&self) -> Result<Plan, RecordingError> {
        let not = |message: String| RecordingError::NotBrash {
            path: self.path.display().to_string(),
            message,
        };
        let run = self.metadata.get(RUN_METADATA).ok_or_else(|| {
            not(format!(
                "no '{RUN_METADATA}' metadata record: not a brash run recording"
            ))
        })?;
        let plan = run
            .get("plan")
            .ok_or_else(|| not("the run metadata has no plan".into()))?;
        serde_json::from_str(plan)
            .map_err(|e| not(format!("the recorded plan cannot be read: {e}")))
    }

    /// Every message, in file order.
    pub fn messages(&self) -> impl Iterator<Item = RecordedMessage<'_>> {
        mcap::MessageStream::new(&self.bytes)
            .expect("checked in open")
            .map(|m| m.expect("checked in open"))
            .map(|m| RecordedMessage {
                channel_id: m.channel.id,
                log_time_ns: m.log_time,
                sequence: m.sequence,
                data: m.data,
            })
    }
}
