//! The robot as the simulated camera sees it (issue 16): every part of
//! [`DualArmModel::placed_parts`] as the URDF's own coarse mesh (a parry `TriMesh` with its BVH),
//! at the simulator's joint state, labelled by what it is. Perception never sees these shapes:
//! its URDF filter renders its own inflated hulls of them.

use super::gripper::SurfaceLabel;
use crate::control::{Arm, DualArmModel, JointVector, PartKind};
use crate::geometry::Pose;
use crate::{Error, Result};
use parry3d_f64::shape::TriMesh;
use std::sync::{Arc, OnceLock};

/// One robot part placed in the world.
#[derive(Debug, Clone)]
pub struct RobotSurface {
    /// The part's mesh in its link frame.
    pub mesh: Arc<TriMesh>,
    /// Its link frame in the world (the robot base frame).
    pub pose_in_world: Pose,
    /// What the camera's ground truth calls it.
    pub label: SurfaceLabel,
}

/// Each part kind's mesh, read once per process (in [`PartKind::ALL`] order).
fn part_meshes() -> Result<&'static [Arc<TriMesh>]> {
    static MESHES: OnceLock<std::result::Result<Vec<Arc<TriMesh>>, String>> = OnceLock::new();
    let read = || -> Result<Vec<Arc<TriMesh>>> { PartKind::ALL.iter().map(|kind| kind.trimesh().map(Arc::new)).collect() };
    MESHES
        .get_or_init(|| read().map_err(|e| e.to_string()))
        .as_ref()
        .map(Vec::as_slice)
        .map_err(|why| Error::InvalidConfig(why.clone()))
}

/// The robot's parts at `joints` and the finger positions (left, right), the world being the
/// robot base frame: the grasping arm's gripper base and fingers labelled
/// [`SurfaceLabel::GraspingGripper`], the other arm's [`SurfaceLabel::Pusher`], every link and
/// the body [`SurfaceLabel::RobotArm`].
pub fn robot_surfaces(model: &DualArmModel, joints: &JointVector, finger_positions: [f64; 2], grasping_arm: Arm) -> Result<Vec<RobotSurface>> {
    let meshes = part_meshes()?;
    Ok(model
        .placed_parts(joints, finger_positions)
        .into_iter()
        .map(|part| {
            let label = match (part.kind, part.arm) {
                (PartKind::GripperBase | PartKind::Finger, Some(arm)) if arm == grasping_arm => SurfaceLabel::GraspingGripper,
                (PartKind::GripperBase | PartKind::Finger, Some(_)) => SurfaceLabel::Pusher,
                _ => SurfaceLabel::RobotArm,
            };
            RobotSurface { mesh: meshes[part.kind.index()].clone(), pose_in_world: part.pose, label }
        })
        .collect())
}
