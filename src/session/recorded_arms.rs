//! The arms as the session records them: a [`DualArm`] wrapper that reports the joint state to
//! the recorder while a push runs (every [`RECORD_PERIOD_S`] of arm time), so the recordings
//! show the arms moving through the four steps of IV-B, not only where each cycle looks.

use super::decide;
use crate::control::{Arm, Contact, DualArm, DualArmModel, GripperCommand, JointVector, RobotConfig};
use crate::record::{Recorder, RobotState};
use crate::Result;

/// Arm time between two recorded joint states during a push, seconds.
pub(super) const RECORD_PERIOD_S: f64 = 0.1;

/// The arms' state at `time` (session clock): joints as the backend reports them, F and P by
/// forward kinematics.
pub(super) fn robot_state(model: &DualArmModel, config: &RobotConfig, arms: &dyn DualArm, time: f64) -> RobotState {
    let joints = arms.joint_positions();
    let fingers = [arms.finger_position(Arm::Left), arms.finger_position(Arm::Right)];
    RobotState {
        time,
        joint_positions: joints.iter().copied().collect(),
        joint_velocities: arms.joint_velocities().iter().copied().collect(),
        finger_positions: fingers,
        fingertip_in_world: (&decide::fingertip_in_world(model, config, &joints, fingers)).into(),
        pusher_in_world: (&decide::pusher_in_world(model, config, &joints, fingers)).into(),
    }
}

/// A [`DualArm`] that forwards everything to `arms` and records its state as it moves.
pub(super) struct RecordedArms<'a> {
    pub arms: &'a mut dyn DualArm,
    pub recorder: &'a mut dyn Recorder,
    pub model: &'a DualArmModel,
    pub config: &'a RobotConfig,
    /// Session clock at the last command.
    pub clock: f64,
    /// Arm time since the last recorded state.
    pub since_recorded: f64,
}

impl DualArm for RecordedArms<'_> {
    fn joint_positions(&self) -> JointVector {
        self.arms.joint_positions()
    }
    fn joint_velocities(&self) -> JointVector {
        self.arms.joint_velocities()
    }
    fn finger_position(&self, arm: Arm) -> f64 {
        self.arms.finger_position(arm)
    }
    fn command_joint_velocities(&mut self, joint_velocities: &JointVector, dt: f64) -> Result<()> {
        self.arms.command_joint_velocities(joint_velocities, dt)?;
        self.clock += dt;
        self.since_recorded += dt;
        if self.since_recorded >= RECORD_PERIOD_S - 1e-9 {
            self.since_recorded = 0.0;
            let state = robot_state(self.model, self.config, &*self.arms, self.clock);
            self.recorder.robot_state(&state)?;
        }
        Ok(())
    }
    fn command_gripper(&mut self, arm: Arm, command: GripperCommand) -> Result<()> {
        self.arms.command_gripper(arm, command)
    }
    fn contact(&self, arm: Arm) -> Option<Contact> {
        self.arms.contact(arm)
    }
}
