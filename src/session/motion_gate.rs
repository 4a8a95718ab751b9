//! The innovation gate of the grasp estimate: a registered grasp is compared with the grasp the
//! push should have produced, under the registration's covariance plus the spread of a real
//! push's motion around the planned one (slip, section V). A registration that is confident and
//! far from any plausible motion (a wrong minimum on a nearly symmetric object fits as tightly as
//! the right one) is not trusted on one look: a second look must agree with it first.

use crate::geometry::{PlanarGrasp, wrap_angle};
use crate::perception::GraspEstimate;
use nalgebra::{Matrix3, Vector3};

/// How far a measured motion may stray from the planned one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionGate {
    /// One-sigma spread of a push's real motion around the planned one, as a fraction of the
    /// planned motion (the simulator's slip and rotation slip are relative errors of this kind).
    pub slip_fraction: f64,
    /// One-sigma spread of the contact with no motion planned (a push's contact settling, the
    /// pusher's touch), metres.
    pub floor_m: f64,
    /// One-sigma spread of the angle with no motion planned, radians.
    pub floor_rad: f64,
    /// Squared Mahalanobis distance a plausible motion stays below: χ²(3) at 99.9 %.
    pub chi2: f64,
}

impl Default for MotionGate {
    fn default() -> Self {
        Self { slip_fraction: 0.3, floor_m: 0.005, floor_rad: 0.05, chi2: 16.27 }
    }
}

impl MotionGate {
    /// The squared Mahalanobis distance of `measured` from `predicted` (the planned motion from
    /// `before`), under the measurement's covariance plus the motion's spread; `None` when the
    /// measurement has no covariance.
    pub fn distance_squared(&self, measured: &GraspEstimate, predicted: &PlanarGrasp, before: &PlanarGrasp) -> Option<f64> {
        let planned_m = (predicted.contact - before.contact).norm();
        let planned_rad = wrap_angle(predicted.angle - before.angle).abs();
        let sigma_m = self.floor_m + self.slip_fraction * planned_m;
        let sigma_rad = self.floor_rad + self.slip_fraction * planned_rad;
        let spread = Matrix3::from_diagonal(&Vector3::new(sigma_m * sigma_m, sigma_m * sigma_m, sigma_rad * sigma_rad));
        mahalanobis_squared(&measured.grasp, predicted, &(measured.covariance? + spread))
    }

    /// Whether two looks at the same grasp agree: their difference within the gate under the
    /// sum of their covariances (and the floors, for the frames' own noise).
    pub fn agree(&self, a: &GraspEstimate, b: &GraspEstimate) -> bool {
        let floors = Matrix3::from_diagonal(&Vector3::new(1e-6, 1e-6, 1e-4));
        let (Some(ca), Some(cb)) = (a.covariance, b.covariance) else { return false };
        mahalanobis_squared(&a.grasp, &b.grasp, &(ca + cb + floors)).is_some_and(|d2| d2 < self.chi2)
    }
}

fn mahalanobis_squared(a: &PlanarGrasp, b: &PlanarGrasp, covariance: &Matrix3<f64>) -> Option<f64> {
    let e = Vector3::new(a.contact.x - b.contact.x, a.contact.y - b.contact.y, wrap_angle(a.angle - b.angle));
    let d2 = e.dot(&(covariance.try_inverse()? * e));
    d2.is_finite().then_some(d2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose;
    use nalgebra::{Point3, Vector2};

    fn estimate(x: f64, angle: f64, sigma_m: f64) -> GraspEstimate {
        GraspEstimate {
            grasp: PlanarGrasp::new(Vector2::new(x, 0.0), angle),
            contact_object: Point3::origin(),
            object_in_fingertip: Pose::identity(),
            position_sigma_m: sigma_m,
            angle_sigma_rad: sigma_m * 10.0,
            covariance: Some(Matrix3::from_diagonal(&Vector3::new(sigma_m * sigma_m, sigma_m * sigma_m, 100.0 * sigma_m * sigma_m))),
            trusted: true,
        }
    }

    #[test]
    fn a_push_that_slipped_is_plausible_a_wrong_minimum_is_not() {
        let gate = MotionGate::default();
        let before = PlanarGrasp::new(Vector2::zeros(), 0.0);
        let predicted = PlanarGrasp::new(Vector2::new(0.02, 0.0), 0.0);
        // A 30 % slip of a 2 cm push.
        let slipped = gate.distance_squared(&estimate(0.014, 0.0, 3e-4), &predicted, &before).expect("a covariance");
        assert!(slipped < gate.chi2, "{slipped}");
        // 8 cm and a quarter turn away.
        let wrong = gate.distance_squared(&estimate(0.10, 1.5, 3e-4), &predicted, &before).expect("a covariance");
        assert!(wrong > gate.chi2, "{wrong}");
        let no_covariance = GraspEstimate { covariance: None, ..estimate(0.02, 0.0, 3e-4) };
        assert!(gate.distance_squared(&no_covariance, &predicted, &before).is_none());
    }

    #[test]
    fn two_looks_agree_within_their_noise_only() {
        let gate = MotionGate::default();
        assert!(gate.agree(&estimate(0.10, 1.5, 3e-4), &estimate(0.1005, 1.5, 3e-4)));
        assert!(!gate.agree(&estimate(0.10, 1.5, 3e-4), &estimate(0.02, 0.0, 3e-4)));
    }
}
