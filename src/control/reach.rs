//! The inverse-kinematics feasibility check of a push (section IV-B): the whole motion sequence
//! is run on the kinematic model — the differential IK of the ECTS integrated without commanding
//! the robot — and the push is reachable when every step reaches its target there.

use super::DualArm;
use super::arm::{Arm, Contact, GripperCommand, JointVector};
use super::config::RobotConfig;
use super::ects::Ects;
use super::primitive::{Mode, PushCommand, PushStep, StepOutcome, run_sequence};
use crate::Result;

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
