//! The two arms, the joint vector layout and the gripper commands shared by the controller and
//! every [`DualArm`](super::DualArm) backend.

use nalgebra::{Point3, SVector, Unit, Vector3};
use serde::{Deserialize, Serialize};

/// The 14 joint values of the dual-arm robot: the left arm's 7 joints, then the right arm's 7,
/// each arm in kinematic chain order (YuMi joints 1, 2, 7, 3, 4, 5, 6). Radians, or rad/s for
/// velocities.
pub type JointVector = SVector<f64, 14>;

/// The 7 joint values of one arm, chain order (YuMi joints 1, 2, 7, 3, 4, 5, 6).
pub type ArmJoints = SVector<f64, 7>;

/// Number of joints of one arm.
pub const JOINTS_PER_ARM: usize = 7;

/// One of the two arms. Deserializes from `"left"` / `"right"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Arm {
    /// The robot's left arm (positive y in the base frame), joints 0..7 of a [`JointVector`].
    Left,
    /// The robot's right arm (negative y), joints 7..14.
    Right,
}

impl Arm {
    /// The other arm.
    pub fn other(self) -> Arm {
        match self {
            Arm::Left => Arm::Right,
            Arm::Right => Arm::Left,
        }
    }

    /// Index of this arm's first joint in a [`JointVector`] (0 or 7).
    pub fn joint_offset(self) -> usize {
        match self {
            Arm::Left => 0,
            Arm::Right => JOINTS_PER_ARM,
        }
    }

    /// This arm's 7 joints out of a [`JointVector`].
    pub fn joints(self, q: &JointVector) -> ArmJoints {
        q.fixed_rows::<JOINTS_PER_ARM>(self.joint_offset()).into_owned()
    }

    /// Writes this arm's 7 joints into a [`JointVector`].
    pub fn set_joints(self, q: &mut JointVector, arm_q: &ArmJoints) {
        q.fixed_rows_mut::<JOINTS_PER_ARM>(self.joint_offset()).copy_from(arm_q);
    }
}

/// What a gripper is told to do (section IV-B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GripperCommand {
    /// Fingers fully open (each finger at its 0.025 m stroke limit on the YuMi).
    Open,
    /// A firm grasp: the fingers close until they squeeze the object (or meet); a held object
    /// does not move in the hand.
    Close,
    /// A loose grasp (IV-B step 3, translational pushes): the fingers keep touching the object
    /// with a reduced force, so that a push makes it slide (and turn) between them.
    Loose,
}

/// A contact between an arm's gripper (fingers or gripper body) and the world that the
/// [`DualArm`](super::DualArm) backend models (the held object in particular), after the most
/// recent step. Base frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// A point of the contact on the gripper's surface, base frame.
    pub point_world: Point3<f64>,
    /// The contact normal, base frame: unit, pointing from the touched body towards the gripper
    /// (the direction in which the gripper is pushed back).
    pub normal_world: Unit<Vector3<f64>>,
    /// Signed distance between the surfaces, metres: ≤ 0 is penetration by −separation; small
    /// positive values (within the backend's contact tolerance) still count as touching.
    pub separation: f64,
}
