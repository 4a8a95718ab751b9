//! The YuMi as the Rerun recording draws it: each distinct URDF mesh once, at its own entity
//! under `world/robot/mesh/`, instanced wherever the robot has that part (a link mesh twice, one
//! per arm; the finger four times), and the instances' poses at a joint state by forward
//! kinematics ([`DualArmModel::placed_parts`]); beside them the kinematic chain (link origins)
//! as its own entity. Pure functions, so the recorder only decides when to log them.

use super::events::RobotState;
use super::rerun_scene::{f32_pose, f32v3};
use crate::control::{DualArmModel, JointVector, PartKind};

/// The kinematic chains: one strip of link origins per arm.
pub(super) const CHAIN_ENTITY: &str = "world/robot/chain";
/// The URDF's `Light_Grey` (body, gripper bases) and `Grey` (links, fingers).
const LIGHT_GREY: [u8; 4] = [204, 204, 204, 255];
const GREY: [u8; 4] = [128, 128, 128, 255];

/// One mesh of the robot: where the recording logs it and in which colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct MeshPart {
    /// Entity path; the mesh is static there, its instances' poses change over time.
    pub entity: &'static str,
    pub kind: PartKind,
    pub color: [u8; 4],
}

/// The body: fixed in the robot base frame (the world frame of the recording), one instance.
pub(super) const BODY_PART: MeshPart = MeshPart { entity: "world/robot/mesh/body", kind: PartKind::Body, color: LIGHT_GREY };

const fn link(entity: &'static str, i: usize) -> MeshPart {
    MeshPart { entity, kind: PartKind::Link(i), color: GREY }
}

/// The parts that move with the joints: links 1..7 (instances left, right), the gripper bases
/// (left, right) and the fingers (left `finger_r`, left `finger_l`, right `finger_r`, right
/// `finger_l`).
pub(super) const MOVING_PARTS: [MeshPart; 9] = [
    link("world/robot/mesh/link_1", 0),
    link("world/robot/mesh/link_2", 1),
    link("world/robot/mesh/link_3", 2),
    link("world/robot/mesh/link_4", 3),
    link("world/robot/mesh/link_5", 4),
    link("world/robot/mesh/link_6", 5),
    link("world/robot/mesh/link_7", 6),
    MeshPart { entity: "world/robot/mesh/gripper_base", kind: PartKind::GripperBase, color: LIGHT_GREY },
    MeshPart { entity: "world/robot/mesh/finger", kind: PartKind::Finger, color: GREY },
];

/// A pose as Rerun takes it: translation and quaternion (x, y, z, w).
pub(super) type PoseF32 = ([f32; 3], [f32; 4]);

/// The robot at one joint state.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RobotDrawing {
    /// Two strips (left, right): base, joint frames 1..7 (the last is the flange).
    pub chain: Vec<Vec<[f32; 3]>>,
    /// The poses of each moving part's instances (base frame), in [`MOVING_PARTS`] order.
    pub instances: [Vec<PoseF32>; 9],
}

/// The robot at a recorded state; `None` when the state does not have 14 joints.
pub(super) fn robot_drawing(model: &DualArmModel, state: &RobotState) -> Option<RobotDrawing> {
    if state.joint_positions.len() != 14 {
        return None;
    }
    let joints = JointVector::from_column_slice(&state.joint_positions);
    let mut chain: Vec<Vec<[f32; 3]>> = Vec::with_capacity(2);
    let mut instances: [Vec<PoseF32>; 9] = Default::default();
    for part in model.placed_parts(&joints, state.finger_positions) {
        if let Some(slot) = MOVING_PARTS.iter().position(|p| p.kind == part.kind) {
            instances[slot].push(f32_pose(&part.pose));
        }
        if part.kind == PartKind::Link(0) {
            chain.push(vec![[0.0; 3]]);
        }
        if let (PartKind::Link(_), Some(strip)) = (part.kind, chain.last_mut()) {
            strip.push(f32v3(&part.pose.translation.vector));
        }
    }
    Some(RobotDrawing { chain, instances })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Arm;
    use crate::geometry::Pose;
    use crate::record::PoseRecord;

    fn state(joints: Vec<f64>, fingers: [f64; 2]) -> RobotState {
        let identity = PoseRecord::from(&Pose::identity());
        RobotState {
            time: 0.0,
            joint_velocities: vec![0.0; joints.len()],
            joint_positions: joints,
            finger_positions: fingers,
            fingertip_in_world: identity,
            pusher_in_world: identity,
        }
    }

    #[test]
    fn each_part_is_instanced_where_forward_kinematics_puts_it() {
        let model = DualArmModel::yumi();
        let q = crate::control::yumi::default_grasp_configuration();
        let drawing = robot_drawing(&model, &state(q.iter().copied().collect(), [0.01, 0.02])).expect("14 joints");
        assert_eq!(drawing.chain.iter().map(Vec::len).collect::<Vec<_>>(), vec![8, 8]);
        let counts: Vec<usize> = drawing.instances.iter().map(Vec::len).collect();
        assert_eq!(counts, vec![2, 2, 2, 2, 2, 2, 2, 2, 4]);
        for (k, arm) in [Arm::Left, Arm::Right].into_iter().enumerate() {
            let links = model.arm(arm).link_poses(&arm.joints(&q)).links;
            for (i, pose) in links.iter().enumerate() {
                assert_eq!(drawing.instances[i][k], f32_pose(pose), "link {} of {arm:?}", i + 1);
            }
            let flange = model.arm(arm).flange_pose(&arm.joints(&q));
            assert_eq!(drawing.chain[k][7], f32v3(&flange.translation.vector));
            assert_eq!(drawing.instances[7][k], f32_pose(&(flange * model.gripper_in_flange)));
            let fingers = model.finger_poses(arm, &arm.joints(&q), [0.01, 0.02][k]);
            assert_eq!(drawing.instances[8][2 * k..2 * k + 2], fingers.map(|p| f32_pose(&p)));
        }
        assert!(robot_drawing(&model, &state(vec![0.0; 7], [0.0; 2])).is_none());
    }

    #[test]
    fn every_part_has_its_own_entity_under_the_robot() {
        let mut entities: Vec<&str> = MOVING_PARTS.iter().map(|p| p.entity).chain([BODY_PART.entity, CHAIN_ENTITY]).collect();
        assert!(entities.iter().all(|e| e.starts_with("world/robot/")));
        entities.sort_unstable();
        entities.dedup();
        assert_eq!(entities.len(), MOVING_PARTS.len() + 2);
        for (i, part) in MOVING_PARTS[..7].iter().enumerate() {
            assert_eq!(part.kind, PartKind::Link(i));
        }
    }
}
