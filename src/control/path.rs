//! Relative paths of the pusher frame P in the grasping fingertip frame F, sampled as a target
//! pose and a feed-forward relative twist (eq. 3 and 4) at time t since the path's start.

use super::motion::{rotation_twist, translation_twist};
use super::twist::Twist;
use crate::geometry::Pose;
use nalgebra::{Translation3, UnitQuaternion, Vector2, Vector3};

/// A relative motion of P in F.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RelativePath {
    /// A free move from `start` to `end` (straight line and slerp) with a minimum-jerk time
    /// profile over `duration` seconds (IV-B step 1).
    Transfer { start: Pose, end: Pose, duration: f64 },
    /// Eq. 3: a straight line from `start` along the planar unit `direction` (F) at `speed` m/s
    /// for `distance` m, orientation fixed (steps 2, 3 translation, 4).
    Line { start: Pose, direction: Vector2<f64>, speed: f64, distance: f64 },
    /// Eq. 4: an orbit of `start` about F's z axis through F's origin by `angle` rad at
    /// `rate` rad/s (step 3 rotation).
    Orbit { start: Pose, angle: f64, rate: f64 },
}

impl RelativePath {
    /// A transfer whose duration follows from peak speeds (m/s, rad/s) of the minimum-jerk
    /// profile (peak = 1.875 × mean).
    pub(crate) fn transfer(start: Pose, end: Pose, speed: f64, angular_speed: f64) -> Self {
        let distance = (end.translation.vector - start.translation.vector).norm();
        let angle = start.rotation.angle_to(&end.rotation);
        let duration = (1.875 * (distance / speed).max(angle / angular_speed)).max(1e-3);
        RelativePath::Transfer { start, end, duration }
    }

    /// The nominal duration, seconds.
    pub(crate) fn duration(&self) -> f64 {
        match *self {
            RelativePath::Transfer { duration, .. } => duration,
            RelativePath::Line { speed, distance, .. } => distance / speed,
            RelativePath::Orbit { angle, rate, .. } => angle.abs() / rate,
        }
    }

    /// Target pose of P in F and feed-forward relative twist (components in F) at time `t`;
    /// after the duration the target stays at the end and the twist is zero.
    pub(crate) fn sample(&self, t: f64) -> (Pose, Twist) {
        let duration = self.duration();
        let moving = t < duration;
        let t = t.clamp(0.0, duration);
        match *self {
            RelativePath::Transfer { start, end, duration } => {
                let tau = t / duration;
                let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
                let s_dot = 30.0 * tau * tau * (1.0 - tau).powi(2) / duration;
                let delta = end.translation.vector - start.translation.vector;
                let turn = end.rotation * start.rotation.inverse();
                let position = start.translation.vector + s * delta;
                let rotation = UnitQuaternion::from_scaled_axis(turn.scaled_axis() * s) * start.rotation;
                let twist = Twist::new(s_dot * delta, s_dot * turn.scaled_axis());
                (Pose::from_parts(Translation3::from(position), rotation), if moving { twist } else { Twist::zero() })
            }
            RelativePath::Line { start, direction, speed, .. } => {
                let along = Vector3::new(direction.x, direction.y, 0.0) * (speed * t);
                let target = Pose::from_parts(Translation3::from(start.translation.vector + along), start.rotation);
                (target, if moving { translation_twist(&direction, speed) } else { Twist::zero() })
            }
            RelativePath::Orbit { start, angle, rate } => {
                let signed_rate = rate * angle.signum();
                let turned = signed_rate * t;
                let about_z = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turned);
                let target = Pose::from_parts(Translation3::identity(), about_z) * start;
                let p = start.translation.vector;
                let twist = rotation_twist(p.xy().norm(), p.y.atan2(p.x), turned, signed_rate);
                (target, if moving { twist } else { Twist::zero() })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start() -> Pose {
        Pose::new(Vector3::new(-0.1, 0.03, 0.01), Vector3::new(0.2, -0.4, 1.0))
    }

    /// The feed-forward twist is the time derivative of the target pose (central differences).
    fn assert_feed_forward_is_the_derivative(path: &RelativePath) {
        let h = 1e-6;
        for k in 1..10 {
            let t = path.duration() * k as f64 / 10.0;
            let (before, after) = (path.sample(t - h).0, path.sample(t + h).0);
            let linear = (after.translation.vector - before.translation.vector) / (2.0 * h);
            let angular = (after.rotation * before.rotation.inverse()).scaled_axis() / (2.0 * h);
            let twist = path.sample(t).1;
            assert!((twist.linear - linear).norm() < 1e-6, "{path:?} at {t}: linear");
            assert!((twist.angular - angular).norm() < 1e-6, "{path:?} at {t}: angular");
        }
    }

    #[test]
    fn feed_forward_twists_are_the_derivatives_of_the_target_poses() {
        let end = Pose::new(Vector3::new(0.05, -0.02, 0.0), Vector3::new(-0.3, 0.1, 2.0));
        assert_feed_forward_is_the_derivative(&RelativePath::transfer(start(), end, 0.1, 1.0));
        let direction = Vector2::new(0.6, 0.8);
        assert_feed_forward_is_the_derivative(&RelativePath::Line {
            start: start(),
            direction,
            speed: 0.01,
            distance: 0.02,
        });
        assert_feed_forward_is_the_derivative(&RelativePath::Orbit { start: start(), angle: -0.5, rate: 0.2 });
    }

    #[test]
    fn paths_end_at_their_targets_and_then_hold_still() {
        let end = Pose::new(Vector3::new(0.05, -0.02, 0.0), Vector3::new(-0.3, 0.1, 2.0));
        let transfer = RelativePath::transfer(start(), end, 0.1, 1.0);
        let (at_end, twist) = transfer.sample(transfer.duration() + 1.0);
        assert!((at_end.translation.vector - end.translation.vector).norm() < 1e-12);
        assert!(at_end.rotation.angle_to(&end.rotation) < 1e-9);
        assert_eq!(twist, Twist::zero());
        let orbit = RelativePath::Orbit { start: start(), angle: 0.4, rate: 0.2 };
        assert!((orbit.duration() - 2.0).abs() < 1e-12);
        let turned = orbit.sample(orbit.duration()).0;
        let expected = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.4) * start().translation.vector;
        assert!((turned.translation.vector - expected).norm() < 1e-12);
        let line =
            RelativePath::Line { start: start(), direction: Vector2::new(0.0, -1.0), speed: 0.01, distance: 0.03 };
        let moved = line.sample(10.0).0.translation.vector - start().translation.vector;
        assert!((moved - Vector3::new(0.0, -0.03, 0.0)).norm() < 1e-12);
    }
}
