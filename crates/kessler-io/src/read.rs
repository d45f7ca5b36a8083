//! Reading a user's file whole, bounded: a link to `/dev/zero` or a mistaken multi-gigabyte
//! file is refused with its name instead of filling the memory.

use std::io::Read as _;
use std::path::Path;

use crate::IoError;

/// The file at `path` as UTF-8 text (a leading byte-order mark removed), refused when it holds
/// more than `max_bytes`.
pub fn read_text_bounded(path: &Path, max_bytes: u64) -> Result<String, IoError> {
    refuse_pipes(path)?;
    let file = std::fs::File::open(path).map_err(|e| IoError::io(path, e))?;
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| IoError::io(path, e))?;
    let other = |message: String| IoError::Other {
        path: path.display().to_string(),
        message,
    };
    if bytes.len() as u64 > max_bytes {
        return Err(other(format!(
            "larger than {}: not a file kessler reads (is it the right path?)",
            shown_size(max_bytes)
        )));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        other(format!(
            "not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// A named pipe or a socket is refused before it is opened: opening one waits, without end,
/// for a writer that may never come.
fn refuse_pipes(path: &Path) -> Result<(), IoError> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if let Ok(meta) = std::fs::metadata(path) {
            let t = meta.file_type();
            let kind = if t.is_fifo() {
                Some("a named pipe (FIFO)")
            } else if t.is_socket() {
                Some("a socket")
            } else {
                None
            };
            if let Some(kind) = kind {
                return Err(IoError::Other {
                    path: path.display().to_string(),
                    message: format!("{kind}, not a file: kessler reads regular files"),
                });
            }
        }
    }
    Ok(())
}

fn shown_size(bytes: u64) -> String {
    if bytes >= 1 << 20 {
        format!("{} MiB", bytes >> 20)
    } else {
        format!("{bytes} bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_named_pipe_is_refused_at_once_not_waited_on() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("mission-03.txt");
        let made = std::process::Command::new("mkfifo").arg(&p).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo failed");
        let e = read_text_bounded(&p, 100).unwrap_err().to_string();
        assert!(
            e.contains("mission-03.txt") && e.contains("named pipe"),
            "{e}"
        );
    }

    #[test]
    fn a_file_past_the_bound_is_refused_and_a_bom_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f.txt");
        std::fs::write(&p, "\u{feff}hello").unwrap();
        assert_eq!(read_text_bounded(&p, 100).unwrap(), "hello");
        let e = read_text_bounded(&p, 4).unwrap_err().to_string();
        assert!(
            e.contains("larger than 4 bytes") && e.contains("f.txt"),
            "{e}"
        );
        std::fs::write(&p, [0xff, 0xfe, 0x00]).unwrap();
        let e = read_text_bounded(&p, 100).unwrap_err().to_string();
        assert!(e.contains("not UTF-8"), "{e}");
    }

    #[test]
    fn an_endless_file_is_read_only_to_the_bound() {
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let e = read_text_bounded(zero, 1 << 20).unwrap_err().to_string();
            assert!(e.contains("larger than 1 MiB"), "{e}");
        }
    }
}
