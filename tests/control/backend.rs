//! A minimal ideal kinematic [`DualArm`] for tests (not a simulator): it integrates q̇ exactly,
//! records gripper commands, and reports a contact when the pusher frame P's origin crosses a
//! virtual plane.

use inhand::control::{Arm, Contact, DualArm, DualArmModel, GripperCommand, JointVector};
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Unit, Vector3};

/// A plane, in the base frame or (`attached`) in the grasping fingertip frame F, moving with the
/// held object; "inside" is where `normal · (x − point) < 0`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactPlane {
    pub(crate) point: Point3<f64>,
    /// Unit, pointing out of the virtual obstacle (towards the approaching pusher).
    pub(crate) normal: Unit<Vector3<f64>>,
    pub(crate) attached: bool,
}

#[derive(Debug)]
pub(crate) struct IdealArms {
    pub(crate) model: DualArmModel,
    pub(crate) q: JointVector,
    pub(crate) joint_velocities: JointVector,
    pub(crate) finger_positions: [f64; 2],
    pub(crate) plane: Option<ContactPlane>,
    pub(crate) pusher: Arm,
    pub(crate) gripper_log: Vec<(Arm, GripperCommand)>,
    pub(crate) steps: usize,
    /// The largest |q̇_j| / limit_j seen, and whether any joint ever left its limits.
    pub(crate) max_velocity_ratio: f64,
    pub(crate) left_limits: bool,
    /// P's origin after every step, base frame.
    pub(crate) pusher_trace_world: Vec<Point3<f64>>,
}

impl IdealArms {
    pub(crate) fn new(q: JointVector, grasping_finger_position: f64, pusher: Arm) -> Self {
        let mut finger_positions = [0.0; 2];
        finger_positions[index(pusher.other())] = grasping_finger_position;
        Self {
            model: DualArmModel::yumi(),
            q,
            joint_velocities: JointVector::zeros(),
            finger_positions,
            plane: None,
            pusher,
            gripper_log: Vec::new(),
            steps: 0,
            max_velocity_ratio: 0.0,
            left_limits: false,
            pusher_trace_world: Vec::new(),
        }
    }

    pub(crate) fn fingertip_world(&self) -> Pose {
        let arm = self.pusher.other();
        let tool = self.model.fingertip_in_flange(self.finger_positions[index(arm)]);
        self.model.arm(arm).tool_pose(&arm.joints(&self.q), &tool)
    }

    pub(crate) fn pusher_origin_world(&self) -> Point3<f64> {
        let arm = self.pusher;
        let tool = self.model.pusher_in_flange(self.finger_positions[index(arm)]);
        self.model.arm(arm).tool_pose(&arm.joints(&self.q), &tool) * Point3::origin()
    }
}

fn index(arm: Arm) -> usize {
    match arm {
        Arm::Left => 0,
        Arm::Right => 1,
    }
}

impl DualArm for IdealArms {
    fn joint_positions(&self) -> JointVector {
        self.q
    }

    fn joint_velocities(&self) -> JointVector {
        self.joint_velocities
    }

    fn finger_position(&self, arm: Arm) -> f64 {
        self.finger_positions[index(arm)]
    }

    fn command_joint_velocities(&mut self, joint_velocities: &JointVector, dt: f64) -> inhand::Result<()> {
        let limits = self.model.velocity_limits();
        for j in 0..14 {
            self.max_velocity_ratio = self.max_velocity_ratio.max(joint_velocities[j].abs() / limits[j]);
        }
        self.joint_velocities = *joint_velocities;
        self.q += joint_velocities * dt;
        self.left_limits |= !self.model.within_limits(&self.q);
        self.steps += 1;
        self.pusher_trace_world.push(self.pusher_origin_world());
        Ok(())
    }

    fn command_gripper(&mut self, arm: Arm, command: GripperCommand) -> inhand::Result<()> {
        self.gripper_log.push((arm, command));
        Ok(())
    }

    fn contact(&self, arm: Arm) -> Option<Contact> {
        let plane = self.plane?;
        if arm != self.pusher {
            return None;
        }
        let point_world = self.pusher_origin_world();
        let frame = if plane.attached { self.fingertip_world() } else { Pose::identity() };
        let normal_world = Unit::new_unchecked(frame.rotation * plane.normal.into_inner());
        let separation = normal_world.dot(&(point_world - frame * plane.point));
        (separation <= 0.0).then_some(Contact { point_world, normal_world, separation })
    }
}
