//! Replay: the recorded frames and joint states of a session go through perception and planning
//! again (no action is taken), and the re-derived grasp estimates and plans are compared with
//! the recorded ones. The decisions the loop made from the robot's reports (which pushes were
//! executed, which push points were avoided) are taken from the recording.

use super::decide;
use super::estimator::{GraspEstimator, Observation};
use super::robot_bodies::robot_view_at;
use super::task::Task;
use super::planning::LoopPlanning;
use super::{PlanningModel, SessionConfig};
use crate::control::{DualArmModel, JointVector};
use crate::geometry::wrap_angle;
use crate::record::{PlaneChange, Recorder, Recording, RobotState, StepRecord};
use crate::scenario::Scenario;
use crate::{Error, Result};
use nalgebra::Point3;
use serde::Serialize;
use std::path::Path;

/// The re-derived estimate and plan of one recorded cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayedStep {
    /// The recorded cycle.
    pub step: usize,
    /// Re-derived contact p (task plane), metres.
    pub contact: [f64; 2],
    /// Re-derived α, radians.
    pub angle: f64,
    /// Pushes of the re-derived plan (0 when the cycle did not plan).
    pub pushes_planned: usize,
    /// Distance of the re-derived contact from the recorded one, metres.
    pub contact_diff_m: f64,
    /// |wrap(α − recorded α)|, radians.
    pub angle_diff_rad: f64,
    /// Whether the re-derived plan has as many pushes as the recorded one.
    pub plan_matches: bool,
}

/// What a replay found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// The recording ends early (read up to its last complete chunk).
    pub truncated: bool,
    /// Why, when truncated.
    pub warning: Option<String>,
    /// One entry per cycle that estimated the grasp.
    pub steps: Vec<ReplayedStep>,
    /// The largest contact difference, metres.
    pub max_contact_diff_m: f64,
    /// The largest angle difference, radians.
    pub max_angle_diff_rad: f64,
}

/// Replays `recording`, feeding the re-derived session to `recorder` (e.g. a new `.rrd`).
pub fn replay(recording: &Recording, recorder: &mut dyn Recorder) -> Result<ReplayReport> {
    let info = &recording.session;
    let scenario = Scenario::parse(&info.scenario_toml, Path::new(&info.scenario_path))?;
    let task = Task::from_scenario(&scenario)?;
    let model_cloud = match scenario.perception.plan_on {
        super::PlanOn::Model => PlanningModel::Known(std::sync::Arc::new(scenario.object.cloud()?)),
        super::PlanOn::Perceived => PlanningModel::Perceived,
    };
    let config = SessionConfig { perception: scenario.perception.clone(), planning_model: model_cloud, ..SessionConfig::default() };
    let robot = &scenario.robot;
    let model = DualArmModel::yumi();
    let mut estimator = GraspEstimator::for_session(&config, task.plane)?;
    let mut planning = LoopPlanning::new(&config, &task.planner);
    recorder.start(info)?;
    let mut expected = task.initial_object_in_fingertip;
    let mut guesses = vec![expected];
    let mut held_after_look = None;
    let mut continuation = None;
    let mut steps = Vec::new();
    for record in &recording.steps {
        for frame in recording.frames.iter().filter(|f| f.step == record.step) {
            let state = state_at(&recording.robot_states, frame.frame.timestamp)
                .ok_or_else(|| Error::InvalidConfig(format!("no joint state before the frame of step {}", record.step)))?;
            recorder.robot_state(state)?;
            recorder.depth_frame(record.step, &frame.frame)?;
            let (joints, fingers) = joints_of(state)?;
            let view = robot_view_at(&model, robot, state, frame.frame.timestamp)?;
            let observation = match &held_after_look {
                Some(held) => estimator.observe_held(&frame.frame, &view, held)?,
                None => estimator.observe(&frame.frame, &view, &expected, &guesses)?,
            };
            let Observation::Estimated(estimate) = observation else {
                continue;
            };
            held_after_look = None;
            planning.observed(&mut estimator)?;
            if let Some(cloud) = estimator.model_cloud() {
                recorder.object_model(record.step, record.time, &cloud, &estimate.object_in_world)?;
            }
            let object_in_fingertip = estimate.grasp.object_in_fingertip;
            let mut replayed = compare(record, &estimate.grasp.grasp);
            if record.decision.starts_with(decide::LOOK_DECISION) {
                held_after_look = Some(estimate.grasp);
            }
            if let Some(recorded_plan) = &record.plan {
                let avoid: Vec<Point3<f64>> = record.avoided.iter().map(|p| Point3::from(*p)).collect();
                let arms = decide::ArmState { model: &model, robot, joints, fingers, avoid: &avoid };
                let tolerance = decide::stop_tolerance(&config, &task, &estimate.grasp);
                let replanned = match decide::replan(&task, planning.planner()?, &object_in_fingertip, tolerance, &arms, continuation.as_ref())? {
                    Ok(plan) => Some(plan),
                    Err(refused) if record.decision.starts_with(decide::PROGRESS_DECISION) => refused.progress,
                    Err(_) => None,
                };
                if let Some(plan) = replanned {
                    replayed.pushes_planned = plan.pushes.len();
                    replayed.plan_matches = plan.pushes.len() == recorded_plan.pushes.len();
                    if let Some(executed) = record.push.as_ref().filter(|p| p.executed && !plan.pushes.is_empty()) {
                        // The next view is registered from the motion the loop executed, as
                        // recorded: a re-derived plan whose first push differs (a near tie of
                        // the planner's, broken otherwise by rounding) would change the guess.
                        let planes = PlaneChange { from: &task.plane, to: &plan.plane };
                        let motion = executed.push.motion_in(planes).ok_or_else(|| {
                            Error::InvalidConfig(format!("the push of step {} has neither a rotation nor a translation", record.step))
                        })?;
                        (expected, guesses) = decide::guesses_after_motion(&config, &object_in_fingertip, &plan.plane, motion);
                        // The open loop plans anew each time (it has no new estimate to anchor on).
                        continuation = if info.open_loop { None } else { decide::continuation_after(&config, &plan) };
                    }
                }
            }
            steps.push(replayed);
        }
        recorder.step(record)?;
    }
    if let Some(outcome) = &recording.outcome {
        recorder.finish(outcome)?;
    }
    let max = |f: fn(&ReplayedStep) -> f64| steps.iter().map(f).fold(0.0, f64::max);
    Ok(ReplayReport {
        truncated: recording.truncated,
        warning: recording.warning.clone(),
        max_contact_diff_m: max(|s| s.contact_diff_m),
        max_angle_diff_rad: max(|s| s.angle_diff_rad),
        steps,
    })
}

/// The re-derived grasp against the recorded estimate of the same cycle.
fn compare(record: &StepRecord, grasp: &crate::geometry::PlanarGrasp) -> ReplayedStep {
    let (contact_diff_m, angle_diff_rad) = match &record.estimate {
        Some(recorded) => {
            let d = nalgebra::Vector2::from(recorded.grasp.contact) - grasp.contact;
            (d.norm(), wrap_angle(recorded.grasp.angle - grasp.angle).abs())
        }
        None => (f64::INFINITY, f64::INFINITY),
    };
    ReplayedStep {
        step: record.step,
        contact: [grasp.contact.x, grasp.contact.y],
        angle: grasp.angle,
        pushes_planned: 0,
        contact_diff_m,
        angle_diff_rad,
        plan_matches: record.plan.is_none(),
    }
}

/// The last robot state at or before `time` (the arms are still while the camera looks).
fn state_at(states: &[RobotState], time: f64) -> Option<&RobotState> {
    states.iter().filter(|s| s.time <= time + 1e-9).next_back()
}

fn joints_of(state: &RobotState) -> Result<(JointVector, [f64; 2])> {
    if state.joint_positions.len() != 14 {
        return Err(Error::InvalidConfig(format!("a joint state has {} positions, the YuMi 14", state.joint_positions.len())));
    }
    Ok((JointVector::from_column_slice(&state.joint_positions), state.finger_positions))
}
