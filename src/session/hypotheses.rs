//! Choosing among registrations from several starting guesses (the planned motion scaled, since
//! slip makes the real one differ; and the cells of a plane search): which one explains the view.

use crate::geometry::Pose;
use crate::perception::{IcpResult, IcpStatus};

/// Among converged registrations, those that fit about as well as the best (RMSE within
/// [`SIMILAR_FIT`]) are equally good explanations of the view (a slide along a nearly symmetric
/// object); of those, the one closest to the expected object pose wins. When none converged,
/// registrations that ran out of iterations while fitting tightly ([`is_tight_fit`]: a slow
/// creep along a weakly constrained direction, not a wrong match) are used the same way.
pub(super) fn most_plausible(results: &[IcpResult], expected_object_in_world: &Pose) -> Option<IcpResult> {
    let mut converged: Vec<&IcpResult> = results.iter().filter(|r| r.status == IcpStatus::Converged).collect();
    if converged.is_empty() {
        converged = results.iter().filter(|r| r.status == IcpStatus::NotConverged && is_tight_fit(r)).collect();
    }
    let best_rmse = converged.iter().map(|r| r.rmse).fold(f64::INFINITY, f64::min);
    let distance = |r: &IcpResult| {
        let object_in_world = r.target_from_source.inverse();
        (object_in_world.translation.vector - expected_object_in_world.translation.vector).norm()
            + 0.05 * object_in_world.rotation.angle_to(&expected_object_in_world.rotation)
    };
    converged
        .into_iter()
        .filter(|r| r.rmse <= best_rmse * SIMILAR_FIT)
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .copied()
}

/// Registrations whose RMSE is within this factor of the best fit equally well.
const SIMILAR_FIT: f64 = 1.2;

/// A registration explains the view tightly: nearly every point matched, within the camera's noise.
pub(super) fn is_tight_fit(r: &IcpResult) -> bool {
    r.inlier_ratio >= TIGHT_INLIER_RATIO && r.rmse <= TIGHT_RMSE_M
}

/// Inlier fraction of a tight fit.
const TIGHT_INLIER_RATIO: f64 = 0.9;
/// RMSE of a tight fit, metres (the Kinect model's noise is 1-2 mm at 1 m).
const TIGHT_RMSE_M: f64 = 0.0015;

#[cfg(test)]
mod tests {
    use super::*;

    fn result(status: IcpStatus, x: f64, inlier_ratio: f64, rmse: f64) -> IcpResult {
        IcpResult {
            target_from_source: Pose::translation(x, 0.0, 0.0),
            converged: status == IcpStatus::Converged,
            status,
            iterations: 10,
            inliers: 500,
            inlier_ratio,
            rmse,
            conditioning: 0.01,
            span_m: 0.1,
            centroid: nalgebra::Point3::origin(),
            covariance: None,
            weakest_motion: None,
        }
    }

    #[test]
    fn converged_registrations_win_over_tight_unconverged_ones() {
        let expected = Pose::identity();
        let results = [result(IcpStatus::NotConverged, 0.0, 0.99, 0.0005), result(IcpStatus::Converged, -0.01, 0.95, 0.0008)];
        let chosen = most_plausible(&results, &expected).expect("one converged");
        assert_eq!(chosen.status, IcpStatus::Converged);
    }

    #[test]
    fn without_a_converged_registration_only_a_tight_fit_is_used() {
        let expected = Pose::identity();
        let tight = [result(IcpStatus::NotConverged, -0.002, 0.97, 0.0006), result(IcpStatus::Degenerate, 0.0, 1.0, 0.0001)];
        let chosen = most_plausible(&tight, &expected).expect("a tight fit");
        assert_eq!(chosen.status, IcpStatus::NotConverged);
        let loose = [result(IcpStatus::NotConverged, 0.0, 0.6, 0.0006), result(IcpStatus::NotConverged, 0.0, 0.97, 0.004)];
        assert!(most_plausible(&loose, &expected).is_none(), "a loose or partial fit is not trusted");
    }
}
