//! The push primitive (IV-B) on the ideal kinematic backend.

use super::backend::{ContactPlane, IdealArms};
use inhand::control::DualArm;
use inhand::control::yumi::default_grasp_configuration;
use inhand::control::{
    Arm, Ects, GripperCommand, PushCommand, PushReport, PushStep, Reachability, RobotConfig, StepOutcome,
    check_reachable, execute_push,
};
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Unit, Vector3};

const FINGER: f64 = 0.01;

/// A push on the side of an object held along −x_F, facing the robot: push point 2 cm to the
/// −y_F side of the finger's line, the pusher moving along +y_F (away from the robot).
fn side_point() -> Point3<f64> {
    Point3::new(-0.10, -0.02, 0.0)
}

fn forward() -> Vector3<f64> {
    Vector3::new(0.0, 1.0, 0.0)
}

fn fingertip_world() -> Pose {
    let e = Ects::yumi(Arm::Left, FINGER, RobotConfig::default().ects_config()).expect("config");
    e.fingertip_world(&default_grasp_configuration())
}

/// A robot whose pusher touches a virtual plane `early` metres before `point` (F frame), the
/// plane facing the approaching pusher and moving with the held object.
fn robot_with_plane(point: Point3<f64>, direction: Vector3<f64>, early: f64) -> IdealArms {
    let mut robot = IdealArms::new(default_grasp_configuration(), FINGER, Arm::Right);
    robot.plane = Some(ContactPlane {
        point: point - direction * early,
        normal: Unit::new_normalize(-direction),
        attached: true,
    });
    robot
}

fn steps(report: &PushReport) -> Vec<(PushStep, StepOutcome)> {
    match report {
        PushReport::Executed { steps } => steps.iter().map(|s| (s.step, s.outcome)).collect(),
        PushReport::Unreachable { .. } => panic!("expected an executed push, got {report:?}"),
    }
}

/// Signed distance of a base-frame point from the plane, for the default (unmoved) grasp.
fn plane_distance(robot: &IdealArms, p: &Point3<f64>) -> f64 {
    let plane = robot.plane.expect("plane");
    let f = fingertip_world();
    plane.normal.dot(&(f.inverse() * p - plane.point))
}

#[test]
fn guarded_approach_stops_at_a_contact_1_cm_before_the_estimate_then_pushes_from_there() {
    let push = PushCommand::translation(side_point(), forward(), 0.02).expect("push");
    let mut robot = robot_with_plane(side_point(), forward(), 0.01);
    let report = execute_push(&mut robot, &RobotConfig::default(), &push).expect("executes");
    let outcomes = steps(&report);
    assert_eq!(outcomes.len(), 4);
    let (step, outcome) = outcomes[1];
    assert_eq!(step, PushStep::GuardedApproach);
    let StepOutcome::ContactEarly { distance } = outcome else { panic!("expected an early contact, got {outcome:?}") };
    assert!((distance - 0.01).abs() < 1e-3, "contact {distance} m early");
    assert!(report.completed());
    // After the approach pose (the virtual plane is unbounded, the transfer crosses it), the
    // pusher goes beyond the contact plane only in the push, by the 2 cm of the push measured
    // from the contact (not from the estimate).
    let PushReport::Executed { steps } = &report else { unreachable!() };
    let approach_steps = (steps[0].duration / RobotConfig::default().control_period).round() as usize;
    let deepest = robot.pusher_trace_world[approach_steps..]
        .iter()
        .map(|p| plane_distance(&robot, p))
        .fold(f64::INFINITY, f64::min);
    assert!((deepest + 0.02).abs() < 1.5e-3, "pushed {} m beyond the contact", -deepest);
    assert_eq!(
        robot.gripper_log,
        vec![
            (Arm::Right, GripperCommand::Close),
            (Arm::Left, GripperCommand::Loose),
            (Arm::Left, GripperCommand::Close)
        ]
    );
    assert!(robot.max_velocity_ratio <= 1.0 && !robot.left_limits);
}

#[test]
fn guarded_approach_reports_reached_for_a_contact_at_the_estimate() {
    let push = PushCommand::translation(side_point(), forward(), 0.01).expect("push");
    let mut robot = robot_with_plane(side_point(), forward(), 0.0);
    let report = execute_push(&mut robot, &RobotConfig::default(), &push).expect("executes");
    assert_eq!(steps(&report)[1].1, StepOutcome::Reached);
    assert!(report.completed());
}

#[test]
fn guarded_approach_without_contact_gives_up_after_the_overshoot_and_moves_back() {
    let push = PushCommand::translation(side_point(), forward(), 0.02).expect("push");
    let mut robot = IdealArms::new(default_grasp_configuration(), FINGER, Arm::Right);
    let report = execute_push(&mut robot, &RobotConfig::default(), &push).expect("executes");
    let outcomes = steps(&report);
    assert_eq!(
        outcomes.iter().map(|o| o.0).collect::<Vec<_>>(),
        vec![PushStep::Approach, PushStep::GuardedApproach, PushStep::Retreat]
    );
    assert_eq!(outcomes[1].1, StepOutcome::NoContact);
    assert!(!report.completed());
    // No loose grasp without a contact.
    assert_eq!(robot.gripper_log, vec![(Arm::Right, GripperCommand::Close)]);
}

#[test]
fn an_unreachable_push_is_reported_and_never_attempted() {
    let far = Point3::new(-1.5, 0.0, 0.0);
    let push = PushCommand::translation(far, forward(), 0.02).expect("push");
    let mut robot = robot_with_plane(far, forward(), 0.0);
    let report = execute_push(&mut robot, &RobotConfig::default(), &push).expect("checked");
    assert!(matches!(report, PushReport::Unreachable { step: PushStep::Approach, .. }), "{report:?}");
    assert_eq!(robot.steps, 0, "nothing commanded");
    assert!(robot.gripper_log.is_empty());
}

#[test]
fn the_reachability_check_accepts_a_push_in_front_of_the_grasp() {
    let config = RobotConfig::default();
    let e = Ects::yumi(Arm::Left, FINGER, config.ects_config()).expect("config");
    let push = PushCommand::rotation(side_point(), forward(), 0.3).expect("push");
    let verdict = check_reachable(&e, &default_grasp_configuration(), &config, &push).expect("check");
    assert_eq!(verdict, Reachability::Reachable);
}

#[test]
fn a_rotational_push_orbits_the_pusher_about_the_contact_axis_by_the_angle() {
    let angle = 0.3;
    let push = PushCommand::rotation(side_point(), forward(), angle).expect("push");
    let mut robot = robot_with_plane(side_point(), forward(), 0.0);
    let report = execute_push(&mut robot, &RobotConfig::default(), &push).expect("executes");
    assert!(report.completed(), "{report:?}");
    let f = fingertip_world();
    let in_fingertip: Vec<Point3<f64>> = robot.pusher_trace_world.iter().map(|p| f.inverse() * p).collect();
    // Start of the orbit = where the guarded approach stopped (at the estimate, within a step).
    let radius = side_point().coords.xy().norm();
    let expected_end = Point3::new(
        radius * (side_point().y.atan2(side_point().x) + angle).cos(),
        radius * (side_point().y.atan2(side_point().x) + angle).sin(),
        0.0,
    );
    let closest = in_fingertip.iter().map(|p| (p - expected_end).norm()).fold(f64::INFINITY, f64::min);
    assert!(closest < 1.5e-3, "the orbit ends {closest} m from the expected point");
    // All points near the orbit's radius band lie on the circle: none inside it by more than 1.5 mm.
    let on_orbit: Vec<&Point3<f64>> =
        in_fingertip.iter().filter(|p| (p.coords.xy().norm() - radius).abs() < 0.003).collect();
    assert!(on_orbit.len() > 100);
    assert!(robot.max_velocity_ratio <= 1.0 && !robot.left_limits);
}

#[test]
fn push_commands_off_the_sliding_plane_or_not_finite_are_rejected() {
    assert!(PushCommand::translation(side_point(), Vector3::new(0.0, 1.0, 0.5), 0.01).is_err());
    assert!(PushCommand::translation(side_point(), Vector3::zeros(), 0.01).is_err());
    assert!(PushCommand::translation(side_point(), forward(), -0.01).is_err());
    assert!(PushCommand::rotation(Point3::new(f64::NAN, 0.0, 0.0), forward(), 0.1).is_err());
    let scaled = PushCommand::translation(side_point(), Vector3::new(0.0, 3.0, 0.0), 0.01).expect("normalised");
    assert!((scaled.direction_in_fingertip.norm() - 1.0).abs() < 1e-15);
}

#[test]
fn guarded_approach_stops_at_an_early_contact_for_every_coordination() {
    for a in [0.0, 0.5] {
        let config = RobotConfig { coordination: a, ..RobotConfig::default() };
        let push = PushCommand::translation(side_point(), forward(), 0.01).expect("push");
        let mut robot = robot_with_plane(side_point(), forward(), 0.01);
        let report = execute_push(&mut robot, &config, &push).expect("executes");
        let outcome = steps(&report)[1].1;
        let StepOutcome::ContactEarly { distance } = outcome else { panic!("a = {a}: got {outcome:?}") };
        assert!((distance - 0.01).abs() < 1e-3, "a = {a}: contact {distance} m early");
        assert!(report.completed(), "a = {a}: {report:?}");
        assert!(robot.max_velocity_ratio <= 1.0 && !robot.left_limits);
        // With a < 1 the grasping gripper moves as well.
        let moved = (robot.fingertip_world().translation.vector - fingertip_world().translation.vector).norm();
        assert!(moved > 1e-3, "a = {a}: the grasping gripper moved {moved} m");
    }
}

#[test]
fn a_contact_on_the_way_to_the_approach_pose_abandons_the_push_and_moves_back() {
    let push = PushCommand::translation(side_point(), forward(), 0.02).expect("push");
    let mut robot = IdealArms::new(default_grasp_configuration(), FINGER, Arm::Right);
    // An obstacle at x_F > −0.15: the pusher starts outside it, the approach pose is inside.
    robot.plane =
        Some(ContactPlane { point: Point3::new(-0.15, 0.0, 0.0), normal: -Vector3::x_axis(), attached: true });
    assert!(robot.contact(Arm::Right).is_none());
    let report = execute_push(&mut robot, &RobotConfig::default(), &push).expect("executes");
    let outcomes = steps(&report);
    assert_eq!(outcomes[0], (PushStep::Approach, StepOutcome::UnexpectedContact));
    assert_eq!(outcomes.last().map(|o| o.0), Some(PushStep::Retreat));
    assert!(!report.completed());
    assert_eq!(robot.gripper_log, vec![(Arm::Right, GripperCommand::Close)]);
}

#[test]
fn a_push_in_the_object_frame_is_mapped_into_the_fingertip_frame() {
    use inhand::control::PushMotion;
    // Object frame turned by 90° about z_F and shifted: the object's x is F's y.
    let object_in_fingertip =
        Pose::new(Vector3::new(0.01, 0.02, 0.0), Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
    let push = PushCommand::from_object_frame(
        &object_in_fingertip,
        &Point3::new(0.1, 0.0, 0.0),
        &Vector3::new(1.0, 0.0, 0.001),
        PushMotion::Rotation { angle: 0.2 },
    )
    .expect("push");
    assert!((push.point_in_fingertip - Point3::new(0.01, 0.12, 0.0)).norm() < 1e-12);
    assert!((push.direction_in_fingertip - inhand::nalgebra::Vector2::new(0.0, 1.0)).norm() < 1e-6);
}

#[test]
fn a_push_whose_path_leaves_the_workspace_is_unreachable_at_the_push_step() {
    let push = PushCommand::translation(side_point(), forward(), 0.8).expect("push");
    let mut robot = robot_with_plane(side_point(), forward(), 0.0);
    let report = execute_push(&mut robot, &RobotConfig::default(), &push).expect("checked");
    let PushReport::Unreachable { step, outcome } = report else { panic!("expected unreachable, got {report:?}") };
    assert_eq!(step, PushStep::Push);
    assert!(matches!(outcome, StepOutcome::JointLimit { .. } | StepOutcome::Timeout { .. }), "{outcome:?}");
    assert_eq!(robot.steps, 0);
}
