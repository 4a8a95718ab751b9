//! Segmentation: keep the object only (section V's pipeline). The table is removed by a RANSAC
//! plane fit refined by least squares and the rest is cropped to a region around the grasp; the
//! robot is gone before back-projection, by the URDF filter on the depth image
//! ([`super::remove_robot_pixels`]).

use super::clusters::{ClusterFilter, drop_small_clusters};
use crate::cloud::PointCloud;
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Cuboid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A plane nᵀx = offset with unit normal n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// nᵀx of the plane's points, metres.
    pub offset: f64,
}

impl Plane {
    /// Signed distance of a point, metres (positive on the normal's side).
    pub fn signed_distance(&self, point: &Point3<f64>) -> f64 {
        self.normal.dot(&point.coords) - self.offset
    }
}

/// Parameters of the table fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFit {
    /// Inlier distance, metres.
    pub threshold_m: f64,
    /// RANSAC hypotheses.
    pub iterations: usize,
    /// RNG seed (the fit is deterministic).
    pub seed: u64,
    /// The table's upward direction, when known: hypotheses tilted from it by more than
    /// `max_tilt_rad` are rejected (so an object's large face is not taken for the table), the
    /// fitted normal points along it, and [`segment_object`] also drops what is under the table.
    pub up: Option<Vector3<f64>>,
    /// Largest tilt of the plane's normal from `up`, radians.
    pub max_tilt_rad: f64,
}

impl Default for PlaneFit {
    fn default() -> Self {
        Self { threshold_m: 0.01, iterations: 200, seed: 0, up: None, max_tilt_rad: 0.35 }
    }
}

/// Points a RANSAC hypothesis is scored on, at most.
const SCORING_SAMPLE: usize = 4096;

/// The dominant plane of the cloud (RANSAC on three-point hypotheses, then a least-squares refit
/// on the inliers) and the number of its inliers; `None` when no plane has three inliers.
pub fn fit_plane(cloud: &PointCloud, fit: &PlaneFit) -> Option<(Plane, usize)> {
    let points = cloud.points();
    if points.len() < 3 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(fit.seed);
    // Hypotheses are scored on an evenly strided sample (a whole frame is 100k+ points; a few
    // thousand rank planes the same), the winner is refitted and counted on every point.
    let stride = points.len().div_ceil(SCORING_SAMPLE).max(1);
    let within = |plane: &Plane, p: &&Point3<f64>| plane.signed_distance(p).abs() <= fit.threshold_m;
    let count_sampled = |plane: &Plane| points.iter().step_by(stride).filter(|p| within(plane, p)).count();
    let count_inliers = |plane: &Plane| points.iter().filter(|p| within(plane, p)).count();
    let mut best: Option<(Plane, usize)> = None;
    for _ in 0..fit.iterations {
        let pick = |rng: &mut ChaCha8Rng| points[rng.random_range(0..points.len())];
        let (a, b, c) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
        let Some(mut normal) = (b - a).cross(&(c - a)).try_normalize(1e-12) else { continue };
        if let Some(up) = fit.up.and_then(|u| u.try_normalize(1e-12)) {
            if normal.dot(&up) < 0.0 {
                normal = -normal;
            }
            if normal.dot(&up) < fit.max_tilt_rad.cos() {
                continue;
            }
        }
        let plane = Plane { normal, offset: normal.dot(&a.coords) };
        let inliers = count_sampled(&plane);
        if best.is_none_or(|(_, n)| inliers > n) {
            best = Some((plane, inliers));
        }
    }
    let (plane, _) = best?;
    let inliers: Vec<Point3<f64>> =
        points.iter().filter(|p| plane.signed_distance(p).abs() <= fit.threshold_m).copied().collect();
    let refined = least_squares_plane(&inliers).unwrap_or(plane);
    // Keep the RANSAC orientation (along `up` when given) so "above the table" stays meaningful.
    let refined = if refined.normal.dot(&plane.normal) < 0.0 {
        Plane { normal: -refined.normal, offset: -refined.offset }
    } else {
        refined
    };
    let n = count_inliers(&refined);
    (n >= 3).then_some((refined, n))
}

/// The least-squares plane of the points (normal = the covariance's smallest eigenvector).
fn least_squares_plane(points: &[Point3<f64>]) -> Option<Plane> {
    if points.len() < 3 {
        return None;
    }
    let mean = points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / points.len() as f64;
    let covariance = points.iter().fold(nalgebra::Matrix3::zeros(), |acc, p| {
        let d = p.coords - mean;
        acc + d * d.transpose()
    });
    let eigen = covariance.symmetric_eigen();
    let normal = eigen.eigenvectors.column(eigen.eigenvalues.imin()).into_owned().try_normalize(1e-12)?;
    Some(Plane { normal, offset: normal.dot(&mean) })
}

/// The cloud without the points within `threshold_m` of the plane, or on its far side when
/// `keep_side` is given (+1: keep the normal's side, −1: the other). `None` when nothing is left.
pub fn remove_plane(cloud: &PointCloud, plane: &Plane, threshold_m: f64, keep_side: Option<f64>) -> Option<PointCloud> {
    cloud.filtered(|_, p| {
        let d = plane.signed_distance(p);
        d.abs() > threshold_m && keep_side.is_none_or(|side| d * side > 0.0)
    })
}

/// A region around the grasp that the object must lie in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CropRegion {
    /// A ball.
    Sphere {
        /// Centre, the cloud's frame.
        centre: Point3<f64>,
        /// Radius, metres.
        radius_m: f64,
    },
    /// An oriented box.
    Box {
        /// The box's centre frame in the cloud's frame.
        pose: Pose,
        /// Half extents, metres.
        half_extents_m: Vector3<f64>,
    },
}

/// The points inside the region; `None` when nothing is left.
pub fn crop(cloud: &PointCloud, region: &CropRegion) -> Option<PointCloud> {
    match region {
        CropRegion::Sphere { centre, radius_m } => {
            let r2 = radius_m * radius_m;
            cloud.filtered(|_, p| (p - centre).norm_squared() <= r2)
        }
        CropRegion::Box { pose, half_extents_m } => {
            let cuboid = Cuboid::new(*half_extents_m);
            cloud.filtered(|_, p| cuboid.contains_point(pose, p))
        }
    }
}

/// The whole segmentation of section V, in the cloud's frame (the robot base frame, typically).
#[derive(Debug, Clone, Default)]
pub struct Segmentation {
    /// Remove the dominant plane (the table) with this fit (see [`PlaneFit::up`]).
    pub table: Option<PlaneFit>,
    /// Region around the grasp.
    pub crop: Option<CropRegion>,
    /// The clusters the view keeps, after the crop.
    pub clusters: Option<ClusterFilter>,
}

/// Applies the segmentation: table removal (on the whole view, where the table dominates), then
/// the crop, then the small clusters' removal. An error when nothing is left.
pub fn segment_object(cloud: &PointCloud, segmentation: &Segmentation) -> Result<PointCloud> {
    let empty = |stage: &str| Error::InvalidCloud(format!("segmentation left no point after {stage}"));
    let mut current = cloud.clone();
    if let Some(fit) = &segmentation.table
        && let Some((plane, _)) = fit_plane(&current, fit)
    {
        let side = fit.up.map(|_| 1.0);
        current = remove_plane(&current, &plane, fit.threshold_m, side).ok_or_else(|| empty("removing the table"))?;
    }
    if let Some(region) = &segmentation.crop {
        current = crop(&current, region).ok_or_else(|| empty("cropping"))?;
    }
    if let Some(filter) = &segmentation.clusters {
        current = drop_small_clusters(&current, filter).ok_or_else(|| empty("dropping the clusters too small to be the object"))?;
    }
    Ok(current)
}
