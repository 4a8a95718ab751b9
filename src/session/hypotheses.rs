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

/// When `tightest` (the best fit of a view) lies far from any plausible motion, the registration
/// among `results` that explains the view about as well and lies nearest the planned motion:
/// `surprise` is its squared Mahalanobis distance from the predicted grasp
/// ([`super::MotionGate::distance_squared`]), `seen` the share of its points that land where
/// earlier frames looked and match the model ([`super::overlap_gate::seen_overlap`]). About as
/// well: converged within the camera's noise ([`TIGHT_RMSE_M`]), matching at least
/// [`COMPARABLE_OVERLAP`] of the view and of the seen share that `tightest` matches.
///
/// The view cannot tell such fits apart, the motion can (issue 15, items 3 and 6): a box
/// turned half a turn shows the face its back had, and with the back face not yet in a
/// perceived model, the pose the push did not reach (the front face where the back now is)
/// fits tighter than the true one, whose points over the unseen face match nothing. Among fits
/// the view allows, the prior on the motion decides; the tightest fit wins only when nothing
/// plausible explains the view as well (a real jump leaves the planned pose matching a fraction
/// of the view), and then a second look must confirm it.
pub(super) fn least_surprising(
    results: &[IcpResult],
    tightest: &IcpResult,
    seen: impl Fn(&IcpResult) -> Option<f64>,
    surprise: impl Fn(&IcpResult) -> Option<f64>,
) -> Option<IcpResult> {
    let seen_by_tightest = seen(tightest);
    let comparable = |r: &IcpResult| {
        r.status == IcpStatus::Converged
            && r.rmse <= TIGHT_RMSE_M
            && r.inlier_ratio >= COMPARABLE_OVERLAP * tightest.inlier_ratio
            && seen_by_tightest.is_none_or(|best| seen(r).is_some_and(|s| s >= COMPARABLE_OVERLAP * best))
    };
    results
        .iter()
        .filter(|r| comparable(r))
        .filter_map(|r| surprise(r).map(|d2| (d2, r)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, r)| *r)
}

/// A fit explains a view about as well as the tightest one when it matches this fraction of
/// what that one matches (the half-turned box's true pose: 0.87 of its flip's inliers).
const COMPARABLE_OVERLAP: f64 = 0.85;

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
    fn of_the_fits_that_explain_a_view_as_well_the_one_nearest_the_planned_motion_is_least_surprising() {
        // The tightest fit sits 5 cm from the planned motion; one nearly as good sits on it.
        let tightest = result(IcpStatus::Converged, 0.05, 0.99, 0.0008);
        let near = result(IcpStatus::Converged, 0.0, 0.87, 0.0012);
        let surprise = |r: &IcpResult| Some((r.target_from_source.translation.x / 0.005).powi(2));
        let all_seen = |_: &IcpResult| Some(0.9);
        let chosen = least_surprising(&[tightest, near], &tightest, all_seen, surprise).expect("two comparable fits");
        assert_eq!(chosen.target_from_source.translation.x, 0.0);
        // A fit matching much less of the view (a real jump leaves the planned pose so), or less
        // of what earlier frames saw, one that did not converge, or one beyond the camera's noise
        // explains the view worse, however near the planned motion.
        let partial = result(IcpStatus::Converged, 0.0, 0.6, 0.0012);
        let contradicted = |r: &IcpResult| Some(if r.target_from_source.translation.x == 0.0 { 0.5 } else { 0.9 });
        let unconverged = result(IcpStatus::NotConverged, 0.0, 0.87, 0.0012);
        let loose = result(IcpStatus::Converged, 0.0, 0.87, 0.004);
        for (others, seen) in [([partial], all_seen as fn(&IcpResult) -> Option<f64>), ([near], contradicted), ([unconverged], all_seen), ([loose], all_seen)] {
            let pool = [tightest, others[0]];
            assert_eq!(least_surprising(&pool, &tightest, seen, surprise).expect("the tightest").target_from_source.translation.x, 0.05);
        }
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
