//! The error of reading a reference table shipped for the reports (Perry's EMG timing,
//! Winter's normal gait).

/// Errors reading a reference table: the file, or a line of it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TableError {
    /// The file could not be read.
    #[error("{path}: cannot read {what}: {source}")]
    Io {
        /// What the file should hold (e.g. "EMG timing table").
        what: &'static str,
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// A line is malformed.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// File.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong and how to fix it.
        message: String,
    },
}
