//! The ABB YuMi (IRB 14000) model: the numbers of `data/yumi/urdf/yumi.urdf`
//! (Orebro University yumi_description, BSD-3-Clause) and the fingertip frames of its
//! parallel gripper.
//!
//! Base frame = the URDF's `yumi_base_link` (= `yumi_body`); the URDF's `world_joint` (0.1 m
//! below it) is not part of the model. Flange = `yumi_link_7_*`; gripper base =
//! `gripper_*_base` (0.007 m along the flange z, turned by π about it). Each gripper has two
//! prismatic fingers at (0, ∓0.0065, 0.0837) in the gripper base; `gripper_*_finger_r` moves
//! along −x, `gripper_*_finger_l` along +x, each 0..0.025 m ("finger position" below: 0 =
//! closed, the pads meet at x = 0). The finger mesh is 10.9 × 21.2 × 52.2 mm, pad face at the
//! finger's inner side, tip 0.1359 m from the gripper base.

use super::arm::{Arm, ArmJoints, JointVector};
use super::kinematics::{ArmChain, RevoluteJoint, urdf_origin};
use crate::geometry::Pose;
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Height of the finger joints above the gripper base, metres (URDF `gripper_*_joint`).
pub const FINGER_BASE_HEIGHT: f64 = 0.0837;
/// Finger length from its joint frame to the tip, metres (finger mesh z extent).
pub const FINGER_LENGTH: f64 = 0.0522;
/// Finger thickness across the closing axis, metres (finger mesh x extent).
pub const FINGER_THICKNESS: f64 = 0.0109;
/// Stroke of each finger, metres (URDF limit 0..0.025).
pub const FINGER_STROKE: f64 = 0.025;
/// Distance of the fingertip contact point from the finger's tip along the finger, metres: the
/// contact is the centre of the pad's last 20 mm.
pub const CONTACT_FROM_TIP: f64 = 0.010;

const PI_2: f64 = std::f64::consts::FRAC_PI_2;
/// The URDF's literal for joints 1, 2, 7, 3 (π rad/s, as written there).
#[allow(clippy::approx_constant)]
const V_SLOW: f64 = 3.14159265359;
const V_FAST: f64 = 6.98131700798;

/// The joints of one YuMi arm from the URDF, chain order 1, 2, 7, 3, 4, 5, 6; only joint 1's
/// origin differs between the arms.
fn yumi_arm(side: Arm) -> ArmChain {
    let (first, names) = match side {
        Arm::Left => (
            RevoluteJoint::from_urdf(
                "yumi_joint_1_l",
                [0.05355, 0.0725, 0.41492],
                [0.9781, -0.5716, 2.3180],
                [0.0, 0.0, 1.0],
                [-2.94087978961, 2.94087978961, V_SLOW],
            ),
            [
                "yumi_joint_2_l",
                "yumi_joint_7_l",
                "yumi_joint_3_l",
                "yumi_joint_4_l",
                "yumi_joint_5_l",
                "yumi_joint_6_l",
            ],
        ),
        Arm::Right => (
            RevoluteJoint::from_urdf(
                "yumi_joint_1_r",
                [0.05355, -0.0725, 0.41492],
                [-0.9795, -0.5682, -2.3155],
                [0.0, 0.0, 1.0],
                [-2.94087978961, 2.94087978961, V_SLOW],
            ),
            [
                "yumi_joint_2_r",
                "yumi_joint_7_r",
                "yumi_joint_3_r",
                "yumi_joint_4_r",
                "yumi_joint_5_r",
                "yumi_joint_6_r",
            ],
        ),
    };
    let z = [0.0, 0.0, 1.0];
    ArmChain {
        joints: [
            first,
            RevoluteJoint::from_urdf(
                names[0],
                [0.03, 0.0, 0.1],
                [PI_2, 0.0, 0.0],
                z,
                [-2.50454747661, 0.759218224618, V_SLOW],
            ),
            RevoluteJoint::from_urdf(
                names[1],
                [-0.03, 0.17283, 0.0],
                [-PI_2, 0.0, 0.0],
                z,
                [-2.94087978961, 2.94087978961, V_SLOW],
            ),
            RevoluteJoint::from_urdf(
                names[2],
                [-0.04188, 0.0, 0.07873],
                [PI_2, -PI_2, 0.0],
                z,
                [-2.15548162621, 1.3962634016, V_SLOW],
            ),
            RevoluteJoint::from_urdf(
                names[3],
                [0.0405, 0.16461, 0.0],
                [-PI_2, 0.0, 0.0],
                z,
                [-5.06145483078, 5.06145483078, V_FAST],
            ),
            RevoluteJoint::from_urdf(
                names[4],
                [-0.027, 0.0, 0.10039],
                [PI_2, 0.0, 0.0],
                z,
                [-1.53588974176, 2.40855436775, V_FAST],
            ),
            RevoluteJoint::from_urdf(
                names[5],
                [0.027, 0.029, 0.0],
                [-PI_2, 0.0, 0.0],
                z,
                [-3.99680398707, 3.99680398707, V_FAST],
            ),
        ],
    }
}

/// The dual-arm robot model: two 7-joint chains and the gripper geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct DualArmModel {
    /// The left arm (joints 0..7 of a [`JointVector`]).
    pub left: ArmChain,
    /// The right arm (joints 7..14).
    pub right: ArmChain,
    /// Flange → gripper base (URDF `yumi_link_7_*_joint`).
    pub gripper_in_flange: Pose,
}

impl DualArmModel {
    /// The YuMi model from its URDF numbers.
    pub fn yumi() -> Self {
        Self {
            left: yumi_arm(Arm::Left),
            right: yumi_arm(Arm::Right),
            gripper_in_flange: urdf_origin([0.0, 0.0, 0.007], [0.0, 0.0, std::f64::consts::PI]),
        }
    }

    /// One arm's chain.
    pub fn arm(&self, arm: Arm) -> &ArmChain {
        match arm {
            Arm::Left => &self.left,
            Arm::Right => &self.right,
        }
    }

    /// The grasping **fingertip frame F** (common conventions) in the flange frame, for a
    /// finger position (0..0.025 m, 0 = closed). The grasping finger is `gripper_*_finger_r`
    /// (the one moving along the gripper base's −x): F's origin is the contact point on its
    /// pad, [`CONTACT_FROM_TIP`] from the tip, on the finger's centre line (gripper base
    /// (−s, 0, 0.1259)); z_F = +x of the gripper base (closing axis, towards the other finger),
    /// x_F = −z of the gripper base (finger direction, towards the gripper base), y_F = +y.
    pub fn fingertip_in_flange(&self, finger_position: f64) -> Pose {
        self.gripper_in_flange * fingertip_in_gripper(-finger_position)
    }

    /// The **pusher frame P** in the flange frame: the point where the pusher touches the
    /// object. The pusher pushes with the outer face of `gripper_*_finger_l` (the finger moving
    /// along +x of the gripper base), so P's origin is on that face at [`CONTACT_FROM_TIP`]
    /// from the tip, gripper base (s + 0.0109, 0, 0.1259); its axes are those of F: z_P = the
    /// outward face normal = the push direction, x_P = finger direction (towards the gripper
    /// base), y_P = z_P × x_P.
    pub fn pusher_in_flange(&self, finger_position: f64) -> Pose {
        self.gripper_in_flange * fingertip_in_gripper(finger_position + FINGER_THICKNESS)
    }

    /// The link frames of `arm`'s two fingers, base frame, for the arm's joints `arm_q` and a
    /// finger position (0..0.025 m): `[gripper_*_finger_r, gripper_*_finger_l]` as in the URDF,
    /// where the finger mesh `meshes/gripper/coarse/finger.stl` is attached. The first is the
    /// grasping finger of F, the second the pushing finger of P.
    pub fn finger_poses(&self, arm: Arm, arm_q: &ArmJoints, finger_position: f64) -> [Pose; 2] {
        let gripper = self.arm(arm).flange_pose(arm_q) * self.gripper_in_flange;
        let grasping = urdf_origin([-finger_position, -0.0065, FINGER_BASE_HEIGHT], [0.0, 0.0, 0.0]);
        let other = urdf_origin([finger_position, 0.0065, FINGER_BASE_HEIGHT], [0.0, 0.0, std::f64::consts::PI]);
        [gripper * grasping, gripper * other]
    }

    /// Lower joint position limits, radians.
    pub fn lower_limits(&self) -> JointVector {
        self.stack(ArmChain::lower_limits)
    }

    /// Upper joint position limits, radians.
    pub fn upper_limits(&self) -> JointVector {
        self.stack(ArmChain::upper_limits)
    }

    /// Joint velocity limits, rad/s.
    pub fn velocity_limits(&self) -> JointVector {
        self.stack(ArmChain::velocity_limits)
    }

    /// Whether all 14 joints are within their position limits.
    pub fn within_limits(&self, q: &JointVector) -> bool {
        self.left.within_limits(&Arm::Left.joints(q)) && self.right.within_limits(&Arm::Right.joints(q))
    }

    fn stack(&self, f: impl Fn(&ArmChain) -> ArmJoints) -> JointVector {
        let mut out = JointVector::zeros();
        Arm::Left.set_joints(&mut out, &f(&self.left));
        Arm::Right.set_joints(&mut out, &f(&self.right));
        out
    }
}

/// A fingertip-style frame at x = `x_in_gripper` on a finger's centre line, [`CONTACT_FROM_TIP`]
/// below the tip, with axes z = +x, x = −z, y = +y of the gripper base.
fn fingertip_in_gripper(x_in_gripper: f64) -> Pose {
    let axes = Matrix3::from_columns(&[-Vector3::z(), Vector3::y(), Vector3::x()]);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    let height = FINGER_BASE_HEIGHT + FINGER_LENGTH - CONTACT_FROM_TIP;
    Pose::from_parts(Translation3::new(x_in_gripper, 0.0, height), rotation)
}

/// A default configuration (left arm grasping, right arm free): the left fingertip frame F at
/// (0.40, 0.10, 0.20) m (fingers at 0.01 m) in front of the robot with its closing axis pointing straight down
/// (so a camera above sees the sliding plane face-on) and the finger direction along +y; the right
/// arm waits beside it with its fingers pointing down. Within limits and well-conditioned (see the
/// tests). Radians, [`JointVector`] order.
pub fn default_grasp_configuration() -> JointVector {
    JointVector::from_column_slice(&DEFAULT_GRASP_CONFIGURATION)
}

/// Found by damped-Newton IK from random seeds (best smallest singular value × distance to the
/// nearest limit): left F at (0.40, 0.10, 0.20) with the fingers at 0.01 m (a 20 mm thick
/// object), z_F = −z, x_F = +y; right P at (0.40, −0.15, 0.25), x_P = +z, z_P = +x.
const DEFAULT_GRASP_CONFIGURATION: [f64; 14] = [
    -1.224865259481006,
    -1.6569472804000587,
    1.138942647586443,
    0.2807163892473719,
    0.5923957901605419,
    1.1992271611866494,
    1.9407940233901142,
    0.5207742827494799,
    -0.6362598963603814,
    -0.7556621116218744,
    0.8508097263557662,
    1.4990976145751287,
    -0.8704951037815606,
    1.1976315243163531,
];
