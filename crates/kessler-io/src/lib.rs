//! Files for kessler: outputs written atomically ([`write_atomic`], [`produce_atomic`]: a
//! temporary file beside the target, renamed into place, so a failure or a kill never leaves a
//! partial output), and append-only CSV journals ([`CsvJournal`]) that long runs write as they
//! go, so an interrupted run resumes without losing finished work.

mod atomic;
mod journal;

pub use atomic::{produce_atomic, write_atomic};
pub use journal::{CsvJournal, to_csv};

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
    #[error("{path}: {message}")]
    Other { path: String, message: String },
}

impl IoError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
