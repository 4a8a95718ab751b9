//! The grippers as boxes: the grasping gripper's two fingers on both sides of the object along
//! z_F with its body behind them, and the pusher's closed fingers with its body. They occlude the
//! camera; the pusher's tip box is what touches the object.

use super::config::GripperGeometry;
use crate::geometry::Pose;
use nalgebra::{Translation3, Vector3};
use parry3d_f64::shape::Cuboid;
use serde::{Deserialize, Serialize};

/// What a gripper is doing. Data only: the push model assumes the grasping gripper holds the
/// object and the pusher is closed; faults (a later `[faults]` table) will act on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GripperState {
    /// Fingers apart.
    Open,
    /// Fingers closed (on the object, for the grasping gripper).
    Closed,
    /// Closed with reduced force: the object may slide.
    Loose,
}

/// What a camera ray hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceLabel {
    /// Nothing within range.
    None,
    /// The grasped object.
    Object,
    /// The grasping gripper (fingers or body).
    GraspingGripper,
    /// The pushing gripper (fingers or body).
    Pusher,
    /// An arm link or the robot's body.
    RobotArm,
    /// The table plane.
    Table,
}

impl SurfaceLabel {
    /// An arm link, the body or a gripper: the robot, which perception must remove.
    pub fn is_robot(self) -> bool {
        matches!(self, SurfaceLabel::RobotArm | SurfaceLabel::GraspingGripper | SurfaceLabel::Pusher)
    }
}

/// One box of a gripper, placed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperBox {
    /// Which gripper it belongs to.
    pub label: SurfaceLabel,
    /// The box.
    pub shape: Cuboid,
    /// The box centre's pose in the world.
    pub box_in_world: Pose,
}

fn half(size: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(size[0], size[1], size[2]) / 2.0
}

fn placed(label: SurfaceLabel, frame_in_world: &Pose, centre_in_frame: Vector3<f64>, size: &[f64; 3]) -> GripperBox {
    GripperBox {
        label,
        shape: Cuboid::new(half(size)),
        box_in_world: frame_in_world * Translation3::from(centre_in_frame),
    }
}

impl GripperGeometry {
    /// The grasping gripper's boxes for the fingertip frame F in the world and the distance
    /// `grasp_width` from this fingertip to the other one along z_F.
    pub fn grasping_boxes(&self, fingertip_in_world: &Pose, grasp_width: f64) -> Vec<GripperBox> {
        let [length, _, thickness] = self.finger_size;
        let finger_x = length / 2.0 - self.finger_tip_overhang;
        let base_x = length - self.finger_tip_overhang + self.base_size[0] / 2.0;
        let base_size = [self.base_size[0], self.base_size[1], self.base_size[2].max(grasp_width + 2.0 * thickness)];
        let label = SurfaceLabel::GraspingGripper;
        vec![
            placed(label, fingertip_in_world, Vector3::new(finger_x, 0.0, -thickness / 2.0), &self.finger_size),
            placed(label, fingertip_in_world, Vector3::new(finger_x, 0.0, grasp_width + thickness / 2.0), &self.finger_size),
            placed(label, fingertip_in_world, Vector3::new(base_x, 0.0, grasp_width / 2.0), &base_size),
        ]
    }

    /// The pusher's boxes (two closed fingers side by side along z_P, then its body) for the
    /// pusher's fingertip frame P in the world (origin at the tip face, x_P towards its base).
    pub fn pusher_boxes(&self, pusher_in_world: &Pose) -> Vec<GripperBox> {
        let [length, _, thickness] = self.finger_size;
        let label = SurfaceLabel::Pusher;
        vec![
            placed(label, pusher_in_world, Vector3::new(length / 2.0, 0.0, -thickness / 2.0), &self.finger_size),
            placed(label, pusher_in_world, Vector3::new(length / 2.0, 0.0, thickness / 2.0), &self.finger_size),
            placed(label, pusher_in_world, Vector3::new(length + self.base_size[0] / 2.0, 0.0, 0.0), &self.base_size),
        ]
    }

    /// The part of the pusher that touches the object: its tip box and the box's pose in P.
    pub fn pusher_tip(&self) -> (Cuboid, Pose) {
        let h = half(&self.pusher_tip_size);
        (Cuboid::new(h), Pose::translation(h.x, 0.0, 0.0))
    }
}
