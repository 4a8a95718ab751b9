//! The robust cost of a view at fixed poses, without iterating: how well each of many candidate
//! poses explains a view, for a global search (re-localisation after the object jumped in the
//! hand, where a local registration from the expected pose has nothing near to converge to).
//!
//! The cost is [`super::register`]'s own: the Geman-McClure kernel of the point-to-plane
//! residual, ρ(r) = r² / (s² + r²) in [0, 1), against the coarse model, with a point that finds no
//! model point within the radius, or one facing away, at the kernel's ceiling 1.

use super::IcpTarget;
use super::icp::find_match;
use crate::cloud::PointCloud;
use crate::geometry::Pose;
use rayon::prelude::*;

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
    let index = target.coarse_index();
    let s2 = kernel_m * kernel_m;
    let normals = source.normals().filter(|_| target.has_oriented_normals());
    let min_cosine = max_normal_angle_deg.to_radians().cos();
    candidates
        .par_iter()
        .map(|pose| {
            if source.is_empty() {
                return 1.0;
            }
            let mut hint = u32::MAX;
            let total: f64 = source
                .points()
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let moved = pose * p;
                    let moved_normal = normals.map(|n| pose.rotation * n[i]);
                    let Some(found) = find_match(index, &moved, moved_normal, (radius_m, min_cosine), hint) else {
                        return 1.0;
                    };
                    hint = found.slot;
                    if !found.faces_alike {
                        return 1.0;
                    }
                    let r = found.residual(&moved);
                    r * r / (s2 + r * r)
                })
                .sum();
            total / source.len() as f64
        })
        .collect()
}
