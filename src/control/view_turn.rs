//! Showing the camera another side of the held object: an absolute motion of eq. 5. The absolute
//! twist ẋ_a turns the grasping fingertip frame F about a base-frame axis through F's origin while
//! the relative twist ẋ_r is zero, so the pusher keeps its pose relative to F (it stays clear
//! where it retreated to) and the grasp itself is untouched: only where the object sits in front
//! of the camera changes.
//!
//! Both the turn's angle and F's position are tracked in closed loop on forward kinematics; the
//! ECTS scales every step to the joint limits, so a turn the arms cannot complete stops where a
//! limit holds it, and the report says how far it got and which joint stopped it.

use super::arm::JointVector;
use super::DualArm;
use super::ects::{ActiveLimit, Ects};
use super::config::RobotConfig;
use super::twist::Twist;
use crate::{Error, Result};
use nalgebra::{Unit, Vector3};

/// Angular speed of a view turn, rad/s.
const TURN_RATE: f64 = 0.6;
/// Proportional gains on the remaining angle and on F's drift, 1/s.
const ANGLE_GAIN: f64 = 4.0;
const POSITION_GAIN: f64 = 4.0;
/// The turn is done within this angle, radians.
const ANGLE_TOLERANCE: f64 = 1e-3;

/// What a view turn did.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewTurnReport {
    /// The angle F turned about the axis, radians (the one asked for, unless a limit held it).
    pub turned: f64,
    /// Arm time, seconds.
    pub duration: f64,
    /// The joint limit that stopped the turn short, if one did.
    pub stopped_by: Option<ActiveLimit>,
}

/// Turns F (and the held object with it) by `angle` about the base-frame `axis` through F's
/// origin, the pusher following rigidly (ẋ_r = 0).
pub fn turn_held_object(robot: &mut dyn DualArm, config: &RobotConfig, axis: &Unit<Vector3<f64>>, angle: f64) -> Result<ViewTurnReport> {
    if !angle.is_finite() || !axis.iter().all(|c| c.is_finite()) {
        return Err(Error::InvalidConfig(format!("a view turn of {angle} rad about {axis:?}")));
    }
    let ects = Ects::yumi(config.grasping_arm, robot.finger_position(config.grasping_arm), config.ects_config())?;
    let dt = config.control_period;
    let start = ects.fingertip_world(&robot.joint_positions());
    let turned = |q: &JointVector| {
        let relative = ects.fingertip_world(q).rotation * start.rotation.inverse();
        let scaled = relative.scaled_axis();
        scaled.dot(axis)
    };
    let max_steps = ((angle.abs() / TURN_RATE + 2.0) / dt).ceil() as usize;
    let (mut duration, mut stopped_by) = (0.0, None);
    let mut progress = 0.0;
    for _ in 0..max_steps {
        let q = robot.joint_positions();
        progress = turned(&q);
        let remaining = angle - progress;
        if remaining.abs() < ANGLE_TOLERANCE {
            return Ok(ViewTurnReport { turned: progress, duration, stopped_by: None });
        }
        let rate = (ANGLE_GAIN * remaining).clamp(-TURN_RATE, TURN_RATE);
        let drift = start.translation.vector - ects.fingertip_world(&q).translation.vector;
        let absolute = Twist::new(drift * POSITION_GAIN, axis.into_inner() * rate);
        let command = ects.step(&q, &absolute, &Twist::zero(), dt)?;
        if command.scale < 1e-3 {
            stopped_by = command.limit;
            break;
        }
        robot.command_joint_velocities(&command.joint_velocities, dt)?;
        duration += dt;
    }
    Ok(ViewTurnReport { turned: progress, duration, stopped_by })
}
