//! The MCAP archive of a session (issue 6, "MCAP"): ROS 2 profile, CDR messages with `ros2msg`
//! schemas, written in place and chunked so that a killed process leaves a readable prefix.
//!
//! Layout (log time = publish time = the session clock in nanoseconds):
//!
//! | topic | schema | per |
//! |---|---|---|
//! | `/camera/depth/image_raw` | `sensor_msgs/msg/Image` (16UC1, mm) | depth frame |
//! | `/camera/depth/camera_info` | `sensor_msgs/msg/CameraInfo` | depth frame |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | depth frame (camera), robot state (fingertip, pusher), object model (object estimate) |
//! | `/tf_static` | `tf2_msgs/msg/TFMessage` | once: world → `yumi_base_link` (identity: world is the robot base) |
//! | `/joint_states` | `sensor_msgs/msg/JointState` | robot state (14 joints + 2 finger joints) |
//! | `/inhand/frame` | `inhand_msgs/msg/FrameStamp` | depth frame: its cycle and exact f64 timestamp |
//! | `/inhand/step` | `inhand_msgs/msg/Step` | cycle |
//! | `/inhand/outcome` | `inhand_msgs/msg/SessionOutcome` | once, at finish |
//!
//! Every channel is CDR with a `ros2msg` schema, as the ROS 2 profile requires; the `inhand_msgs`
//! definitions are `ros2/inhand_msgs/msg/*.msg` ([`super::inhand_msgs`]). Recordings of schema
//! version 1 had JSON on the `/inhand/*` topics; [`super::read_recording`] reads both.
//!
//! Metadata `"session"`: `schema_version` ([`SCHEMA_VERSION`]), `clock` (what the log times
//! count, [`SIMULATED_CLOCK`]), the [`SessionInfo`] fields as strings, and all of them as JSON
//! under `session_info_json`.
//!
//! Chunking: an event's messages never straddle a chunk. The chunk is closed and the file flushed
//! after every depth frame, every step and at finish, and after any event that brings the open
//! chunk past [`CHUNK_TARGET_BYTES`]. Chunks are zstd-compressed.

use super::ros2::{CameraInfo, DepthImage, Header, JointState, Ros2Message, TfMessage, Time, TransformStamped};
use super::{PoseRecord, Recorder, RobotState, SessionInfo, SessionOutcome, StepRecord};
use crate::cloud::PointCloud;
use crate::geometry::Pose;
use crate::perception::DepthFrame;
use crate::{Error, Result};
use mcap::records::{MessageHeader, Metadata};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The open chunk is closed once an event brings it past this many (uncompressed) bytes.
pub const CHUNK_TARGET_BYTES: usize = 1 << 20;

/// Topics of the archive.
pub mod topics {
    /// Depth images.
    pub const DEPTH_IMAGE: &str = "/camera/depth/image_raw";
    /// Depth camera intrinsics.
    pub const CAMERA_INFO: &str = "/camera/depth/camera_info";
    /// Joint states.
    pub const JOINT_STATES: &str = "/joint_states";
    /// Moving frames.
    pub const TF: &str = "/tf";
    /// Static frames.
    pub const TF_STATIC: &str = "/tf_static";
    /// The cycle and exact timestamp of each depth frame.
    pub const FRAME: &str = "/inhand/frame";
    /// The loop's decisions, one per cycle.
    pub const STEP: &str = "/inhand/step";
    /// How the session ended.
    pub const OUTCOME: &str = "/inhand/outcome";
}

/// Frame ids of `/tf`.
pub mod frames {
    /// The world = robot base frame.
    pub const WORLD: &str = "world";
    /// The depth camera's optical frame.
    pub const CAMERA: &str = "camera_depth_optical_frame";
    /// The grasping fingertip frame F.
    pub const FINGERTIP: &str = "fingertip";
    /// The pusher's contact frame P.
    pub const PUSHER: &str = "pusher";
    /// The estimated object frame.
    pub const OBJECT_ESTIMATE: &str = "object_estimate";
    /// The root link of the YuMi URDF.
    pub const ROBOT_BASE: &str = "yumi_base_link";
}

/// Names of the finger joints appended to the arm joints on `/joint_states` (YuMi URDF).
pub const FINGER_JOINT_NAMES: [&str; 2] = ["gripper_l_joint", "gripper_r_joint"];

/// The layout of the archive this recorder writes: 2 = every channel CDR (1 = `/inhand/*` JSON).
pub const SCHEMA_VERSION: u32 = 2;

/// The `clock` metadata of a simulated session: log times and stamps are the session clock,
/// nanoseconds since the session started (a real robot's would be the wall clock, nanoseconds
/// since the Unix epoch, as ROS 2 stamps them).
pub const SIMULATED_CLOCK: &str = "session: nanoseconds since the start of a simulated session";

/// Name of the metadata record describing the session.
pub const SESSION_METADATA: &str = "session";

/// Metres per depth unit of the recorded images (16UC1 = millimetres).
pub const RECORDED_DEPTH_SCALE: f64 = 0.001;

/// The `/inhand/frame` message: which cycle a depth frame belongs to, and its exact timestamp.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
pub(crate) struct FrameStamp {
    pub(crate) step: usize,
    pub(crate) timestamp: f64,
}

/// The session clock in nanoseconds (MCAP log time and ROS stamp).
pub(crate) fn nanoseconds(time_s: f64) -> Result<u64> {
    if !(time_s.is_finite() && (0.0..=i32::MAX as f64).contains(&time_s)) {
        return Err(Error::InvalidConfig(format!("session time {time_s} s cannot be recorded (not in 0..2^31 s)")));
    }
    Ok((time_s * 1e9).round() as u64)
}

#[derive(Debug, Clone, Copy)]
struct Channels {
    depth_image: u16,
    camera_info: u16,
    joint_states: u16,
    tf: u16,
    frame: u16,
    step: u16,
    outcome: u16,
}

/// Writes a session to an `.mcap` file, in place (see the module documentation for the layout).
pub struct McapRecorder {
    path: PathBuf,
    /// None once finished (or failed beyond repair).
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: Option<Channels>,
    joint_names: Vec<String>,
    open_chunk_bytes: usize,
    last_log_time: u64,
}

impl std::fmt::Debug for McapRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "McapRecorder({}, open: {})", self.path.display(), self.writer.is_some())
    }
}

impl McapRecorder {
    /// Creates (truncates) `path` and writes the MCAP header (profile `ros2`).
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let file = File::create(&path).map_err(|e| Error::io(&path, e))?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("inhand/", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            // Chunks are closed by the recorder, at event boundaries.
            .chunk_size(None);
        let writer = options.create(BufWriter::new(file)).map_err(|e| Error::file(&path, format!("cannot start MCAP: {e}")))?;
        Ok(Self { path, writer: Some(writer), channels: None, joint_names: Vec::new(), open_chunk_bytes: 0, last_log_time: 0 })
    }

    fn mcap_error(&self, what: &str, e: mcap::McapError) -> Error {
        match e {
            mcap::McapError::Io(source) => Error::io(&self.path, source),
            other => Error::file(&self.path, format!("{what}: {other}")),
        }
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>> {
        let path = &self.path;
        self.writer.as_mut().ok_or_else(|| Error::file(path, "the MCAP recording is already finished"))
    }

    fn channels(&self) -> Result<Channels> {
        self.channels.ok_or_else(|| Error::file(&self.path, "MCAP recorder used before start"))
    }

    /// Writes one message at `log_time` (nanoseconds of the session clock).
    fn write(&mut self, channel_id: u16, log_time: u64, data: &[u8]) -> Result<()> {
        let header = MessageHeader { channel_id, sequence: 0, log_time, publish_time: log_time };
        let result = self.writer()?.write_to_known_channel(&header, data);
        result.map_err(|e| self.mcap_error("cannot write message", e))?;
        self.open_chunk_bytes += data.len();
        self.last_log_time = self.last_log_time.max(log_time);
        Ok(())
    }

    fn write_message(&mut self, channel_id: u16, log_time: u64, message: &impl Ros2Message) -> Result<()> {
        self.write(channel_id, log_time, &message.to_cdr())
    }

    /// Closes the open chunk and flushes the file, so that everything so far survives a kill.
    fn close_chunk(&mut self) -> Result<()> {
        let result = self.writer()?.flush();
        result.map_err(|e| self.mcap_error("cannot close chunk", e))?;
        self.open_chunk_bytes = 0;
        Ok(())
    }

    fn close_chunk_if_large(&mut self) -> Result<()> {
        if self.open_chunk_bytes > CHUNK_TARGET_BYTES { self.close_chunk() } else { Ok(()) }
    }

    fn tf(&mut self, log_time: u64, children: &[(&str, PoseRecord)]) -> Result<()> {
        let stamp = Time::from_nanoseconds(log_time);
        let transforms = children
            .iter()
            .map(|(child, pose)| TransformStamped {
                header: Header { stamp, frame_id: frames::WORLD.into() },
                child_frame_id: (*child).into(),
                translation: pose.translation,
                rotation_xyzw: pose.rotation_xyzw,
            })
            .collect();
        let tf = self.channels()?.tf;
        self.write_message(tf, log_time, &TfMessage { transforms })
    }

    fn add_channel(&mut self, topic: &str, schema: (&str, &str, &[u8]), message_encoding: &str) -> Result<u16> {
        let (name, encoding, data) = schema;
        let writer = self.writer()?;
        let ids = writer
            .add_schema(name, encoding, data)
            .and_then(|schema_id| writer.add_channel(schema_id, topic, message_encoding, &BTreeMap::new()));
        ids.map_err(|e| self.mcap_error("cannot add channel", e))
    }

    fn add_cdr_channel<M: Ros2Message>(&mut self, topic: &str) -> Result<u16> {
        self.add_channel(topic, (M::SCHEMA_NAME, "ros2msg", M::schema_text().as_bytes()), "cdr")
    }

    fn session_metadata(&self, info: &SessionInfo) -> Result<Metadata> {
        let json = serde_json::to_string(info).map_err(|e| Error::file(&self.path, format!("cannot encode session: {e}")))?;
        let entries = [
            ("schema_version", SCHEMA_VERSION.to_string()),
            ("clock", SIMULATED_CLOCK.to_string()),
            ("scenario_name", info.scenario_name.clone()),
            ("scenario_toml", info.scenario_toml.clone()),
            ("seed", info.seed.to_string()),
            ("version", info.version.clone()),
            ("open_loop", info.open_loop.to_string()),
            ("max_pushes", info.max_pushes.to_string()),
            ("grasping_arm", info.grasping_arm.clone()),
            ("joint_names", info.joint_names.join(",")),
            ("session_info_json", json),
        ];
        let metadata = entries.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        Ok(Metadata { name: SESSION_METADATA.into(), metadata })
    }
}

impl Recorder for McapRecorder {
    fn start(&mut self, info: &SessionInfo) -> Result<()> {
        if self.channels.is_some() {
            return Err(Error::file(&self.path, "MCAP recorder started twice"));
        }
        let metadata = self.session_metadata(info)?;
        let result = self.writer()?.write_metadata(&metadata);
        result.map_err(|e| self.mcap_error("cannot write metadata", e))?;
        let channels = Channels {
            depth_image: self.add_cdr_channel::<DepthImage>(topics::DEPTH_IMAGE)?,
            camera_info: self.add_cdr_channel::<CameraInfo>(topics::CAMERA_INFO)?,
            joint_states: self.add_cdr_channel::<JointState>(topics::JOINT_STATES)?,
            tf: self.add_cdr_channel::<TfMessage>(topics::TF)?,
            frame: self.add_cdr_channel::<FrameStamp>(topics::FRAME)?,
            step: self.add_cdr_channel::<StepRecord>(topics::STEP)?,
            outcome: self.add_cdr_channel::<SessionOutcome>(topics::OUTCOME)?,
        };
        self.channels = Some(channels);
        self.joint_names = info.joint_names.clone();
        let tf_static = self.add_cdr_channel::<TfMessage>(topics::TF_STATIC)?;
        let identity = TransformStamped {
            header: Header { stamp: Time::from_nanoseconds(0), frame_id: frames::WORLD.into() },
            child_frame_id: frames::ROBOT_BASE.into(),
            translation: [0.0; 3],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        };
        self.write_message(tf_static, 0, &TfMessage { transforms: vec![identity] })?;
        self.close_chunk()
    }

    fn robot_state(&mut self, state: &RobotState) -> Result<()> {
        let channels = self.channels()?;
        let arm_joints = self.joint_names.len();
        if state.joint_positions.len() != arm_joints || state.joint_velocities.len() != arm_joints {
            return Err(Error::InvalidConfig(format!(
                "robot state has {} positions and {} velocities for {arm_joints} joint names",
                state.joint_positions.len(),
                state.joint_velocities.len()
            )));
        }
        let log_time = nanoseconds(state.time)?;
        let name = self.joint_names.iter().cloned().chain(FINGER_JOINT_NAMES.map(String::from)).collect();
        let joints = JointState {
            header: Header { stamp: Time::from_nanoseconds(log_time), frame_id: String::new() },
            name,
            position: state.joint_positions.iter().chain(&state.finger_positions).copied().collect(),
            // The finger velocities are not measured: recorded as 0.
            velocity: state.joint_velocities.iter().copied().chain([0.0, 0.0]).collect(),
            effort: Vec::new(),
        };
        self.write_message(channels.joint_states, log_time, &joints)?;
        self.tf(log_time, &[(frames::FINGERTIP, state.fingertip_in_world), (frames::PUSHER, state.pusher_in_world)])?;
        self.close_chunk_if_large()
    }

    fn depth_frame(&mut self, step: usize, frame: &DepthFrame) -> Result<()> {
        let channels = self.channels()?;
        let intrinsics = frame.intrinsics;
        if intrinsics.depth_scale != RECORDED_DEPTH_SCALE {
            return Err(Error::InvalidConfig(format!(
                "depth frames are recorded in millimetres (depth_scale {RECORDED_DEPTH_SCALE}), this one has depth_scale {}",
                intrinsics.depth_scale
            )));
        }
        let expected = intrinsics.width as usize * intrinsics.height as usize;
        if frame.depth.len() != expected {
            return Err(Error::InvalidConfig(format!("depth frame has {} values for {expected} pixels", frame.depth.len())));
        }
        let log_time = nanoseconds(frame.timestamp)?;
        let stamp = Time::from_nanoseconds(log_time);
        let header = Header { stamp, frame_id: frames::CAMERA.into() };
        let (fx, fy, cx, cy) = (intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy);
        let info = CameraInfo {
            header: header.clone(),
            height: intrinsics.height,
            width: intrinsics.width,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        };
        let image = DepthImage {
            header,
            height: intrinsics.height,
            width: intrinsics.width,
            encoding: "16UC1".into(),
            is_bigendian: 0,
            step: 2 * intrinsics.width,
            depth: frame.depth.clone(),
        };
        self.write_message(channels.frame, log_time, &FrameStamp { step, timestamp: frame.timestamp })?;
        self.tf(log_time, &[(frames::CAMERA, PoseRecord::from(&frame.camera_in_world))])?;
        self.write_message(channels.camera_info, log_time, &info)?;
        self.write_message(channels.depth_image, log_time, &image)?;
        self.close_chunk()
    }

    fn object_model(&mut self, _step: usize, time: f64, _model_object: &PointCloud, object_in_world: &Pose) -> Result<()> {
        self.channels()?;
        self.tf(nanoseconds(time)?, &[(frames::OBJECT_ESTIMATE, PoseRecord::from(object_in_world))])?;
        self.close_chunk_if_large()
    }

    fn step(&mut self, record: &StepRecord) -> Result<()> {
        let channels = self.channels()?;
        self.write_message(channels.step, nanoseconds(record.time)?, record)?;
        self.close_chunk()
    }

    /// Writes the outcome (when started), then the summary and footer. Later calls are no-ops.
    fn finish(&mut self, outcome: &SessionOutcome) -> Result<()> {
        if self.writer.is_none() {
            return Ok(());
        }
        let outcome_written = match self.channels {
            // Stamped with the last message's time: the outcome does not hold the session clock.
            Some(channels) => self.write_message(channels.outcome, self.last_log_time, outcome),
            None => Ok(()),
        };
        let finished = self.writer.as_mut().map(|w| w.finish());
        let writer = self.writer.take();
        let finished = match finished {
            Some(Err(e)) => Err(self.mcap_error("cannot finish MCAP", e)),
            _ => Ok(()),
        };
        // Flush the buffered summary to the file (the mcap writer flushes it only on drop).
        let flushed = writer.map(|w| w.into_inner().into_inner().map(drop).map_err(|e| Error::io(&self.path, e.into_error())));
        outcome_written?;
        finished?;
        flushed.unwrap_or(Ok(()))
    }
}
