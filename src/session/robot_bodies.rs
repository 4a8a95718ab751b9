//! The robot's own geometry at its reported joint state, as perception uses it: the parts'
//! inflated hulls that the URDF filter renders into each depth frame (what `realtime_urdf_filter`
//! does in the paper's section V), and each gripper's base and fingers as boxes bounding the
//! URDF's coarse collision meshes, the volume a view cannot see into.

use super::decide;
use crate::control::{Arm, DualArmModel, JointVector, PartKind, PlacedPart, RobotConfig};
use crate::geometry::Pose;
use crate::perception::{FilterMesh, PlacedFilterMesh, RobotBody};
use crate::record::RobotState;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use parry3d_f64::shape::{Cuboid, SharedShape};
use std::sync::Arc;

/// Longest lag of a joint state behind a frame that [`robot_view_at`] extrapolates over, seconds.
const MAX_STATE_LAG_S: f64 = 0.1;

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

/// The robot model the URDF filter renders: each part kind's convex hull inflated by a margin.
#[derive(Debug, Clone)]
pub struct RobotFilterModel {
    /// In [`PartKind::ALL`] order.
    hulls: Vec<Arc<FilterMesh>>,
}

impl RobotFilterModel {
    /// The hulls of the YuMi's meshes, each face pushed out by `margin_m`, each simplified within
    /// its [`hull_tolerance_m`].
    pub fn yumi(margin_m: f64) -> Result<Self> {
        let hulls = PartKind::ALL
            .iter()
            .map(|kind| {
                let mesh = kind.mesh().read()?;
                let points: Vec<Point3<f64>> = mesh.positions.iter().map(|p| Point3::new(p[0].into(), p[1].into(), p[2].into())).collect();
                FilterMesh::inflated_hull(&points, margin_m, hull_tolerance_m(*kind)).map(Arc::new)
            })
            .collect::<Result<_>>()?;
        Ok(Self { hulls })
    }

    /// The hulls at the parts' poses.
    pub fn place(&self, parts: &[PlacedPart]) -> Vec<PlacedFilterMesh> {
        parts.iter().map(|part| PlacedFilterMesh { mesh: self.hulls[part.kind.index()].clone(), pose: part.pose }).collect()
    }
}

/// How far a part's filter hull may cut into its mesh's hull before the margin makes it up,
/// metres: the fatter hull this leaves drops readings of whatever lies just beyond the part. Tight
/// for the gripper, whose base and fingers hold or push the object (the filter takes object points
/// there by every tenth of a millimetre); loose for the arm and the body, centimetres from the
/// object and most of a frame's triangles (`benches/perception.rs`).
fn hull_tolerance_m(kind: PartKind) -> f64 {
    match kind {
        PartKind::Finger => 0.0002,
        PartKind::Body | PartKind::Link(_) | PartKind::GripperBase => 0.002,
    }
}

/// Where the robot is while the camera looks: the fingertip frame and the robot's own bodies.
#[derive(Debug, Clone)]
pub struct RobotView {
    /// The grasping fingertip frame F in the world (forward kinematics).
    pub fingertip_in_world: Pose,
    /// The grippers' boxes: the volume the view cannot see into.
    pub bodies: Vec<RobotBody>,
    /// Every robot part at the frame's joint state, for the URDF filter.
    pub parts: Vec<PlacedPart>,
}

/// What perception needs of the robot for a frame at `joints` (base frame): the grasping
/// fingertip F, the gripper boxes and every part's pose.
pub(super) fn robot_view(model: &DualArmModel, config: &RobotConfig, joints: &JointVector, fingers: [f64; 2]) -> RobotView {
    RobotView {
        fingertip_in_world: decide::fingertip_in_world(model, config, joints, fingers),
        bodies: gripper_bodies(model, joints, fingers),
        parts: model.placed_parts(joints, fingers),
    }
}

/// [`robot_view`] for a frame taken at `frame_time` from the last joint state before it: the
/// positions advanced by the state's velocities over the lag (at most [`MAX_STATE_LAG_S`]), as
/// a real driver's joint states trail the camera by a few milliseconds.
pub(super) fn robot_view_at(model: &DualArmModel, config: &RobotConfig, state: &RobotState, frame_time: f64) -> Result<RobotView> {
    if state.joint_positions.len() != 14 || state.joint_velocities.len() != 14 {
        return Err(Error::InvalidConfig(format!(
            "a joint state has {} positions and {} velocities, the YuMi 14",
            state.joint_positions.len(),
            state.joint_velocities.len()
        )));
    }
    let lag = (frame_time - state.time).clamp(0.0, MAX_STATE_LAG_S);
    let joints = JointVector::from_column_slice(&state.joint_positions) + JointVector::from_column_slice(&state.joint_velocities) * lag;
    Ok(robot_view(model, config, &joints, state.finger_positions))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::yumi::default_grasp_configuration;
    use crate::record::PoseRecord;

    fn state(time: f64, joints: &JointVector, velocities: &JointVector) -> RobotState {
        let identity = PoseRecord::from(&Pose::identity());
        RobotState {
            time,
            joint_positions: joints.iter().copied().collect(),
            joint_velocities: velocities.iter().copied().collect(),
            finger_positions: [0.01, 0.0],
            fingertip_in_world: identity,
            pusher_in_world: identity,
        }
    }

    #[test]
    fn a_joint_state_behind_the_frame_is_advanced_by_its_velocities_to_the_frame_time() {
        let (model, config) = (DualArmModel::yumi(), RobotConfig::default());
        let q = default_grasp_configuration();
        let velocities = JointVector::from_element(0.5);
        let lagging = state(1.0, &q, &velocities);
        let at_frame = robot_view_at(&model, &config, &lagging, 1.004).unwrap();
        let expected = robot_view(&model, &config, &(q + velocities * 0.004), [0.01, 0.0]);
        assert_eq!(at_frame.parts, expected.parts);
        assert_eq!(at_frame.fingertip_in_world, expected.fingertip_in_world);
        assert_ne!(at_frame.parts, robot_view(&model, &config, &q, [0.01, 0.0]).parts);
        // A state after the frame is not run backwards; one far behind is advanced by at most 0.1 s.
        assert_eq!(robot_view_at(&model, &config, &lagging, 0.9).unwrap().parts, robot_view(&model, &config, &q, [0.01, 0.0]).parts);
        let far = robot_view(&model, &config, &(q + velocities * MAX_STATE_LAG_S), [0.01, 0.0]);
        assert_eq!(robot_view_at(&model, &config, &lagging, 5.0).unwrap().parts, far.parts);
        let broken = RobotState { joint_velocities: vec![0.0; 7], ..lagging };
        assert!(robot_view_at(&model, &config, &broken, 1.0).is_err());
    }

    #[test]
    fn the_filter_model_has_one_inflated_hull_per_part_kind_placed_at_each_part() {
        let filter = RobotFilterModel::yumi(0.006).unwrap();
        let model = DualArmModel::yumi();
        let parts = model.placed_parts(&default_grasp_configuration(), [0.01, 0.0]);
        let placed = filter.place(&parts);
        assert_eq!(placed.len(), parts.len());
        for (hull, part) in placed.iter().zip(&parts) {
            assert_eq!(hull.pose, part.pose);
            assert!(Arc::ptr_eq(&hull.mesh, &filter.hulls[part.kind.index()]));
            assert!(hull.mesh.triangle_count() >= 4);
        }
        assert!(RobotFilterModel::yumi(-1.0).is_err());
    }
}
