//! Relaxed snapshots kept in memory for the life of the process, keyed by cache directory and
//! scene TOML: every env of one scene shares one copy (and one relaxation).

use crate::cancel::Cancel;
use crate::dim::{D2, D3};
use crate::error::Result;
use crate::relax;
use crate::rigid::BodyDim;
use crate::scene::SceneConfig;
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

static RELAXED: Mutex<Option<HashMap<String, Arc<Vec<u8>>>>> = Mutex::new(None);

fn relax_typed<D: BodyDim>(config: &SceneConfig, dir: &Path, cancel: &Cancel) -> Result<Vec<u8>> {
    let (sim, _) = relax::relaxed_cancellable::<D>(config.clone(), dir, |_, _| {}, cancel)?;
    sim.snapshot_bytes()
}

/// The relaxed snapshot of `config` (from memory, the cache in `dir`, or a new relaxation).
pub fn relaxed_bytes(config: &SceneConfig, dir: &Path, cancel: &Cancel) -> Result<Arc<Vec<u8>>> {
    let key = format!("{}\n{}", dir.display(), config.to_toml());
    let mut guard = RELAXED.lock().unwrap_or_else(|p| p.into_inner());
    let map = guard.get_or_insert_with(HashMap::new);
    if let Some(b) = map.get(&key) {
        return Ok(b.clone());
    }
    let bytes = Arc::new(match config.dimension {
        2 => relax_typed::<D2>(config, dir, cancel)?,
        _ => relax_typed::<D3>(config, dir, cancel)?,
    });
    map.insert(key, bytes.clone());
    Ok(bytes)
}
