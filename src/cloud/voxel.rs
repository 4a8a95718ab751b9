//! Voxel downsampling: one point per occupied voxel, the average of the points that fell in it.

use super::PointCloud;
use nalgebra::{Point3, Vector3};
use std::collections::BTreeMap;

/// Replaces the points of each cubic voxel of side `voxel_size` by their centroid (normals are
/// averaged and renormalised). Deterministic: the output is ordered by voxel.
pub fn voxel_downsample(cloud: &PointCloud, voxel_size: f64) -> PointCloud {
    if voxel_size <= 0.0 {
        return cloud.clone();
    }
    let mut voxels: BTreeMap<(i64, i64, i64), (Vector3<f64>, Vector3<f64>, u32)> = BTreeMap::new();
    let normals = cloud.normals();
    for (i, p) in cloud.points().iter().enumerate() {
        let key = (
            (p.x / voxel_size).floor() as i64,
            (p.y / voxel_size).floor() as i64,
            (p.z / voxel_size).floor() as i64,
        );
        let entry = voxels.entry(key).or_insert((Vector3::zeros(), Vector3::zeros(), 0));
        entry.0 += p.coords;
        if let Some(ns) = normals {
            entry.1 += ns[i];
        }
        entry.2 += 1;
    }
    let points = voxels.values().map(|(sum, _, n)| Point3::from(sum / *n as f64)).collect();
    let normals = normals.map(|_| {
        voxels.values().map(|(_, sum, _)| sum.try_normalize(1e-12).unwrap_or(Vector3::z())).collect()
    });
    PointCloud::new(points, normals).expect("a downsampled valid cloud is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voxel_downsample_keeps_one_centroid_per_voxel() {
        let points = vec![
            Point3::new(0.001, 0.001, 0.001),
            Point3::new(0.003, 0.003, 0.003),
            Point3::new(0.011, 0.0, 0.0),
        ];
        let cloud = PointCloud::new(points, None).unwrap();
        let down = voxel_downsample(&cloud, 0.01);
        assert_eq!(down.len(), 2);
        assert!(down.points().iter().any(|p| (p - Point3::new(0.002, 0.002, 0.002)).norm() < 1e-12));
    }
}
