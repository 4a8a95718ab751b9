//! The overlap test of a registration. The ICP's own test asks only for a floor
//! (`icp.min_inlier_ratio`); the view must also match the model over
//! [`PerceptionConfig::min_view_overlap`] of its points, or over
//! [`PerceptionConfig::min_seen_overlap`] of those that land where earlier frames looked (on the
//! model, or in space they saw free). A view after a turn shows surface no frame has seen: its
//! points land in unknown space and say nothing against the fit, while a wrong fit puts points
//! where an earlier frame saw through (the free-space violation that pose-hypothesis
//! verification counts). Anything else is refused as [`IcpStatus::InsufficientOverlap`].

use super::perception_config::PerceptionConfig;
use crate::cloud::PointCloud;
use crate::perception::{DepthViewSpace, IcpResult, IcpStatus};
use crate::planner::ObservedSpace;

/// `result` as the overlap test leaves it: refused (`InsufficientOverlap`) when it matched too
/// little of `view_world` (module docs).
pub(super) fn overlap_gate(config: &PerceptionConfig, space: &DepthViewSpace, view_world: &PointCloud, mut result: IcpResult) -> IcpResult {
    if result.status != IcpStatus::Converged || result.inlier_ratio >= config.min_view_overlap {
        return result;
    }
    if seen_overlap(space, view_world, &result).is_none_or(|seen| seen < config.min_seen_overlap) {
        result.status = IcpStatus::InsufficientOverlap;
        result.converged = false;
    }
    result
}

/// The fraction of the view's points that the registration puts where earlier frames looked
/// (on the model or in space they saw free) that match the model; `None` before any frame.
pub(super) fn seen_overlap(space: &DepthViewSpace, view_world: &PointCloud, result: &IcpResult) -> Option<f64> {
    if space.views() == 0 {
        return None;
    }
    let contradicting = view_world.points().iter().filter(|p| space.is_free(&(result.target_from_source * *p))).count();
    Some(result.inliers as f64 / (result.inliers + contradicting).max(1) as f64)
}

#[cfg(test)]
mod tests {
    use super::super::estimator::exact_registration;
    use super::*;
    use crate::geometry::Pose;
    use crate::perception::{CameraIntrinsics, HiddenBodies};
    use nalgebra::Point3;

    /// One frame: a 5×5-pixel camera at the origin looking along +z at a wall 1 m away (in
    /// front of the wall is seen free, behind it unknown).
    fn space_seeing_a_wall() -> DepthViewSpace {
        let intrinsics = CameraIntrinsics { width: 5, height: 5, fx: 5.0, fy: 5.0, cx: 2.5, cy: 2.5, depth_scale: 0.001 };
        let mut space = DepthViewSpace::new();
        space.add_view(vec![1000; 25], intrinsics, Pose::identity(), HiddenBodies::default());
        space
    }

    /// 40 points matched the model (on the wall); 60 more at depth `unmatched_z`: behind the
    /// wall (surface no frame saw) or, for a wrong fit, in front of it (where the frame saw
    /// through).
    fn view(unmatched_z: f64) -> PointCloud {
        let wall = (0..40).map(|i| Point3::new(0.001 * i as f64, 0.0, 1.0));
        let rest = (0..60).map(|i| Point3::new(0.001 * i as f64, 0.01, unmatched_z));
        PointCloud::new(wall.chain(rest).collect(), None).expect("a cloud")
    }

    #[test]
    fn a_view_matching_under_half_is_trusted_only_when_the_rest_was_never_seen() {
        let (config, space) = (PerceptionConfig::default(), space_seeing_a_wall());
        let fit = IcpResult { inliers: 40, inlier_ratio: 0.4, ..exact_registration(100) };
        let behind = overlap_gate(&config, &space, &view(1.2), fit);
        assert_eq!(behind.status, IcpStatus::Converged, "the unmatched points are new surface");
        let in_front = overlap_gate(&config, &space, &view(0.6), fit);
        assert_eq!(in_front.status, IcpStatus::InsufficientOverlap, "the unmatched points lie where the frame saw through");
        assert!(!in_front.converged);
        // Without any frame, under half of the view is refused.
        assert_eq!(overlap_gate(&config, &DepthViewSpace::new(), &view(1.2), fit).status, IcpStatus::InsufficientOverlap);
        // Half of the view or more needs no test.
        let half = IcpResult { inlier_ratio: 0.5, ..fit };
        assert_eq!(overlap_gate(&config, &space, &view(0.6), half).status, IcpStatus::Converged);
    }
}
