//! The framing of a checkpoint file, shared by PPO training and guide training: a magic line
//! naming the kind, then each part as its length (u64, little-endian) and its bytes.

use crate::error::TrainError;

/// `magic`, then every part with its length.
pub(crate) fn pack(magic: &[u8], parts: &[&[u8]]) -> Vec<u8> {
    let mut out = magic.to_vec();
    for part in parts {
        out.extend_from_slice(&(part.len() as u64).to_le_bytes());
        out.extend_from_slice(part);
    }
    out
}

/// The `count` parts of bytes written by [`pack`] with `magic`; `kind` names the checkpoint in
/// errors (a file of another kind, or one cut short).
pub(crate) fn unpack<'a>(
    bytes: &'a [u8],
    magic: &[u8],
    count: usize,
    kind: &str,
) -> Result<Vec<&'a [u8]>, TrainError> {
    let bad = |m: String| TrainError::Checkpoint(m);
    let mut rest = bytes
        .strip_prefix(magic)
        .ok_or_else(|| bad(format!("not a kessler {kind} checkpoint (wrong header)")))?;
    let mut parts = Vec::with_capacity(count);
    for _ in 0..count {
        if rest.len() < 8 {
            return Err(bad("truncated".into()));
        }
        let (len, tail) = rest.split_at(8);
        let len = u64::from_le_bytes(len.try_into().map_err(|_| bad("truncated".into()))?);
        let len = usize::try_from(len).map_err(|_| bad("truncated".into()))?;
        if tail.len() < len {
            return Err(bad("truncated".into()));
        }
        let (part, tail) = tail.split_at(len);
        parts.push(part);
        rest = tail;
    }
    Ok(parts)
}
