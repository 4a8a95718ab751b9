//! Thin, flat tools held on their top face: the sliding plane is the tool's top face and its
//! border is the tool's outline, a few millimetres high.

use crate::support::{p3, prisms_cloud};
use inhand::geometry::{ObjectGrasp, Tolerance};
use inhand::planner::{Coverage, Goal, GoalContact, PlanTask, Planner, PlannerConfig, PushMotion, Rule};
use inhand::{Error, Infeasible};
use nalgebra::{Unit, Vector2, Vector3};
use std::f64::consts::FRAC_PI_2;

/// A flat knife: a 100 × 16 × 3 mm handle with a blunt end at x = −0.1, and a 2 mm blade
/// widening to 24 mm and ending in a point at x = 0.13.
fn knife() -> inhand::cloud::PointCloud {
    prisms_cloud(&[
        (vec![[-0.1, -0.008], [0.0, -0.008], [0.0, 0.008], [-0.1, 0.008]], 0.0, 0.003),
        (vec![[-0.002, -0.012], [0.09, -0.012], [0.13, 0.0], [0.09, 0.012], [-0.002, 0.012]], 0.0005, 0.0025),
    ])
}

fn top_grasp(x: f64, angle: f64) -> ObjectGrasp {
    ObjectGrasp { contact: p3(x, 0.0, 0.003), closing_axis: Unit::new_normalize(-Vector3::z()), angle }
}

fn task(initial: ObjectGrasp, offset_x: f64) -> PlanTask<'static> {
    let goal = Goal { contact: GoalContact::Offset(Vector2::new(offset_x, 0.0)), angle: initial.angle };
    PlanTask { initial, goal, tolerance: None, pusher_side: None, admissibility: None }
}

#[test]
fn a_flat_knife_slides_along_its_handle_towards_its_blunt_end() {
    let config = PlannerConfig::default();
    let mut planner = Planner::new(knife(), Coverage::Full, config.clone()).unwrap();
    // The finger across the handle, at the handle's root; the goal 60 mm towards the blunt end.
    let initial = top_grasp(-0.01, FRAC_PI_2);
    let plan = planner.plan(&task(initial, -0.06)).unwrap();
    assert!(!plan.pushes.is_empty());
    // The pusher pushes the blunt end (x = −0.1) towards the blade: the fingertip slides −x.
    let first = &plan.pushes[0];
    assert!(matches!(first.motion, PushMotion::Translation(t) if t.x < 0.0), "{:?}", first.motion);
    assert!((first.point.point_object.x + 0.1).abs() < 0.004, "{}", first.point.point_object);
    let context = planner.context(&initial.contact, &initial.closing_axis).unwrap();
    super::check::assert_obeys_rules(&context, &plan, &config, &Tolerance::from_paper(config.delta, config.r_delta));
}

#[test]
fn a_slide_towards_the_pointed_end_is_infeasible_and_says_why() {
    let config = PlannerConfig::default();
    let mut planner = Planner::new(knife(), Coverage::Full, config).unwrap();
    // From the handle, 90 mm towards the point: no face there has a normal along the blade.
    let outcome = planner.plan(&task(top_grasp(-0.07, FRAC_PI_2), 0.09));
    let Err(Error::Infeasible(Infeasible::NoPlan(explanation))) = outcome else { panic!("{outcome:?}") };
    let counts = explanation.candidate_counts();
    assert!(counts.total() > 0, "{}", explanation.summary());
    assert!(counts.get(Rule::Eta) + counts.get(Rule::NoBorder) + counts.get(Rule::NormalAway) > 0, "{}", explanation.summary());
}

#[test]
fn the_ycb_spatula_slides_along_its_handle_towards_its_blunt_end() {
    let s = crate::support::scenario("ycb_spatula");
    let config = PlannerConfig::default();
    let mut planner = Planner::new(s.object.cloud().unwrap(), Coverage::Full, config.clone()).unwrap();
    // On the handle's top face, the finger across it. The handle runs from the blade (x ≈ 0)
    // to its rounded end at (−0.18, −0.04) in the object frame: (−0.966, +0.258); the sliding
    // plane's y is the object's −y for this closing axis. The goal: 40 mm along the handle.
    let initial = ObjectGrasp { contact: p3(-0.08, -0.066, 0.02), closing_axis: Unit::new_normalize(-Vector3::z()), angle: -1.31 };
    let along = Vector2::new(-0.966, -0.258);
    let goal = Goal { contact: GoalContact::Offset(along * 0.04), angle: initial.angle };
    let plan = planner.plan(&PlanTask { initial, goal, tolerance: None, pusher_side: None, admissibility: None }).unwrap();
    assert!(!plan.pushes.is_empty());
    // Every push slides the fingertip towards the end, pushed at the handle's end.
    for push in &plan.pushes {
        let PushMotion::Translation(t) = push.motion else { panic!("{:?}", push.motion) };
        assert!(t.normalize().dot(&along) > 0.9, "{t}");
        assert!(push.point.point_object.x < -0.17, "{}", push.point.point_object);
    }
    let context = planner.context(&initial.contact, &initial.closing_axis).unwrap();
    super::check::assert_obeys_rules(&context, &plan, &config, &Tolerance::from_paper(config.delta, config.r_delta));
}
