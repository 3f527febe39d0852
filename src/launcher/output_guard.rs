//! The run's output claimed before any process starts: an output that cannot be a recording (a
//! directory, the player's own input, a folder that cannot be written) is refused, and a second run writing the same output while
//! the first is still running is refused instead of corrupting the first's recording.
//!
//! The claim is a lock file `OUTPUT.lock` created exclusively, holding the launcher's pid; it is
//! removed when the run ends. A lock whose process is gone (a launcher killed with SIGKILL) is
//! taken over.

use std::io::Write;
use std::path::{Path, PathBuf};

use brash_launch::{NodeLaunch, Plan};

use crate::error::CliError;

/// Holds the claim on a run's output until dropped.
#[derive(Debug)]
pub struct OutputGuard {
    lock: Option<PathBuf>,
}

impl Drop for OutputGuard {
    fn drop(&mut self) {
        if let Some(lock) = &self.lock {
            let _ = std::fs::remove_file(lock);
        }
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => std::path::absolute(a).ok() == std::path::absolute(b).ok(),
    }
}

fn alive(pid: i32) -> bool {
    // SAFETY: kill with signal 0 sends nothing; it only reports whether the process exists.
    pid > 0 && unsafe { libc::kill(pid, 0) } == 0
}

/// Checks `plan`'s output and claims it.
pub fn claim(plan: &Plan) -> Result<OutputGuard, CliError> {
    let Some(output) = &plan.output else {
        return Ok(OutputGuard { lock: None });
    };
    let shown = output.display();
    if output.is_dir() {
        return Err(CliError::Input(format!(
            "output {shown} is a directory: give a file name ending in .mcap"
        )));
    }
    for node in &plan.nodes {
        if matches!(&node.launch, NodeLaunch::Builtin(k) if k == "player")
            && let Some(input) = node.params.get("recording").and_then(|v| v.as_str())
        {
            let input = plan.base_dir().join(input);
            if same_file(&input, output) {
                return Err(CliError::Input(format!(
                    "output {shown} is the recording node '{}' plays: give another output",
                    node.name
                )));
            }
        }
    }
    if let Some(dir) = output.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).map_err(|e| {
            CliError::Input(format!("output {shown}: cannot create its folder: {e}"))
        })?;
    }
    let lock = PathBuf::from(format!("{}.lock", output.display()));
    for _ in 0..2 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&lock)
        {
            Ok(mut f) => {
                let _ = write!(f, "{}", std::process::id());
                return Ok(OutputGuard { lock: Some(lock) });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let holder = std::fs::read_to_string(&lock)
                    .ok()
                    .and_then(|t| t.trim().parse::<i32>().ok());
                match holder {
                    Some(pid) if alive(pid) => {
                        return Err(CliError::Input(format!(
                            "output {shown} is being written by another brash run (pid {pid}): wait for it to end, or give another --output"
                        )));
                    }
                    // A run that died without removing its claim: take it over.
                    _ => {
                        let _ = std::fs::remove_file(&lock);
                    }
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::ReadOnlyFilesystem
                ) =>
            {
                return Err(CliError::Input(format!(
                    "output {shown}: its folder is not writable ({e}): give an --output where you can write"
                )));
            }
            Err(e) => {
                return Err(CliError::Input(format!(
                    "output {shown}: cannot claim it ({}): {e}",
                    lock.display()
                )));
            }
        }
    }
    Err(CliError::Input(format!(
        "output {shown}: cannot claim it ({} keeps coming back)",
        lock.display()
    )))
}
