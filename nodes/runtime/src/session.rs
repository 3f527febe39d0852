//! A run's session: the token that isolates its shared memory from every other run.

use std::path::PathBuf;
use std::time::Duration;

use iceoryx2::config::Config;
use iceoryx2::node::{Node, NodeState};
use iceoryx2::prelude::*;

use crate::RuntimeError;

/// The session of one run: names its iceoryx2 services and files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Session {
    token: String,
}

impl Session {
    /// A new, unique session for a run started by this process.
    pub fn new_unique() -> Session {
        use std::sync::atomic::{AtomicU32, Ordering};
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        Session {
            token: format!("b{}x{n}x{:x}", std::process::id(), nanos & 0xffff),
        }
    }

    /// The session of a token passed on the command line.
    pub fn from_token(token: &str) -> Result<Session, RuntimeError> {
        if token.is_empty() || token.len() > 40 || !token.chars().all(|c| c.is_ascii_alphanumeric())
        {
            return Err(RuntimeError::Usage(format!(
                "invalid session token '{token}'"
            )));
        }
        Ok(Session {
            token: token.to_string(),
        })
    }

    /// The token.
    pub fn token(&self) -> &str {
        &self.token
    }

    /// The file-name prefix of every shared-memory object of this run (`/dev/shm/<prefix>…`).
    pub fn file_prefix(&self) -> String {
        format!("brash_{}_", self.token)
    }

    /// The iceoryx2 root directory of this run (node and service bookkeeping).
    pub fn root_dir(&self) -> PathBuf {
        std::env::temp_dir().join("brash-iox").join(&self.token)
    }

    /// The iceoryx2 configuration of this run.
    pub fn iceoryx_config(&self) -> Result<Config, RuntimeError> {
        let mut config = Config::default();
        config.global.prefix = FileName::new(self.file_prefix().as_bytes())
            .map_err(|e| RuntimeError::transport("file prefix", e))?;
        let root = format!("{}/", self.root_dir().display());
        config.global.set_root_path(
            &Path::new(root.as_bytes()).map_err(|e| RuntimeError::transport("root path", e))?,
        );
        Ok(config)
    }

    /// Service name of a channel of this run.
    pub(crate) fn channel_service(&self, channel: &str) -> Result<ServiceName, RuntimeError> {
        service_name(&format!("brash/{}/ch/{channel}", self.token))
    }

    /// Event service that wakes a node of this run.
    pub(crate) fn wake_service(&self, node: &str) -> Result<ServiceName, RuntimeError> {
        service_name(&format!("brash/{}/wake/{node}", self.token))
    }

    /// Service name of a run-control channel.
    pub(crate) fn control_service(&self, what: &str) -> Result<ServiceName, RuntimeError> {
        service_name(&format!("brash/{}/control/{what}", self.token))
    }

    /// Removes what dead processes of this run left behind: their iceoryx2 nodes' stale resources,
    /// then any shared-memory file with this run's prefix and the run's root directory. Call it
    /// once every process of the run has ended.
    pub fn remove_leftovers(&self) -> Result<(), RuntimeError> {
        let prefix = self.file_prefix();
        // A segment of size zero is one whose creator died before sizing it (a node killed in
        // its start-up): iceoryx2 0.10 retries opening such a segment for ever, so the dead
        // nodes' clean-up below would never return. Every node is gone by now; they go first.
        if let Ok(entries) = std::fs::read_dir("/dev/shm") {
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with(&prefix)
                    && e.metadata().is_ok_and(|m| m.len() == 0)
                {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        let config = self.iceoryx_config()?;
        let mut dead = Vec::new();
        let _ = Node::<ipc::Service>::list(&config, |state| {
            if let NodeState::Dead(view) = state {
                dead.push(view);
            }
            CallbackProgression::Continue
        });
        for view in dead {
            let _ = view.blocking_remove_stale_resources(Duration::from_millis(500));
        }
        if let Ok(entries) = std::fs::read_dir("/dev/shm") {
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with(&prefix) {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        let _ = std::fs::remove_dir_all(self.root_dir());
        Ok(())
    }

    /// Removes what runs whose launcher has died left in shared memory (a launcher killed with
    /// SIGKILL cleans nothing): every `/dev/shm/brash_b<PID>x…` file whose launcher process
    /// `PID` no longer exists, and those sessions' iceoryx2 directories. Their nodes, told of
    /// the launcher's death by the kernel, are stopping or gone. Returns the files removed. A
    /// launcher calls it before it starts a run, so a killed run's leftovers never pile up.
    pub fn remove_abandoned() -> usize {
        let Ok(entries) = std::fs::read_dir("/dev/shm") else {
            return 0;
        };
        let mut removed = 0;
        let mut tokens = std::collections::BTreeSet::new();
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(token) = name
                .strip_prefix("brash_")
                .and_then(|rest| rest.split('_').next())
            else {
                continue;
            };
            let Some(pid) = token
                .strip_prefix('b')
                .and_then(|t| t.split('x').next())
                .and_then(|p| p.parse::<i32>().ok())
            else {
                continue;
            };
            // Linux's process table: no /proc/PID, no process.
            let gone = !std::path::Path::new(&format!("/proc/{pid}")).exists();
            if gone && std::fs::remove_file(e.path()).is_ok() {
                removed += 1;
                tokens.insert(token.to_string());
            }
        }
        for token in tokens {
            let _ = std::fs::remove_dir_all(std::env::temp_dir().join("brash-iox").join(token));
        }
        removed
    }

    /// Paths under /dev/shm that belong to this run (for checks and tests).
    pub fn shared_memory_files(&self) -> Vec<PathBuf> {
        let prefix = self.file_prefix();
        std::fs::read_dir("/dev/shm")
            .map(|rd| {
                rd.flatten()
                    .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
                    .map(|e| e.path())
                    .collect()
            })
            .unwrap_or_default()
    }
}

fn service_name(s: &str) -> Result<ServiceName, RuntimeError> {
    ServiceName::new(s).map_err(|e| RuntimeError::transport(&format!("service name '{s}'"), e))
}
