//! The robot's rigid parts where the YuMi URDF attaches its meshes: the body, links 1..7 of each
//! arm, each gripper's base and its two fingers, placed by forward kinematics at a joint state.
//! One list for everything that draws, renders or filters the robot: the Rerun recording, the
//! simulated camera (the meshes themselves) and perception's URDF filter (their inflated hulls).

use super::arm::{Arm, JointVector};
use super::yumi::DualArmModel;
use super::yumi_meshes::{EmbeddedMesh, BODY, FINGER, GRIPPER_BASE, LINKS};
use crate::geometry::Pose;

/// Which of the URDF's meshes a part carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PartKind {
    /// `yumi_body`, fixed in the base frame.
    Body,
    /// `yumi_link_{i+1}_*` for `Link(i)`, i in 0..7.
    Link(usize),
    /// `gripper_*_base`.
    GripperBase,
    /// `gripper_*_finger_r` or `gripper_*_finger_l` (one mesh).
    Finger,
}

impl PartKind {
    /// Every kind, each once: the body, the seven links, the gripper base, the finger.
    pub const ALL: [PartKind; 10] = [
        PartKind::Body,
        PartKind::Link(0),
        PartKind::Link(1),
        PartKind::Link(2),
        PartKind::Link(3),
        PartKind::Link(4),
        PartKind::Link(5),
        PartKind::Link(6),
        PartKind::GripperBase,
        PartKind::Finger,
    ];

    /// Its mesh, in its link frame (`data/yumi/meshes/`, compiled into the binary).
    pub(crate) fn mesh(self) -> EmbeddedMesh {
        match self {
            PartKind::Body => BODY,
            PartKind::Link(i) => LINKS[i.min(LINKS.len() - 1)],
            PartKind::GripperBase => GRIPPER_BASE,
            PartKind::Finger => FINGER,
        }
    }

    /// Its mesh as a parry triangle mesh (link frame), for ray casts and surface samples.
    pub(crate) fn trimesh(self) -> crate::Result<parry3d_f64::shape::TriMesh> {
        let mesh = self.mesh().read()?;
        let vertices = mesh.positions.iter().map(|p| nalgebra::Point3::new(p[0].into(), p[1].into(), p[2].into())).collect();
        parry3d_f64::shape::TriMesh::new(vertices, mesh.triangles)
            .map_err(|e| crate::Error::InvalidConfig(format!("the robot's {self:?} mesh does not mesh: {e:?}")))
    }

    /// Its place in [`PartKind::ALL`].
    pub fn index(self) -> usize {
        match self {
            PartKind::Body => 0,
            PartKind::Link(i) => 1 + i.min(6),
            PartKind::GripperBase => 8,
            PartKind::Finger => 9,
        }
    }
}

/// One part at a joint state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedPart {
    /// Its mesh.
    pub kind: PartKind,
    /// The arm it belongs to (`None` for the body).
    pub arm: Option<Arm>,
    /// Its link frame in the base frame.
    pub pose: Pose,
}

impl DualArmModel {
    /// Every part of the robot at `joints` with the finger positions (left, right), base frame:
    /// the body, then for the left arm and the right arm its links 1..7, its gripper base and
    /// its fingers (`finger_r`, `finger_l`).
    pub fn placed_parts(&self, joints: &JointVector, finger_positions: [f64; 2]) -> Vec<PlacedPart> {
        let mut parts = Vec::with_capacity(21);
        parts.push(PlacedPart { kind: PartKind::Body, arm: None, pose: Pose::identity() });
        for (arm, finger) in [(Arm::Left, finger_positions[0]), (Arm::Right, finger_positions[1])] {
            let q = arm.joints(joints);
            let links = self.arm(arm).link_poses(&q).links;
            let placed = |kind, pose| PlacedPart { kind, arm: Some(arm), pose };
            parts.extend(links.iter().enumerate().map(|(i, pose)| placed(PartKind::Link(i), *pose)));
            parts.push(placed(PartKind::GripperBase, links[6] * self.gripper_in_flange));
            parts.extend(self.finger_poses(arm, &q, finger).map(|pose| placed(PartKind::Finger, pose)));
        }
        parts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_arm_has_seven_links_a_gripper_base_and_two_fingers_where_forward_kinematics_puts_them() {
        let model = DualArmModel::yumi();
        let q = crate::control::yumi::default_grasp_configuration();
        let parts = model.placed_parts(&q, [0.01, 0.02]);
        assert_eq!(parts.len(), 21);
        assert_eq!((parts[0].kind, parts[0].arm), (PartKind::Body, None));
        for (k, arm) in [Arm::Left, Arm::Right].into_iter().enumerate() {
            let own: Vec<&PlacedPart> = parts.iter().filter(|p| p.arm == Some(arm)).collect();
            assert_eq!(own.len(), 10);
            let links = model.arm(arm).link_poses(&arm.joints(&q)).links;
            for i in 0..7 {
                assert_eq!((own[i].kind, own[i].pose), (PartKind::Link(i), links[i]));
            }
            assert_eq!(own[7].pose, links[6] * model.gripper_in_flange);
            let fingers = model.finger_poses(arm, &arm.joints(&q), [0.01, 0.02][k]);
            assert_eq!([own[8].pose, own[9].pose], fingers);
            assert!(own[8..].iter().all(|p| p.kind == PartKind::Finger));
        }
        let indices: Vec<usize> = PartKind::ALL.iter().map(|k| k.index()).collect();
        assert_eq!(indices, (0..10).collect::<Vec<_>>());
    }
}
