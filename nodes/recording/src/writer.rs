//! Writing a run's recording.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use brash_schemas::{MessageHeader, MessageType, envelope};

use crate::{DECIMATE_KEY, RECORD_MODE_KEY, SOURCE_CHANNEL_KEY, sim_time_ns};

/// Errors while writing a recording.
#[derive(Debug, thiserror::Error)]
pub enum WriterError {
    /// The file could not be created or renamed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed (an I/O failure named as the system names it: "No space left
    /// on device" …).
    #[error("{path}: MCAP: {}", mcap_cause(source))]
    Mcap {
        /// The file.
        path: String,
        /// The error.
        #[source]
        source: mcap::McapError,
    },
}

/// An MCAP error with its I/O cause spelled out (mcap's own message for I/O does not say which).
pub(crate) fn mcap_cause(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => format!("{e}: {io}"),
        other => other.to_string(),
    }
}

/// How a recording ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Completion {
    /// Every input stream ended: the file becomes `NAME.mcap`.
    Complete,
    /// The run was stopped or failed: the file becomes `NAME.incomplete.mcap`; a good `NAME.mcap`
    /// from an earlier run is left as it is.
    Incomplete,
}

/// Writes one recording: channels, messages, metadata.
pub struct RecordingWriter {
    writer: mcap::Writer<BufWriter<File>>,
    final_path: PathBuf,
    partial_path: PathBuf,
    schemas: BTreeMap<String, u16>,
    written: u64,
}

impl RecordingWriter {
    /// Starts a recording that will end up at `final_path` (written to `final_path.partial`).
    pub fn create(final_path: &Path) -> Result<RecordingWriter, WriterError> {
        let partial_path = PathBuf::from(format!("{}.partial", final_path.display()));
        let io = |source| WriterError::Io {
            path: partial_path.display().to_string(),
            source,
        };
        if let Some(dir) = final_path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = File::create(&partial_path).map_err(io)?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(512 * 1024))
            .profile("")
            .library(format!("brash {}", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|source| WriterError::Mcap {
                path: partial_path.display().to_string(),
                source,
            })?;
        Ok(RecordingWriter {
            writer,
            final_path: final_path.to_path_buf(),
            partial_path,
            schemas: BTreeMap::new(),
            written: 0,
        })
    }

    fn mcap_err(&self, source: mcap::McapError) -> WriterError {
        WriterError::Mcap {
            path: self.partial_path.display().to_string(),
            source,
        }
    }

    fn schema(&mut self, name: &str, schema_json: &str) -> Result<u16, WriterError> {
        if let Some(&id) = self.schemas.get(name) {
            return Ok(id);
        }
        let id = self
            .writer
            .add_schema(name, "jsonschema", schema_json.as_bytes())
            .map_err(|e| self.mcap_err(e))?;
        self.schemas.insert(name.to_string(), id);
        Ok(id)
    }

    /// Adds the exact recording of brash channel `name`; returns its MCAP channel id.
    pub fn add_exact_channel(
        &mut self,
        name: &str,
        message: MessageType,
        decimate: u32,
    ) -> Result<u16, WriterError> {
        let schema = self.schema(message.schema_name(), &envelope::json_schema(message))?;
        let metadata = BTreeMap::from([
            (RECORD_MODE_KEY.to_string(), "exact".to_string()),
            (DECIMATE_KEY.to_string(), decimate.to_string()),
        ]);
        self.writer
            .add_channel(schema, &format!("/{name}"), "json", &metadata)
            .map_err(|e| self.mcap_err(e))
    }

    /// Adds a Foxglove view channel `topic` made from brash channel `source`.
    pub fn add_view_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_json: &str,
        source: &str,
        decimate: u32,
    ) -> Result<u16, WriterError> {
        let schema = self.schema(schema_name, schema_json)?;
        let metadata = BTreeMap::from([
            (RECORD_MODE_KEY.to_string(), "view".to_string()),
            (DECIMATE_KEY.to_string(), decimate.to_string()),
            (SOURCE_CHANNEL_KEY.to_string(), source.to_string()),
        ]);
        self.writer
            .add_channel(schema, topic, "json", &metadata)
            .map_err(|e| self.mcap_err(e))
    }

    /// Writes one message: `data` is its JSON; times and sequence come from `header`.
    pub fn write(
        &mut self,
        channel_id: u16,
        header: &MessageHeader,
        data: &[u8],
    ) -> Result<(), WriterError> {
        let publish_time = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        let mcap_header = mcap::records::MessageHeader {
            channel_id,
            sequence: header.step as u32,
            log_time: sim_time_ns(header.sim_time_s),
            publish_time,
        };
        self.writer
            .write_to_known_channel(&mcap_header, data)
            .map_err(|e| self.mcap_err(e))?;
        self.written += 1;
        Ok(())
    }

    /// Writes a metadata record.
    pub fn write_metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), WriterError> {
        self.writer
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: entries,
            })
            .map_err(|e| self.mcap_err(e))
    }

    /// Number of messages written.
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Finishes the file (summary, indexes, statistics) and moves it to its final name; returns it.
    pub fn finish(mut self, completion: Completion) -> Result<PathBuf, WriterError> {
        self.writer.finish().map_err(|e| self.mcap_err(e))?;
        drop(self.writer);
        let target = match completion {
            Completion::Complete => self.final_path.clone(),
            Completion::Incomplete => {
                let stem = self
                    .final_path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                self.final_path
                    .with_file_name(format!("{stem}.incomplete.mcap"))
            }
        };
        std::fs::rename(&self.partial_path, &target).map_err(|source| WriterError::Io {
            path: target.display().to_string(),
            source,
        })?;
        Ok(target)
    }
}
