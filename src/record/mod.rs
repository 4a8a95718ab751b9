//! Recording a session: every step streamed to Rerun (`.rrd`) for looking, and the raw data to
//! MCAP (`.mcap`) for replaying through perception and planning again.
//!
//! The session calls one [`Recorder`] (usually a [`Recorders`] fan-out of both files); every
//! recorder gets the same events, in time order:
//!
//! 1. [`Recorder::start`] once, with the scenario and parameters ([`SessionInfo`]);
//! 2. [`Recorder::robot_state`] whenever the arms move (joint positions, finger openings, and
//!    the fingertip and pusher poses the session derived from them by forward kinematics);
//! 3. [`Recorder::depth_frame`] for every frame observed, raw as the camera gave it;
//! 4. [`Recorder::object_model`] after every fusion (the model in the object frame, and where the
//!    estimate puts the object in the world);
//! 5. [`Recorder::step`] once per cycle of the loop, with its decisions ([`StepRecord`]);
//! 6. [`Recorder::finish`] once, on every exit path, with the outcome ([`SessionOutcome`]); after
//!    it the file is complete.

mod cdr;
mod events;
mod inhand_msgs;
mod last_decision;
mod mcap_reader;
mod mcap_scan;
mod mcap_writer;
mod plan_rrd;
mod rerun_layout;
mod rerun_recorder;
mod rerun_robot;
mod rerun_scene;
mod ros2;
mod rrd_decode;
mod rrd_info;
mod rrd_reader;
mod rrd_replay_fields;

pub use events::{
    EstimateCalibration, EstimateRecord, GraspRecord, IcpRecord, PlaneChange, PlanRecord, PlannedPush, PoseRecord, PushRecord, RobotState,
    SessionInfo, SessionOutcome, StepRecord, Verdict,
};
pub use mcap_reader::{read_recording, recording_info, ObjectEstimate, RecordedFrame, Recording, RecordingInfo, TopicInfo};
pub use rerun_recorder::{RerunRecorder, RerunSink, RERUN_APPLICATION_ID};
pub use rrd_info::{rrd_info, RrdEntity, RrdInfo};
pub use rrd_reader::read_rrd_recording;
pub use mcap_writer::{
    frames, topics, McapRecorder, CHUNK_TARGET_BYTES, FINGER_JOINT_NAMES, RECORDED_DEPTH_SCALE, SCHEMA_VERSION, SESSION_METADATA,
    SIMULATED_CLOCK,
};
pub use last_decision::LastDecision;
pub use plan_rrd::write_plan_rrd;

use crate::cloud::PointCloud;
use crate::geometry::Pose;
use crate::perception::DepthFrame;
use crate::Result;

/// A sink for a session's events (see the module documentation for their order). Every event
/// but the step is ignored unless a recorder implements it (an observer of the decisions, such
/// as a progress display, needs only those).
pub trait Recorder {
    /// The session starts.
    fn start(&mut self, _info: &SessionInfo) -> Result<()> {
        Ok(())
    }
    /// The arms' state at `state.time`.
    fn robot_state(&mut self, _state: &RobotState) -> Result<()> {
        Ok(())
    }
    /// A depth frame observed during cycle `step` (raw, before any filtering).
    fn depth_frame(&mut self, _step: usize, _frame: &DepthFrame) -> Result<()> {
        Ok(())
    }
    /// The fused object model (object frame) after cycle `step`'s observation, and the
    /// estimated object pose in the world at `time`.
    fn object_model(&mut self, _step: usize, _time: f64, _model_object: &PointCloud, _object_in_world: &Pose) -> Result<()> {
        Ok(())
    }
    /// The decisions of one cycle.
    fn step(&mut self, record: &StepRecord) -> Result<()>;
    /// The session ended (also after an error); flush and close.
    fn finish(&mut self, _outcome: &SessionOutcome) -> Result<()> {
        Ok(())
    }
}

/// Several recorders fed the same events (the `.rrd` and the `.mcap` of one session).
#[derive(Default)]
pub struct Recorders {
    sinks: Vec<Box<dyn Recorder>>,
}

impl std::fmt::Debug for Recorders {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Recorders({})", self.sinks.len())
    }
}

impl Recorders {
    /// No recorder: events are dropped.
    pub fn none() -> Self {
        Self::default()
    }

    /// Adds a recorder.
    pub fn push(&mut self, recorder: Box<dyn Recorder>) {
        self.sinks.push(recorder);
    }

    fn each(&mut self, mut event: impl FnMut(&mut dyn Recorder) -> Result<()>) -> Result<()> {
        let mut first_error = None;
        for sink in &mut self.sinks {
            if let Err(e) = event(sink.as_mut()) {
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }
}

impl Recorder for Recorders {
    fn start(&mut self, info: &SessionInfo) -> Result<()> {
        self.each(|r| r.start(info))
    }
    fn robot_state(&mut self, state: &RobotState) -> Result<()> {
        self.each(|r| r.robot_state(state))
    }
    fn depth_frame(&mut self, step: usize, frame: &DepthFrame) -> Result<()> {
        self.each(|r| r.depth_frame(step, frame))
    }
    fn object_model(&mut self, step: usize, time: f64, model_object: &PointCloud, object_in_world: &Pose) -> Result<()> {
        self.each(|r| r.object_model(step, time, model_object, object_in_world))
    }
    fn step(&mut self, record: &StepRecord) -> Result<()> {
        self.each(|r| r.step(record))
    }
    /// Finishes every recorder, even when an earlier one fails.
    fn finish(&mut self, outcome: &SessionOutcome) -> Result<()> {
        self.each(|r| r.finish(outcome))
    }
}
