//! The one error type of the `signal` module.

use std::path::PathBuf;

/// Everything that can go wrong in `signal`. Every variant says which input was at fault.
///
/// Functions in this module never panic on empty, constant or non-finite input; they
/// return one of these instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The input slice has no samples.
    #[error("input signal is empty")]
    Empty,
    /// The input contains NaN or ±inf; `index` is the first offending sample.
    #[error("input contains a non-finite value at index {index}")]
    NonFinite {
        /// Index of the first non-finite sample.
        index: usize,
    },
    /// The sample interval (time step or spatial step) is not finite and positive.
    #[error("sample interval must be finite and > 0, got dt_s = {dt_s}")]
    InvalidSampleInterval {
        /// The rejected sample interval.
        dt_s: f64,
    },
    /// The input has fewer samples than the method needs.
    #[error("input too short: needs at least {needed} samples, got {got}")]
    TooShort {
        /// Minimum number of samples.
        needed: usize,
        /// Number of samples supplied.
        got: usize,
    },
    /// A parameter is outside its documented range.
    #[error("parameter `{name}` = {value} is out of range: expected {expected}")]
    InvalidParameter {
        /// Parameter name as it appears in the API (field or argument name).
        name: String,
        /// The rejected value.
        value: f64,
        /// The valid range, in words.
        expected: String,
    },
    /// The sample rate is too low for the method (aliasing or filter-design limit).
    #[error("sample rate {fs_hz} Hz is too low: {reason} needs at least {min_hz} Hz")]
    SampleRateTooLow {
        /// The sample rate supplied, 1/dt.
        fs_hz: f64,
        /// The minimum sample rate of the method.
        min_hz: f64,
        /// What needs it.
        reason: &'static str,
    },
    /// Two slices that must pair up element by element have different lengths.
    #[error("`{left_name}` has {left} values but `{right_name}` has {right}")]
    LengthMismatch {
        /// Name of the first slice.
        left_name: &'static str,
        /// Its length.
        left: usize,
        /// Name of the second slice.
        right_name: &'static str,
        /// Its length.
        right: usize,
    },
    /// A sequence that must be strictly increasing is not.
    #[error("`{name}` must be strictly increasing, but element {index} is not greater than element {}", index.saturating_sub(1))]
    NotIncreasing {
        /// Name of the sequence.
        name: &'static str,
        /// First index `i` with `x[i] <= x[i-1]` (always ≥ 1).
        index: usize,
    },
    /// A CSV file could not be read or parsed. `line` is 1-based; 0 means the file as a whole.
    #[error("{}:{line}: {message}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0: not tied to a line, e.g. the file could not be opened).
        line: u64,
        /// What is wrong.
        message: String,
    },
}

/// Result alias of the `signal` module.
pub type Result<T> = std::result::Result<T, SignalError>;
