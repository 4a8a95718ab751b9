//! What a session reports about itself against the simulator's truth: the outcome (the true
//! grasp's errors against cd, the last estimate's against the truth) and how honest the
//! estimates' uncertainty was.

use super::estimator::Estimate;
use super::source::GroundTruth;
use super::task::Task;
use super::SessionConfig;
use crate::cloud::PointCloud;
use crate::geometry::{PlanarGrasp, Pose, wrap_angle};
use crate::perception::{DepthFrame, GraspEstimate};
use crate::record::{EstimateCalibration, SessionOutcome, Verdict};
use nalgebra::{Matrix3, Vector3};

/// What the loop counted.
pub(super) struct Counts {
    /// Pushes executed.
    pub pushes: usize,
    /// Plans made (the first included).
    pub plans: usize,
    /// What was checked against the truth on the way.
    pub checks: TruthChecks,
}

/// What the loop checks against the simulator's truth as it goes.
#[derive(Debug, Clone, Default)]
pub(super) struct TruthChecks {
    /// The registered estimates against the truth ([`count_calibration`]).
    pub calibration: EstimateCalibration,
    /// Per segmented frame, the fraction of the object's view that showed the robot.
    pub robot_point_fractions: Vec<f64>,
    /// Per registered estimate, its contact's distance from the truth, metres ...
    pub registered_errors_m: Vec<f64>,
    /// ... and its angle's, radians.
    pub registered_errors_rad: Vec<f64>,
}

impl TruthChecks {
    /// Counts a registered `estimate` against the truth of its frame ([`count_calibration`]).
    pub(super) fn estimate(&mut self, config: &SessionConfig, task: &Task, truth: &dyn GroundTruth, estimate: &Estimate) {
        if estimate.registration.is_some() {
            let true_grasp = task.grasp_of(&truth.object_in_fingertip());
            count_calibration(&mut self.calibration, config, &estimate.grasp, &true_grasp);
            let (position, angle) = grasp_errors(&estimate.grasp.grasp, &true_grasp);
            self.registered_errors_m.push(position);
            self.registered_errors_rad.push(angle);
        }
    }

    /// Counts the robot's points left in `view`, the object view segmented from `frame` and
    /// placed with the camera pose `camera_in_world`.
    pub(super) fn view(&mut self, truth: &dyn GroundTruth, (view, camera_in_world): (&PointCloud, &Pose), frame: &DepthFrame) {
        if let Some(robot) = truth.robot_points(view.points(), frame, camera_in_world) {
            self.robot_point_fractions.push(robot as f64 / view.len().max(1) as f64);
        }
    }
}

/// The session's result: errors of the true grasp (the simulator's `truth`, else the last
/// `estimate`) against cd, and of the last estimate against the truth.
pub(super) fn session_outcome(
    task: &Task,
    truth: Option<PlanarGrasp>,
    estimate: Option<PlanarGrasp>,
    counts: Counts,
    verdict: Verdict,
    seed: u64,
) -> SessionOutcome {
    let truth = truth.or(estimate);
    let (position_error_m, angle_error_rad) = truth.map_or((f64::INFINITY, f64::INFINITY), |g| task.errors(&g));
    let (estimate_error_m, estimate_error_rad) = match (estimate, truth) {
        (Some(e), Some(t)) => grasp_errors(&e, &t),
        _ => (f64::INFINITY, f64::INFINITY),
    };
    SessionOutcome {
        success: truth.is_some_and(|g| task.reached_with_margin(&g, 0.0, 0.0)),
        seed,
        pushes_executed: counts.pushes,
        replans: counts.plans.saturating_sub(1),
        position_error_m,
        angle_error_rad,
        estimate_error_m,
        estimate_error_rad,
        verdict,
        calibration: counts.checks.calibration,
        robot_point_fractions: counts.checks.robot_point_fractions,
        registered_errors_m: counts.checks.registered_errors_m,
        registered_errors_rad: counts.checks.registered_errors_rad,
    }
}

/// How far `estimate` is from `truth`: the contacts' distance, metres, and |wrap(Δα)|, radians.
fn grasp_errors(estimate: &PlanarGrasp, truth: &PlanarGrasp) -> (f64, f64) {
    ((estimate.contact - truth.contact).norm(), wrap_angle(estimate.angle - truth.angle).abs())
}

/// Counts a registered `estimate` against the `truth` of its frame, under the uncertainty the
/// loop acts on: the estimate's covariance and the floors of the systematic errors it does not
/// see ([`SessionConfig::min_position_uncertainty_m`], [`SessionConfig::min_angle_uncertainty_rad`]).
fn count_calibration(
    calibration: &mut EstimateCalibration,
    config: &SessionConfig,
    estimate: &GraspEstimate,
    truth: &PlanarGrasp,
) {
    let (floor_m, floor_rad) = (config.min_position_uncertainty_m, config.min_angle_uncertainty_rad);
    let floors = Matrix3::from_diagonal(&Vector3::new(floor_m.powi(2), floor_m.powi(2), floor_rad.powi(2)));
    let believed = GraspEstimate { covariance: estimate.covariance.map(|c| c + floors), ..*estimate };
    if let Some(covered) = believed.covers(truth) {
        calibration.checked += 1;
        calibration.covered += usize::from(covered);
    }
}
