//! Why a registration is not trusted, said in the terms a user of the grasp knows: what motion
//! in the sliding plane the view did not constrain, or how little of the view matched the model
//! (every refused registration explains itself).

use super::overlap_gate::seen_overlap;
use super::perception_config::PerceptionConfig;
use crate::cloud::PointCloud;
use crate::geometry::SlidingPlane;
use crate::perception::{DepthViewSpace, IcpResult, IcpStatus};
use nalgebra::{Vector2, Vector3};

/// Why the registration `r` of `view_world` is not trusted, in the terms of the grasp's sliding
/// `plane` (what the view did not constrain, or how little of it matched the model).
pub(super) fn refusal(config: &PerceptionConfig, space: &DepthViewSpace, plane: &SlidingPlane, r: &IcpResult, view_world: &PointCloud) -> String {
    let icp = &config.icp;
    match r.status {
        IcpStatus::Converged => "converged".into(),
        IcpStatus::NotConverged => format!("NotConverged: still moving after {} iterations", r.iterations),
        IcpStatus::InsufficientOverlap => {
            let seen = seen_overlap(space, view_world, r)
                .map_or(String::new(), |seen| format!(" ({seen:.2} of its points that land where earlier frames looked)"));
            format!(
                "InsufficientOverlap: {} points, {:.2} of the view{seen}, matched the model; {} and {:.2} of the view needed, or {:.2} of those points",
                r.inliers, r.inlier_ratio, icp.min_inliers, config.min_view_overlap, config.min_seen_overlap
            )
        }
        IcpStatus::Degenerate => {
            let what = r.weakest_motion.map_or("a motion".to_string(), |m| {
                let turn = Vector3::new(m[0], m[1], m[2]).dot(&plane.normal()) * r.span_m;
                let (ex, ey) = plane.axes();
                let t = Vector3::new(m[3], m[4], m[5]);
                let slide = Vector2::new(t.dot(&ex), t.dot(&ey));
                if turn.abs() >= slide.norm() {
                    "the turn about the closing axis".to_string()
                } else {
                    let u = slide / slide.norm();
                    format!("the slide along ({:+.2}, {:+.2}) in the sliding plane", u.x, u.y)
                }
            });
            format!("Degenerate: the view does not constrain {what} (conditioning {:.1e} < {:.1e})", r.conditioning, icp.min_conditioning)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use super::super::estimator::exact_registration;
    use nalgebra::{Point3, Vector6};

    #[test]
    fn a_refused_registration_says_what_the_view_did_not_constrain() {
        let plane = SlidingPlane::new(Point3::origin(), &Vector3::z()).expect("a plane");
        let (ex, _) = plane.axes();
        let (config, space) = (PerceptionConfig::default(), DepthViewSpace::new());
        let view = PointCloud::new(vec![Point3::origin()], None).expect("a cloud");
        let mut result = exact_registration(400);
        result.status = IcpStatus::Degenerate;
        result.conditioning = 1e-5;
        result.weakest_motion = Some(Vector6::new(0.0, 0.0, 0.0, ex.x, ex.y, ex.z));
        let why = refusal(&config, &space, &plane, &result, &view);
        assert!(why.contains("the slide along (+1.00, +0.00) in the sliding plane"), "{why}");
        result.weakest_motion = Some(Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0));
        assert!(refusal(&config, &space, &plane, &result, &view).contains("the turn about the closing axis"));
        result.status = IcpStatus::InsufficientOverlap;
        result.inlier_ratio = 0.2;
        assert!(refusal(&config, &space, &plane, &result, &view).contains("0.20 of the view"), "{}", refusal(&config, &space, &plane, &result, &view));
    }
}
