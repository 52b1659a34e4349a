//! Library error type. The binary maps [`Error::BadInput`] to exit code 2 with a one-line
//! message naming the input and the reason, and the API to a 4xx; everything else is exit
//! code 1 in the binary and a 5xx in the API.
//!
//! File errors take one of two constructors, by whose file it is: [`Error::user_file`] for a
//! file the user named (a song, `--out`, `--frame`: missing or unreadable is bad input), and
//! [`Error::io`] for the program's own files (data folder, caches, temporaries: internal).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The user handed us something unusable: a missing, empty, corrupt or unsupported file,
    /// or an out-of-range parameter. `what` names the file or the parameter.
    #[error("{what}: {reason}")]
    BadInput { what: String, reason: String },
    /// The input is well-formed but exceeds a configured limit (a song's duration, its
    /// decoded size): bad input too, told apart so the API can answer 413. `code` is the
    /// API's error code (`too_long`, `too_large`), `reason` names the limit and its setting.
    #[error("{what}: {reason}")]
    OverLimit { what: String, reason: String, code: &'static str },
    /// The program's own file I/O failed (its data folder, a cache, a temporary file).
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// A shared resource is fully in use (every FPGA model process a server may run): try
    /// again later.
    #[error("{0}")]
    Busy(String),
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
    /// The program's own file: an internal error.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
    /// A file the user named (to read or to write): bad input naming the file.
    pub fn user_file(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        Error::bad_input(path.as_ref().display().to_string(), source.to_string())
    }
    /// True for errors caused by the input rather than by this program or the machine.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, Error::BadInput { .. } | Error::OverLimit { .. })
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::Error;

    #[test]
    fn a_users_file_is_bad_input_and_the_programs_own_file_is_not() {
        let gone = || std::io::Error::from(std::io::ErrorKind::NotFound);
        let user = Error::user_file("song.flac", gone());
        assert!(user.is_bad_input());
        assert!(user.to_string().starts_with("song.flac: "), "{user}");
        let own = Error::io("raybeat-data/params.json", gone());
        assert!(!own.is_bad_input());
        assert!(own.to_string().starts_with("raybeat-data/params.json: "), "{own}");
    }
}
