//! A closed loop holding on to its plan: the pushes left after a slip, re-anchored on the new
//! grasp and checked again, or a new plan when they no longer pass the rules.

use super::check;
use crate::support::{boxes_cloud, p3};
use inhand::geometry::{ObjectGrasp, Tolerance};
use inhand::planner::{Continuation, Coverage, Goal, GoalContact, Plan, PlanTask, Planner, PlannerConfig, PushMotion, SearchKind};
use nalgebra::{Point3, Unit, Vector2, Vector3};

const TOP: f64 = 0.005;
const ANGLE: f64 = -2.35;
/// A closed loop's tolerance: δ less its uncertainty margin, r_Δ / 2.
const TOLERANCE: Tolerance = Tolerance { position: 0.004, angle: 0.085 };

/// A 200 × 200 mm plate: only its four faces' normals are feasible translation directions.
fn plate_planner() -> Planner {
    Planner::new(boxes_cloud(&[([0.0, 0.0, 0.0], [0.1, 0.1, TOP])]), Coverage::Full, PlannerConfig::default()).unwrap()
}

fn task_from(contact: Point3<f64>, goal: Point3<f64>) -> PlanTask<'static> {
    PlanTask {
        initial: ObjectGrasp { contact, closing_axis: Unit::new_normalize(-Vector3::z()), angle: ANGLE },
        goal: Goal { contact: GoalContact::Contact(goal), angle: ANGLE },
        tolerance: Some(TOLERANCE),
        pusher_side: None,
        admissibility: None,
    }
}

fn translation(plan: &Plan, i: usize) -> Vector2<f64> {
    match plan.pushes[i].motion {
        PushMotion::Translation(t) => t,
        PushMotion::Rotation(r) => panic!("push {i} is a rotation by {r}"),
    }
}

/// The first plan, from the plate's centre to 60 mm along both faces' normals, and the grasp its
/// first push left when the object slipped: half of the way, 2 mm aside.
fn slipped_first_push(planner: &mut Planner, goal: Point3<f64>) -> (Plan, Point3<f64>) {
    let plan = planner.plan(&task_from(p3(0.0, 0.0, TOP), goal)).unwrap();
    assert_eq!(plan.pushes.len(), 2, "one push along each face's normal: {:?}", plan.pushes);
    let t = translation(&plan, 0);
    let aside = Vector2::new(-t.y, t.x).normalize() * 0.002;
    let slipped = plan.plane.to_object(&(t * 0.5 + aside), 0.0);
    (plan, slipped)
}

#[test]
fn a_push_that_fell_short_is_finished_and_the_plan_goes_on_along_its_faces() {
    let mut planner = plate_planner();
    let config = planner.config().clone();
    let goal = p3(0.06, 0.06, TOP);
    let (plan, slipped) = slipped_first_push(&mut planner, goal);
    let continuation = Continuation::after_first_push(&plan, &plan.pushes[0]).expect("a push is left");
    let task = task_from(slipped, goal);
    let held = planner.plan_continuing(&task, Some(&continuation)).unwrap();
    assert_eq!(held.search, SearchKind::Continued, "{:?}", held.pushes);
    // The rest of the first push (half of it), then the second push along its own direction:
    // turning the second towards the goal would leave η.
    assert_eq!(held.pushes.len(), 2, "{:?}", held.pushes);
    let (first, second) = (translation(&plan, 0), translation(&plan, 1));
    let finish = translation(&held, 0);
    assert!((finish - first * 0.5).norm() < 1e-6, "finishes the first push: {finish} of {first}");
    let along = translation(&held, 1);
    assert!(inhand::geometry::angle_between(&along, &second) < 1e-6, "along the second push: {along} vs {second}");
    let context = planner.context(&slipped, &task.initial.closing_axis).unwrap();
    check::assert_obeys_rules(&context, &held, &config, &TOLERANCE);
}

#[test]
fn a_continuation_that_breaks_a_rule_gives_way_to_a_new_plan() {
    let mut planner = plate_planner();
    let config = planner.config().clone();
    let goal = p3(0.06, 0.06, TOP);
    let (plan, _) = slipped_first_push(&mut planner, goal);
    let continuation = Continuation::after_first_push(&plan, &plan.pushes[0]).expect("a push is left");
    // The first push overshot by 30 mm: the push left, turned to the goal, leaves η, and there
    // is nothing to finish.
    let first = translation(&plan, 0);
    let overshot = plan.plane.to_object(&(first * 1.5), 0.0);
    let task = task_from(overshot, goal);
    let replanned = planner.plan_continuing(&task, Some(&continuation)).unwrap();
    assert_ne!(replanned.search, SearchKind::Continued, "{:?}", replanned.pushes);
    assert_eq!(replanned, planner.plan(&task).unwrap(), "the new plan is the one without a continuation");
    let context = planner.context(&overshot, &task.initial.closing_axis).unwrap();
    check::assert_obeys_rules(&context, &replanned, &config, &TOLERANCE);
}
