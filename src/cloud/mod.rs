//! Point clouds: points with optional normals, validated once at the boundary (section III-D's P).
//!
//! [`PointCloud::new`] refuses empty clouds and non-finite coordinates, so the planner and
//! perception never see them. Spatial queries go through [`SpatialGrid`], a hashed voxel grid whose
//! radius-bounded nearest-neighbour search is what eq. 1, eq. 2, normal estimation and ICP need.

mod delta;
mod grid;
mod mesh;
mod normals;
mod ply;
mod voxel;

pub use delta::{CloudDelta, CloudPoint};
pub use grid::SpatialGrid;
pub use mesh::{load_mesh, sample_surface, MeshSampling};
pub use normals::estimate_normals;
pub use ply::{read_ply, write_ply};
pub use voxel::voxel_downsample;

use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};

/// A set of 3-D points in one frame (named by whoever holds it), with optional unit normals.
#[derive(Debug, Clone, PartialEq)]
pub struct PointCloud {
    points: Vec<Point3<f64>>,
    normals: Option<Vec<Vector3<f64>>>,
}

impl PointCloud {
    /// A validated cloud: non-empty, finite, and as many normals as points when given.
    pub fn new(points: Vec<Point3<f64>>, normals: Option<Vec<Vector3<f64>>>) -> Result<Self> {
        if points.is_empty() {
            return Err(Error::InvalidCloud("the cloud has no points".into()));
        }
        if let Some(i) = points.iter().position(|p| !p.coords.iter().all(|c| c.is_finite())) {
            return Err(Error::InvalidCloud(format!("point {i} is not finite ({})", points[i])));
        }
        if let Some(normals) = &normals {
            if normals.len() != points.len() {
                return Err(Error::InvalidCloud(format!(
                    "{} normals for {} points",
                    normals.len(),
                    points.len()
                )));
            }
            if let Some(i) = normals.iter().position(|n| !n.iter().all(|c| c.is_finite())) {
                return Err(Error::InvalidCloud(format!("normal {i} is not finite")));
            }
        }
        Ok(Self { points, normals })
    }

    /// The points.
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// The normals, when known.
    pub fn normals(&self) -> Option<&[Vector3<f64>]> {
        self.normals.as_deref()
    }

    /// Number of points (never zero).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: a `PointCloud` is never empty.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The same cloud with normals replaced.
    pub fn with_normals(self, normals: Vec<Vector3<f64>>) -> Result<Self> {
        Self::new(self.points, Some(normals))
    }

    /// The cloud expressed in another frame: `target_from_source` maps these coordinates.
    pub fn transformed(&self, target_from_source: &Pose) -> Self {
        Self {
            points: self.points.iter().map(|p| target_from_source * p).collect(),
            normals: self
                .normals
                .as_ref()
                .map(|ns| ns.iter().map(|n| target_from_source.rotation * n).collect()),
        }
    }

    /// The axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = self.points[0];
        let mut hi = self.points[0];
        for p in &self.points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        (lo, hi)
    }

    /// The points (and normals) selected by `keep`, or `None` when nothing is kept.
    pub fn filtered(&self, mut keep: impl FnMut(usize, &Point3<f64>) -> bool) -> Option<Self> {
        let indices: Vec<usize> =
            (0..self.points.len()).filter(|&i| keep(i, &self.points[i])).collect();
        self.select(&indices)
    }

    /// The points (and normals) at `indices`, or `None` when `indices` is empty.
    pub fn select(&self, indices: &[usize]) -> Option<Self> {
        if indices.is_empty() {
            return None;
        }
        Some(Self {
            points: indices.iter().map(|&i| self.points[i]).collect(),
            normals: self.normals.as_ref().map(|ns| indices.iter().map(|&i| ns[i]).collect()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_and_nan_clouds_are_refused() {
        assert!(matches!(PointCloud::new(vec![], None), Err(Error::InvalidCloud(_))));
        let nan = vec![Point3::new(0.0, f64::NAN, 0.0)];
        assert!(matches!(PointCloud::new(nan, None), Err(Error::InvalidCloud(_))));
        let one = vec![Point3::origin()];
        assert!(PointCloud::new(one.clone(), Some(vec![])).is_err());
        assert!(PointCloud::new(one, Some(vec![Vector3::z()])).is_ok());
    }
}
