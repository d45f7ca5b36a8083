use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::{IoError, write_atomic};

/// SHA-256 of `bytes`, as 64 lowercase hex digits.
pub fn digest_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Everything a resumable run's results depend on, by name (`kessler_version`, `scenarios`,
/// `planners`, `seed`, …), kept beside its journal.
///
/// A run resumes only when the fingerprint of its inputs equals the one stored by the run that
/// wrote the journal ([`Fingerprint::check_or_store`]); otherwise it refuses and says which
/// inputs changed, so that results of other inputs are never passed off as this run's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Fingerprint {
    pub inputs: BTreeMap<String, Value>,
}

impl Fingerprint {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) one input.
    pub fn with(mut self, name: &str, value: impl Serialize) -> Self {
        self.inputs.insert(
            name.to_string(),
            serde_json::to_value(value).unwrap_or(Value::Null),
        );
        self
    }

    /// What differs from `earlier`, one line per changed input (empty: the same inputs).
    pub fn changes(&self, earlier: &Fingerprint) -> Vec<String> {
        let names: std::collections::BTreeSet<&String> =
            self.inputs.keys().chain(earlier.inputs.keys()).collect();
        names
            .into_iter()
            .filter_map(|name| {
                let (was, now) = (earlier.inputs.get(name), self.inputs.get(name));
                (was != now).then(|| format!("{name}: {}", describe_change(was, now)))
            })
            .collect()
    }

    /// Reads a fingerprint file; `Ok(None)` when there is none.
    pub fn load(path: &Path) -> Result<Option<Self>, IoError> {
        match std::fs::read(path) {
            Ok(bytes) => serde_json::from_slice(&bytes)
                .map(Some)
                .map_err(|e| IoError::Other {
                    path: path.display().to_string(),
                    message: format!("not a run fingerprint: {e}"),
                }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(IoError::io(path, e)),
        }
    }

    /// Writes the fingerprint file atomically.
    pub fn store(&self, path: &Path) -> Result<(), IoError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| IoError::Other {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        write_atomic(path, format!("{text}\n").as_bytes())
    }

    /// The resume contract. `has_results`: the folder already holds results of a run.
    /// - `restart`: the fingerprint is stored and the caller starts afresh;
    /// - no earlier results: stored, start afresh;
    /// - earlier results and the same fingerprint: resume;
    /// - earlier results with another fingerprint, or none: [`IoError::Mismatch`] naming
    ///   what changed.
    pub fn check_or_store(
        &self,
        path: &Path,
        has_results: bool,
        restart: bool,
    ) -> Result<(), IoError> {
        if restart || !has_results {
            return self.store(path);
        }
        let dir = path
            .parent()
            .map_or_else(|| ".".to_string(), |d| d.display().to_string());
        match Self::load(path)? {
            Some(earlier) => {
                let changes = self.changes(&earlier);
                if changes.is_empty() {
                    Ok(())
                } else {
                    Err(IoError::Mismatch {
                        path: dir,
                        changes: changes.join("; "),
                    })
                }
            }
            None => Err(IoError::Mismatch {
                path: dir,
                changes: format!(
                    "it holds results without a fingerprint ({} is missing), so they cannot be \
                     shown to come from these inputs",
                    path.file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
                ),
            }),
        }
    }
}

/// "was X, now Y", short enough for an error line; for lists, the first entry that differs.
fn describe_change(was: Option<&Value>, now: Option<&Value>) -> String {
    match (was, now) {
        (None, Some(now)) => format!("not recorded before, now {}", short(now)),
        (Some(was), None) => format!("was {}, now not given", short(was)),
        (Some(Value::Array(a)), Some(Value::Array(b))) => {
            let count = if a.len() == b.len() {
                String::new()
            } else {
                format!("now {} entries, was {}; ", b.len(), a.len())
            };
            match a.iter().zip(b).position(|(x, y)| x != y) {
                Some(i) => format!(
                    "{count}entry {} was {}, now {}",
                    i + 1,
                    short(&a[i]),
                    short(&b[i])
                ),
                None => count.trim_end_matches("; ").to_string(),
            }
        }
        (Some(was), Some(now)) => format!("was {}, now {}", short(was), short(now)),
        (None, None) => String::new(),
    }
}

fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() <= 120 {
        s
    } else {
        format!("{}…", s.chars().take(117).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digests_are_sha256() {
        assert_eq!(
            digest_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn resume_only_with_the_same_inputs() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("fingerprint.json");
        let a = Fingerprint::new()
            .with("seed", 0)
            .with("planners", ["greedy", "ga"]);
        a.check_or_store(&p, false, false).unwrap();
        a.check_or_store(&p, true, false).unwrap();
        let b = a.clone().with("seed", 1).with("planners", ["greedy"]);
        let e = b.check_or_store(&p, true, false).unwrap_err().to_string();
        assert!(e.contains("seed: was 0, now 1"), "{e}");
        assert!(e.contains("planners: now 1 entries, was 2"), "{e}");
        // --restart replaces it.
        b.check_or_store(&p, true, true).unwrap();
        b.check_or_store(&p, true, false).unwrap();
        // Results without a fingerprint are refused.
        std::fs::remove_file(&p).unwrap();
        let e = b.check_or_store(&p, true, false).unwrap_err().to_string();
        assert!(e.contains("without a fingerprint"), "{e}");
    }
}
