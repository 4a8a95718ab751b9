//! The inverse-kinematics feasibility check of a push (section IV-B): the whole motion sequence
//! is run on the kinematic model — the differential IK of the ECTS integrated without commanding
//! the robot — and the push is reachable when every step reaches its target there. For cheaper
//! checks, [`approach_waypoints`] and [`push_waypoints`] give the poses that sequence passes
//! through.

use super::DualArm;
use super::arm::{Arm, Contact, GripperCommand, JointVector};
use super::config::RobotConfig;
use super::ects::Ects;
use super::path::RelativePath;
use super::primitive::{Mode, PushStep, StepOutcome, lifted, retreat_legs, run_sequence};
use super::push_command::{PushCommand, PushMotion};
use crate::Result;
use crate::geometry::Pose;

/// The largest gap between consecutive poses of [`push_waypoints`], metres and radians (of the
/// pusher's orientation, or of an orbit). A chosen figure: inverse kinematics chained through
/// poses this close follows the joint-space path the tracking takes, which one solution per end
/// pose, solved from afar, need not (it may land past a joint limit the tracking stops at).
pub const WAYPOINT_SPACING_M: f64 = 0.02;
/// See [`WAYPOINT_SPACING_M`].
pub const WAYPOINT_SPACING_RAD: f64 = 0.2;

/// The poses of P in F that steps 1 and 2 of `push` pass through from the pusher pose `start`,
/// as [`run_sequence`] tracks them (the free move to above the approach pose, down to it, the
/// guarded approach to the expected contact), each with its step, in order and at most
/// [`WAYPOINT_SPACING_M`] and [`WAYPOINT_SPACING_RAD`] apart. They end at the contact pose.
pub fn approach_waypoints(config: &RobotConfig, push: &PushCommand, start: &Pose) -> Vec<(PushStep, Pose)> {
    let c = &config.push;
    let approach = push.approach_pose(c.approach_distance);
    let above = lifted(&approach, c.transfer_clearance);
    let u = push.direction_in_fingertip;
    sampled(&[
        (PushStep::Approach, RelativePath::transfer(*start, above, c.transfer_speed, c.transfer_angular_speed)),
        (PushStep::Approach, RelativePath::transfer(above, approach, c.transfer_speed, c.transfer_angular_speed)),
        (PushStep::GuardedApproach, RelativePath::Line { start: approach, direction: u, speed: c.approach_speed, distance: c.approach_distance }),
    ])
}

/// The poses of P in F that steps 3 and 4 of `push` pass through from the contact pose (the
/// push, then back and up), like [`approach_waypoints`].
pub fn push_waypoints(config: &RobotConfig, push: &PushCommand) -> Vec<(PushStep, Pose)> {
    let c = &config.push;
    let (contact, u) = (push.contact_pose(), push.direction_in_fingertip);
    let push_path = match push.motion {
        PushMotion::Translation { distance } => RelativePath::Line { start: contact, direction: u, speed: c.push_speed, distance },
        PushMotion::Rotation { angle } => RelativePath::Orbit { start: contact, angle, rate: c.rotation_rate },
    };
    let [back, up] = retreat_legs(c, &push_path.sample(push_path.duration()).0, &u);
    sampled(&[(PushStep::Push, push_path), (PushStep::Retreat, back), (PushStep::Retreat, up)])
}

/// The ends of `legs`' pieces at most [`WAYPOINT_SPACING_M`] and [`WAYPOINT_SPACING_RAD`] long.
fn sampled(legs: &[(PushStep, RelativePath)]) -> Vec<(PushStep, Pose)> {
    let mut waypoints = Vec::new();
    for &(step, path) in legs {
        let (from, to) = (path.sample(0.0).0, path.sample(path.duration()).0);
        let (arc, turn) = match path {
            RelativePath::Orbit { start, angle, .. } => (start.translation.vector.xy().norm() * angle.abs(), angle.abs()),
            _ => ((to.translation.vector - from.translation.vector).norm(), from.rotation.angle_to(&to.rotation)),
        };
        let samples = ((arc / WAYPOINT_SPACING_M).max(turn / WAYPOINT_SPACING_RAD).ceil() as usize).max(1);
        waypoints.extend((1..=samples).map(|k| (step, path.sample(path.duration() * k as f64 / samples as f64).0)));
    }
    waypoints
}

/// Whether the pusher can follow a push on the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reachability {
    /// Every step (approach pose, approach to the expected contact, push, retreat) reaches its
    /// target on the model within the joint limits.
    Reachable,
    /// `step` fails on the model with `outcome` (a joint limit, or a timeout when the pose
    /// cannot be reached, e.g. out of the workspace or at a singularity).
    Unreachable {
        /// The first failing step.
        step: PushStep,
        /// How it fails.
        outcome: StepOutcome,
    },
}

/// Runs the four steps of `push` on the model from the joint positions `q` (the guarded approach
/// going exactly to the expected contact) and says whether they all succeed.
pub fn check_reachable(ects: &Ects, q: &JointVector, config: &RobotConfig, push: &PushCommand) -> Result<Reachability> {
    let mut model = ModelArms { q: *q, joint_velocities: JointVector::zeros() };
    let steps = run_sequence(&mut model, ects, config, push, Mode::ModelCheck)?;
    let failed = steps.iter().find(|s| !s.outcome.succeeded());
    Ok(match failed {
        Some(s) => Reachability::Unreachable { step: s.step, outcome: s.outcome },
        None => Reachability::Reachable,
    })
}

/// The kinematic model as a [`DualArm`]: integrates q̇ exactly, touches nothing.
#[derive(Debug)]
struct ModelArms {
    q: JointVector,
    joint_velocities: JointVector,
}

impl DualArm for ModelArms {
    fn joint_positions(&self) -> JointVector {
        self.q
    }

    fn joint_velocities(&self) -> JointVector {
        self.joint_velocities
    }

    fn finger_position(&self, _arm: Arm) -> f64 {
        0.0
    }

    fn command_joint_velocities(&mut self, joint_velocities: &JointVector, dt: f64) -> Result<()> {
        self.joint_velocities = *joint_velocities;
        self.q += joint_velocities * dt;
        Ok(())
    }

    fn command_gripper(&mut self, _arm: Arm, _command: GripperCommand) -> Result<()> {
        Ok(())
    }

    fn contact(&self, _arm: Arm) -> Option<Contact> {
        None
    }
}
