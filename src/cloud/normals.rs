//! Normal estimation by principal component analysis of each point's neighbourhood.

use super::{PointCloud, SpatialGrid};
use nalgebra::{Matrix3, Point3, Vector3};
use rayon::prelude::*;

/// Estimates a unit normal per point from its `k` nearest neighbours within `radius` (the
/// eigenvector of the smallest eigenvalue of their covariance). When `viewpoint` is given, each
/// normal is flipped to face it (the camera, for a depth view); points with fewer than three
/// neighbours get the direction towards the viewpoint, or +z.
pub fn estimate_normals(
    cloud: &PointCloud,
    k: usize,
    radius: f64,
    viewpoint: Option<Point3<f64>>,
) -> Vec<Vector3<f64>> {
    let grid = SpatialGrid::new(cloud.points(), radius.max(1e-6));
    cloud
        .points()
        .par_iter()
        .map(|p| {
            let towards_view = viewpoint.and_then(|v| (v - p).try_normalize(1e-12));
            let neighbours = grid.k_nearest_within(p, k, radius);
            let fallback = towards_view.unwrap_or(Vector3::z());
            if neighbours.len() < 3 {
                return fallback;
            }
            let mean = neighbours.iter().map(|&(i, _)| cloud.points()[i].coords).sum::<Vector3<f64>>()
                / neighbours.len() as f64;
            let covariance = neighbours.iter().fold(Matrix3::zeros(), |acc, &(i, _)| {
                let d = cloud.points()[i].coords - mean;
                acc + d * d.transpose()
            });
            let eigen = covariance.symmetric_eigen();
            let smallest = eigen.eigenvalues.imin();
            let normal = eigen.eigenvectors.column(smallest).into_owned();
            let normal = normal.try_normalize(1e-12).unwrap_or(fallback);
            match towards_view {
                Some(v) if normal.dot(&v) < 0.0 => -normal,
                _ => normal,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_plane_face_the_viewpoint() {
        let points: Vec<Point3<f64>> = (0..400)
            .map(|i| Point3::new((i % 20) as f64 * 0.002, (i / 20) as f64 * 0.002, 0.0))
            .collect();
        let cloud = PointCloud::new(points, None).unwrap();
        let normals = estimate_normals(&cloud, 10, 0.01, Some(Point3::new(0.0, 0.0, -1.0)));
        assert!(normals.iter().all(|n| (n + Vector3::z()).norm() < 1e-6));
    }
}
