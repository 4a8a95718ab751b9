//! One test per planning rule of sections III-D to III-G: each fails if its rule is broken.

use crate::support::{boxes_cloud, p3};
use inhand::cloud::PointCloud;
use inhand::geometry::{cross2, unit_at, ObjectGrasp, PlanarGrasp, Tolerance};
use inhand::planner::finger::FingerModel;
use super::check;
use inhand::planner::{
    in_hand_path, Coverage, Goal, GoalContact, PlanRequest, Planner, PlannerConfig, PushMotion, Rule, SearchKind,
};
use inhand::{Error, Infeasible};
use nalgebra::{Rotation2, Unit, Vector2, Vector3};
use std::f64::consts::FRAC_PI_2;

/// A 120 × 80 × 25 mm box centred at the origin.
fn plug_box() -> PointCloud {
    boxes_cloud(&[([0.0, 0.0, 0.0], [0.06, 0.04, 0.0125])])
}

fn top_grasp(x: f64, y: f64, top: f64, angle: f64) -> ObjectGrasp {
    ObjectGrasp { contact: p3(x, y, top), closing_axis: Unit::new_normalize(-Vector3::z()), angle }
}

fn request(cloud: &PointCloud, coverage: Coverage, initial: ObjectGrasp, goal: Goal) -> PlanRequest<'_> {
    PlanRequest { cloud, coverage, initial, goal, admissibility: None }
}

fn offset_goal(x: f64, y: f64, angle: f64) -> Goal {
    Goal { contact: GoalContact::Offset(Vector2::new(x, y)), angle }
}

#[test]
fn eta_rejects_an_oblique_translation_push() {
    let cloud = plug_box();
    let config = PlannerConfig::default();
    let grasp = top_grasp(0.0, 0.0, 0.0125, -FRAC_PI_2);
    let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&grasp.contact, &grasp.closing_axis).unwrap();
    let start = PlanarGrasp::new(Vector2::zeros(), grasp.angle);
    let turned = |degrees: f64| Rotation2::new(degrees.to_radians()) * Vector2::x();
    // sin 2° = 0.035 ≤ η = 0.06 < sin 5° = 0.087: the +x face admits the first, not the second.
    assert!(context.translation_push(&start, &turned(0.0)).is_ok());
    assert!(context.translation_push(&start, &turned(2.0)).is_ok());
    assert_eq!(context.translation_push(&start, &turned(5.0)).unwrap_err().rule, Rule::Eta);
    assert_eq!(context.translation_push(&start, &turned(-5.0)).unwrap_err().rule, Rule::Eta);
    // Towards a corner there is no face at all.
    let corner = context.translation_push(&start, &Vector2::new(0.06, 0.04).normalize()).unwrap_err();
    assert_eq!(corner.rule, Rule::NoBorder);
}

#[test]
fn translation_push_is_at_the_ray_exit_and_moves_the_object_along_minus_d() {
    let cloud = plug_box();
    let config = PlannerConfig::default();
    let grasp = top_grasp(0.01, 0.0, 0.0125, -FRAC_PI_2);
    let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&grasp.contact, &grasp.closing_axis).unwrap();
    let start = PlanarGrasp::new(Vector2::zeros(), grasp.angle);
    let push = context.translation_push(&start, &-Vector2::x()).unwrap();
    assert!((push.point_object.x + 0.06).abs() < 0.003, "on the −x face: {}", push.point_object);
    assert!(push.point_object.y.abs() < 0.003, "on the ray through the contact: {}", push.point_object);
    assert!((push.direction_plane - Vector2::x()).norm() < 1e-12, "the pusher moves along −d");
    assert!(push.normal_plane.dot(&-Vector2::x()) > 0.99, "outward normal n with n·d > 0");
}

#[test]
fn push_points_keep_clear_of_the_grasping_gripper() {
    let cloud = plug_box();
    let config = PlannerConfig::default();
    // The finger points along plane +x, so the +x face lies under the gripper. (From the box's
    // centre no push point's arc meets a face within η_rotation: from 2 cm along the finger the
    // side faces near the −x end are pushed.)
    let grasp = top_grasp(0.02, 0.0, 0.0125, 0.0);
    let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&grasp.contact, &grasp.closing_axis).unwrap();
    let start = PlanarGrasp::new(Vector2::zeros(), 0.0);
    assert_eq!(context.translation_push(&start, &Vector2::x()).unwrap_err().rule, Rule::NearGripper);
    assert!(context.translation_push(&start, &-Vector2::x()).is_ok());
    for r in [0.3, -0.3] {
        let push = context.rotation_push(&start, r).unwrap();
        let rel = push.point_plane - start.contact;
        let beside_gripper = cross2(&unit_at(0.0), &rel).abs() - config.finger_width / 2.0;
        assert!(rel.x < 0.0 || beside_gripper >= config.gripper_clearance, "{rel}");
    }
}

#[test]
fn rotational_push_follows_the_side_rule_of_fig_4() {
    let cloud = plug_box();
    let config = PlannerConfig::default();
    // 1 cm off the centre towards the end face the finger points away from (plane y = −object
    // y): from the centre no push point's arc meets the box within η_rotation.
    let grasp = top_grasp(0.0, -0.01, 0.0125, -FRAC_PI_2);
    let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&grasp.contact, &grasp.closing_axis).unwrap();
    let start = PlanarGrasp::new(Vector2::zeros(), grasp.angle);
    let finger = start.finger_direction();
    for rotation in [0.4, -0.4] {
        let push = context.rotation_push(&start, rotation).unwrap();
        let rel = push.point_plane - start.contact;
        // Torque about the contact turns the object by −rotation, so the finger turns by +rotation.
        let torque = cross2(&rel, &push.direction_plane);
        assert!(torque * rotation < 0.0, "rotation {rotation}: torque {torque}");
        // On the left of the finger the push runs along the finger for a positive rotation.
        let side = cross2(&finger, &rel).signum();
        let along = push.direction_plane.dot(&finger).signum();
        assert_eq!(side * along, rotation.signum(), "rotation {rotation} at {rel}");
        // The furthest valid point: at the box's end, not near the contact.
        assert!(rel.norm() > 0.05, "{rel}");
    }
}

/// A 200 × 200 × 10 mm plate with a block standing 20 mm above it, 30 mm from the origin at +60°.
fn plate_with_block() -> (PointCloud, f64) {
    let at = unit_at(60f64.to_radians()) * 0.03;
    let cloud = boxes_cloud(&[
        ([0.0, 0.0, 0.0], [0.1, 0.1, 0.005]),
        ([at.x, -at.y, 0.015], [0.006, 0.006, 0.01]),
    ]);
    (cloud, 0.005)
}

#[test]
fn a_rotation_whose_sector_hits_the_object_is_refused() {
    let (cloud, top) = plate_with_block();
    let config = PlannerConfig::default();
    let grasp = top_grasp(0.0, 0.0, top, 0.0);
    let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&grasp.contact, &grasp.closing_axis).unwrap();
    let slice = context.slice();
    let finger = FingerModel { length: config.finger_length, width: config.finger_width };
    let start = PlanarGrasp::new(Vector2::zeros(), 0.0);
    assert!(!finger.body_collides(slice, &start));
    assert!(finger.sweep_collides(slice, &start, 1.2), "sweeping over the block at +60°");
    assert!(!finger.sweep_collides(slice, &start, -1.2), "sweeping the other way is free");
    assert!(finger.body_collides(slice, &PlanarGrasp::new(Vector2::zeros(), 60f64.to_radians())));

    // The planner turns the free way, and reports that the blocked turn cannot be made.
    // (From the plate's centre no push point's arc meets its border within η_rotation, so the
    // plan slides the finger off the centre to turn.)
    let free = in_hand_path(&request(&cloud, Coverage::Full, grasp, offset_goal(0.0, 0.0, -1.2)), &config).unwrap();
    let turns: Vec<f64> = free.pushes.iter().filter_map(|p| if let PushMotion::Rotation(r) = p.motion { Some(r) } else { None }).collect();
    assert!(turns.iter().all(|r| *r < 0.0) && (turns.iter().sum::<f64>() + 1.2).abs() < 1e-9, "{:#?}", free.pushes);
    // The blocked turn cannot be made where the finger is: the greedy Algorithm 3 gives up, and
    // the lattice search slides the finger away from the block, turns there, and slides back.
    let greedy_only = PlannerConfig { max_graph_expansions: 0, ..config.clone() };
    let blocked = in_hand_path(&request(&cloud, Coverage::Full, grasp, offset_goal(0.0, 0.0, 1.2)), &greedy_only);
    let Err(Error::Infeasible(Infeasible::NoPlan(explanation))) = blocked else { panic!("{blocked:?}") };
    assert!(explanation.candidate_counts().get(Rule::SweepCollides) > 0, "{}", explanation.summary());
    let detour = in_hand_path(&request(&cloud, Coverage::Full, grasp, offset_goal(0.0, 0.0, 1.2)), &config).unwrap();
    assert_eq!(detour.search, SearchKind::Graph);
    assert!(detour.pushes.iter().any(|p| matches!(p.motion, PushMotion::Translation(_))), "{:#?}", detour.pushes);
    check::assert_obeys_rules(&context, &detour, &config, &Tolerance::from_paper(config.delta, config.r_delta));
}

#[test]
fn the_fingertip_never_slides_into_a_wall() {
    // A plate with a 15 mm high ridge across x = 0.03 for y ≥ −0.06 (plane y = −object y).
    let cloud = boxes_cloud(&[([0.0, 0.0, 0.0], [0.1, 0.1, 0.005]), ([0.03, 0.02, 0.0125], [0.004, 0.08, 0.0075])]);
    // The detour takes 13,094 configurations, more than the default budget of 10,000.
    let config = PlannerConfig { max_graph_expansions: 50_000, ..PlannerConfig::default() };
    let grasp = top_grasp(0.0, 0.0, 0.005, FRAC_PI_2);
    let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&grasp.contact, &grasp.closing_axis).unwrap();
    assert!(!context.segment_fingertip_admissible(&Vector2::zeros(), &Vector2::new(0.05, 0.0)));
    assert!(context.segment_fingertip_admissible(&Vector2::zeros(), &Vector2::new(-0.05, 0.0)));
    // The goal lies beyond the ridge: the plan goes round its end (plane y > 0.06).
    let plan = in_hand_path(&request(&cloud, Coverage::Full, grasp, offset_goal(0.06, 0.0, FRAC_PI_2)), &config).unwrap();
    let mut contact = Vector2::zeros();
    for t in &plan.translations {
        let next = contact + t;
        assert!(context.segment_fingertip_admissible(&contact, &next), "{contact} → {next} crosses the ridge");
        contact = next;
    }
    check::assert_obeys_rules(&context, &plan, &config, &Tolerance::from_paper(config.delta, config.r_delta));
}

#[test]
fn a_visible_goal_off_the_sliding_area_needs_a_regrasp() {
    let cloud = plug_box();
    let goal = Goal { contact: GoalContact::Contact(p3(0.0, 0.0, -0.0125)), angle: 0.0 };
    let result = in_hand_path(&request(&cloud, Coverage::Full, top_grasp(0.0, 0.0, 0.0125, 0.0), goal), &PlannerConfig::default());
    assert!(matches!(result, Err(Error::Infeasible(Infeasible::RegraspNeeded))), "{result:?}");
}

#[test]
fn an_invisible_goal_is_off_a_full_model_but_free_plane_in_a_partial_view() {
    // A partial view: the box's top face, with a hole (occluded) of radius 22 mm around the goal.
    let full = plug_box();
    let goal_object = p3(-0.03, 0.0, 0.0125);
    let partial = full
        .filtered(|i, p| full.normals().unwrap()[i].z > 0.9 && (p - goal_object).norm() > 0.022)
        .unwrap();
    let grasp = top_grasp(0.0, 0.0, 0.0125, -FRAC_PI_2);
    let goal = offset_goal(-0.03, 0.0, -FRAC_PI_2);
    let config = PlannerConfig::default();
    let as_full = in_hand_path(&request(&partial, Coverage::Full, grasp, goal), &config);
    assert!(matches!(as_full, Err(Error::Infeasible(Infeasible::GoalOffObject))), "{as_full:?}");
    let plan = in_hand_path(&request(&partial, Coverage::Partial, grasp, goal), &config).unwrap();
    assert!((plan.final_grasp.contact - Vector2::new(-0.03, 0.0)).norm() < 1e-9, "{:#?}", plan.pushes);
    // The push is at the box's real border, not at the rim of the occluded hole.
    assert!((plan.pushes[0].point.point_object.x + 0.06).abs() < 0.004, "{}", plan.pushes[0].point.point_object);
}

#[test]
fn bad_inputs_are_clear_errors() {
    let cloud = plug_box();
    let config = PlannerConfig::default();
    let goal = offset_goal(0.01, 0.0, 0.0);
    let far = top_grasp(0.5, 0.0, 0.0125, 0.0);
    let e = in_hand_path(&request(&cloud, Coverage::Full, far, goal), &config).unwrap_err();
    assert!(matches!(e, Error::InvalidGrasp(_)) && e.to_string().contains("max_contact_distance"), "{e}");
    let mut axis = top_grasp(0.0, 0.0, 0.0125, 0.0);
    axis.closing_axis = Unit::new_unchecked(Vector3::zeros());
    assert!(matches!(in_hand_path(&request(&cloud, Coverage::Full, axis, goal), &config), Err(Error::InvalidGrasp(_))));
    let nan_goal = offset_goal(f64::NAN, 0.0, 0.0);
    let e = in_hand_path(&request(&cloud, Coverage::Full, top_grasp(0.0, 0.0, 0.0125, 0.0), nan_goal), &config);
    assert!(matches!(e, Err(Error::InvalidGoal(_))));
    let bad_config = PlannerConfig { epsilon: -1.0, ..PlannerConfig::default() };
    let e = in_hand_path(&request(&cloud, Coverage::Full, top_grasp(0.0, 0.0, 0.0125, 0.0), goal), &bad_config);
    assert!(matches!(e, Err(Error::InvalidConfig(_))));
}

#[test]
fn a_slide_between_two_faces_normals_takes_fewer_pushes_than_the_greedy_staircase() {
    // A 200 × 200 mm plate: only its four faces' normals are feasible translation directions.
    // The goal lies between +x and +y, so the greedy Algorithm 3 alternates between them.
    let cloud = boxes_cloud(&[([0.0, 0.0, 0.0], [0.1, 0.1, 0.005])]);
    let config = PlannerConfig::default();
    let grasp = top_grasp(0.0, 0.0, 0.005, -2.35);
    let goal = offset_goal(0.03, 0.03, -2.35);
    let greedy_only = PlannerConfig { max_graph_expansions: 0, ..config.clone() };
    let greedy = in_hand_path(&request(&cloud, Coverage::Full, grasp, goal), &greedy_only).unwrap();
    assert_eq!(greedy.search, SearchKind::Greedy);
    assert!(greedy.pushes.len() >= 3, "the staircase: {:?}", greedy.pushes);
    let plan = in_hand_path(&request(&cloud, Coverage::Full, grasp, goal), &config).unwrap();
    assert_eq!(plan.search, SearchKind::Graph, "{:?}", plan.pushes);
    assert_eq!(plan.pushes.len(), 2, "one push along each face's normal: {:?}", plan.pushes);
    let mut planner = Planner::new(cloud.clone(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&grasp.contact, &grasp.closing_axis).unwrap();
    check::assert_obeys_rules(&context, &plan, &config, &Tolerance::from_paper(config.delta, config.r_delta));

    // A plan the greedy makes in the fewest pushes stays the greedy's (the paper's behaviour).
    let along_x = in_hand_path(&request(&cloud, Coverage::Full, grasp, offset_goal(0.05, 0.0, -2.35)), &config).unwrap();
    assert_eq!((along_x.search, along_x.pushes.len()), (SearchKind::Greedy, 1));
}
