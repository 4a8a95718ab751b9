//! Twists: a linear velocity of a frame's origin and an angular velocity, in a named frame.

use crate::geometry::Pose;
use nalgebra::{Vector3, Vector6};

/// A twist (ẋ in the paper): the linear velocity of a frame's origin (m/s) and the frame's
/// angular velocity (rad/s). The frame the components are expressed in is named by the variable
/// (`pusher_in_fingertip`, `grasping_world`). As a 6-vector: (v, ω), linear first, as the
/// paper's eq. 3 and 4 write it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// Linear velocity, m/s.
    pub linear: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub angular: Vector3<f64>,
}

impl Twist {
    /// A twist from its parts.
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// The zero twist.
    pub fn zero() -> Self {
        Self::default()
    }

    /// (v, ω) as a 6-vector.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.linear.x, self.linear.y, self.linear.z, self.angular.x, self.angular.y, self.angular.z)
    }

    /// From a 6-vector (v, ω).
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self::new(Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]))
    }

    /// The same twist with its components rotated by `frame`'s rotation (e.g. from the
    /// fingertip frame into the base frame with `frame = fingertip_world`). The reference point
    /// is unchanged: only the components are re-expressed.
    pub fn rotated_by(&self, frame: &Pose) -> Self {
        Self::new(frame.rotation * self.linear, frame.rotation * self.angular)
    }

    /// Whether all components are finite.
    pub fn is_finite(&self) -> bool {
        self.linear.iter().chain(self.angular.iter()).all(|c| c.is_finite())
    }

    /// The twist scaled by `s`.
    pub fn scaled(&self, s: f64) -> Self {
        Self::new(self.linear * s, self.angular * s)
    }
}
