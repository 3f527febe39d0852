//! Launch file errors: each names the file, the key and what is allowed.

use std::path::PathBuf;

/// A launch file that cannot be run. Displays as one line: `FILE: KEY: what is wrong`.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", file.display())]
pub struct LaunchError {
    /// The launch file.
    pub file: PathBuf,
    /// What is wrong, naming the key and the allowed values.
    pub message: String,
}

impl LaunchError {
    pub(crate) fn new(file: &std::path::Path, message: impl Into<String>) -> Self {
        LaunchError {
            file: file.to_path_buf(),
            message: message.into(),
        }
    }
}
