//! The paper's four examples (section V, Figs. 6-13) on the shipped scenarios: the structure of
//! each plan, not just that one exists.

use crate::support::scenario;
use inhand::geometry::{angle_between, Tolerance};
use inhand::planner::{in_hand_path, Plan, PlanRequest, Planner, PushMotion, SearchKind};
use inhand::scenario::Scenario;
use nalgebra::Vector2;

fn plan(s: &Scenario) -> Plan {
    let cloud = s.object.cloud().unwrap();
    let request = PlanRequest { cloud: &cloud, coverage: s.object.coverage, initial: s.grasp, goal: s.goal, admissibility: None };
    in_hand_path(&request, &s.planner).unwrap()
}

fn translation(motion: &PushMotion) -> Vector2<f64> {
    match motion {
        PushMotion::Translation(t) => *t,
        PushMotion::Rotation(r) => panic!("expected a translation, got a rotation by {r}"),
    }
}

fn assert_reached(plan: &Plan, s: &Scenario) {
    let tolerance = Tolerance::from_paper(s.planner.delta, s.planner.r_delta);
    assert!(tolerance.reached(&plan.final_grasp, &plan.goal), "{:?} vs {:?}", plan.final_grasp, plan.goal);
}

#[test]
fn hammer_needs_a_single_translation_push_at_the_head() {
    let s = scenario("paper_hammer");
    let plan = plan(&s);
    assert_eq!(plan.pushes.len(), 1, "{:#?}", plan.pushes);
    let t = translation(&plan.pushes[0].motion);
    assert!((t - Vector2::new(0.06, 0.0)).norm() < 1e-9, "the push slides the contact onto the goal: {t}");
    // The pusher pushes the far face of the head (x = 0.15) along −d = −x.
    let push = &plan.pushes[0].point;
    assert!((push.point_object.x - 0.15).abs() < 0.003, "{}", push.point_object);
    assert!((push.direction_plane + Vector2::x()).norm() < 1e-9);
    assert!(plan.rotations.iter().all(|r| *r == 0.0));
    assert_reached(&plan, &s);
}

#[test]
fn glue_bottle_needs_two_pushes_because_the_direct_direction_is_infeasible() {
    let s = scenario("paper_glue_bottle");
    let mut planner = Planner::new(s.object.cloud().unwrap(), s.object.coverage, s.planner.clone()).unwrap();
    let context = planner.context(&s.grasp.contact, &s.grasp.closing_axis).unwrap();
    let offset = match s.goal.contact {
        inhand::planner::GoalContact::Offset(v) => v,
        _ => unreachable!("the scenario gives an offset"),
    };
    let start = inhand::geometry::PlanarGrasp::new(Vector2::zeros(), s.grasp.angle);
    assert!(context.translation_push(&start, &offset.normalize()).is_err(), "the direct push must be infeasible");

    let plan = plan(&s);
    assert_eq!(plan.pushes.len(), 2, "{:#?}", plan.pushes);
    let first = translation(&plan.pushes[0].motion);
    let second = translation(&plan.pushes[1].motion);
    // First along the bottle's axis towards the goal's side, then sideways towards the goal.
    assert!(angle_between(&first, &-Vector2::x()) < 1e-6, "{first}");
    assert!(angle_between(&second, &Vector2::y()) < 1e-6, "{second}");
    assert!(first.norm() > second.norm());
    assert_reached(&plan, &s);
}

#[test]
fn plug_box_is_reached_by_pushes_against_its_faces_only() {
    let s = scenario("paper_plug_box");
    let plan = plan(&s);
    // The greedy Algorithm 3 alternates between the two faces' normals, one push per t_Δ step
    // (five pushes); the same motion in runs takes one push along each.
    assert_eq!((plan.pushes.len(), plan.search), (2, SearchKind::Graph), "{:#?}", plan.pushes);
    let eta = s.planner.eta;
    for (i, push) in plan.pushes.iter().enumerate() {
        let t = translation(&push.motion);
        // Along a face's normal within η (the paper's rule, III-E), never across a corner.
        let off_axis = t.x.abs().min(t.y.abs()) / t.norm();
        assert!(off_axis <= eta, "push {i} is not along a face normal: {t}");
        // The push point lies on the face whose normal the push follows (120 × 80 mm box).
        let p = push.point.point_object;
        let on_face = if t.x.abs() > t.y.abs() { (p.x.abs() - 0.06).abs() < 0.003 } else { (p.y.abs() - 0.04).abs() < 0.003 };
        assert!(on_face, "push {i} at {p}");
        if i > 0 {
            let previous = translation(&plan.pushes[i - 1].motion);
            assert!(angle_between(&previous, &t) > 1e-6, "same-direction pushes must have been merged");
        }
    }
    assert_reached(&plan, &s);
}

#[test]
fn spatula_rotates_first_at_the_initial_contact_then_translates() {
    let s = scenario("paper_spatula");
    let plan = plan(&s);
    assert_eq!(plan.pushes.len(), 2, "{:#?}", plan.pushes);
    match plan.pushes[0].motion {
        PushMotion::Rotation(r) => assert!((r - 0.6).abs() < 1e-9, "rotation {r}"),
        PushMotion::Translation(t) => panic!("first push translates by {t}"),
    }
    assert_eq!(plan.pushes[0].before.contact, Vector2::zeros());
    let t = translation(&plan.pushes[1].motion);
    assert!((t - Vector2::new(0.05, 0.0)).norm() < 1e-9);
    assert!((plan.pushes[1].before.angle - plan.goal.angle).abs() < 1e-9, "translated at the new angle");
    // Along the finger direction (Fig. 4's d') the only push point is the blade's tip, whose arc
    // about the contact runs along the tip's face: a pusher there slides and jams the turn. The
    // push is at the blade's side instead, its arc pressing into the border within η_rotation.
    let push = &plan.pushes[0].point;
    let finger = plan.pushes[0].before.finger_direction();
    assert!(angle_between(&push.direction_plane, &finger).min(angle_between(&push.direction_plane, &-finger)) > 0.5);
    let rel = push.point_plane - plan.pushes[0].before.contact;
    // The finger turns by +0.6, the object by −0.6: clockwise, the arc along −perp(rel).
    let arc = -Vector2::new(-rel.y, rel.x);
    assert!(arc.dot(&push.normal_plane) < 0.0, "the arc presses into the border");
    assert!(angle_between(&arc, &-push.normal_plane).sin() <= s.planner.eta_rotation + 1e-9);
    assert!(rel.norm() > 0.15, "on the blade, far from the contact: {rel}");
    assert_reached(&plan, &s);
}
