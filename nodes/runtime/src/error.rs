//! Runtime errors.

/// What can go wrong in a node's transport and run control.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    /// The command line did not give plan, node and session.
    #[error("{0} (a node is started as: PROGRAM --plan PLAN.json --node NAME --session TOKEN)")]
    Usage(String),
    /// The plan file could not be read.
    #[error("cannot read plan {path}: {message}")]
    Plan {
        /// The plan file.
        path: String,
        /// Why.
        message: String,
    },
    /// The node asked for a channel the plan does not give it, or with another type.
    #[error("node '{node}': {message}")]
    Wiring {
        /// The node.
        node: String,
        /// What does not match.
        message: String,
    },
    /// The node's parameters are wrong.
    #[error("node '{node}': params: {message}")]
    Params {
        /// The node.
        node: String,
        /// What is wrong.
        message: String,
    },
    /// iceoryx2 refused an operation.
    #[error("shared-memory transport: {0}")]
    Transport(String),
    /// A message could not be sent because the run is stopping.
    #[error("the run is stopping")]
    Stopping,
    /// The node's report could not be written.
    #[error("report {path}: {message}")]
    Report {
        /// The report file.
        path: String,
        /// Why.
        message: String,
    },
}

impl RuntimeError {
    pub(crate) fn transport(what: &str, e: impl core::fmt::Debug) -> Self {
        RuntimeError::Transport(format!("{what}: {e:?}"))
    }
}
