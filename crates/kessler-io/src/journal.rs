use std::fs::OpenOptions;
use std::io::Write;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::{IoError, write_atomic};

/// An append-only CSV file of rows of `T`, written as work finishes so that an interrupted
/// run keeps it.
///
/// The one rule for reading it back ([`CsvJournal::open`]): a last line without its newline
/// is a row torn by a kill mid-append, and is cut off the file (the work it stood for is
/// simply done again); every complete row must read as a `T`, or opening fails with the file
/// and line — a journal is never silently filtered. Appends from several threads are
/// serialised, and each is flushed to disk before it returns.
#[derive(Debug)]
pub struct CsvJournal<T> {
    path: PathBuf,
    lock: Mutex<()>,
    _row: PhantomData<fn() -> T>,
}

impl<T: Serialize + DeserializeOwned> CsvJournal<T> {
    /// Opens the journal at `path` (a missing file is an empty journal, created on the first
    /// append) and returns the rows already in it.
    pub fn open(path: &Path) -> Result<(Self, Vec<T>), IoError> {
        let rows = match std::fs::read(path) {
            Ok(bytes) => {
                let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
                if complete < bytes.len() {
                    let f = OpenOptions::new()
                        .write(true)
                        .open(path)
                        .map_err(|e| IoError::io(path, e))?;
                    f.set_len(complete as u64)
                        .map_err(|e| IoError::io(path, e))?;
                }
                parse_rows(path, &bytes[..complete])?
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(IoError::io(path, e)),
        };
        Ok((Self::at(path), rows))
    }

    /// A new, empty journal at `path` (an existing file is discarded).
    pub fn create(path: &Path) -> Result<Self, IoError> {
        match std::fs::remove_file(path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(IoError::io(path, e)),
        }
        Ok(Self::at(path))
    }

    fn at(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            lock: Mutex::new(()),
            _row: PhantomData,
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends rows (with the header if the file is new or empty) and flushes them to disk.
    pub fn append(&self, rows: &[T]) -> Result<(), IoError> {
        let _guard = self
            .lock
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let path = &self.path;
        let new = std::fs::metadata(path).map_or(true, |m| m.len() == 0);
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| IoError::io(path, e))?;
        let mut w = csv::WriterBuilder::new().has_headers(new).from_writer(file);
        for r in rows {
            w.serialize(r).map_err(|e| other(path, e))?;
        }
        let file = w.into_inner().map_err(|e| other(path, e))?;
        (&file).flush().map_err(|e| IoError::io(path, e))?;
        file.sync_data().ok();
        Ok(())
    }

    /// Replaces the whole journal by `rows`, atomically.
    pub fn rewrite(&self, rows: &[T]) -> Result<(), IoError> {
        let _guard = self
            .lock
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        write_atomic(
            &self.path,
            to_csv(rows).map_err(|e| other(&self.path, e))?.as_bytes(),
        )
    }
}

fn other(path: &Path, e: impl std::fmt::Display) -> IoError {
    IoError::Other {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn parse_rows<T: DeserializeOwned>(path: &Path, bytes: &[u8]) -> Result<Vec<T>, IoError> {
    Ok(parse_numbered_rows(path, bytes)?
        .into_iter()
        .map(|(_, row)| row)
        .collect())
}

/// Every row of a whole CSV file (with a header) and the line it starts on; a row that does not
/// read as `T` is an error with the file and line. Unlike [`CsvJournal::open`], nothing is cut:
/// for files written whole (results.csv), which the caller only reads.
pub fn read_csv_rows<T: DeserializeOwned>(path: &Path) -> Result<Vec<(u64, T)>, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::io(path, e))?;
    parse_numbered_rows(path, &bytes)
}

fn parse_numbered_rows<T: DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
) -> Result<Vec<(u64, T)>, IoError> {
    let bad = |line: u64, e: csv::Error| IoError::BadRow {
        path: path.display().to_string(),
        line,
        message: match e.kind() {
            csv::ErrorKind::Deserialize { err, .. } => err.to_string(),
            _ => e.to_string(),
        },
    };
    let line_of = |e: &csv::Error| e.position().map_or(0, |p| p.line());
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(bytes);
    let headers = r.headers().map_err(|e| bad(line_of(&e), e))?.clone();
    r.records()
        .map(|record| {
            let record = record.map_err(|e| bad(line_of(&e), e))?;
            let line = record.position().map_or(0, |p| p.line());
            let row = record
                .deserialize(Some(&headers))
                .map_err(|e| bad(line, e))?;
            Ok((line, row))
        })
        .collect()
}

/// Rows as CSV text with a header.
pub fn to_csv<T: Serialize>(rows: &[T]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Row {
        name: String,
        value: f64,
        note: Option<u32>,
    }

    fn row(name: &str, value: f64) -> Row {
        Row {
            name: name.into(),
            value,
            note: None,
        }
    }

    #[test]
    fn rows_come_back_and_a_torn_last_line_is_cut() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("j.csv");
        let (j, rows) = CsvJournal::<Row>::open(&p).unwrap();
        assert!(rows.is_empty());
        j.append(&[row("a", 1.0)]).unwrap();
        j.append(&[row("b", 2.0), row("c", 3.5)]).unwrap();
        // A kill in the middle of an append.
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"d,4.").unwrap();
        drop(f);
        let (j, rows) = CsvJournal::<Row>::open(&p).unwrap();
        assert_eq!(rows, vec![row("a", 1.0), row("b", 2.0), row("c", 3.5)]);
        j.append(&[row("d", 4.0)]).unwrap();
        let (_, rows) = CsvJournal::<Row>::open(&p).unwrap();
        assert_eq!(rows.len(), 4);
        assert_eq!(rows[3], row("d", 4.0));
        assert_eq!(
            std::fs::read_to_string(&p).unwrap().matches("name").count(),
            1
        );
    }

    #[test]
    fn a_bad_complete_row_is_an_error_with_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("j.csv");
        std::fs::write(&p, "name,value,note\na,1,\nb,oops,\nc,3,\n").unwrap();
        let e = CsvJournal::<Row>::open(&p).unwrap_err().to_string();
        assert!(e.contains("j.csv:3"), "{e}");
        std::fs::write(&p, "name,value,note\na,1\n").unwrap();
        assert!(CsvJournal::<Row>::open(&p).is_err(), "a wrong column count");
    }

    #[test]
    fn rewrite_and_create_replace_the_rows() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("j.csv");
        let (j, _) = CsvJournal::<Row>::open(&p).unwrap();
        j.append(&[row("a", 1.0), row("b", 2.0)]).unwrap();
        j.rewrite(&[row("b", 2.0)]).unwrap();
        assert_eq!(CsvJournal::<Row>::open(&p).unwrap().1, vec![row("b", 2.0)]);
        let j = CsvJournal::<Row>::create(&p).unwrap();
        assert!(CsvJournal::<Row>::open(&p).unwrap().1.is_empty());
        j.append(&[row("z", 0.5)]).unwrap();
        assert_eq!(CsvJournal::<Row>::open(&p).unwrap().1, vec![row("z", 0.5)]);
    }
}
