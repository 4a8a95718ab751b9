//! Clearing the camera's view after a push: the pushing arm goes back, in joint space, to the
//! configuration it started the session in, where it did not hide the object. Section IV-B's
//! retreat leaves the pusher a few centimetres from the object, and with the whole robot in the
//! depth image its arm then stands between the camera and the grasp (on the glue bottle, every
//! seed's second view had no object point left). The grasping arm does not move, so the grasp and
//! the object's pose are untouched.

use super::arm::JointVector;
use super::config::RobotConfig;
use super::yumi::DualArmModel;
use super::DualArm;
use crate::Result;

/// Proportional gain on the joint error, 1/s.
const GAIN: f64 = 3.0;
/// The fraction of each joint's velocity limit the move may use.
const SPEED_FRACTION: f64 = 0.5;
/// The move is done when every joint of the arm is within this of its target, radians.
const TOLERANCE_RAD: f64 = 1e-3;
/// The longest the move may take, seconds (a move it cannot finish stops there).
const MAX_DURATION_S: f64 = 10.0;

/// Moves `config`'s pushing arm back to its initial joints (`config.initial_joint_positions`),
/// the grasping arm held still; returns the arm time it took, seconds.
pub fn park_pusher(robot: &mut dyn DualArm, config: &RobotConfig) -> Result<f64> {
    let pusher = config.grasping_arm.other();
    let target = pusher.joints(&config.initial_joint_positions());
    let limits = pusher.joints(&DualArmModel::yumi().velocity_limits()) * SPEED_FRACTION;
    let dt = config.control_period;
    let mut duration = 0.0;
    while duration < MAX_DURATION_S {
        let error = target - pusher.joints(&robot.joint_positions());
        if error.amax() < TOLERANCE_RAD {
            break;
        }
        let arm_velocities = (error * GAIN).zip_map(&limits, |v, limit| v.clamp(-limit, limit));
        let mut velocities = JointVector::zeros();
        pusher.set_joints(&mut velocities, &arm_velocities);
        robot.command_joint_velocities(&velocities, dt)?;
        duration += dt;
    }
    Ok(duration)
}
