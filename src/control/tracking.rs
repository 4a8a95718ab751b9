//! Following a [`RelativePath`] on a [`DualArm`] through the ECTS: feed-forward twist (eq. 3 or 4)
//! plus proportional feedback on the pose of P in F, one [`Ects::step`] per control period.

use super::DualArm;
use super::arm::Contact;
use super::ects::{ActiveLimit, Ects};
use super::path::RelativePath;
use super::twist::Twist;
use crate::Result;

/// Below this limit scale the arms effectively cannot move: the step ends as a joint limit hit.
const STALLED_SCALE: f64 = 1e-3;

/// How a tracked path ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TrackEnd {
    /// The path's end was reached within the tolerances.
    Reached,
    /// The pusher touched something (only when contacts stop the motion).
    Contact(Contact),
    /// A joint limit stopped the arms.
    JointLimit(ActiveLimit),
    /// Not reached in time; the remaining errors (m, rad).
    Timeout { position_error: f64, angle_error: f64 },
}

/// Settings of one tracking run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tracking {
    /// Control period, s.
    pub(crate) dt: f64,
    /// Proportional gain on the pose error, 1/s.
    pub(crate) gain: f64,
    /// Position tolerance of "reached", m.
    pub(crate) position_tolerance: f64,
    /// Angle tolerance of "reached", rad.
    pub(crate) angle_tolerance: f64,
    /// Extra time after the nominal duration before a timeout, s.
    pub(crate) timeout_margin: f64,
    /// Whether the first pusher contact ends the run (guarded approach).
    pub(crate) stop_on_contact: bool,
}

/// Runs `path` on `robot` until it ends; returns how, and the time taken (s).
pub(crate) fn track(
    robot: &mut dyn DualArm,
    ects: &Ects,
    path: &RelativePath,
    tracking: &Tracking,
) -> Result<(TrackEnd, f64)> {
    let timeout = path.duration() + tracking.timeout_margin;
    let mut t = 0.0;
    loop {
        if tracking.stop_on_contact
            && let Some(contact) = robot.contact(ects.pusher_arm())
        {
            return Ok((TrackEnd::Contact(contact), t));
        }
        let q = robot.joint_positions();
        let current = ects.pusher_in_fingertip(&q);
        let (target, feed_forward) = path.sample(t);
        let position_error = target.translation.vector - current.translation.vector;
        let angle_error = (target.rotation * current.rotation.inverse()).scaled_axis();
        let settled =
            position_error.norm() <= tracking.position_tolerance && angle_error.norm() <= tracking.angle_tolerance;
        if t >= path.duration() && settled {
            return Ok((TrackEnd::Reached, t));
        }
        if t > timeout {
            let end = TrackEnd::Timeout { position_error: position_error.norm(), angle_error: angle_error.norm() };
            return Ok((end, t));
        }
        let relative_in_fingertip = Twist::new(
            feed_forward.linear + tracking.gain * position_error,
            feed_forward.angular + tracking.gain * angle_error,
        );
        let command = ects.step(&q, &Twist::zero(), &relative_in_fingertip, tracking.dt)?;
        if let (true, Some(limit)) = (command.scale < STALLED_SCALE, command.limit) {
            return Ok((TrackEnd::JointLimit(limit), t));
        }
        robot.command_joint_velocities(&command.joint_velocities, tracking.dt)?;
        t += tracking.dt;
    }
}
