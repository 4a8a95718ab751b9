//! The robot's surface near the grasp at a reported joint state, the known geometry each frame's
//! camera pose is refined on ([`crate::perception::refine_camera_pose`]): every part's URDF
//! mesh sampled once in its link frame, placed by forward kinematics per frame.

use crate::cloud::{MeshSampling, PointCloud, sample_surface};
use crate::control::{PartKind, PlacedPart};
use crate::perception::{IcpTarget, IcpTargetConfig};
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use std::sync::{Arc, OnceLock};

/// Spacing of the samples on each part's mesh, metres.
const SAMPLE_SPACING_M: f64 = 0.002;

/// The index of the robot's surface: its dense fine grid spans the whole 0.8 m ball, so its cells
/// are coarser than an object model's (4 mm cells would be 8 million, allocated per frame; the
/// nearest neighbours, and so the fit, are the same).
const TARGET: IcpTargetConfig =
    IcpTargetConfig { fine_cell_m: 0.008, fine_voxel_m: 0.0, coarse_voxel_m: 0.005, normal_neighbours: 20, normal_radius_m: 0.01 };

/// One part kind's surface samples in its link frame, and the sphere around them.
#[derive(Debug, Clone)]
struct PartSurface {
    points: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    centre: Point3<f64>,
    radius_m: f64,
}

/// The robot's surface, each part kind sampled once.
#[derive(Debug, Clone)]
pub struct RobotSurfaceModel {
    /// In [`PartKind::ALL`] order.
    parts: Vec<PartSurface>,
}

impl RobotSurfaceModel {
    /// The YuMi's meshes (`data/yumi/meshes/`) sampled every 2 mm, each sample with its
    /// triangle's outward normal; sampled once per process (the sampling is seeded, so every
    /// estimator would sample the same points) and shared.
    pub fn yumi() -> Result<Arc<Self>> {
        static MODEL: OnceLock<std::result::Result<Arc<RobotSurfaceModel>, String>> = OnceLock::new();
        MODEL
            .get_or_init(|| Self::sample_yumi().map(Arc::new).map_err(|e| e.to_string()))
            .clone()
            .map_err(Error::InvalidConfig)
    }

    fn sample_yumi() -> Result<Self> {
        let parts = PartKind::ALL
            .iter()
            .map(|kind| {
                let sampling = MeshSampling { spacing: SAMPLE_SPACING_M, max_points: 200_000, seed: kind.index() as u64 };
                let cloud = sample_surface(&kind.trimesh()?, &sampling)?;
                let points = cloud.points().to_vec();
                let normals = cloud.normals().map(<[_]>::to_vec).unwrap_or_default();
                let centre = Point3::from(points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / points.len() as f64);
                let radius_m = points.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
                Ok(PartSurface { points, normals, centre, radius_m })
            })
            .collect::<Result<_>>()?;
        Ok(Self { parts })
    }

    /// The surface of `parts` within `radius_m` of `centre` (base frame), indexed for
    /// registration; `None` when no part reaches that far.
    pub fn near(&self, parts: &[PlacedPart], centre: &Point3<f64>, radius_m: f64) -> Result<Option<IcpTarget>> {
        let (mut points, mut normals) = (Vec::new(), Vec::new());
        for placed in parts {
            let part = &self.parts[placed.kind.index()];
            if (placed.pose * part.centre - centre).norm() > radius_m + part.radius_m {
                continue;
            }
            for (p, n) in part.points.iter().zip(&part.normals) {
                let p = placed.pose * p;
                if (p - centre).norm() <= radius_m {
                    points.push(p);
                    normals.push(placed.pose.rotation * n);
                }
            }
        }
        if points.is_empty() {
            return Ok(None);
        }
        let cloud = PointCloud::new(points, Some(normals))?;
        IcpTarget::new(&cloud, &TARGET).map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::DualArmModel;
    use crate::control::yumi::default_grasp_configuration;

    #[test]
    fn the_surface_near_a_fingertip_holds_the_grippers_and_nothing_beyond_the_radius() {
        let model = RobotSurfaceModel::yumi().unwrap();
        let parts = DualArmModel::yumi().placed_parts(&default_grasp_configuration(), [0.01, 0.0]);
        let finger = parts.iter().find(|p| p.kind == PartKind::Finger).unwrap();
        let centre = finger.pose * Point3::origin();
        let near = model.near(&parts, &centre, 0.1).unwrap().expect("the finger's own surface");
        let wider = model.near(&parts, &centre, 0.25).unwrap().unwrap();
        assert!(near.len() > 1000 && wider.len() > near.len(), "{} {}", near.len(), wider.len());
        let far = centre + Vector3::new(5.0, 0.0, 0.0);
        assert!(model.near(&parts, &far, 0.1).unwrap().is_none());
    }

    #[test]
    fn the_yumi_surface_is_sampled_once_and_shared() {
        assert!(Arc::ptr_eq(&RobotSurfaceModel::yumi().unwrap(), &RobotSurfaceModel::yumi().unwrap()));
    }
}
