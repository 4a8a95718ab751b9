//! The push primitive: the robot's motion sequence of section IV-B for one push.
//!
//! 1. **Approach pose**: the pusher frame P moves (relative to F) to `approach_distance` before
//!    the push point, back along the push direction u, in the push orientation.
//! 2. **Guarded approach**: P moves slowly along u and stops at the first contact, which may come
//!    earlier than the estimate from a partial cloud (or later, up to `contact_overshoot`).
//! 3. **Push**: a translation (eq. 3, grasping gripper [`GripperCommand::Loose`], then
//!    [`GripperCommand::Close`] again) or a rotation about z_F (eq. 4, the grasp stays as it is:
//!    the object pivots about the fingertip axis), from wherever the contact happened.
//! 4. **Move back**: P retreats `retreat_distance` against its push direction.
//!
//! **Pusher orientation**: the pusher's fingers are closed and point along z_F (for the default
//! grasp configuration: down); it pushes with the outer face of one finger, so P's axes in F are
//! x_P = −z_F (finger direction, towards its gripper base), z_P = u (the face normal, the push
//! direction), y_P = z_P × x_P. All motions are relative (ECTS with the configured coordination
//! a), so the grasping arm moves too when a < 1. No collision avoidance beyond this sequence.

use super::DualArm;
use super::arm::{Contact, GripperCommand};
use super::config::RobotConfig;
use super::ects::{ActiveLimit, Ects};
use super::path::RelativePath;
use super::push_command::{PushCommand, PushMotion};
use super::reach::{Reachability, check_reachable};
use super::tracking::{TrackEnd, Tracking, track};
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Translation3, Vector2, Vector3};
use serde::Deserialize;

/// Parameters of the push primitive (section IV-B). Metres, seconds, radians.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PushConfig {
    /// Distance of the approach pose before the push point along u (default 0.03 m).
    pub approach_distance: f64,
    /// Peak speed of the free moves of steps 1 and 4 (default 0.10 m/s).
    pub transfer_speed: f64,
    /// Peak angular speed of the free moves (default 1.0 rad/s).
    pub transfer_angular_speed: f64,
    /// Speed of the guarded approach (default 0.01 m/s).
    pub approach_speed: f64,
    /// How far past the expected contact the guarded approach goes before giving up
    /// (default 0.02 m).
    pub contact_overshoot: f64,
    /// A contact within this distance of the estimate counts as "at the estimate" (default 0.002 m).
    pub contact_tolerance: f64,
    /// v_t of eq. 3 (default 0.01 m/s).
    pub push_speed: f64,
    /// ϕ̇_r of eq. 4 (default 0.2 rad/s).
    pub rotation_rate: f64,
    /// Retreat distance of step 4 (default 0.05 m).
    pub retreat_distance: f64,
    /// Height above the push (along −z_F, away from the object on the fingertip's side) at
    /// which the pusher travels to and from the approach pose, so that the transfer does not
    /// sweep through the object (default 0.06 m).
    pub transfer_clearance: f64,
    /// Proportional gain on the relative pose error (default 5 1/s).
    pub feedback_gain: f64,
    /// Position tolerance of "reached" (default 0.001 m).
    pub position_tolerance: f64,
    /// Angle tolerance of "reached" (default 0.01 rad).
    pub angle_tolerance: f64,
    /// Time allowed after a step's nominal duration before it times out (default 2 s).
    pub timeout_margin: f64,
}

impl Default for PushConfig {
    fn default() -> Self {
        Self {
            approach_distance: 0.03,
            transfer_speed: 0.10,
            transfer_angular_speed: 1.0,
            approach_speed: 0.01,
            contact_overshoot: 0.02,
            contact_tolerance: 0.002,
            push_speed: 0.01,
            rotation_rate: 0.2,
            retreat_distance: 0.05,
            transfer_clearance: 0.06,
            feedback_gain: 5.0,
            position_tolerance: 0.001,
            angle_tolerance: 0.01,
            timeout_margin: 2.0,
        }
    }
}

impl PushConfig {
    /// Checks that every value is finite and positive (distances may be zero).
    pub fn validate(&self) -> Result<()> {
        let positive = [
            self.transfer_speed,
            self.transfer_angular_speed,
            self.approach_speed,
            self.push_speed,
            self.rotation_rate,
            self.feedback_gain,
            self.position_tolerance,
            self.angle_tolerance,
        ];
        let non_negative = [
            self.approach_distance,
            self.contact_overshoot,
            self.contact_tolerance,
            self.retreat_distance,
            self.transfer_clearance,
            self.timeout_margin,
        ];
        if positive.iter().all(|v| v.is_finite() && *v > 0.0) && non_negative.iter().all(|v| v.is_finite() && *v >= 0.0)
        {
            Ok(())
        } else {
            Err(Error::InvalidConfig(format!(
                "robot.push: speeds, gains and tolerances must be positive, distances non-negative; got {self:?}"
            )))
        }
    }
}

/// The four steps of IV-B.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PushStep {
    /// 1) Move to the approach pose.
    Approach,
    /// 2) Approach the contact point slowly, stop at contact.
    GuardedApproach,
    /// 3) Push (translation or rotation).
    Push,
    /// 4) Move back.
    Retreat,
}

/// What happened in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The step's target was reached (for the guarded approach: contact at the estimate,
    /// within `contact_tolerance`).
    Reached,
    /// The guarded approach touched `distance` m before the expected contact point.
    ContactEarly {
        /// Metres before the estimate.
        distance: f64,
    },
    /// The guarded approach touched `distance` m after the expected contact point.
    ContactLate {
        /// Metres past the estimate.
        distance: f64,
    },
    /// The guarded approach went `contact_overshoot` past the estimate without touching.
    NoContact,
    /// The pusher touched something while moving to the approach pose (a collision: the push
    /// is abandoned and the pusher moves back).
    UnexpectedContact,
    /// A joint limit stopped the arms.
    JointLimit {
        /// The joint.
        limit: ActiveLimit,
    },
    /// The target was not reached in time; the remaining errors.
    Timeout {
        /// Metres.
        position_error: f64,
        /// Radians.
        angle_error: f64,
    },
}

impl StepOutcome {
    /// Whether the sequence may go on after this outcome (reached, or a contact).
    pub fn succeeded(&self) -> bool {
        matches!(self, StepOutcome::Reached | StepOutcome::ContactEarly { .. } | StepOutcome::ContactLate { .. })
    }
}

/// The report of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Which step.
    pub step: PushStep,
    /// What happened.
    pub outcome: StepOutcome,
    /// Time the step took, s (control steps × period).
    pub duration: f64,
    /// The contact that ended a guarded approach.
    pub contact: Option<Contact>,
}

/// The report of a push.
#[derive(Debug, Clone, PartialEq)]
pub enum PushReport {
    /// The model check found the push unreachable at `step`; nothing was commanded.
    Unreachable {
        /// The step that failed on the model.
        step: PushStep,
        /// How it failed.
        outcome: StepOutcome,
    },
    /// The push was executed; the steps in order. After a failure in step 2 or 3, or a
    /// collision in step 1, the sequence is cut short, but the pusher still moves back (step 4).
    Executed {
        /// One report per executed step.
        steps: Vec<StepReport>,
    },
}

impl PushReport {
    /// Whether all four steps were executed and succeeded.
    pub fn completed(&self) -> bool {
        match self {
            PushReport::Unreachable { .. } => false,
            PushReport::Executed { steps } => steps.len() == 4 && steps.iter().all(|s| s.outcome.succeeded()),
        }
    }
}

/// Whether the guarded approach stops at contacts (execution) or runs to the estimate (model
/// check).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    Execute,
    ModelCheck,
}

/// Executes `push` on `robot` (section IV-B): checks reachability on the model first (an
/// unreachable push is reported and never attempted), closes the pusher's fingers, then runs the
/// four steps. Errors only for invalid configuration or a backend error.
pub fn execute_push(robot: &mut dyn DualArm, config: &RobotConfig, push: &PushCommand) -> Result<PushReport> {
    config.validate()?;
    let ects = Ects::yumi(config.grasping_arm, robot.finger_position(config.grasping_arm), config.ects_config())?;
    if let Reachability::Unreachable { step, outcome } = check_reachable(&ects, &robot.joint_positions(), config, push)?
    {
        return Ok(PushReport::Unreachable { step, outcome });
    }
    robot.command_gripper(ects.pusher_arm(), GripperCommand::Close)?;
    let steps = run_sequence(robot, &ects, config, push, Mode::Execute)?;
    Ok(PushReport::Executed { steps })
}

/// The four steps on any backend (the robot, or the model for the reachability check).
pub(crate) fn run_sequence(
    robot: &mut dyn DualArm,
    ects: &Ects,
    config: &RobotConfig,
    push: &PushCommand,
    mode: Mode,
) -> Result<Vec<StepReport>> {
    let c = &config.push;
    let tracking = Tracking {
        dt: config.control_period,
        gain: c.feedback_gain,
        position_tolerance: c.position_tolerance,
        angle_tolerance: c.angle_tolerance,
        timeout_margin: c.timeout_margin,
        stop_on_contact: false,
    };
    let mut steps = Vec::with_capacity(4);
    let current = |robot: &dyn DualArm| ects.pusher_in_fingertip(&robot.joint_positions());

    // 1) Approach pose, by way of a pose above it (lifted along −z_F, away from the object); a
    //    contact that appears on the way is a collision: stop and move back.
    let approach_pose = push.approach_pose(c.approach_distance);
    let guard_transfer = mode == Mode::Execute && robot.contact(ects.pusher_arm()).is_none();
    let mut approach_time = 0.0;
    let mut end = TrackEnd::Reached;
    for target in [lifted(&approach_pose, c.transfer_clearance), approach_pose] {
        let path = RelativePath::transfer(current(robot), target, c.transfer_speed, c.transfer_angular_speed);
        let (leg_end, duration) = track(robot, ects, &path, &Tracking { stop_on_contact: guard_transfer, ..tracking })?;
        approach_time += duration;
        end = leg_end;
        if !matches!(end, TrackEnd::Reached) {
            break;
        }
    }
    steps.push(report(PushStep::Approach, end, approach_time));
    let collided = steps[0].outcome == StepOutcome::UnexpectedContact;
    if !steps[0].outcome.succeeded() && !collided {
        return Ok(steps);
    }

    let u = push.direction_in_fingertip;
    if !collided {
        guarded_approach_and_push(robot, ects, config, push, mode, &tracking, &mut steps)?;
    }
    retreat(robot, ects, config, &u, &tracking, &mut steps)?;
    Ok(steps)
}

/// Steps 2 (guarded approach along u) and 3 (push from wherever the contact happened).
fn guarded_approach_and_push(
    robot: &mut dyn DualArm,
    ects: &Ects,
    config: &RobotConfig,
    push: &PushCommand,
    mode: Mode,
    tracking: &Tracking,
    steps: &mut Vec<StepReport>,
) -> Result<()> {
    let c = &config.push;
    let current = |robot: &dyn DualArm| ects.pusher_in_fingertip(&robot.joint_positions());
    let u = push.direction_in_fingertip;
    let start = current(robot);
    let (distance, stop_on_contact) = match mode {
        Mode::Execute => (c.approach_distance + c.contact_overshoot, true),
        Mode::ModelCheck => (c.approach_distance, false),
    };
    let guarded = RelativePath::Line { start, direction: u, speed: c.approach_speed, distance };
    let (end, duration) = track(robot, ects, &guarded, &Tracking { stop_on_contact, ..*tracking })?;
    let guarded_report = match (end, mode) {
        (TrackEnd::Contact(contact), _) => {
            // How far before the push point (along u) the pusher stopped.
            let early_by = (push.point_in_fingertip.coords - current(robot).translation.vector).xy().dot(&u);
            let outcome = if early_by > c.contact_tolerance {
                StepOutcome::ContactEarly { distance: early_by }
            } else if early_by < -c.contact_tolerance {
                StepOutcome::ContactLate { distance: -early_by }
            } else {
                StepOutcome::Reached
            };
            StepReport { step: PushStep::GuardedApproach, outcome, duration, contact: Some(contact) }
        }
        (TrackEnd::Reached, Mode::Execute) => {
            StepReport { step: PushStep::GuardedApproach, outcome: StepOutcome::NoContact, duration, contact: None }
        }
        (end, _) => report(PushStep::GuardedApproach, end, duration),
    };
    steps.push(guarded_report);

    if guarded_report.outcome.succeeded() {
        let start = current(robot);
        let grasping = ects.grasping_arm();
        let end = match push.motion {
            PushMotion::Translation { distance } => {
                robot.command_gripper(grasping, GripperCommand::Loose)?;
                let path = RelativePath::Line { start, direction: u, speed: c.push_speed, distance };
                let result = track(robot, ects, &path, tracking);
                robot.command_gripper(grasping, GripperCommand::Close)?;
                result?
            }
            PushMotion::Rotation { angle } => {
                track(robot, ects, &RelativePath::Orbit { start, angle, rate: c.rotation_rate }, tracking)?
            }
        };
        steps.push(report(PushStep::Push, end.0, end.1));
    }
    Ok(())
}

/// Step 4.
fn retreat(
    robot: &mut dyn DualArm,
    ects: &Ects,
    config: &RobotConfig,
    u: &Vector2<f64>,
    tracking: &Tracking,
    steps: &mut Vec<StepReport>,
) -> Result<()> {
    let c = &config.push;
    let here = ects.pusher_in_fingertip(&robot.joint_positions());
    let [back, up] = retreat_legs(c, &here, u);
    let (mut end, mut duration) = track(robot, ects, &back, tracking)?;
    if matches!(end, TrackEnd::Reached) {
        let (up_end, up_time) = track(robot, ects, &up, tracking)?;
        (end, duration) = (up_end, duration + up_time);
    }
    steps.push(report(PushStep::Retreat, end, duration));
    Ok(())
}

/// The two moves of step 4 from the pusher pose `here`: back against the pusher's current push
/// direction (z_P projected on F's xy plane; `u` when it has none), then up, clear of the object
/// for the next transfer.
pub(super) fn retreat_legs(c: &PushConfig, here: &Pose, u: &Vector2<f64>) -> [RelativePath; 2] {
    let push_axis = (here.rotation * Vector3::z()).xy();
    let back = push_axis.try_normalize(1e-9).unwrap_or(*u) * c.retreat_distance;
    let retreat_pose = Pose::from_parts(Translation3::from(here.translation.vector - Vector3::new(back.x, back.y, 0.0)), here.rotation);
    [
        RelativePath::transfer(*here, retreat_pose, c.transfer_speed, c.transfer_angular_speed),
        RelativePath::transfer(retreat_pose, lifted(&retreat_pose, c.transfer_clearance), c.transfer_speed, c.transfer_angular_speed),
    ]
}

/// `pose` (of P in F) moved by `height` along −z_F, away from the object on the grasping
/// fingertip's side.
pub(super) fn lifted(pose: &Pose, height: f64) -> Pose {
    Pose::from_parts(Translation3::from(pose.translation.vector - Vector3::z() * height), pose.rotation)
}

fn report(step: PushStep, end: TrackEnd, duration: f64) -> StepReport {
    let (outcome, contact) = match end {
        TrackEnd::Reached => (StepOutcome::Reached, None),
        TrackEnd::Contact(contact) => (StepOutcome::UnexpectedContact, Some(contact)),
        TrackEnd::JointLimit(limit) => (StepOutcome::JointLimit { limit }, None),
        TrackEnd::Timeout { position_error, angle_error } => {
            (StepOutcome::Timeout { position_error, angle_error }, None)
        }
    };
    StepReport { step, outcome, duration, contact }
}
