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
    /// A setting (a node parameter or a command's option) that cannot be used.
    #[error(transparent)]
    Settings(#[from] brash_schemas::ParamError),
    /// Values a distribution cannot be fitted to.
    #[error("{0}")]
    Fit(#[from] FitError),
}

/// Why amplitudes cannot be fitted (Fig. 7's Weibull and log-normal fits).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer than three values.
    #[error("a fit needs at least 3 values (got {got})")]
    TooFew {
        /// How many were given.
        got: usize,
    },
    /// A value that is not a finite positive amplitude.
    #[error("value {index} = {value}: amplitudes must be finite and > 0")]
    NotPositive {
        /// Its index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The Weibull shape equation has no finite root.
    #[error("Weibull fit: no finite shape (the values are all equal?)")]
    NoFiniteShape,
}
