//! Pushes that did not do what they were planned to do. After an executed push, the next trusted
//! estimate is compared with the push's planned motion; a push that moved the grasp by less than
//! [`INEFFECTIVE_FRACTION`] of it along the planned motion was pushed where the model is wrong
//! (the pusher met the object before the push point, or pressed a face the model does not have,
//! so its orbit or its travel slid off), and planning it again from the same estimate gives the
//! same push: the loop used to repeat it until the push budget was spent. Its push point is
//! remembered for the rest of the session, and every re-plan avoids it as it avoids push points
//! the pushing arm could not reach ([`super::reach::ArmReach`]); the step records list it among
//! the avoided points, so a replay plans around it too.

use super::SessionConfig;
use crate::geometry::{wrap_angle, SlidingPlane};
use crate::perception::GraspEstimate;
use crate::planner::{Push, PushMotion};
use nalgebra::Point3;

/// A push whose measured motion along its planned motion is below this fraction of it did not
/// work. A chosen figure: a push that misses its face moves the grasp by almost nothing (0 to
/// 0.3 % of a rotation on the YCB tools), while the simulator's slip of 0.3 (one sigma) leaves a
/// tenth of the motion 3 sigmas away; a push stopped part-way (a fifth of it, at the sliding
/// area's border) is not a push point to give up.
pub(super) const INEFFECTIVE_FRACTION: f64 = 0.1;

/// How many estimate sigmas (before and after, added) a planned motion must exceed to be judged:
/// a shorter one cannot be told from the estimates' noise.
const JUDGED_SIGMAS: f64 = 3.0;

/// The push points that failed so far, and the push waiting for its judgement.
#[derive(Debug, Default)]
pub(super) struct PushEffects {
    failed: Vec<Point3<f64>>,
    pending: Option<(SlidingPlane, Push, GraspEstimate)>,
}

impl PushEffects {
    /// `push` (planned in `plane`) was executed from the estimate `before`, and its guarded
    /// approach touched the object.
    pub(super) fn executed(&mut self, plane: &SlidingPlane, push: &Push, before: &GraspEstimate) {
        self.pending = Some((*plane, *push, before.clone()));
    }

    /// Judges the pending push against the estimate `after` it. When it moved the grasp by less
    /// than [`INEFFECTIVE_FRACTION`] of its motion, its push point is remembered and the reason
    /// is returned.
    pub(super) fn judge(&mut self, config: &SessionConfig, after: &GraspEstimate) -> Option<String> {
        let (plane, push, before) = self.pending.take()?;
        let sigma = |e: &GraspEstimate| (e.position_sigma_m.max(config.min_position_uncertainty_m), e.angle_sigma_rad.max(config.min_angle_uncertainty_rad));
        let ((p0, a0), (p1, a1)) = (sigma(&before), sigma(after));
        let (planned, done, noise, unit) = match push.motion {
            PushMotion::Translation(t) => {
                let along = plane.direction_to_object(&t.normalize());
                let moved = (after.contact_object - before.contact_object).dot(&along);
                (t.norm(), moved, p0 + p1, "mm")
            }
            PushMotion::Rotation(r) => (r.abs(), wrap_angle(after.grasp.angle - before.grasp.angle) * r.signum(), a0 + a1, "mrad"),
        };
        if !(planned > JUDGED_SIGMAS * noise && done < INEFFECTIVE_FRACTION * planned) {
            return None;
        }
        let point = push.point.point_object;
        self.failed.push(point);
        Some(format!(
            "the push at ({:.3}, {:.3}, {:.3}) moved the grasp {:.1} {unit} of the {:.1} planned: its point is avoided from now on",
            point.x,
            point.y,
            point.z,
            done * 1e3,
            planned * 1e3
        ))
    }

    /// The push points that did not work, object frame.
    pub(super) fn failed(&self) -> &[Point3<f64>] {
        &self.failed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{PlanarGrasp, Pose};
    use crate::planner::PushPoint;
    use nalgebra::{Matrix3, Vector2, Vector3};

    fn estimate(plane: &SlidingPlane, contact: Vector2<f64>, angle: f64) -> GraspEstimate {
        GraspEstimate {
            grasp: PlanarGrasp::new(contact, angle),
            contact_object: plane.to_object(&contact, 0.0),
            object_in_fingertip: Pose::identity(),
            position_sigma_m: 0.0005,
            angle_sigma_rad: 0.002,
            covariance: Some(Matrix3::identity() * 1e-7),
            trusted: true,
        }
    }

    fn push(plane: &SlidingPlane, motion: PushMotion) -> Push {
        let point = PushPoint {
            point_plane: Vector2::new(0.05, 0.0),
            point_object: plane.to_object(&Vector2::new(0.05, 0.0), 0.0),
            direction_plane: Vector2::new(-1.0, 0.0),
            normal_plane: Vector2::new(1.0, 0.0),
        };
        Push { motion, point, before: PlanarGrasp::new(Vector2::zeros(), 0.0) }
    }

    #[test]
    fn a_push_that_barely_moved_the_grasp_is_remembered_and_one_that_worked_is_not() {
        let config = SessionConfig::default();
        let plane = SlidingPlane::new(Point3::origin(), &Vector3::z()).unwrap();
        let start = estimate(&plane, Vector2::zeros(), 0.0);
        let mut effects = PushEffects::default();

        let translation = push(&plane, PushMotion::Translation(Vector2::new(0.02, 0.0)));
        effects.executed(&plane, &translation, &start);
        assert_eq!(effects.judge(&config, &estimate(&plane, Vector2::new(0.016, 0.001), 0.0)), None);
        assert!(effects.failed().is_empty());

        // A rotation of 0.6 rad that turned the grasp by 0.01 rad.
        let rotation = push(&plane, PushMotion::Rotation(-0.6));
        effects.executed(&plane, &rotation, &start);
        let why = effects.judge(&config, &estimate(&plane, Vector2::zeros(), -0.01)).expect("an ineffective push is reported");
        assert!(why.contains("10.0 mrad of the 600.0 planned"), "{why}");
        assert_eq!(effects.failed(), &[rotation.point.point_object]);

        // A translation that went the wrong way is ineffective too; nothing pending, nothing judged.
        effects.executed(&plane, &translation, &start);
        assert!(effects.judge(&config, &estimate(&plane, Vector2::new(-0.01, 0.0), 0.0)).is_some());
        assert_eq!(effects.judge(&config, &start), None);
        assert_eq!(effects.failed().len(), 2);
    }

    #[test]
    fn a_motion_within_the_estimates_noise_is_not_judged() {
        let config = SessionConfig::default();
        let plane = SlidingPlane::new(Point3::origin(), &Vector3::z()).unwrap();
        let start = estimate(&plane, Vector2::zeros(), 0.0);
        let mut effects = PushEffects::default();
        // 3 mm planned against sigmas of 1 mm (the floor) before and after.
        effects.executed(&plane, &push(&plane, PushMotion::Translation(Vector2::new(0.003, 0.0))), &start);
        assert_eq!(effects.judge(&config, &start), None);
        assert!(effects.failed().is_empty());
    }
}
