//! The robot's own geometry at its current joint state, for removing it from depth views (what
//! `realtime_urdf_filter` does in the paper's section V): each YuMi gripper's base and fingers as
//! boxes bounding the URDF's coarse collision meshes, placed by forward kinematics.

use crate::control::{Arm, DualArmModel, JointVector};
use crate::geometry::Pose;
use crate::perception::RobotBody;
use nalgebra::Vector3;
use parry3d_f64::shape::{Cuboid, SharedShape};

/// Bounds of `meshes/gripper/coarse/base.stl` in the `gripper_*_base` frame: (centre, half extents).
pub(crate) const BASE_BOX: ([f64; 3], [f64; 3]) = ([0.0, 0.0, 0.04655], [0.04156, 0.03451, 0.04655]);
/// Bounds of `meshes/gripper/coarse/finger.stl` in each `gripper_*_finger_*` frame.
pub(crate) const FINGER_BOX: ([f64; 3], [f64; 3]) = ([-0.005445, 0.006083, 0.026092], [0.005445, 0.010595, 0.026092]);
/// Offset of `gripper_*_base` from the flange (URDF: z = 0.007, rotated by π about z).
const BASE_IN_FLANGE_Z: f64 = 0.007;

fn boxed(frame: &Pose, (centre, half): ([f64; 3], [f64; 3])) -> RobotBody {
    RobotBody {
        shape: SharedShape::new(Cuboid::new(Vector3::from(half))),
        pose: frame * Pose::translation(centre[0], centre[1], centre[2]),
    }
}

/// Both grippers' boxes (base and two fingers each) in the base frame.
pub fn gripper_bodies(model: &DualArmModel, joints: &JointVector, finger_positions: [f64; 2]) -> Vec<RobotBody> {
    let mut bodies = Vec::with_capacity(6);
    for (arm, finger) in [(Arm::Left, finger_positions[0]), (Arm::Right, finger_positions[1])] {
        let q = arm.joints(joints);
        let flange = model.arm(arm).flange_pose(&q);
        let base = flange * Pose::translation(0.0, 0.0, BASE_IN_FLANGE_Z) * Pose::rotation(Vector3::z() * std::f64::consts::PI);
        bodies.push(boxed(&base, BASE_BOX));
        for finger_pose in model.finger_poses(arm, &q, finger) {
            bodies.push(boxed(&finger_pose, FINGER_BOX));
        }
    }
    bodies
}
