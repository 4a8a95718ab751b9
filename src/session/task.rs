//! The task of a session: where the grasp starts and where it must go, in the object frame, and
//! the planner's view of a grasp estimate (the sliding plane at the estimated contact).

use crate::geometry::{angle_of, unit_at, wrap_angle, ObjectGrasp, PlanarGrasp, Pose, SlidingPlane, Tolerance};
use crate::perception::planar_grasp;
use crate::planner::{Goal, GoalContact, PlannerConfig};
use crate::scenario::Scenario;
use crate::Result;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector2, Vector3};
use std::f64::consts::PI;

/// The largest tilt of an estimated closing axis from the task's that re-plans ignore, radians.
pub(super) const AXIS_NOISE_RAD: f64 = 0.035;

/// c0 and cd of a scenario, fixed for the whole session.
#[derive(Debug, Clone)]
pub struct Task {
    /// The sliding-plane frame at p̃0: every reported <p, α> is in it.
    pub plane: SlidingPlane,
    /// c0 as the grasp pose: the object in the fingertip frame F at the start.
    pub initial_object_in_fingertip: Pose,
    /// p̃_d, object frame.
    pub goal_contact_object: Point3<f64>,
    /// cd in the task plane.
    pub goal: PlanarGrasp,
    /// The planner's parameters (δ and r_Δ also make the reached test).
    pub planner: PlannerConfig,
}

impl Task {
    /// The task of a scenario.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self> {
        let grasp = &scenario.grasp;
        let plane = SlidingPlane::new(grasp.contact, &grasp.closing_axis)?;
        let finger_direction = plane.direction_to_object(&unit_at(grasp.angle));
        let initial_object_in_fingertip =
            crate::sim::object_in_fingertip(&grasp.contact, &grasp.closing_axis, &finger_direction)?;
        let goal_contact_object = match scenario.goal.contact {
            GoalContact::Offset(offset) => plane.to_object(&offset, 0.0),
            GoalContact::Contact(p) => p,
        };
        let goal = PlanarGrasp::new(plane.project(&goal_contact_object), scenario.goal.angle);
        Ok(Self { plane, initial_object_in_fingertip, goal_contact_object, goal, planner: scenario.planner.clone() })
    }

    /// The reached test of DESIGN with both tolerances reduced by `margin` (the estimate's
    /// uncertainty), so that a stop means the true grasp is there.
    pub fn reached_with_margin(&self, grasp: &PlanarGrasp, position_margin: f64, angle_margin: f64) -> bool {
        self.tolerance_with_margin(position_margin, angle_margin).reached(grasp, &self.goal)
    }

    /// δ and r_Δ / 2 of the task, each reduced by its margin (never below zero).
    pub fn tolerance_with_margin(&self, position_margin: f64, angle_margin: f64) -> Tolerance {
        let tolerance = Tolerance::from_paper(self.planner.delta, self.planner.r_delta);
        Tolerance {
            position: (tolerance.position - position_margin).max(0.0),
            angle: (tolerance.angle - angle_margin).max(0.0),
        }
    }

    /// The in-plane position error and the absolute angle error of `grasp` against cd.
    pub fn errors(&self, grasp: &PlanarGrasp) -> (f64, f64) {
        ((grasp.contact - self.goal.contact).norm(), crate::geometry::wrap_angle(grasp.angle - self.goal.angle).abs())
    }

    /// The planar grasp of an `object_in_fingertip` pose in the task plane.
    pub fn grasp_of(&self, object_in_fingertip: &Pose) -> PlanarGrasp {
        planar_grasp(object_in_fingertip, &self.plane).0
    }

    /// The planner's c0 and cd for a re-plan from the grasp `object_in_fingertip`: the contact
    /// and closing axis it implies in the object frame, the angle expressed in the sliding plane
    /// at that contact. The grasp moves in SE(2) about the closing axis (section III-B): an
    /// estimated axis within [`AXIS_NOISE_RAD`] of the task's is registration noise, and the
    /// task's axis is kept (so the planner keeps its index); a larger tilt is planned as
    /// estimated. cd is the motion the loop's reached test measures in the task plane (the
    /// contact's offset to p̃_d and the turn to α_d), carried into the estimated plane by the
    /// rotation from the task's axis to it: the planner then calls a grasp reached exactly when
    /// the loop does, and never returns an empty plan for a grasp the loop calls not reached.
    pub fn replan_grasps(&self, object_in_fingertip: &Pose) -> Result<(ObjectGrasp, Goal)> {
        let fingertip_in_object = object_in_fingertip.inverse();
        let contact = fingertip_in_object * Point3::origin();
        let estimated_axis = fingertip_in_object.rotation * Vector3::z();
        let task_axis = self.plane.normal();
        let closing_axis = if estimated_axis.angle(&task_axis) <= AXIS_NOISE_RAD { task_axis } else { estimated_axis };
        let plane = SlidingPlane::new(contact, &closing_axis)?;
        let finger = plane.project_direction(&(fingertip_in_object.rotation * Vector3::x()));
        let initial = ObjectGrasp {
            contact,
            closing_axis: nalgebra::Unit::new_normalize(closing_axis),
            angle: angle_of(&finger),
        };
        let current = self.grasp_of(object_in_fingertip);
        let tilt = UnitQuaternion::rotation_between(&task_axis, &closing_axis)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(self.plane.axes().0), PI));
        let offset = tilt * self.plane.direction_to_object(&(self.goal.contact - current.contact));
        let goal = Goal {
            contact: GoalContact::Contact(contact + offset),
            angle: wrap_angle(initial.angle + wrap_angle(self.goal.angle - current.angle)),
        };
        Ok((initial, goal))
    }
}

/// The object pose in F after a push that moves the fingertip on the object by `translation`
/// (sliding-plane frame `plane`) and turns the finger by `rotation`: the object moves by −t and
/// turns by −r about z_F through the contact (DESIGN signs).
pub fn predicted_object_in_fingertip(
    object_in_fingertip: &Pose,
    plane: &SlidingPlane,
    translation: &Vector2<f64>,
    rotation: f64,
) -> Pose {
    let t_fingertip = object_in_fingertip.rotation * plane.direction_to_object(translation);
    let slide = Pose::from_parts(Translation3::from(-t_fingertip), UnitQuaternion::identity());
    let turn = Pose::rotation(Vector3::z() * -rotation);
    turn * slide * object_in_fingertip
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predicted_motion_moves_the_contact_by_plus_t_and_the_angle_by_plus_r() {
        let plane = SlidingPlane::new(Point3::new(0.0, 0.0, 0.01), &-Vector3::z()).unwrap();
        let grasp = crate::sim::object_in_fingertip(&Point3::new(0.0, 0.0, 0.01), &-Vector3::z(), &Vector3::y()).unwrap();
        let before = planar_grasp(&grasp, &plane).0;
        let slid = predicted_object_in_fingertip(&grasp, &plane, &Vector2::new(0.03, -0.01), 0.0);
        let after = planar_grasp(&slid, &plane).0;
        assert!((after.contact - before.contact - Vector2::new(0.03, -0.01)).norm() < 1e-12);
        let turned = predicted_object_in_fingertip(&grasp, &plane, &Vector2::zeros(), 0.3);
        let after = planar_grasp(&turned, &plane).0;
        assert!((after.angle - before.angle - 0.3).abs() < 1e-12);
        assert!((after.contact - before.contact).norm() < 1e-12);
    }

    /// The task of a push along a plane at z = 0.01, the grasp turned by 1 rad and moved 4 cm.
    fn task() -> Task {
        let (contact, axis) = (Point3::new(0.0, 0.0, 0.01), -Vector3::z());
        let plane = SlidingPlane::new(contact, &axis).unwrap();
        let initial_object_in_fingertip = crate::sim::object_in_fingertip(&contact, &axis, &plane.direction_to_object(&unit_at(0.2))).unwrap();
        let goal = PlanarGrasp::new(Vector2::new(0.04, 0.01), 1.2);
        let goal_contact_object = plane.to_object(&goal.contact, 0.0);
        Task { plane, initial_object_in_fingertip, goal_contact_object, goal, planner: PlannerConfig::default() }
    }

    proptest::proptest! {
        /// Whatever the estimate's tilt, the re-plan's goal is as far from its start, in
        /// distance and in turn, as the loop's reached test measures: the planner's plan is
        /// empty exactly when the loop calls the grasp reached.
        #[test]
        fn a_replans_goal_is_as_far_as_the_loop_measures(
            slide in proptest::array::uniform2(-0.05f64..0.05),
            turn in -3.0f64..3.0,
            tilt in 0.0f64..0.4,
            tilt_direction in 0.0f64..std::f64::consts::TAU,
        ) {
            let task = task();
            let moved = predicted_object_in_fingertip(&task.initial_object_in_fingertip, &task.plane, &Vector2::from(slide), turn);
            // The estimated closing axis tilted about a line in the finger's plane through the contact.
            let tilted = Pose::rotation(Vector3::new(tilt_direction.cos(), tilt_direction.sin(), 0.0) * tilt) * moved;
            let (initial, goal) = task.replan_grasps(&tilted).unwrap();
            let planner_plane = SlidingPlane::new(initial.contact, &initial.closing_axis).unwrap();
            let GoalContact::Contact(goal_contact) = goal.contact else { panic!("a contact goal") };
            let (distance, angle) = task.errors(&task.grasp_of(&tilted));
            proptest::prop_assert!((planner_plane.project(&goal_contact).norm() - distance).abs() < 1e-12);
            proptest::prop_assert!((wrap_angle(goal.angle - initial.angle).abs() - angle).abs() < 1e-12);
        }
    }
}
