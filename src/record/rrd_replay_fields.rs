//! The full-precision fields an inhand `.rrd` carries beside what the viewer draws, so that the
//! `.rrd` alone replays through perception and planning (`inhand replay IN.rrd`). Rerun's own
//! components are f32; these are f64 (or exact JSON) components of inhand archetypes, logged on
//! the same entities as the drawing they belong to:
//!
//! | entity | archetype | fields |
//! |---|---|---|
//! | `/session` (static) | `inhand.Session` | `session_json`: the [`SessionInfo`] |
//! | `/world/camera/depth` | `inhand.DepthFrame` | `frame_step`, `frame_time_s`, `frame_size` (w, h), `frame_intrinsics` (fx, fy, cx, cy, depth scale), `camera_in_world` (t, q xyzw); the raw depth is the `DepthImage:buffer` logged with it |
//! | `/world/robot` | `inhand.RobotState` | `robot_state_json`: the [`RobotState`] |
//! | `/log/steps` | `inhand.Step` | `step_json`: the [`StepRecord`] |
//! | `/log/outcome` | `inhand.Outcome` | `outcome_json`: the [`SessionOutcome`] |
//!
//! JSON numbers round-trip exactly (serde_json `float_roundtrip`).

use super::events::{RobotState, SessionInfo, SessionOutcome, StepRecord};
use crate::perception::DepthFrame;
use crate::{Error, Result};
use rerun::external::arrow::array::{ArrayRef, Float64Array, StringArray, UInt64Array};
use rerun::DynamicArchetype;
use std::sync::Arc;

/// Entity of the session's parameters.
pub(super) const SESSION_ENTITY: &str = "/session";
/// Entity of the depth frames.
pub(super) const DEPTH_ENTITY: &str = "/world/camera/depth";
/// Entity of the robot states.
pub(super) const ROBOT_ENTITY: &str = "/world/robot";
/// Entity of the cycles' records.
pub(super) const STEPS_ENTITY: &str = "/log/steps";
/// Entity of the session's outcome.
pub(super) const OUTCOME_ENTITY: &str = "/log/outcome";

/// Field names as Rerun component identifiers (`archetype:field`).
pub(super) mod fields {
    /// The session parameters as JSON.
    pub(crate) const SESSION_JSON: &str = "inhand.Session:session_json";
    /// The cycle a frame was observed in.
    pub(crate) const FRAME_STEP: &str = "inhand.DepthFrame:frame_step";
    /// The frame's timestamp, seconds.
    pub(crate) const FRAME_TIME: &str = "inhand.DepthFrame:frame_time_s";
    /// Width and height, pixels.
    pub(crate) const FRAME_SIZE: &str = "inhand.DepthFrame:frame_size";
    /// fx, fy, cx, cy, depth scale (metres per unit).
    pub(crate) const FRAME_INTRINSICS: &str = "inhand.DepthFrame:frame_intrinsics";
    /// The optical frame in the world: translation, quaternion x y z w.
    pub(crate) const CAMERA_IN_WORLD: &str = "inhand.DepthFrame:camera_in_world";
    /// A robot state as JSON.
    pub(crate) const ROBOT_STATE_JSON: &str = "inhand.RobotState:robot_state_json";
    /// A cycle's record as JSON.
    pub(crate) const STEP_JSON: &str = "inhand.Step:step_json";
    /// The session's outcome as JSON.
    pub(crate) const OUTCOME_JSON: &str = "inhand.Outcome:outcome_json";
    /// The raw depth: Rerun's own depth image buffer.
    pub(crate) const DEPTH_BUFFER: &str = "DepthImage:buffer";
}

/// The field part of an `archetype:field` identifier (Rerun prefixes the archetype itself).
fn field(identifier: &'static str) -> &'static str {
    identifier.rsplit(':').next().unwrap_or(identifier)
}

fn json<T: serde::Serialize>(value: &T) -> Result<ArrayRef> {
    let text = serde_json::to_string(value).map_err(|e| Error::InvalidConfig(format!("cannot encode a record: {e}")))?;
    Ok(Arc::new(StringArray::from(vec![text])))
}

fn f64s(values: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(values.to_vec()))
}

/// `inhand.Session`.
pub(super) fn session_fields(info: &SessionInfo) -> Result<DynamicArchetype> {
    Ok(DynamicArchetype::new("inhand.Session").with_component_from_data(field(fields::SESSION_JSON), json(info)?))
}

/// `inhand.DepthFrame` (beside the `DepthImage` of the same frame).
pub(super) fn frame_fields(step: usize, frame: &DepthFrame) -> DynamicArchetype {
    let k = &frame.intrinsics;
    let t = frame.camera_in_world.translation.vector;
    let q = frame.camera_in_world.rotation.quaternion();
    DynamicArchetype::new("inhand.DepthFrame")
        .with_component_from_data(field(fields::FRAME_STEP), Arc::new(UInt64Array::from(vec![step as u64])))
        .with_component_from_data(field(fields::FRAME_TIME), f64s(&[frame.timestamp]))
        .with_component_from_data(field(fields::FRAME_SIZE), Arc::new(UInt64Array::from(vec![u64::from(k.width), u64::from(k.height)])))
        .with_component_from_data(field(fields::FRAME_INTRINSICS), f64s(&[k.fx, k.fy, k.cx, k.cy, k.depth_scale]))
        .with_component_from_data(field(fields::CAMERA_IN_WORLD), f64s(&[t.x, t.y, t.z, q.i, q.j, q.k, q.w]))
}

/// `inhand.RobotState`.
pub(super) fn robot_fields(state: &RobotState) -> Result<DynamicArchetype> {
    Ok(DynamicArchetype::new("inhand.RobotState").with_component_from_data(field(fields::ROBOT_STATE_JSON), json(state)?))
}

/// `inhand.Step`.
pub(super) fn step_fields(record: &StepRecord) -> Result<DynamicArchetype> {
    Ok(DynamicArchetype::new("inhand.Step").with_component_from_data(field(fields::STEP_JSON), json(record)?))
}

/// `inhand.Outcome`.
pub(super) fn outcome_fields(outcome: &SessionOutcome) -> Result<DynamicArchetype> {
    Ok(DynamicArchetype::new("inhand.Outcome").with_component_from_data(field(fields::OUTCOME_JSON), json(outcome)?))
}
