//! A plan checked push by push against the rules of sections III-E and III-F, on the slice at
//! the plan's initial contact (the plan's frame).

use inhand::geometry::{cross2, PlanarGrasp, Tolerance};
use inhand::planner::{Plan, PlannerConfig, PlanningContext, PushMotion};

/// Asserts that every push of `plan` passes the rules and that the plan ends reached.
pub(crate) fn assert_obeys_rules(context: &PlanningContext<'_>, plan: &Plan, config: &PlannerConfig, tolerance: &Tolerance) {
    let grasp = assert_pushes_obey_rules(context, plan, config);
    assert!(tolerance.reached(&grasp, &plan.goal), "the plan ends reached: {grasp:?} against {:?}", plan.goal);
}

/// Asserts that every push of `plan` passes the rules, one after the other, and ends at the
/// plan's final grasp; returns it.
pub(crate) fn assert_pushes_obey_rules(context: &PlanningContext<'_>, plan: &Plan, config: &PlannerConfig) -> PlanarGrasp {
    let finger = inhand::planner::finger::FingerModel { length: config.finger_length, width: config.finger_width };
    let mut grasp = plan.initial;
    for (i, push) in plan.pushes.iter().enumerate() {
        assert!((push.before.contact - grasp.contact).norm() < 1e-9, "push {i} starts where the last ended");
        assert!(inhand::geometry::wrap_angle(push.before.angle - grasp.angle).abs() < 1e-9, "push {i} starts at the last angle");
        match push.motion {
            PushMotion::Rotation(r) => {
                assert!(!finger.sweep_collides(context.slice(), &grasp, r), "push {i}: the rotation's sector is free");
                let n = push.point.normal_plane;
                let u = push.point.direction_plane;
                assert!(n.dot(&u) < 0.0, "push {i}: the pusher pushes into the surface");
                assert!(cross2(&n, &u).abs() <= config.eta_rotation + 1e-9, "push {i}: within η_rotation");
                let torque = cross2(&(push.point.point_plane - grasp.contact), &u);
                assert!(torque * r < 0.0, "push {i}: the push turns the object by −r");
                grasp = PlanarGrasp::new(grasp.contact, grasp.angle + r);
            }
            PushMotion::Translation(t) => {
                let d = t.normalize();
                let n = push.point.normal_plane;
                assert!(n.dot(&d) > 0.0, "push {i}: n·d > 0");
                assert!(cross2(&n, &d).abs() <= config.eta + 1e-9, "push {i}: within η");
                assert!((push.point.direction_plane + d).norm() < 1e-9, "push {i}: the pusher moves along −d");
                assert!(context.translation_push(&grasp, &d).is_ok(), "push {i}: a feasible push at its start");
                let end = grasp.contact + t;
                assert!(context.segment_admissible(&grasp.contact, &end, grasp.angle).is_ok(), "push {i}: an admissible slide");
                grasp = PlanarGrasp::new(end, grasp.angle);
            }
        }
    }
    assert!((grasp.contact - plan.final_grasp.contact).norm() < 1e-9);
    assert!(inhand::geometry::wrap_angle(grasp.angle - plan.final_grasp.angle).abs() < 1e-9);
    grasp
}
