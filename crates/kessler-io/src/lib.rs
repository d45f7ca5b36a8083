//! Files for kessler: outputs written atomically ([`write_atomic`], [`produce_atomic`]: a
//! temporary file beside the target, renamed into place, so a failure or a kill never leaves a
//! partial output), and append-only CSV journals ([`CsvJournal`]) that long runs write as they
//! go, so an interrupted run resumes without losing finished work, and run fingerprints
//! ([`Fingerprint`]) that let a run resume only with the inputs that made its journal; and
//! user files read whole but bounded ([`read_text_bounded`]).

mod atomic;
mod fingerprint;
mod journal;
mod read;

pub use atomic::{check_output, lies_under, produce_atomic, write_atomic};
pub use fingerprint::{Fingerprint, digest_hex};
pub use journal::{CsvJournal, read_csv_rows, to_csv};
pub use read::read_text_bounded;

/// What went wrong with a file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// A complete row of a journal that does not read back: the file was edited or belongs to
    /// another program. It is never silently skipped.
    #[error("{path}:{line}: {message}")]
    BadRow {
        path: String,
        line: u64,
        message: String,
    },
    /// A folder holds the results of a run with other inputs than this one's.
    #[error(
        "{path} holds results of a run with other inputs ({changes}); give --restart to discard them, or another output folder"
    )]
    Mismatch { path: String, changes: String },
    #[error("{path}: {message}")]
    Other { path: String, message: String },
}

impl IoError {
    /// What is wrong, without the path (for callers that name the file themselves).
    pub fn reason(&self) -> String {
        match self {
            Self::Io { source, .. } => source.to_string(),
            Self::BadRow { line, message, .. } => format!("line {line}: {message}"),
            Self::Mismatch { changes, .. } => format!("other inputs ({changes})"),
            Self::Other { message, .. } => message.clone(),
        }
    }

    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
