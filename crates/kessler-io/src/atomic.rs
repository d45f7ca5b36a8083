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
    remove_stale_temporaries(&dir, &name);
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

/// Removes the temporary files that killed runs left beside `name` in `dir`: those named
/// `.tmp-PID-name` whose process is gone. Where the system cannot tell (no `/proc`), none are
/// touched: another live run's temporary is never removed.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(".tmp-")) else {
            continue;
        };
        let Some((pid, target)) = rest.split_once('-') else {
            continue;
        };
        if target == name
            && pid.parse::<u32>().is_ok()
            && pid != std::process::id().to_string()
            && !proc.join(pid).exists()
        {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Checks, before any work, that a command may write `output`: it must not be one of its
/// `inputs` (an input is never overwritten, even with `force`), and an existing file is
/// replaced only with `force`.
pub fn check_output(output: &Path, force: bool, inputs: &[&Path]) -> Result<(), IoError> {
    let refuse = |message: String| {
        Err(IoError::Other {
            path: output.display().to_string(),
            message,
        })
    };
    if let Ok(out) = std::fs::canonicalize(output) {
        for input in inputs {
            if std::fs::canonicalize(input).is_ok_and(|i| i == out) {
                return refuse(format!(
                    "is also an input ({}); an input is never overwritten: write elsewhere",
                    input.display()
                ));
            }
        }
        if !force {
            return refuse("exists; give --force to replace it".into());
        }
        if out.is_dir() {
            return refuse("is a directory".into());
        }
        // A device, a FIFO or a socket would be replaced by a plain file by the rename.
        if !out.is_file() {
            return refuse(
                "is not a regular file (a device, a pipe or a socket); write to a file".into(),
            );
        }
    }
    Ok(())
}

/// Whether `input` is `dir` or lies anywhere under it, both resolved (links, `..`); an
/// `input` that does not exist yet (an output to be written) by its folder. False when `dir`
/// (or that folder) does not exist. A command that writes, replaces or removes files in `dir`
/// refuses such an input: it could be the file it replaces.
pub fn lies_under(input: &Path, dir: &Path) -> bool {
    let resolved = std::fs::canonicalize(input).or_else(|e| {
        let folder = match input.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        match input.file_name() {
            Some(name) => std::fs::canonicalize(folder).map(|f| f.join(name)),
            None => Err(e),
        }
    });
    match (resolved, std::fs::canonicalize(dir)) {
        (Ok(i), Ok(d)) => i.starts_with(d),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lies_under_resolves_links_and_outputs_not_yet_written() {
        let dir = tempfile::tempdir().unwrap();
        let inner = dir.path().join("fleet");
        std::fs::create_dir_all(&inner).unwrap();
        std::fs::write(inner.join("a.txt"), "x").unwrap();
        assert!(lies_under(&inner.join("a.txt"), &inner));
        assert!(lies_under(&inner.join("../fleet/a.txt"), &inner));
        // Not written yet: judged by its folder.
        assert!(lies_under(&inner.join("mission-15.txt"), &inner));
        assert!(!lies_under(&dir.path().join("b.txt"), &inner));
        assert!(!lies_under(&inner.join("a.txt"), &dir.path().join("none")));
    }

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

    #[test]
    fn temporaries_of_dead_runs_are_removed_and_live_ones_kept() {
        if !Path::new("/proc/self").exists() {
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        // PID 4194304 is above Linux's largest (2^22): no such process.
        let dead = dir.path().join(".tmp-4194304-out.csv");
        let live = dir.path().join(".tmp-1-out.csv");
        let other = dir.path().join(".tmp-4194304-other.csv");
        for p in [&dead, &live, &other] {
            std::fs::write(p, b"partial").unwrap();
        }
        write_atomic(&dir.path().join("out.csv"), b"done").unwrap();
        assert!(!dead.exists(), "a dead run's temporary is removed");
        assert!(live.exists(), "PID 1 is alive: its temporary stays");
        assert!(other.exists(), "another output's temporary stays");
    }

    #[test]
    fn outputs_never_replace_inputs_and_existing_ones_need_force() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.csv");
        std::fs::write(&input, b"x").unwrap();
        let e = check_output(&input, true, &[&input])
            .unwrap_err()
            .to_string();
        assert!(e.contains("is also an input"), "{e}");
        // The same file by another path.
        let other = dir.path().join("sub/../in.csv");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        assert!(check_output(&other, true, &[&input]).is_err());
        let out = dir.path().join("out.csv");
        check_output(&out, false, &[&input]).unwrap();
        std::fs::write(&out, b"y").unwrap();
        let e = check_output(&out, false, &[&input])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--force"), "{e}");
        check_output(&out, true, &[&input]).unwrap();
    }
}
