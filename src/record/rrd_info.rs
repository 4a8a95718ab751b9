//! What a Rerun `.rrd` file holds (for `inhand info FILE.rrd` and for tests): its entities with
//! how many rows each was logged with, the archetypes logged there, and the span of the `step`
//! and `time` timelines. A file cut off mid-way reports what was decoded before the cut.

use crate::{Error, Result};
use rerun::log::{Chunk, LogMsg};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One entity of a recording.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RrdEntity {
    /// Rows logged at this path (one per log call, static ones included).
    pub rows: usize,
    /// The archetypes logged at this path ("Points3D", "Transform3D", ...).
    pub archetypes: BTreeSet<String>,
    /// Whether some of it was logged as static (timeless).
    pub has_static: bool,
}

/// A summary of an `.rrd` file.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RrdInfo {
    /// The application id of the recording(s) in the file.
    pub application_ids: BTreeSet<String>,
    /// Log messages decoded.
    pub message_count: usize,
    /// Every entity path, with what it holds.
    pub entities: BTreeMap<String, RrdEntity>,
    /// The first and last value of the `step` timeline.
    pub step_range: Option<[i64; 2]>,
    /// The first and last value of the `time` timeline, seconds.
    pub time_range_s: Option<[f64; 2]>,
    /// Whether decoding stopped at an error (a cut-off or damaged file).
    pub truncated: bool,
    /// Why decoding stopped early.
    pub warning: Option<String>,
}

impl RrdInfo {
    /// The number of distinct steps (from the `step` timeline).
    pub fn step_count(&self) -> usize {
        self.step_range.map_or(0, |[a, b]| (b - a + 1).max(0) as usize)
    }
}

fn widen<T: PartialOrd + Copy>(range: &mut Option<[T; 2]>, lo: T, hi: T) {
    *range = Some(match *range {
        None => [lo, hi],
        Some([a, b]) => [if lo < a { lo } else { a }, if hi > b { hi } else { b }],
    });
}

/// Reads an `.rrd` file. Not an rrd at all (or nothing decodable) is an error.
pub fn rrd_info(path: &Path) -> Result<RrdInfo> {
    super::rrd_decode::guard_decoder(path, || read_info(path))
}

fn read_info(path: &Path) -> Result<RrdInfo> {
    let decoded = super::rrd_decode::decode_rrd(path)?;
    let mut info = RrdInfo { truncated: decoded.warning.is_some(), warning: decoded.warning, ..RrdInfo::default() };
    for message in &decoded.messages {
        info.message_count += 1;
        match message {
            LogMsg::SetStoreInfo(store) => {
                info.application_ids.insert(store.info.application_id().to_string());
            }
            LogMsg::ArrowMsg(_, arrow) => {
                let chunk = Chunk::from_arrow_msg(arrow).map_err(|e| Error::file(path, format!("bad chunk: {e}")))?;
                add_chunk(&mut info, &chunk);
            }
            LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    if info.message_count == 0 {
        return Err(Error::file(path, "not a Rerun recording: no message in it"));
    }
    Ok(info)
}

fn add_chunk(info: &mut RrdInfo, chunk: &Chunk) {
    let entity = info.entities.entry(chunk.entity_path().to_string()).or_default();
    entity.rows += chunk.num_rows();
    entity.has_static |= chunk.is_static();
    for descriptor in chunk.components().component_descriptors() {
        if let Some(archetype) = descriptor.archetype {
            let name = archetype.short_name().to_string();
            entity.archetypes.insert(name);
        }
    }
    for (name, column) in chunk.timelines() {
        let range = column.time_range();
        let (lo, hi) = (range.min().as_i64(), range.max().as_i64());
        match name.as_str() {
            "step" => widen(&mut info.step_range, lo, hi),
            "time" => widen(&mut info.time_range_s, lo as f64 * 1e-9, hi as f64 * 1e-9),
            _ => {}
        }
    }
}
