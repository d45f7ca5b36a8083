//! Reading a user's file whole, bounded: a link to `/dev/zero` or a mistaken multi-gigabyte
//! file is refused with its name instead of filling the memory.

use std::io::Read as _;
use std::path::Path;

use crate::IoError;

/// The file at `path` as UTF-8 text (a leading byte-order mark removed), refused when it holds
/// more than `max_bytes`.
pub fn read_text_bounded(path: &Path, max_bytes: u64) -> Result<String, IoError> {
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
