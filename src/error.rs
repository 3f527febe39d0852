//! The errors of the command line and their exit codes.

use std::process::ExitCode;

/// What stops a `brash` command.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input (file, key, value): nothing was started, nothing overwritten. Exit code 2.
    #[error("{0}")]
    Input(String),
    /// The run or the check failed. Exit code 1.
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    /// The process exit code.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            CliError::Input(_) => ExitCode::from(2),
            CliError::Failed(_) => ExitCode::from(1),
        }
    }
}

impl From<brash_launch::LaunchError> for CliError {
    fn from(e: brash_launch::LaunchError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<brash_recording::RecordingError> for CliError {
    fn from(e: brash_recording::RecordingError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<brash_series::SeriesError> for CliError {
    fn from(e: brash_series::SeriesError) -> Self {
        CliError::Input(e.0)
    }
}
