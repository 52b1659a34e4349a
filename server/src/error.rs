//! Library error type. The binary maps [`Error::BadInput`] to exit code 2 with a one-line
//! message naming the input and the reason; everything else is exit code 1.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The user handed us something unusable: a missing, empty, corrupt or unsupported file,
    /// or an out-of-range parameter. `what` names the file or the parameter.
    #[error("{what}: {reason}")]
    BadInput { what: String, reason: String },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// A runtime facility is missing or failed (GPU adapter, ffmpeg, Verilator, ...).
    #[error("{0}")]
    Unavailable(String),
    #[error("{0}")]
    Internal(String),
}

impl Error {
    pub fn bad_input(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::BadInput { what: what.into(), reason: reason.into() }
    }
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
    /// True for errors caused by the input rather than by this program or the machine.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, Error::BadInput { .. } | Error::Io { .. })
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
