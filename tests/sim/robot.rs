//! The simulator's DualArm backend driven by the real controller (`control::execute_push`):
//! planned pushes move the simulated grasp as planned, a pusher that misses moves nothing, and
//! the guarded approach stops where the real surface is.

use crate::support::scenario;
use inhand::control::{self, DualArm, PushCommand, PushReport, PushStep, RobotConfig, StepOutcome};
use inhand::geometry::{angle_of, wrap_angle, ObjectGrasp, PlanarGrasp, SlidingPlane};
use inhand::nalgebra::{Point3, Unit, Vector2, Vector3};
use inhand::planner::{self, in_hand_path, PlanRequest};
use inhand::scenario::Scenario;
use inhand::sim::{sim_pusher_in_control_pusher, ObjectModel, ProceduralShape, SimConfig, SimRobot};

/// The default robot with a 10 ms control period (debug-build test time).
fn robot_config() -> RobotConfig {
    RobotConfig { control_period: 0.01, ..RobotConfig::default() }
}

/// The paper's plug box held as in `scenarios/paper_plug_box.toml`, in the default configuration.
fn plug_box_robot(sim: SimConfig) -> (SimRobot, Scenario) {
    let s = scenario("paper_plug_box");
    let robot = SimRobot::from_object_grasp(ObjectModel::procedural(ProceduralShape::PlugBox), &s.grasp, &robot_config(), sim)
        .unwrap();
    (robot, s)
}

fn plane_of(grasp: &ObjectGrasp) -> SlidingPlane {
    SlidingPlane::new(grasp.contact, &grasp.closing_axis).unwrap()
}

/// The true planar grasp of the simulated world in `plane` (DESIGN conventions).
fn truth(robot: &SimRobot, plane: &SlidingPlane) -> PlanarGrasp {
    let grasp = robot.world().object_in_fingertip();
    let finger_object = grasp.rotation.inverse() * Vector3::x();
    PlanarGrasp::new(plane.project(&robot.world().contact_in_object()), angle_of(&plane.project_direction(&finger_object)))
}

/// A planner push as a controller command, in the robot's current true grasp.
fn command_of(push: &planner::Push, plane: &SlidingPlane, robot: &SimRobot) -> PushCommand {
    let motion = match push.motion {
        planner::PushMotion::Translation(t) => control::PushMotion::Translation { distance: t.norm() },
        planner::PushMotion::Rotation(r) => control::PushMotion::Rotation { angle: -r },
    };
    PushCommand::from_object_frame(
        &robot.world().object_in_fingertip(),
        &push.point.point_object,
        &push.direction_object(plane),
        motion,
    )
    .unwrap()
}

/// A push given in the object frame (point, pusher direction) as a controller command.
fn object_push(robot: &SimRobot, point: Point3<f64>, direction: Vector3<f64>, motion: control::PushMotion) -> PushCommand {
    PushCommand::from_object_frame(&robot.world().object_in_fingertip(), &point, &direction, motion).unwrap()
}

fn steps(report: &PushReport) -> &[control::StepReport] {
    match report {
        PushReport::Executed { steps } => steps,
        PushReport::Unreachable { step, outcome } => panic!("unreachable at {step:?}: {outcome:?}"),
    }
}

fn execute(robot: &mut SimRobot, push: &PushCommand) -> PushReport {
    control::execute_push(robot, &robot_config(), push).unwrap()
}

#[test]
fn sim_pusher_tip_box_face_is_the_controller_pushing_face() {
    let (robot, _) = plug_box_robot(SimConfig::exact());
    let p = robot.control_pusher_in_world();
    let (tip, tip_in_pusher) = robot.world().config().gripper.pusher_tip();
    let tip_in_world = robot.world().pusher_in_world() * tip_in_pusher;
    // The box's +z face centre (in the box frame) is P's origin, its normal P's z axis.
    let face_centre = tip_in_world * Point3::new(0.0, 0.0, tip.half_extents.z);
    assert!((face_centre - Point3::from(p.translation.vector)).norm() < 1e-12, "{face_centre} vs {p}");
    assert!((tip_in_world.rotation * Vector3::z() - p.rotation * Vector3::z()).norm() < 1e-12);
    let offset = sim_pusher_in_control_pusher(&robot.world().config().gripper);
    assert!((offset.translation.vector - Vector3::new(-0.010, 0.0, -0.011)).norm() < 1e-12);
}

#[test]
fn construction_closes_the_fingers_on_half_the_grasp_width_and_places_the_object_by_fk() {
    let (robot, s) = plug_box_robot(SimConfig::exact());
    let arm = robot.grasping_arm();
    assert!((robot.finger_position(arm) - 0.0125).abs() < 1e-6, "the box is 25 mm thick");
    assert_eq!(robot.finger_position(robot.pusher_arm()), 0.0);
    let model = robot.model();
    let fk = model.arm(arm).tool_pose(&arm.joints(&robot.joint_positions()), &model.fingertip_in_flange(0.0125));
    let world_f = robot.world().fingertip_in_world();
    assert!((fk.translation.vector - world_f.translation.vector).norm() < 1e-12);
    assert!((robot.world().contact_in_object() - s.grasp.contact).norm() < 1e-9);
    // Too wide for the gripper: the hammer's head is 120 mm across.
    let across_head = ObjectGrasp {
        contact: Point3::new(0.13, 0.06, 0.0),
        closing_axis: Unit::new_normalize(-Vector3::y()),
        angle: 0.0,
    };
    let wide = SimRobot::from_object_grasp(ObjectModel::procedural(ProceduralShape::Hammer), &across_head, &robot_config(), SimConfig::exact());
    assert!(wide.is_err());
}

#[test]
fn non_finite_joint_velocities_are_refused_and_change_nothing() {
    let (mut robot, _) = plug_box_robot(SimConfig::exact());
    let q = robot.joint_positions();
    let mut bad = control::JointVector::zeros();
    bad[3] = f64::NAN;
    assert!(robot.command_joint_velocities(&bad, 0.01).is_err());
    assert!(robot.command_joint_velocities(&control::JointVector::zeros(), 0.0).is_err());
    assert_eq!(robot.joint_positions(), q);
    assert_eq!(robot.time(), 0.0);
}

#[test]
fn planned_translation_push_moves_the_true_contact_by_the_plan() {
    let (mut robot, s) = plug_box_robot(SimConfig::exact());
    let cloud = s.object.cloud().unwrap();
    let request = PlanRequest { cloud: &cloud, coverage: s.object.coverage, initial: s.grasp, goal: s.goal, admissibility: None };
    let plan = in_hand_path(&request, &s.planner).unwrap();
    let plane = plan.plane;
    let push = &plan.pushes[0];
    let planned = match push.motion {
        planner::PushMotion::Translation(t) => t,
        planner::PushMotion::Rotation(r) => panic!("first plug box push is a rotation by {r}"),
    };
    let before = truth(&robot, &plane);
    let command = command_of(push, &plane, &robot);
    let report = execute(&mut robot, &command);
    assert!(report.completed(), "{report:#?}");
    let after = truth(&robot, &plane);
    let moved = after.contact - before.contact;
    assert!((moved - planned).norm() < 1.5e-3, "moved {moved}, planned {planned}");
    assert!(wrap_angle(after.angle - before.angle).abs() < 1e-6);
    assert_eq!(robot.border_stops(), 0);
    assert!(robot.time() > 0.0);
}

/// The hammer of `paper_hammer.toml` in the default configuration points its head towards the
/// robot: the push at the head's far face needs the pusher 0.16 m in front of the base, beyond
/// the right arm's joint 2 limit. The model check refuses it and nothing moves.
/// The grasp the plan expects after its push `index`: the next push's `before`, or the final one.
fn planned_after(plan: &planner::Plan, index: usize) -> PlanarGrasp {
    plan.pushes.get(index + 1).map_or(plan.final_grasp, |next| next.before)
}

#[test]
fn planned_hammer_push_is_reachable_and_moves_the_grasp_as_planned() {
    let s = scenario("paper_hammer");
    let mut robot =
        SimRobot::from_object_grasp(ObjectModel::procedural(ProceduralShape::Hammer), &s.grasp, &robot_config(), SimConfig::exact())
            .unwrap();
    let cloud = s.object.cloud().unwrap();
    let request = PlanRequest { cloud: &cloud, coverage: s.object.coverage, initial: s.grasp, goal: s.goal, admissibility: None };
    let plan = in_hand_path(&request, &s.planner).unwrap();
    let before = truth(&robot, &plan.plane);
    let command = command_of(&plan.pushes[0], &plan.plane, &robot);
    let report = execute(&mut robot, &command);
    assert!(report.completed(), "{report:#?}");
    let after = truth(&robot, &plan.plane);
    let expected = planned_after(&plan, 0);
    let moved = (after.contact - before.contact).norm() + wrap_angle(after.angle - before.angle).abs();
    assert!(moved > 1e-3, "the push moved the grasp: {before:?} -> {after:?}");
    assert!((after.contact - expected.contact).norm() < 3e-3, "contact {:?}, planned {:?}", after.contact, expected.contact);
    assert!(wrap_angle(after.angle - expected.angle).abs() < 3f64.to_radians(), "angle {}, planned {}", after.angle, expected.angle);
}

#[test]
fn rotational_push_turns_the_finger_angle_by_the_planned_rotation() {
    let (mut robot, s) = plug_box_robot(SimConfig::exact());
    let plane = plane_of(&s.grasp);
    // The box's −x face at y = −0.03, pushed along +x: about the contact (0.02, 0.01) a turn
    // of the object about z_F presses there when its velocity has a +x component.
    let point = Point3::new(-0.06, -0.03, 0.0125);
    let direction = Vector3::x();
    let object_angle = -0.2; // about z_F (= −z_object)
    let push = object_push(&robot, point, direction, control::PushMotion::Rotation { angle: object_angle });
    let lever = push.point_in_fingertip.coords.xy();
    let press = Vector2::new(-lever.y, lever.x).dot(&push.direction_in_fingertip) * object_angle;
    assert!(press > 0.0, "the test's push must press: {press}");
    let before = truth(&robot, &plane);
    let report = execute(&mut robot, &push);
    assert!(report.completed(), "{report:#?}");
    let after = truth(&robot, &plane);
    let turned = wrap_angle(after.angle - before.angle);
    // DESIGN: turning the object by −r turns α by +r.
    assert!((turned + object_angle).abs() < 2f64.to_radians(), "turned {turned}");
    let slid = (after.contact - before.contact).norm();
    assert!(slid < 1.5e-3, "a rotation keeps the contact (up to tracking errors): slid {slid}");
}

#[test]
fn a_pusher_that_misses_moves_nothing_and_finds_no_contact() {
    let (mut robot, _) = plug_box_robot(SimConfig::exact());
    let before = robot.world().object_in_fingertip();
    // 3 cm beyond the box's +y side (|y| ≤ 0.04), along +x past the −x face.
    let push = object_push(&robot, Point3::new(-0.06, 0.07, 0.0125), Vector3::x(), control::PushMotion::Translation { distance: 0.02 });
    let report = execute(&mut robot, &push);
    let steps = steps(&report);
    assert_eq!(steps[1].step, PushStep::GuardedApproach);
    assert_eq!(steps[1].outcome, StepOutcome::NoContact, "{steps:#?}");
    assert!(steps.iter().all(|s| s.step != PushStep::Push));
    let after = robot.world().object_in_fingertip();
    assert_eq!(before, after, "the object must not move");
}

/// Runs a 2 cm translation along +x (object) at the box's −x face whose push point is estimated
/// at x = `estimated_x` (the real face is at −0.06); the guarded approach's outcome and the
/// contact's motion along the plane's x.
fn push_with_estimate(estimated_x: f64) -> (StepOutcome, f64) {
    let (mut robot, s) = plug_box_robot(SimConfig::exact());
    let plane = plane_of(&s.grasp);
    let point = Point3::new(estimated_x, 0.0, 0.0125);
    let push = object_push(&robot, point, Vector3::x(), control::PushMotion::Translation { distance: 0.02 });
    let before = truth(&robot, &plane);
    let report = execute(&mut robot, &push);
    assert!(report.completed(), "{report:#?}");
    let moved = truth(&robot, &plane).contact - before.contact;
    assert!(moved.y.abs() < 1e-6);
    (steps(&report)[1].outcome, moved.x)
}

#[test]
fn guarded_approach_stops_at_the_real_surface_before_the_estimate() {
    // The estimate is 1 cm inside the box: the contact comes 1 cm early, and the push still
    // moves the object by the commanded distance from there (fingertip along −x: contact −2 cm).
    let (outcome, moved) = push_with_estimate(-0.05);
    match outcome {
        StepOutcome::ContactEarly { distance } => assert!((distance - 0.01).abs() < 5e-4, "{distance}"),
        other => panic!("expected an early contact, got {other:?}"),
    }
    assert!((moved + 0.02).abs() < 1e-3, "moved {moved}");
}

#[test]
fn guarded_approach_goes_on_to_the_real_surface_past_the_estimate() {
    let (outcome, moved) = push_with_estimate(-0.07);
    match outcome {
        StepOutcome::ContactLate { distance } => assert!((distance - 0.01).abs() < 5e-4, "{distance}"),
        other => panic!("expected a late contact, got {other:?}"),
    }
    assert!((moved + 0.02).abs() < 1e-3, "moved {moved}");
}

#[test]
fn slip_changes_the_outcome_deterministically_for_a_seed() {
    let run = |seed: u64| {
        let sim = SimConfig { slip: 0.3, seed, ..SimConfig::default() };
        let (mut robot, _) = plug_box_robot(sim);
        let push = object_push(&robot, Point3::new(-0.06, 0.0, 0.0125), Vector3::x(), control::PushMotion::Translation { distance: 0.02 });
        let report = execute(&mut robot, &push);
        assert!(report.completed(), "{report:#?}");
        robot.world().object_in_fingertip()
    };
    let exact_motion = -0.02;
    let first = run(7);
    assert_eq!(first, run(7), "same seed, same outcome");
    assert_ne!(first, run(8), "another seed, another outcome");
    let contact = first.inverse_transform_point(&Point3::origin());
    let moved_x = contact.x - 0.02;
    assert!((moved_x - exact_motion).abs() > 1e-4, "slip 0.3 should not reproduce the plan: {moved_x}");
}

/// The controller moves straight between pushes: after the plug box plan's first push (at the
/// −x face) the transfer to the second one (at the −y face) cuts the box's corner. The sim
/// reports the touch, the guard abandons that push, and the object is barely disturbed.
#[test]
fn the_transfer_between_two_pushes_passes_over_the_object_and_the_second_push_runs() {
    let (mut robot, s) = plug_box_robot(SimConfig::exact());
    let cloud = s.object.cloud().unwrap();
    let request = PlanRequest { cloud: &cloud, coverage: s.object.coverage, initial: s.grasp, goal: s.goal, admissibility: None };
    let plan = in_hand_path(&request, &s.planner).unwrap();
    assert!(plan.pushes.len() >= 2, "the plug box plan needs two pushes: {plan:#?}");
    let first = command_of(&plan.pushes[0], &plan.plane, &robot);
    assert!(execute(&mut robot, &first).completed());
    let second = command_of(&plan.pushes[1], &plan.plane, &robot);
    let report = execute(&mut robot, &second);
    let steps = steps(&report);
    assert!(steps.iter().all(|s| s.outcome != StepOutcome::UnexpectedContact), "{steps:#?}");
    assert!(report.completed(), "{report:#?}");
    let after = truth(&robot, &plan.plane);
    let expected = planned_after(&plan, 1);
    assert!((after.contact - expected.contact).norm() < 3e-3, "contact {:?}, planned {:?}", after.contact, expected.contact);
}
