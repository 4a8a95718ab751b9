//! Poses, the fingertip's sliding-plane frame, planar grasps and angle wrapping (section III-B).
//!
//! The paper writes 3-D vectors as ṽ (global frame) and their projections on the plane of in-hand
//! motion as v; here the 3-D values are `Point3`/`Vector3` in the object frame and the planar
//! ones are `Vector2` in the [`SlidingPlane`] frame.

mod angle;
mod grasp;
mod plane;

pub use angle::{angle_between, angle_of, unit_at, wrap_angle};
pub use grasp::{ObjectGrasp, PlanarGrasp, Tolerance};
pub use plane::SlidingPlane;

/// A rigid transform (rotation and translation), named by its frames in identifiers:
/// `object_in_gripper` maps object coordinates to gripper coordinates.
pub type Pose = nalgebra::Isometry3<f64>;

/// 2-D cross product (z component of the 3-D cross product).
pub fn cross2(a: &nalgebra::Vector2<f64>, b: &nalgebra::Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The vector rotated by +90° (counter-clockwise) in the plane.
pub fn perp(v: &nalgebra::Vector2<f64>) -> nalgebra::Vector2<f64> {
    nalgebra::Vector2::new(-v.y, v.x)
}
