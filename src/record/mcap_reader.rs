//! Reading a session's MCAP archive back (for `inhand replay` and `inhand info`), also when it
//! was cut off by a killed process: everything up to the last complete chunk is read and the
//! recording is marked `truncated`, with a warning saying where it ends.

use super::mcap_scan::{scan, ScanItem};
use super::mcap_writer::{frames, topics, FrameStamp, FINGER_JOINT_NAMES, RECORDED_DEPTH_SCALE, SESSION_METADATA};
use super::ros2::{CameraInfo, DepthImage, JointState, Ros2Message, TfMessage, TransformStamped};
use super::{PoseRecord, RobotState, SessionInfo, SessionOutcome, StepRecord};
use crate::geometry::Pose;
use crate::perception::{CameraIntrinsics, DepthFrame};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A depth frame and the cycle it was observed in.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedFrame {
    /// The cycle (`StepRecord::step`).
    pub step: usize,
    /// The frame as the camera gave it.
    pub frame: DepthFrame,
}

/// Where the estimate put the object after a fusion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectEstimate {
    /// Session clock, seconds (to the nanosecond of the stamp).
    pub time: f64,
    /// The estimated object frame in the world.
    pub object_in_world: Pose,
}

/// Everything a session's MCAP archive holds, in recording order.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The session's parameters.
    pub session: SessionInfo,
    /// Every depth frame (exact timestamps, intrinsics from CameraInfo, camera pose from `/tf`).
    pub frames: Vec<RecordedFrame>,
    /// Every robot state (joint states and the fingertip and pusher frames of `/tf`; times to
    /// the nanosecond of the stamps).
    pub robot_states: Vec<RobotState>,
    /// Every object estimate of `/tf`.
    pub object_estimates: Vec<ObjectEstimate>,
    /// Every cycle's record.
    pub steps: Vec<StepRecord>,
    /// How the session ended (None when cut off before the end).
    pub outcome: Option<SessionOutcome>,
    /// The file ends early (killed process): read up to its last complete chunk.
    pub truncated: bool,
    /// Why, for the user (None for a complete file).
    pub warning: Option<String>,
}

/// One topic of a recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopicInfo {
    /// The topic.
    pub topic: String,
    /// Its schema name (`sensor_msgs/msg/Image`, ...).
    pub schema_name: String,
    /// `ros2msg`, `jsonschema`, ...
    pub schema_encoding: String,
    /// `cdr`, `json`, ...
    pub message_encoding: String,
    /// Messages read.
    pub message_count: u64,
}

/// What `inhand info FILE.mcap` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingInfo {
    /// The header's profile (`ros2`).
    pub profile: String,
    /// The writing library.
    pub library: String,
    /// Topics in order of first message.
    pub topics: Vec<TopicInfo>,
    /// Messages in all.
    pub message_count: u64,
    /// Complete chunks read.
    pub chunk_count: usize,
    /// Log time of the first message, seconds (None without messages).
    pub start_time_s: Option<f64>,
    /// Log time of the last message, seconds.
    pub end_time_s: Option<f64>,
    /// Metadata records: name → keys.
    pub metadata: BTreeMap<String, Vec<String>>,
    /// The file ends early.
    pub truncated: bool,
    /// Why.
    pub warning: Option<String>,
}

/// Lists what the MCAP file at `path` holds (tolerates a cut-off file, as [`read_recording`]).
pub fn recording_info(path: impl AsRef<Path>) -> Result<RecordingInfo> {
    let mut topics: Vec<TopicInfo> = Vec::new();
    let mut metadata = BTreeMap::new();
    let mut span: Option<(u64, u64)> = None;
    let outcome = scan(path.as_ref(), &mut |item| {
        match item {
            ScanItem::Metadata(m) => {
                metadata.insert(m.name.clone(), m.metadata.keys().cloned().collect());
            }
            ScanItem::Message { channel, log_time, .. } => {
                span = Some(span.map_or((log_time, log_time), |(a, b)| (a.min(log_time), b.max(log_time))));
                match topics.iter_mut().find(|t| t.topic == channel.topic && t.schema_name == channel.schema_name) {
                    Some(topic) => topic.message_count += 1,
                    None => topics.push(TopicInfo {
                        topic: channel.topic.clone(),
                        schema_name: channel.schema_name.clone(),
                        schema_encoding: channel.schema_encoding.clone(),
                        message_encoding: channel.message_encoding.clone(),
                        message_count: 1,
                    }),
                }
            }
        }
        Ok(())
    })?;
    Ok(RecordingInfo {
        profile: outcome.profile,
        library: outcome.library,
        message_count: topics.iter().map(|t| t.message_count).sum(),
        topics,
        chunk_count: outcome.complete_chunks,
        start_time_s: span.map(|(a, _)| a as f64 / 1e9),
        end_time_s: span.map(|(_, b)| b as f64 / 1e9),
        metadata,
        truncated: outcome.cut_off.is_some(),
        warning: outcome.cut_off,
    })
}

/// Robot states whose `/tf` poses are still to come.
#[derive(Debug)]
struct PartialRobotState {
    stamp_ns: u64,
    state: RobotState,
    fingertip: Option<PoseRecord>,
    pusher: Option<PoseRecord>,
}

/// Assembles the events from the messages, in file order.
#[derive(Debug, Default)]
struct Assembler {
    session: Option<SessionInfo>,
    frame_stamp: Option<(u64, FrameStamp)>,
    camera: Option<(u64, Pose)>,
    camera_info: Option<(u64, CameraInfo)>,
    frames: Vec<RecordedFrame>,
    robot_states: Vec<PartialRobotState>,
    object_estimates: Vec<ObjectEstimate>,
    steps: Vec<StepRecord>,
    outcome: Option<SessionOutcome>,
}

fn seconds(ns: u64) -> f64 {
    ns as f64 / 1e9
}

fn stamp_of(t: &TransformStamped) -> std::result::Result<u64, String> {
    t.header.stamp.nanoseconds().ok_or_else(|| format!("transform to {} has a malformed stamp", t.child_frame_id))
}

fn intrinsics(info: &CameraInfo) -> CameraIntrinsics {
    let k = info.k;
    CameraIntrinsics {
        width: info.width,
        height: info.height,
        fx: k[0],
        fy: k[4],
        cx: k[2],
        cy: k[5],
        depth_scale: RECORDED_DEPTH_SCALE,
    }
}

/// A `/inhand/*` message: CDR `inhand_msgs` (schema version 2), or JSON (version 1).
fn session_message<T: Ros2Message + for<'de> Deserialize<'de>>(topic: &str, encoding: &str, data: &[u8]) -> std::result::Result<T, String> {
    match encoding {
        "cdr" => T::from_cdr(data).map_err(|e| format!("{topic}: {e}")),
        "json" => serde_json::from_slice(data).map_err(|e| format!("{topic}: {e}")),
        other => Err(format!("{topic} has message encoding {other:?} (expected cdr, or json in schema version 1)")),
    }
}

impl Assembler {
    fn metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) -> std::result::Result<(), String> {
        if name == SESSION_METADATA {
            let json = entries.get("session_info_json").ok_or("the session metadata has no session_info_json")?;
            self.session = Some(serde_json::from_str(json).map_err(|e| format!("session metadata: {e}"))?);
        }
        Ok(())
    }

    fn message(&mut self, topic: &str, encoding: &str, log_time: u64, data: &[u8]) -> std::result::Result<(), String> {
        match topic {
            topics::FRAME => self.frame_stamp = Some((log_time, session_message(topic, encoding, data)?)),
            topics::STEP => self.steps.push(session_message(topic, encoding, data)?),
            topics::OUTCOME => self.outcome = Some(session_message(topic, encoding, data)?),
            topics::CAMERA_INFO => {
                let info = CameraInfo::from_cdr(data)?;
                let stamp = info.header.stamp.nanoseconds().ok_or("camera info has a malformed stamp")?;
                self.camera_info = Some((stamp, info));
            }
            topics::DEPTH_IMAGE => self.depth_image(DepthImage::from_cdr(data)?)?,
            topics::JOINT_STATES => self.joint_state(JointState::from_cdr(data)?)?,
            topics::TF => self.tf(TfMessage::from_cdr(data)?)?,
            _ => {}
        }
        Ok(())
    }

    fn depth_image(&mut self, image: DepthImage) -> std::result::Result<(), String> {
        let stamp = image.header.stamp.nanoseconds().ok_or("depth image has a malformed stamp")?;
        let at = seconds(stamp);
        let Some((_, info)) = self.camera_info.as_ref().filter(|(s, _)| *s == stamp) else {
            return Err(format!("depth image at {at} s has no camera info of the same stamp"));
        };
        let Some((_, camera_in_world)) = self.camera.filter(|(s, _)| *s == stamp) else {
            return Err(format!("depth image at {at} s has no {} transform of the same stamp", frames::CAMERA));
        };
        let intrinsics = intrinsics(info);
        if (intrinsics.width, intrinsics.height) != (image.width, image.height) {
            return Err(format!("depth image at {at} s is {}x{}, its camera info {}x{}", image.width, image.height, info.width, info.height));
        }
        // The exact cycle and timestamp, when the frame stamp was recorded (always, by McapRecorder).
        let (step, timestamp) = match self.frame_stamp {
            Some((s, meta)) if s == stamp => (meta.step, meta.timestamp),
            _ => (self.steps.len(), at),
        };
        let frame = DepthFrame::new(image.depth, intrinsics, camera_in_world, timestamp).map_err(|e| e.to_string())?;
        self.frames.push(RecordedFrame { step, frame });
        Ok(())
    }

    fn joint_state(&mut self, joints: JointState) -> std::result::Result<(), String> {
        let stamp = joints.header.stamp.nanoseconds().ok_or("joint state has a malformed stamp")?;
        let session = self.session.as_ref().ok_or("joint states before the session metadata")?;
        let arm = session.joint_names.len();
        let expected: Vec<&str> = session.joint_names.iter().map(String::as_str).chain(FINGER_JOINT_NAMES).collect();
        let names: Vec<&str> = joints.name.iter().map(String::as_str).collect();
        if names != expected || joints.position.len() != arm + 2 || joints.velocity.len() != arm + 2 {
            return Err(format!("joint state at {} s does not hold the session's {} joints", seconds(stamp), arm + 2));
        }
        let state = RobotState {
            time: seconds(stamp),
            joint_positions: joints.position[..arm].to_vec(),
            joint_velocities: joints.velocity[..arm].to_vec(),
            finger_positions: [joints.position[arm], joints.position[arm + 1]],
            fingertip_in_world: PoseRecord { translation: [0.0; 3], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] },
            pusher_in_world: PoseRecord { translation: [0.0; 3], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] },
        };
        self.robot_states.push(PartialRobotState { stamp_ns: stamp, state, fingertip: None, pusher: None });
        Ok(())
    }

    fn tf(&mut self, tf: TfMessage) -> std::result::Result<(), String> {
        for t in &tf.transforms {
            let stamp = stamp_of(t)?;
            let pose = PoseRecord { translation: t.translation, rotation_xyzw: t.rotation_xyzw };
            let robot_state = self.robot_states.last_mut().filter(|s| s.stamp_ns == stamp);
            match (t.child_frame_id.as_str(), robot_state) {
                (frames::CAMERA, _) => self.camera = Some((stamp, Pose::from(&pose))),
                (frames::OBJECT_ESTIMATE, _) => {
                    self.object_estimates.push(ObjectEstimate { time: seconds(stamp), object_in_world: Pose::from(&pose) });
                }
                (frames::FINGERTIP, Some(state)) => state.fingertip = Some(pose),
                (frames::PUSHER, Some(state)) => state.pusher = Some(pose),
                _ => {}
            }
        }
        Ok(())
    }

    fn finish(self, truncated: bool, warning: Option<String>) -> std::result::Result<Recording, String> {
        let session = self.session.ok_or(format!(
            "not an inhand session: no `{SESSION_METADATA}` metadata record (replay needs it, with {}, {}, {}, {} and {})",
            topics::DEPTH_IMAGE,
            topics::CAMERA_INFO,
            topics::TF,
            topics::JOINT_STATES,
            topics::STEP
        ))?;
        let robot_states = self
            .robot_states
            .into_iter()
            .filter_map(|partial| {
                let (fingertip, pusher) = (partial.fingertip?, partial.pusher?);
                Some(RobotState { fingertip_in_world: fingertip, pusher_in_world: pusher, ..partial.state })
            })
            .collect();
        Ok(Recording {
            session,
            frames: self.frames,
            robot_states,
            object_estimates: self.object_estimates,
            steps: self.steps,
            outcome: self.outcome,
            truncated,
            warning,
        })
    }
}

/// Reads a session's MCAP archive written by [`super::McapRecorder`]. A cut-off file is read up
/// to its last complete chunk (`truncated`, with a warning); one without a complete chunk, or
/// whose content is not a session, is an [`Error::File`].
pub fn read_recording(path: impl AsRef<Path>) -> Result<Recording> {
    let path = path.as_ref();
    let mut assembler = Assembler::default();
    let outcome = scan(path, &mut |item| {
        let result = match item {
            ScanItem::Metadata(m) => assembler.metadata(&m.name, &m.metadata),
            ScanItem::Message { channel, log_time, data } => assembler.message(&channel.topic, &channel.message_encoding, log_time, data),
        };
        result.map_err(|e| Error::file(path, e))
    })?;
    assembler.finish(outcome.cut_off.is_some(), outcome.cut_off).map_err(|e| Error::file(path, e))
}
