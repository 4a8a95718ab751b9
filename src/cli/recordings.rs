//! The recordings a session writes: `--rrd FILE`, `--spawn`, `--connect [URL]` (Rerun) and
//! `--mcap FILE`.

use crate::record::{McapRecorder, Recorders, RerunRecorder, RerunSink};
use crate::Result;
use std::path::{Path, PathBuf};

/// The default gRPC address of a Rerun viewer.
const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Where the Rerun recording goes (flags shared by `run` and `replay`).
#[derive(Debug, Clone, clap::Args)]
pub(super) struct RerunOutput {
    /// Save the Rerun recording to this file (open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "OUT.rrd")]
    rrd: Option<PathBuf>,
    /// Start a Rerun viewer (`rerun` on the PATH) and stream the session to it.
    #[arg(long, conflicts_with_all = ["rrd", "connect"])]
    spawn: bool,
    /// Stream the session to a running Rerun viewer.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_VIEWER_URL, conflicts_with = "rrd")]
    connect: Option<String>,
}

impl RerunOutput {
    fn sink(&self) -> Option<RerunSink> {
        if let Some(path) = &self.rrd {
            Some(RerunSink::File(path.clone()))
        } else if self.spawn {
            Some(RerunSink::Spawn)
        } else {
            self.connect.clone().map(RerunSink::Connect)
        }
    }
}

fn create_folder(path: &Path) -> Result<()> {
    match path.parent().filter(|f| !f.as_os_str().is_empty()) {
        Some(folder) => std::fs::create_dir_all(folder).map_err(|e| crate::Error::io(folder, e)),
        None => Ok(()),
    }
}

/// Adds the recorders asked for; the folders of their files are created.
pub(super) fn add(recorders: &mut Recorders, rerun: &RerunOutput, mcap: Option<&Path>) -> Result<()> {
    if let Some(path) = mcap {
        create_folder(path)?;
        recorders.push(Box::new(McapRecorder::create(path)?));
    }
    if let Some(sink) = rerun.sink() {
        if let RerunSink::File(path) = &sink {
            create_folder(path)?;
        }
        recorders.push(Box::new(RerunRecorder::create(&sink)?));
    }
    Ok(())
}
