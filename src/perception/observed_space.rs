//! What the depth frames of a session say about the space around the object, in the object frame:
//! a point is *observed free* when some frame's ray through it measured a depth beyond it (the ray
//! passed through the point and ended on something farther away), and *unknown* otherwise: never
//! in view, behind what a ray hit, in a hole of the depth image, or inside the grasping gripper's
//! fingers at the latest view (forward kinematics says they are there, so the object is hidden,
//! never absent). Observed surface is the fused model itself.
//!
//! Each trusted frame is kept as its filtered depth image with the camera's pose in the object
//! frame (registration gives it), so the question is answered by projecting the point into each
//! frame: exact along every pixel's ray, with no voxel grid to carve or to size.

use super::CameraIntrinsics;
use crate::geometry::Pose;
use crate::planner::ObservedSpace;
use nalgebra::Point3;
use parry3d_f64::shape::SharedShape;
use std::sync::Arc;

/// A ray must have measured at least this much beyond a point for the point to count as seen
/// free, metres: the Kinect model's depth noise is 1-2 mm at 1 m, a registration's error a few
/// more, and a point on the object's surface must never be seen through.
pub const FREE_CLEARANCE_M: f64 = 0.005;

/// One of the robot's bodies at its current pose (from forward kinematics): a volume the camera
/// cannot see into.
#[derive(Debug, Clone)]
pub struct RobotBody {
    /// The body's collision shape, in its own frame.
    pub shape: SharedShape,
    /// The body's frame in the space's frame.
    pub pose: Pose,
}

/// One trusted frame: its filtered depth and the camera's pose in the object frame.
#[derive(Debug, Clone)]
struct SpaceView {
    depth: Arc<Vec<u16>>,
    intrinsics: CameraIntrinsics,
    object_in_camera: Pose,
}

/// The space the session's frames observed (module docs).
#[derive(Debug, Clone, Default)]
pub struct DepthViewSpace {
    views: Vec<SpaceView>,
    /// The grasping gripper's bodies in the object frame at the latest view, with the margin.
    hidden: Vec<RobotBody>,
    hidden_margin_m: f64,
}

impl DepthViewSpace {
    /// No frame yet: every point is unknown.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a trusted frame: its filtered depth (`intrinsics`' size, 0 = no reading) and the
    /// camera's optical frame in the object frame.
    pub fn add_view(&mut self, depth: Vec<u16>, intrinsics: CameraIntrinsics, camera_in_object: Pose) {
        self.views.push(SpaceView { depth: Arc::new(depth), intrinsics, object_in_camera: camera_in_object.inverse() });
    }

    /// The robot's bodies (object frame) that hide the object at the latest view: points within
    /// `margin_m` of them are unknown whatever an earlier frame saw.
    pub fn set_hidden(&mut self, bodies: Vec<RobotBody>, margin_m: f64) {
        self.hidden = bodies;
        self.hidden_margin_m = margin_m.max(0.0);
    }

    /// Frames kept.
    pub fn views(&self) -> usize {
        self.views.len()
    }

    fn hidden(&self, p: &Point3<f64>) -> bool {
        self.hidden.iter().any(|b| b.shape.distance_to_point(&b.pose, p, true) <= self.hidden_margin_m)
    }
}

impl SpaceView {
    /// Whether this frame's ray through `p` measured a depth beyond it.
    fn sees_through(&self, p: &Point3<f64>) -> bool {
        let q = self.object_in_camera * p;
        if q.z <= 0.0 {
            return false;
        }
        let k = &self.intrinsics;
        let [u, v] = k.project(&q).map(f64::floor);
        if !(u >= 0.0 && v >= 0.0 && u < k.width as f64 && v < k.height as f64) {
            return false;
        }
        let raw = self.depth[v as usize * k.width as usize + u as usize];
        raw != 0 && raw as f64 * k.depth_scale > q.z + FREE_CLEARANCE_M
    }
}

impl ObservedSpace for DepthViewSpace {
    fn is_free(&self, point: &Point3<f64>) -> bool {
        !self.hidden(point) && self.views.iter().any(|view| view.sees_through(point))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use parry3d_f64::shape::{Cuboid, SharedShape};

    /// A 5×5-pixel camera at the origin looking along +z at a wall 1 m away, with the centre pixel
    /// at 0.5 m (a small object in front of the wall) and one pixel without a reading.
    fn space() -> DepthViewSpace {
        let intrinsics = CameraIntrinsics { width: 5, height: 5, fx: 5.0, fy: 5.0, cx: 2.5, cy: 2.5, depth_scale: 0.001 };
        let mut depth = vec![1000u16; 25];
        depth[2 * 5 + 2] = 500;
        depth[0] = 0;
        let mut space = DepthViewSpace::new();
        space.add_view(depth, intrinsics, Pose::identity());
        space
    }

    #[test]
    fn in_front_of_a_reading_is_free_and_behind_it_unknown() {
        let space = space();
        assert!(space.is_free(&Point3::new(0.0, 0.0, 0.3)), "in front of the object");
        assert!(!space.is_free(&Point3::new(0.0, 0.0, 0.498)), "on the object's surface, within the clearance");
        assert!(!space.is_free(&Point3::new(0.0, 0.0, 0.7)), "behind the object");
        assert!(space.is_free(&Point3::new(0.12, 0.0, 0.7)), "beside the object, in front of the wall");
        assert!(!space.is_free(&Point3::new(0.0, 0.0, 1.2)), "behind the wall");
    }

    #[test]
    fn holes_the_image_border_and_points_behind_the_camera_are_unknown() {
        let space = space();
        assert!(!space.is_free(&Point3::new(-0.45, -0.45, 0.9)), "the pixel without a reading");
        assert!(!space.is_free(&Point3::new(0.8, 0.0, 0.5)), "outside the image");
        assert!(!space.is_free(&Point3::new(0.0, 0.0, -0.3)), "behind the camera");
        assert!(!DepthViewSpace::new().is_free(&Point3::new(0.0, 0.0, 0.3)), "no frame: nothing is known");
    }

    #[test]
    fn the_fingers_volume_is_never_free() {
        let mut space = space();
        let finger = RobotBody { shape: SharedShape::new(Cuboid::new(Vector3::repeat(0.02))), pose: Pose::translation(0.12, 0.0, 0.7) };
        space.set_hidden(vec![finger], 0.005);
        assert!(!space.is_free(&Point3::new(0.12, 0.0, 0.7)), "inside the finger");
        assert!(!space.is_free(&Point3::new(0.12, 0.0, 0.724)), "within the margin");
        assert!(space.is_free(&Point3::new(0.12, 0.0, 0.4)), "in front of the finger, seen free");
    }
}
