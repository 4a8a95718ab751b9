//! Serial-chain kinematics of one arm (section IV): forward kinematics to the flange and to a tool
//! frame (a fingertip frame), and the geometric Jacobian at the tool frame's origin.
//!
//! A chain is a list of revolute joints as in a URDF: each joint's fixed `origin` (parent link →
//! joint frame, URDF `xyz` and `rpy` with R = Rz(yaw)·Ry(pitch)·Rx(roll)) followed by a rotation
//! by q about the joint's unit `axis`. The flange is the last joint's child link frame.

use super::arm::{ArmJoints, JOINTS_PER_ARM};
use crate::geometry::Pose;
use nalgebra::{SMatrix, Translation3, Unit, UnitQuaternion, Vector3, Vector6};

/// The 6×7 geometric Jacobian of one arm: rows (v, ω), columns the joints in chain order.
pub type ArmJacobian = SMatrix<f64, 6, 7>;

/// One revolute joint: its fixed origin in the parent link, its axis and its limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevoluteJoint {
    /// The URDF joint name (for reports).
    pub name: &'static str,
    /// Parent link frame → joint frame at q = 0.
    pub origin: Pose,
    /// Rotation axis, joint frame, unit.
    pub axis: Unit<Vector3<f64>>,
    /// Lower position limit, radians.
    pub lower: f64,
    /// Upper position limit, radians.
    pub upper: f64,
    /// Velocity limit (symmetric), rad/s.
    pub max_velocity: f64,
}

impl RevoluteJoint {
    /// A joint from URDF numbers: origin `xyz` (m), `rpy` (rad), axis, limits (rad, rad/s).
    pub fn from_urdf(name: &'static str, xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3], limits: [f64; 3]) -> Self {
        Self {
            name,
            origin: urdf_origin(xyz, rpy),
            axis: Unit::new_normalize(Vector3::from(axis)),
            lower: limits[0],
            upper: limits[1],
            max_velocity: limits[2],
        }
    }
}

/// A URDF `<origin xyz rpy>` as a pose: R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub fn urdf_origin(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// A 7-joint arm: joints in chain order from the robot base to the flange.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmChain {
    /// The joints, chain order.
    pub joints: [RevoluteJoint; JOINTS_PER_ARM],
}

/// The poses of every joint frame (after its rotation) and of the flange, base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainPoses {
    /// Joint i's frame after rotating by q_i (= child link i's frame), base frame.
    pub links: [Pose; JOINTS_PER_ARM],
}

impl ChainPoses {
    /// The flange (last link) pose, base frame.
    pub fn flange(&self) -> Pose {
        self.links[JOINTS_PER_ARM - 1]
    }
}

impl ArmChain {
    /// The pose of every link, base frame.
    pub fn link_poses(&self, q: &ArmJoints) -> ChainPoses {
        let mut links = [Pose::identity(); JOINTS_PER_ARM];
        let mut parent = Pose::identity();
        for (i, joint) in self.joints.iter().enumerate() {
            let rotation = UnitQuaternion::from_axis_angle(&joint.axis, q[i]);
            parent = parent * joint.origin * Pose::from_parts(Translation3::identity(), rotation);
            links[i] = parent;
        }
        ChainPoses { links }
    }

    /// Forward kinematics to the flange, base frame.
    pub fn flange_pose(&self, q: &ArmJoints) -> Pose {
        self.link_poses(q).flange()
    }

    /// Forward kinematics to a tool frame given as `tool_in_flange`, base frame.
    pub fn tool_pose(&self, q: &ArmJoints, tool_in_flange: &Pose) -> Pose {
        self.flange_pose(q) * tool_in_flange
    }

    /// The geometric Jacobian at the tool frame's origin, base frame: rows 0..3 the linear
    /// velocity of the tool origin (m/s per rad/s), rows 3..6 the angular velocity.
    pub fn jacobian(&self, q: &ArmJoints, tool_in_flange: &Pose) -> ArmJacobian {
        self.tool_pose_and_jacobian(q, tool_in_flange).1
    }

    /// [`ArmChain::tool_pose`] and [`ArmChain::jacobian`] from one forward-kinematics pass.
    pub fn tool_pose_and_jacobian(&self, q: &ArmJoints, tool_in_flange: &Pose) -> (Pose, ArmJacobian) {
        let poses = self.link_poses(q);
        let tool = poses.flange() * tool_in_flange;
        let tool_origin = tool.translation.vector;
        let mut jacobian = ArmJacobian::zeros();
        for (i, joint) in self.joints.iter().enumerate() {
            let axis_world = poses.links[i].rotation * joint.axis.into_inner();
            let linear = axis_world.cross(&(tool_origin - poses.links[i].translation.vector));
            let column = Vector6::new(linear.x, linear.y, linear.z, axis_world.x, axis_world.y, axis_world.z);
            jacobian.fixed_view_mut::<6, 1>(0, i).copy_from(&column);
        }
        (tool, jacobian)
    }

    /// Lower position limits, radians.
    pub fn lower_limits(&self) -> ArmJoints {
        ArmJoints::from_fn(|i, _| self.joints[i].lower)
    }

    /// Upper position limits, radians.
    pub fn upper_limits(&self) -> ArmJoints {
        ArmJoints::from_fn(|i, _| self.joints[i].upper)
    }

    /// Velocity limits, rad/s.
    pub fn velocity_limits(&self) -> ArmJoints {
        ArmJoints::from_fn(|i, _| self.joints[i].max_velocity)
    }

    /// Whether every joint is within its position limits (inclusive).
    pub fn within_limits(&self, q: &ArmJoints) -> bool {
        self.joints.iter().zip(q.iter()).all(|(j, &qi)| qi >= j.lower && qi <= j.upper)
    }
}
