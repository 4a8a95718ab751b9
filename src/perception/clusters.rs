//! Euclidean clusters of a segmented view, as PCL's `EuclideanClusterExtraction` (Rusu, 2009,
//! section 4.2) finds them: points closer than a radius are connected, and a cluster is a
//! connected set. A held object is one or a few large clusters (the fingers may cut its view in
//! two); what survives the table's removal around it (a few readings the Kinect's multipath or
//! a flying pixel lifted off the table, a speck of the robot) is a cluster of a few points, and
//! a planner that takes such a speck for the object's border pushes at nothing.

use crate::cloud::{PointCloud, SpatialGrid};

/// Which clusters a view keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterFilter {
    /// Points closer than this are connected, metres.
    pub radius_m: f64,
    /// Clusters with fewer points are dropped.
    pub min_points: usize,
}

impl Default for ClusterFilter {
    /// 6 mm connects a Kinect v2 view at a metre (pixels 2.7 mm apart) across a dropped pixel;
    /// 15 points is a patch of about 5 × 3 pixels.
    fn default() -> Self {
        Self { radius_m: 0.006, min_points: 15 }
    }
}

/// The points of `cloud` in clusters of at least `filter.min_points`; `None` when none is.
pub fn drop_small_clusters(cloud: &PointCloud, filter: &ClusterFilter) -> Option<PointCloud> {
    let points = cloud.points();
    let grid = SpatialGrid::new(points, filter.radius_m.max(1e-6));
    let mut cluster_of = vec![usize::MAX; points.len()];
    let mut sizes = Vec::new();
    let mut frontier = Vec::new();
    for seed in 0..points.len() {
        if cluster_of[seed] != usize::MAX {
            continue;
        }
        let cluster = sizes.len();
        let mut size = 0;
        cluster_of[seed] = cluster;
        frontier.push(seed);
        while let Some(i) = frontier.pop() {
            size += 1;
            grid.for_each_within(&points[i], filter.radius_m, |j, _| {
                if cluster_of[j] == usize::MAX {
                    cluster_of[j] = cluster;
                    frontier.push(j);
                }
            });
        }
        sizes.push(size);
    }
    cloud.filtered(|i, _| sizes[cluster_of[i]] >= filter.min_points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};

    #[test]
    fn a_large_patch_stays_and_specks_beside_it_go() {
        let mut points: Vec<Point3<f64>> = (0..20).flat_map(|i| (0..10).map(move |j| Point3::new(i as f64 * 0.002, j as f64 * 0.002, 0.0))).collect();
        // A second patch across a 1 cm gap (the finger's shadow) stays: 4 × 5 points.
        points.extend((0..4).flat_map(|i| (0..5).map(move |j| Point3::new(0.05 + i as f64 * 0.002, j as f64 * 0.002, 0.0))));
        // Three specks: alone, a pair, and a line of 10.
        points.push(Point3::new(0.0, 0.0, -0.03));
        points.extend([Point3::new(0.1, 0.1, 0.0), Point3::new(0.103, 0.1, 0.0)]);
        points.extend((0..10).map(|i| Point3::new(-0.05, i as f64 * 0.004, 0.0)));
        let normals = vec![Vector3::z(); points.len()];
        let cloud = PointCloud::new(points, Some(normals)).unwrap();
        let kept = drop_small_clusters(&cloud, &ClusterFilter::default()).unwrap();
        assert_eq!(kept.len(), 220);
        assert!(kept.points().iter().all(|p| p.z == 0.0 && p.x >= 0.0 && p.x < 0.06));
        assert_eq!(kept.normals().unwrap().len(), 220);
        let strict = ClusterFilter { min_points: 500, ..Default::default() };
        assert!(drop_small_clusters(&cloud, &strict).is_none());
    }
}
