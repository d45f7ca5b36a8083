//! The guide fit's checkpoint: the epoch, the network's weights and Adam's moments, packed
//! after every epoch, and what a resumed fit goes on from.

use std::path::Path;

use burn::module::Module;
use burn::optim::{AdamConfig, ModuleOptimizer};
use burn::store::ModuleRecord;
use burn::tensor::Bytes;

use crate::checkpoint;
use crate::error::TrainError;
use crate::policy::Mlp;

const CHECKPOINT_MAGIC: &[u8] = b"kessler-guide-checkpoint-v1\n";

/// The epoch, network and optimizer to go on from: the checkpoint's when there is one.
pub(crate) fn resume_from(
    checkpoint: &Path,
    epochs_asked: usize,
    model: Mlp,
    optim: ModuleOptimizer,
) -> Result<(usize, Mlp, ModuleOptimizer), TrainError> {
    if !checkpoint.exists() {
        return Ok((0, model, optim));
    }
    let bytes = std::fs::read(checkpoint).map_err(|e| kessler_io::IoError::Io {
        path: checkpoint.display().to_string(),
        source: e,
    })?;
    let (e, m, o) = restore(&bytes, model)?;
    if e > epochs_asked {
        return Err(TrainError::Resume(format!(
            "the run has done {e} epochs, more than the {epochs_asked} asked for: ask for at least {e}"
        )));
    }
    Ok((e, m, o))
}

pub(crate) fn save(
    epoch: usize,
    model: &Mlp,
    optim: &ModuleOptimizer,
) -> Result<Vec<u8>, TrainError> {
    let m = model
        .clone()
        .into_record()
        .into_bytes()
        .map_err(|e| TrainError::Checkpoint(e.to_string()))?;
    let o = optim
        .into_bytes()
        .map_err(|e| TrainError::Checkpoint(e.to_string()))?;
    let epoch = (epoch as u64).to_le_bytes();
    Ok(checkpoint::pack(CHECKPOINT_MAGIC, &[&epoch, &m, &o]))
}

fn restore(bytes: &[u8], model: Mlp) -> Result<(usize, Mlp, ModuleOptimizer), TrainError> {
    let parts = checkpoint::unpack(bytes, CHECKPOINT_MAGIC, 3, "guide")?;
    let epoch: [u8; 8] = parts[0]
        .try_into()
        .map_err(|_| TrainError::Checkpoint("epoch: not 8 bytes".into()))?;
    let epoch = u64::from_le_bytes(epoch) as usize;
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(parts[1].to_vec()))
        .map_err(|e| TrainError::Checkpoint(format!("model: {e}")))?;
    let model = model
        .try_load_record(record)
        .map_err(|e| TrainError::Checkpoint(format!("model: {e}")))?;
    let optim = AdamConfig::new()
        .init()
        .from_bytes(Bytes::from_bytes_vec(parts[2].to_vec()))
        .map_err(|e| TrainError::Checkpoint(format!("optimizer: {e}")))?;
    Ok((epoch, model, optim))
}
