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
//!
//! The fingers hide a frame's view where they were when it was taken: each frame keeps the
//! gripper's bodies of that moment. Space an earlier frame saw free stays free after the fingers
//! slid over it (the object is rigid: where it was absent, it is absent), which is what lets a
//! push reveal what the fingers hid (section VI) and a plan use it afterwards.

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

/// The robot's bodies (object frame) that hid the object in one frame, with a margin.
#[derive(Debug, Clone, Default)]
pub struct HiddenBodies {
    /// The gripper's bodies at the frame's joint state.
    pub bodies: Vec<RobotBody>,
    /// Points within this distance of a body are hidden, metres.
    pub margin_m: f64,
}

impl HiddenBodies {
    fn hide(&self, p: &Point3<f64>) -> bool {
        self.bodies.iter().any(|b| b.shape.distance_to_point(&b.pose, p, true) <= self.margin_m)
    }
}

/// One trusted frame: its filtered depth, the camera's pose in the object frame, and what the
/// robot hid in it.
#[derive(Debug, Clone)]
struct SpaceView {
    depth: Arc<Vec<u16>>,
    intrinsics: CameraIntrinsics,
    object_in_camera: Pose,
    hidden: HiddenBodies,
}

/// The space the session's frames observed (module docs).
#[derive(Debug, Clone, Default)]
pub struct DepthViewSpace {
    views: Vec<SpaceView>,
}

impl DepthViewSpace {
    /// No frame yet: every point is unknown.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a trusted frame: its filtered depth (`intrinsics`' size, 0 = no reading), the
    /// camera's optical frame in the object frame, and the robot's bodies that hid the object in
    /// it (points near them are unknown as far as this frame can tell).
    pub fn add_view(&mut self, depth: Vec<u16>, intrinsics: CameraIntrinsics, camera_in_object: Pose, hidden: HiddenBodies) {
        let hidden = HiddenBodies { margin_m: hidden.margin_m.max(0.0), ..hidden };
        self.views.push(SpaceView { depth: Arc::new(depth), intrinsics, object_in_camera: camera_in_object.inverse(), hidden });
    }

    /// Frames kept.
    pub fn views(&self) -> usize {
        self.views.len()
    }

    /// Whether some frame saw through `point` beyond doubt: every ray of the `margin_px`
    /// neighbourhood of its pixel measured at least `clearance_m` beyond it (away from the
    /// bodies that hid the object). A silhouette's edge pixels, whose footprint holds both the
    /// object and what lies behind it, and a concave corner's multipath bias (up to a centimetre,
    /// the simulated Kinect's `multipath_max_m`) then do not count as free.
    pub fn is_clearly_free(&self, point: &Point3<f64>, margin_px: usize, clearance_m: f64) -> bool {
        self.views.iter().any(|view| view.sees_through(point, margin_px as i64, clearance_m))
    }
}

impl SpaceView {
    /// Whether every ray of the `margin` neighbourhood of the pixel through `p` in this frame
    /// measured a depth at least `clearance` beyond it, away from the bodies that hid the object
    /// in this frame.
    fn sees_through(&self, p: &Point3<f64>, margin: i64, clearance: f64) -> bool {
        let q = self.object_in_camera * p;
        if q.z <= 0.0 {
            return false;
        }
        let k = &self.intrinsics;
        let [u, v] = k.project(&q).map(f64::floor);
        let inside = |u: f64, v: f64| u >= 0.0 && v >= 0.0 && u < k.width as f64 && v < k.height as f64;
        if !(inside(u - margin as f64, v - margin as f64) && inside(u + margin as f64, v + margin as f64)) {
            return false;
        }
        let beyond = |du: i64, dv: i64| {
            let raw = self.depth[(v as i64 + dv) as usize * k.width as usize + (u as i64 + du) as usize];
            raw != 0 && raw as f64 * k.depth_scale > q.z + clearance
        };
        (-margin..=margin).all(|dv| (-margin..=margin).all(|du| beyond(du, dv))) && !self.hidden.hide(p)
    }
}

impl ObservedSpace for DepthViewSpace {
    fn is_free(&self, point: &Point3<f64>) -> bool {
        self.views.iter().any(|view| view.sees_through(point, 0, FREE_CLEARANCE_M))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use parry3d_f64::shape::{Cuboid, SharedShape};

    const INTRINSICS: CameraIntrinsics = CameraIntrinsics { width: 5, height: 5, fx: 5.0, fy: 5.0, cx: 2.5, cy: 2.5, depth_scale: 0.001 };

    /// A 5×5-pixel camera at the origin looking along +z at a wall 1 m away, with the centre pixel
    /// at 0.5 m (a small object in front of the wall) and one pixel without a reading.
    fn depth() -> Vec<u16> {
        let mut depth = vec![1000u16; 25];
        depth[2 * 5 + 2] = 500;
        depth[0] = 0;
        depth
    }

    fn space() -> DepthViewSpace {
        let mut space = DepthViewSpace::new();
        space.add_view(depth(), INTRINSICS, Pose::identity(), HiddenBodies::default());
        space
    }

    /// A finger-sized box beside the object, 5 mm margin.
    fn finger() -> HiddenBodies {
        let finger = RobotBody { shape: SharedShape::new(Cuboid::new(Vector3::repeat(0.02))), pose: Pose::translation(0.12, 0.0, 0.7) };
        HiddenBodies { bodies: vec![finger], margin_m: 0.005 }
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
    fn the_fingers_volume_is_never_free_in_the_frame_they_hid() {
        let mut space = DepthViewSpace::new();
        space.add_view(depth(), INTRINSICS, Pose::identity(), finger());
        assert!(!space.is_free(&Point3::new(0.12, 0.0, 0.7)), "inside the finger");
        assert!(!space.is_free(&Point3::new(0.12, 0.0, 0.724)), "within the margin");
        assert!(space.is_free(&Point3::new(0.12, 0.0, 0.4)), "in front of the finger, seen free");
    }

    #[test]
    fn clearly_free_space_is_away_from_silhouette_edges_and_well_in_front_of_the_reading() {
        // A 9×9-pixel camera looking at a wall 1 m away, with a small object at 0.5 m in pixel
        // (4, 4): the wall's pixels next to it are seen free, but not clearly so with a margin.
        let k = CameraIntrinsics { width: 9, height: 9, fx: 9.0, fy: 9.0, cx: 4.5, cy: 4.5, depth_scale: 0.001 };
        let mut depth = vec![1000u16; 81];
        depth[4 * 9 + 4] = 500;
        let mut space = DepthViewSpace::new();
        space.add_view(depth, k, Pose::identity(), HiddenBodies::default());
        let at_pixel = |u: f64, v: f64, z: f64| Point3::new((u + 0.5 - k.cx) * z / k.fx, (v + 0.5 - k.cy) * z / k.fy, z);
        let beside = at_pixel(5.0, 4.0, 0.7);
        assert!(space.is_free(&beside) && !space.is_clearly_free(&beside, 1, 0.015), "next to the object's pixel");
        let away = at_pixel(7.0, 4.0, 0.7);
        assert!(space.is_clearly_free(&away, 1, 0.015), "two pixels from it");
        assert!(!space.is_clearly_free(&at_pixel(8.0, 4.0, 0.7), 1, 0.015), "the neighbourhood leaves the image");
        let close = at_pixel(7.0, 4.0, 0.99);
        assert!(space.is_free(&close) && !space.is_clearly_free(&close, 1, 0.015), "1 cm in front of the wall: within the clearance");
    }

    #[test]
    fn space_seen_free_before_the_fingers_came_stays_free() {
        let mut space = space();
        space.add_view(depth(), INTRINSICS, Pose::identity(), finger());
        assert!(space.is_free(&Point3::new(0.12, 0.0, 0.7)), "the first frame saw it free, without the finger");
        assert!(!space.is_free(&Point3::new(0.0, 0.0, 0.7)), "behind the object in both frames");
    }
}
