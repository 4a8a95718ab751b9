//! Fusion: the object model in the object frame grows as views arrive, so that what was hidden at
//! the start becomes known after pushes (section VI). A voxel map keeps, per voxel, the sums of the
//! points and normals that fell in it and their count; the model is their averages.
//!
//! Every change is also kept as a [`CloudDelta`] until [`FusedModel::take_delta`] hands it out:
//! the voxels whose average moved and the ones that are new, so the planner updates its index
//! instead of rebuilding it.
//!
//! Memory is bounded by [`FusionConfig::max_voxels`]. The policy when the map is full: new voxels
//! are refused (and counted in the [`FusionReport`]); voxels already in the map keep being refined.
//! The model therefore never forgets what it has seen, and the caller learns when it stops growing.

use super::view_normals::estimate_view_normals;
use crate::cloud::{CloudDelta, CloudPoint, PointCloud};
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use std::collections::HashMap;

/// Voxel size and memory bound of the fused model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionConfig {
    /// Voxel side, metres.
    pub voxel_m: f64,
    /// Largest number of voxels (each about 64 bytes plus the hash map's overhead).
    pub max_voxels: usize,
    /// Radius of the normal estimation for views given without normals, metres.
    pub normal_radius_m: f64,
}

impl Default for FusionConfig {
    fn default() -> Self {
        Self { voxel_m: 0.002, max_voxels: 500_000, normal_radius_m: 0.006 }
    }
}

#[derive(Debug, Clone, Copy)]
struct Voxel {
    point_sum: Vector3<f64>,
    normal_sum: Vector3<f64>,
    first_normal: Vector3<f64>,
    count: u32,
}

impl Voxel {
    /// The model point of the voxel: the average of its points and their normals.
    fn model_point(&self) -> (Point3<f64>, Vector3<f64>) {
        (Point3::from(self.point_sum / self.count as f64), self.normal_sum.try_normalize(1e-6).unwrap_or(self.first_normal))
    }
}

type VoxelKey = (i32, i32, i32);

/// What one integration did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FusionReport {
    /// Voxels created.
    pub new_voxels: usize,
    /// Points averaged into existing voxels.
    pub updated_points: usize,
    /// Points dropped because they would have needed a new voxel in a full map.
    pub refused_points: usize,
}

/// The fused object model (object frame).
#[derive(Debug, Clone)]
pub struct FusedModel {
    config: FusionConfig,
    voxels: HashMap<VoxelKey, Voxel>,
    /// Voxels changed since the last [`FusedModel::take_delta`], with their model point before
    /// the first change (`None`: new).
    changed: HashMap<VoxelKey, Option<(Point3<f64>, Vector3<f64>)>>,
}

impl FusedModel {
    /// An empty model.
    pub fn new(config: FusionConfig) -> Result<Self> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(positive(config.voxel_m) && positive(config.normal_radius_m) && config.max_voxels > 0) {
            return Err(Error::InvalidConfig(format!("unusable fusion configuration {config:?}")));
        }
        Ok(Self { config, voxels: HashMap::new(), changed: HashMap::new() })
    }

    /// Number of voxels (model points).
    pub fn len(&self) -> usize {
        self.voxels.len()
    }

    /// Whether no view has been integrated yet.
    pub fn is_empty(&self) -> bool {
        self.voxels.is_empty()
    }

    /// Averages a cloud already in the object frame, with normals, into the model.
    pub fn integrate(&mut self, cloud_object: &PointCloud) -> Result<FusionReport> {
        let normals =
            cloud_object.normals().ok_or_else(|| Error::InvalidCloud("fusion needs a cloud with normals".into()))?;
        let mut report = FusionReport::default();
        let size = self.config.voxel_m;
        for (p, n) in cloud_object.points().iter().zip(normals) {
            let key = [p.x, p.y, p.z].map(|c| (c / size).floor().clamp(i32::MIN as f64, i32::MAX as f64) as i32);
            let key = (key[0], key[1], key[2]);
            let full = self.voxels.len() >= self.config.max_voxels;
            match self.voxels.get_mut(&key) {
                Some(voxel) => {
                    self.changed.entry(key).or_insert_with(|| Some(voxel.model_point()));
                    voxel.point_sum += p.coords;
                    voxel.normal_sum += n;
                    voxel.count += 1;
                    report.updated_points += 1;
                }
                None if full => report.refused_points += 1,
                None => {
                    self.changed.entry(key).or_insert(None);
                    self.voxels.insert(key, Voxel { point_sum: p.coords, normal_sum: *n, first_normal: *n, count: 1 });
                    report.new_voxels += 1;
                }
            }
        }
        Ok(report)
    }

    /// Integrates a camera view (optical frame) seen from `camera_in_object` (the inverse of the
    /// registered object pose in the camera). Views without normals get PCA normals facing the
    /// camera first.
    pub fn integrate_view(&mut self, view_camera: &PointCloud, camera_in_object: &Pose) -> Result<FusionReport> {
        let view = match view_camera.normals() {
            Some(_) => view_camera.clone(),
            None => {
                let normals = estimate_view_normals(view_camera, self.config.normal_radius_m, Point3::origin());
                view_camera.clone().with_normals(normals)?
            }
        };
        self.integrate(&view.transformed(camera_in_object))
    }

    /// The model as a cloud with normals, ordered by voxel (deterministic); `None` when empty.
    pub fn to_cloud(&self) -> Option<PointCloud> {
        let mut keys: Vec<_> = self.voxels.keys().copied().collect();
        keys.sort_unstable();
        let mut points = Vec::with_capacity(keys.len());
        let mut normals = Vec::with_capacity(keys.len());
        for key in keys {
            let (point, normal) = self.voxels[&key].model_point();
            points.push(point);
            normals.push(normal);
        }
        PointCloud::new(points, Some(normals)).ok()
    }

    /// What changed in the model (as [`FusedModel::to_cloud`] gives it) since the last call: the
    /// old points of voxels that moved, and the new points of voxels that moved or appeared.
    pub fn take_delta(&mut self) -> CloudDelta {
        let mut changed: Vec<_> = self.changed.drain().collect();
        changed.sort_unstable_by_key(|(key, _)| *key);
        let mut delta = CloudDelta::default();
        for (key, before) in changed {
            let now = self.voxels[&key].model_point();
            if before == Some(now) {
                continue;
            }
            let as_point = |(p, n): (Point3<f64>, Vector3<f64>)| -> CloudPoint { (p, Some(n)) };
            delta.removed.extend(before.map(as_point));
            delta.added.push(as_point(now));
        }
        delta
    }
}
