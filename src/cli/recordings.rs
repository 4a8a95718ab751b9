//! The recording files a session writes (`--rrd`, `--mcap`).

use crate::record::{McapRecorder, Recorders};
use crate::Result;
use std::path::Path;

/// Adds the recorders for the files asked for; their folders are created.
pub(super) fn add(recorders: &mut Recorders, rrd: Option<&Path>, mcap: Option<&Path>) -> Result<()> {
    for path in [rrd, mcap].into_iter().flatten() {
        if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty()) {
            std::fs::create_dir_all(folder).map_err(|e| crate::Error::io(folder, e))?;
        }
    }
    if let Some(path) = mcap {
        recorders.push(Box::new(McapRecorder::create(path)?));
    }
    if let Some(path) = rrd {
        return Err(crate::Error::file(path, "Rerun recording is not built yet"));
    }
    Ok(())
}
