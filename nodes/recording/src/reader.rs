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
        let bytes = std::fs::read(path).map_err(|source| RecordingError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Recording::from_bytes(path, bytes)
    }

    /// Checks and reads a recording held in memory; `path` names it in errors. What
    /// [`Recording::open`] does after reading the file (and what the fuzz target feeds).
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Recording, RecordingError> {
        let p = path.display().to_string();
        let malformed = |message: String| RecordingError::Malformed {
            path: p.clone(),
            message,
        };
        // Every record framed and its layout checked, every chunk bounded, decompressed and
        // checked against its CRC, before anything else reads it (a damaged file is refused
        // with what is wrong, never an abort). The same walk gives the channels, their counts
        // and time ranges, and the metadata: the summary section (whose offsets could point
        // anywhere in a damaged file) is not needed to read the file.
        let mut ranges: BTreeMap<u16, (u64, u64)> = BTreeMap::new();
        let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
        let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
        let mut found: BTreeMap<u16, mcap::records::Channel> = BTreeMap::new();
        let mut metadata = BTreeMap::new();
        let walked = crate::recover::walk(&bytes, |r| match r {
            mcap::records::Record::Message { header, .. } => {
                let t = header.log_time;
                let e = ranges.entry(header.channel_id).or_insert((t, t));
                e.0 = e.0.min(t);
                e.1 = e.1.max(t);
                *counts.entry(header.channel_id).or_default() += 1;
            }
            mcap::records::Record::Schema { header, .. } => {
                schemas
                    .entry(header.id)
                    .or_insert_with(|| header.name.clone());
            }
            mcap::records::Record::Channel(c) => {
                found.entry(c.id).or_insert_with(|| c.clone());
            }
            mcap::records::Record::Metadata(m) => {
                metadata.insert(m.name.clone(), m.metadata.clone());
            }
            _ => {}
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
        if let Some(why) = &walked.summary_damaged {
            return Err(malformed(format!(
                "its summary section is damaged ({why}); `brash recover` salvages the messages"
            )));
        }
        if walked.data_section_damaged {
            return Err(malformed(
                "is damaged: its data section's CRC does not match (a metadata record or an index changed; every chunk is intact); `brash recover` salvages the messages".into(),
            ));
        }
        if !bytes.ends_with(b"\x89MCAP0\r\n") || walked.summary_damaged.is_some() {
            return Err(malformed(
                "does not end with a summary and the MCAP magic: not a finished recording (`brash recover` makes one of what it holds)".into(),
            ));
        }
        // The message stream's own checks (schemas and channels defined before use).
        for msg in mcap::MessageStream::new(&bytes).map_err(|e| malformed(e.to_string()))? {
            msg.map_err(|e| malformed(e.to_string()))?;
        }
        let mut channels: Vec<ChannelInfo> = found
            .into_values()
            .map(|c| ChannelInfo {
                id: c.id,
                schema_name: schemas.get(&c.schema_id).cloned().unwrap_or_default(),
                message_count: counts.get(&c.id).copied().unwrap_or(0),
                time_range_ns: ranges.get(&c.id).copied(),
                topic: c.topic,
                message_encoding: c.message_encoding,
                metadata: c.metadata,
            })
            .collect();
        channels.sort_by(|a, b| a.topic.cmp(&b.topic));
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
