//! Reads a session back from its `.rrd` (Rerun's own decoder of the pinned version): the
//! full-precision fields of [`super::rrd_replay_fields`] and the raw depth images, into the
//! same [`Recording`] the MCAP reader gives, so replay does not care which file it was handed.
//! Rows are put back in logging order (row ids); a file cut off mid-way gives what was decoded
//! before the cut, with a warning.

use super::events::{RobotState, SessionInfo, SessionOutcome, StepRecord};
use super::mcap_reader::{RecordedFrame, Recording};
use super::rrd_replay_fields::{fields, DEPTH_ENTITY, OUTCOME_ENTITY, ROBOT_ENTITY, SESSION_ENTITY, STEPS_ENTITY};
use crate::geometry::Pose;
use crate::perception::{CameraIntrinsics, DepthFrame};
use crate::{Error, Result};
use rerun::external::arrow::array::{Array, ArrayRef, ListArray, PrimitiveArray, StringArray, UInt8Array};
use rerun::external::arrow::datatypes::{ArrowPrimitiveType, Float64Type, UInt64Type};
use rerun::log::{Chunk, LogMsg, RowId};
use rerun::{ComponentIdentifier, StoreKind};
use std::path::{Path, PathBuf};

/// What one row of the file contributes, with its row id (logging order).
enum Row {
    Session(Box<SessionInfo>),
    Frame(RecordedFrame),
    Robot(RobotState),
    Step(Box<StepRecord>),
    Outcome(SessionOutcome),
}

struct RowReader<'a> {
    path: &'a Path,
    chunk: &'a Chunk,
    row: usize,
}

impl RowReader<'_> {
    fn raw(&self, field: &'static str) -> Result<Option<ArrayRef>> {
        match self.chunk.component_batch_raw(ComponentIdentifier::from(field), self.row) {
            None => Ok(None),
            Some(Ok(array)) => Ok(Some(array)),
            Some(Err(e)) => Err(self.bad(field, &e.to_string())),
        }
    }

    fn bad(&self, field: &'static str, what: &str) -> Error {
        Error::file(PathBuf::from(self.path), format!("{} {field}: {what}", self.chunk.entity_path()))
    }

    /// A numeric field of exactly `len` values of the arrow type `T`.
    fn numbers<T: ArrowPrimitiveType>(&self, field: &'static str, len: usize) -> Result<Vec<T::Native>> {
        let array = self.raw(field)?.ok_or_else(|| self.bad(field, "missing"))?;
        let values = array.as_any().downcast_ref::<PrimitiveArray<T>>().ok_or_else(|| self.bad(field, "of the wrong type"))?;
        if values.len() != len || values.null_count() > 0 {
            return Err(self.bad(field, &format!("{} values, {len} expected", values.len())));
        }
        Ok(values.values().to_vec())
    }

    /// A JSON field, `None` when this row does not have it.
    fn json<T: serde::de::DeserializeOwned>(&self, field: &'static str) -> Result<Option<T>> {
        let Some(array) = self.raw(field)? else { return Ok(None) };
        let text = array.as_any().downcast_ref::<StringArray>().filter(|a| a.len() == 1 && a.is_valid(0));
        let text = text.ok_or_else(|| self.bad(field, "not one string"))?.value(0);
        serde_json::from_str(text).map(Some).map_err(|e| self.bad(field, &format!("bad JSON: {e}")))
    }

    /// The raw depth of a `DepthImage` row, as u16 values.
    fn depth_buffer(&self) -> Result<Option<Vec<u16>>> {
        let Some(array) = self.raw(fields::DEPTH_BUFFER)? else { return Ok(None) };
        let list = array.as_any().downcast_ref::<ListArray>().filter(|l| l.len() == 1);
        let blob = list.ok_or_else(|| self.bad(fields::DEPTH_BUFFER, "not one image"))?.value(0);
        let bytes = blob.as_any().downcast_ref::<UInt8Array>().ok_or_else(|| self.bad(fields::DEPTH_BUFFER, "not bytes"))?;
        if bytes.len() % 2 != 0 {
            return Err(self.bad(fields::DEPTH_BUFFER, "odd byte count for 16-bit depth"));
        }
        Ok(Some(bytes.values().chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect()))
    }

    fn frame(&self) -> Result<Option<RecordedFrame>> {
        if self.raw(fields::FRAME_TIME)?.is_none() {
            return Ok(None);
        }
        let step = self.numbers::<UInt64Type>(fields::FRAME_STEP, 1)?[0] as usize;
        let timestamp = self.numbers::<Float64Type>(fields::FRAME_TIME, 1)?[0];
        let size = self.numbers::<UInt64Type>(fields::FRAME_SIZE, 2)?;
        let k = self.numbers::<Float64Type>(fields::FRAME_INTRINSICS, 5)?;
        let pose = self.numbers::<Float64Type>(fields::CAMERA_IN_WORLD, 7)?;
        let (width, height) = (u32::try_from(size[0]), u32::try_from(size[1]));
        let (Ok(width), Ok(height)) = (width, height) else { return Err(self.bad(fields::FRAME_SIZE, "too large")) };
        let intrinsics = CameraIntrinsics { width, height, fx: k[0], fy: k[1], cx: k[2], cy: k[3], depth_scale: k[4] };
        let camera_in_world = Pose::from(&super::PoseRecord {
            translation: [pose[0], pose[1], pose[2]],
            rotation_xyzw: [pose[3], pose[4], pose[5], pose[6]],
        });
        let depth = self.depth_buffer()?.ok_or_else(|| self.bad(fields::DEPTH_BUFFER, "a frame without its depth image"))?;
        let frame = DepthFrame::new(depth, intrinsics, camera_in_world, timestamp)
            .map_err(|e| self.bad(fields::DEPTH_BUFFER, &e.to_string()))?;
        Ok(Some(RecordedFrame { step, frame }))
    }

    fn read(&self) -> Result<Option<Row>> {
        let entity = self.chunk.entity_path().to_string();
        Ok(match entity.as_str() {
            SESSION_ENTITY => self.json(fields::SESSION_JSON)?.map(|s| Row::Session(Box::new(s))),
            DEPTH_ENTITY => self.frame()?.map(Row::Frame),
            ROBOT_ENTITY => self.json(fields::ROBOT_STATE_JSON)?.map(Row::Robot),
            STEPS_ENTITY => self.json(fields::STEP_JSON)?.map(|s| Row::Step(Box::new(s))),
            OUTCOME_ENTITY => self.json(fields::OUTCOME_JSON)?.map(Row::Outcome),
            _ => None,
        })
    }
}

/// Reads the session of an `.rrd` written by `inhand run --rrd`.
pub fn read_rrd_recording(path: &Path) -> Result<Recording> {
    super::rrd_decode::guard_decoder(path, || read(path))
}

fn read(path: &Path) -> Result<Recording> {
    let decoded = super::rrd_decode::decode_rrd(path)?;
    let mut warning = decoded.warning.map(|why| format!("the file is cut off or damaged: {why}; replaying what came before"));
    let mut rows: Vec<(RowId, Row)> = Vec::new();
    for message in &decoded.messages {
        // The recording itself, not the blueprint (layout) store beside it.
        let LogMsg::ArrowMsg(store, arrow) = message else { continue };
        if store.kind() != StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(arrow).map_err(|e| Error::file(path, format!("bad chunk: {e}")))?;
        for (row, id) in chunk.row_ids().enumerate() {
            if let Some(data) = (RowReader { path, chunk: &chunk, row }).read()? {
                rows.push((id, data));
            }
        }
    }
    rows.sort_by_key(|(id, _)| *id);
    let (mut session, mut outcome) = (None, None);
    let (mut frames, mut robot_states, mut steps) = (Vec::new(), Vec::new(), Vec::new());
    for (_, row) in rows {
        match row {
            Row::Session(info) => session = Some(*info),
            Row::Frame(frame) => frames.push(frame),
            Row::Robot(state) => robot_states.push(state),
            Row::Step(step) => steps.push(*step),
            Row::Outcome(o) => outcome = Some(o),
        }
    }
    let missing = |what: &str| {
        Error::file(path, format!("not an inhand session recording: no {what} (written by `inhand run --rrd`, rerun 0.36.3?)"))
    };
    let session = session.ok_or_else(|| missing(&format!("session parameters ({SESSION_ENTITY} {})", fields::SESSION_JSON)))?;
    if frames.is_empty() {
        return Err(missing(&format!("depth images with their camera ({DEPTH_ENTITY})")));
    }
    if outcome.is_none() && warning.is_none() {
        warning = Some("the recording was cut off before the session ended; replaying what it holds".into());
    }
    Ok(Recording {
        session,
        frames,
        robot_states,
        object_estimates: Vec::new(),
        steps,
        truncated: warning.is_some(),
        outcome,
        warning,
    })
}
