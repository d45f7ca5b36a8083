use std::io::Write;
use std::path::{Path, PathBuf};

use crate::IoError;

/// The directory of `path` (created if missing) and its file name.
fn dir_and_name(path: &Path) -> Result<(PathBuf, String), IoError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| IoError::io(&dir, e))?;
    let name = path.file_name().ok_or_else(|| IoError::Other {
        path: path.display().to_string(),
        message: "is not a file path".into(),
    })?;
    Ok((dir, name.to_string_lossy().into_owned()))
}

/// Writes `bytes` to `path` atomically (temp file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    produce_atomic(path, |tmp| {
        let mut f = std::fs::File::create(tmp).map_err(|e| IoError::io(tmp, e))?;
        f.write_all(bytes).map_err(|e| IoError::io(tmp, e))?;
        f.sync_all().ok();
        Ok(())
    })
}

/// Runs `produce` on a temporary path beside `path` (for writers such as plotters that want a
/// file name), then renames the result into place; the temporary file is removed on failure.
/// The temporary name keeps the extension last (plotters picks the image format from it).
pub fn produce_atomic<E: From<IoError>>(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    let (dir, name) = dir_and_name(path)?;
    let tmp = dir.join(format!(".tmp-{}-{name}", std::process::id()));
    let result = produce(&tmp).and_then(|()| {
        std::fs::rename(&tmp, path).map_err(|e| {
            E::from(IoError::Other {
                path: path.display().to_string(),
                message: format!("cannot move {} into place: {e}", tmp.display()),
            })
        })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replace_whole_files_and_failures_leave_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/out.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        let failed: Result<(), IoError> = produce_atomic(&dir.path().join("x.png"), |tmp| {
            std::fs::write(tmp, b"partial").unwrap();
            Err(IoError::Other {
                path: "x".into(),
                message: "drawing failed".into(),
            })
        });
        assert!(failed.is_err());
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "only sub/ remains: {left:?}");
    }
}
