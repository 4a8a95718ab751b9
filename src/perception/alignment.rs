//! The robust cost of a view at fixed poses, without iterating: how well each of many candidate
//! poses explains a view, for a global search (re-localisation after the object jumped in the
//! hand, where a local registration from the expected pose has nothing near to converge to) and
//! for the direct search against the space earlier frames saw free ([`super::fit_to_free_space`]).
//!
//! The cost is [`super::register`]'s own: the Geman-McClure kernel of the point-to-plane
//! residual, ρ(r) = r² / (s² + r²) in [0, 1), against the model, with a point that finds no
//! model point within the radius, or one facing away, at the kernel's ceiling 1.

use super::IcpTarget;
use super::icp::find_match;
use super::voxel_index::VoxelIndex;
use crate::cloud::PointCloud;
use crate::geometry::Pose;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

/// The per-point robust cost against one of a target's indexes (module docs).
pub(super) struct RobustCost<'a> {
    index: &'a VoxelIndex,
    radius_m: f64,
    kernel_squared: f64,
    /// The cosine two normals must reach, when the source's are compared with the target's.
    min_cosine: Option<f64>,
}

impl<'a> RobustCost<'a> {
    /// Against `index`, correspondences within `radius_m`, kernel scale `kernel_m`, normals at
    /// most `max_normal_angle_deg` apart when `compare_normals` (both sides have them, as in
    /// [`super::register`]).
    pub(super) fn new(index: &'a VoxelIndex, radius_m: f64, kernel_m: f64, max_normal_angle_deg: f64, compare_normals: bool) -> Self {
        let min_cosine = compare_normals.then(|| max_normal_angle_deg.to_radians().cos());
        Self { index, radius_m, kernel_squared: kernel_m * kernel_m, min_cosine }
    }

    /// The cost of one moved source point (with its moved normal), searched from `hint` (a
    /// slot, `u32::MAX` for none), which it updates to the match found.
    pub(super) fn of_point(&self, moved: &Point3<f64>, moved_normal: Option<Vector3<f64>>, hint: &mut u32) -> f64 {
        let moved_normal = moved_normal.filter(|_| self.min_cosine.is_some());
        let Some(found) = find_match(self.index, moved, moved_normal, (self.radius_m, self.min_cosine.unwrap_or(-1.0)), *hint) else {
            return 1.0;
        };
        *hint = found.slot;
        if !found.faces_alike {
            return 1.0;
        }
        let r = found.residual(moved);
        r * r / (self.kernel_squared + r * r)
    }
}

/// The mean robust cost of `source` at each of `candidates` (target_from_source poses) against
/// `target`'s coarse model: correspondences within `radius_m`, kernel scale `kernel_m`, normals
/// at most `max_normal_angle_deg` apart (when both sides have them, as in [`super::register`]).
/// 1 for an empty source.
pub fn alignment_costs(
    source: &PointCloud,
    target: &IcpTarget,
    candidates: &[Pose],
    radius_m: f64,
    kernel_m: f64,
    max_normal_angle_deg: f64,
) -> Vec<f64> {
    let compare_normals = source.normals().is_some() && target.has_oriented_normals();
    let cost = RobustCost::new(target.coarse_index(), radius_m, kernel_m, max_normal_angle_deg, compare_normals);
    candidates
        .par_iter()
        .map(|pose| {
            if source.is_empty() {
                return 1.0;
            }
            let mut hint = u32::MAX;
            let normals = source.normals();
            let total: f64 = source
                .points()
                .iter()
                .enumerate()
                .map(|(i, p)| cost.of_point(&(pose * p), normals.map(|n| pose.rotation * n[i]), &mut hint))
                .sum();
            total / source.len() as f64
        })
        .collect()
}
