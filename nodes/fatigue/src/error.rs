//! Fatigue errors: each names the sample, cycle, key or curve at fault.

/// What can go wrong in a fatigue assessment.
#[derive(Debug, Clone, thiserror::Error)]
pub enum FatigueError {
    /// A sample that is NaN or infinite.
    #[error("sample {index} (t = {time_s} s): value {value} is not finite")]
    NonFinite {
        /// Sample index.
        index: u64,
        /// Its time, s.
        time_s: f64,
        /// The value.
        value: f64,
    },
    /// Time going backwards (or standing still).
    #[error("sample {index}: time {time_s} s does not increase (previous sample: {previous_s} s)")]
    TimeBackwards {
        /// Sample index.
        index: u64,
        /// Its time, s.
        time_s: f64,
        /// The previous time, s.
        previous_s: f64,
    },
    /// No samples at all.
    #[error("the series is empty: there is nothing to count")]
    Empty,
    /// An S–N curve name that is not known.
    #[error("unknown S-N curve '{name}' (known: {known})")]
    UnknownCurve {
        /// The name given.
        name: String,
        /// What is known.
        known: String,
    },
    /// A user curve that is malformed.
    #[error("S-N curve '{name}': {message}")]
    Curve {
        /// Its name.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// A cycle whose mean stress reaches the strength of the mean-stress correction.
    #[error(
        "cycle {cycle} (starting at sample {start}): mean stress {mean_pa} Pa reaches the strength {strength_pa} Pa of the mean-stress correction"
    )]
    MeanAboveStrength {
        /// Cycle number in counting order.
        cycle: usize,
        /// Its first sample.
        start: u64,
        /// Its mean, Pa.
        mean_pa: f64,
        /// The strength, Pa.
        strength_pa: f64,
    },
    /// Inconsistent settings.
    #[error("{0}")]
    Settings(String),
}
