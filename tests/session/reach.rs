//! The planner's reach predicate and the primitive's own check agree: a push the predicate
//! admits is one the motion sequence can follow on the kinematic model (`check_reachable`, which
//! the primitive runs before it moves). Solving only a push's approach and end poses, each from
//! the current joints, admitted pushes whose approach the tracking stalls on at a joint limit:
//! after a look turned the hammer +1 rad, 6 of the 10 pushes it admitted here.
//!
//! Not yet: from the joint state a look turning the object −1 rad leaves (the pushing arm's
//! joint 3 within 3 mrad of its limit), the 4 pushes the predicate admits all stall in the model
//! check (the chained solutions move that joint away from its limit, the tracking into it); the
//! primitive's check refuses them before moving and the loop plans around them.

use inhand::control::{check_reachable, Arm, DualArm, DualArmModel, Ects, PushCommand, PushMotion as ArmMotion, Reachability};
use inhand::geometry::{unit_at, PlanarGrasp};
use inhand::planner::{CandidatePush, Coverage, Planner, PushAdmissibility, PushMotion};
use inhand::session::{loop_planner, simulated_lab, ArmReach, SessionConfig, Task};
use nalgebra::Vector2;

#[test]
fn every_push_the_reach_predicate_admits_the_primitives_model_check_reaches() {
    for turn in [0.0, 1.0] {
        pushes_admitted_are_reached_with_the_object_turned_by(turn);
    }
}

/// The check with the held object first turned `view_turn` rad about the vertical (as a look from
/// another view turns it: both arms move, and the pusher's joints with them).
fn pushes_admitted_are_reached_with_the_object_turned_by(view_turn: f64) {
    let scenario = crate::support::scenario("ycb_hammer");
    let task = Task::from_scenario(&scenario).unwrap();
    let (mut arms, _camera) = simulated_lab(&scenario, &task, 0).unwrap();
    inhand::control::turn_held_object(&mut arms, &scenario.robot, &nalgebra::Vector3::z_axis(), view_turn).unwrap();
    let model = DualArmModel::yumi();
    let joints = arms.joint_positions();
    let fingers = [arms.finger_position(Arm::Left), arms.finger_position(Arm::Right)];
    let robot = &scenario.robot;
    let reach = ArmReach::new(&model, robot, &joints, fingers, &[]);
    let ects = Ects::yumi(robot.grasping_arm, arms.finger_position(robot.grasping_arm), robot.ects_config()).unwrap();
    let config = loop_planner(&SessionConfig::default(), &scenario.planner);
    let mut planner = Planner::new(scenario.object.cloud().unwrap(), Coverage::Full, config.clone()).unwrap();
    let context = planner.context(&scenario.grasp.contact, &scenario.grasp.closing_axis).unwrap();
    let plane = *context.plane();
    let (mut admitted, mut refused, mut disagreements) = (0, 0, Vec::new());
    // The pushes a plan can start with (from the start contact, the finger as it is or turned
    // either way): every translation of t_Δ round the circle, and rotations both ways, that the
    // object's own rules allow. (Later pushes of a plan get the cheap check only: they are
    // checked again when the loop re-plans from where the first one left the object.)
    let mut candidates: Vec<(PlanarGrasp, PushMotion, inhand::planner::PushPoint)> = Vec::new();
    for turn in [-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9] {
        let grasp = PlanarGrasp::new(Vector2::zeros(), scenario.grasp.angle + turn);
        for k in 0..36 {
            let d = unit_at(k as f64 * 10f64.to_radians());
            if let Ok(point) = context.translation_push(&grasp, &d) {
                candidates.push((grasp, PushMotion::Translation(d * config.t_delta), point));
            }
        }
        for rotation in [-1.2, -0.6, -0.3, 0.3, 0.6, 1.2] {
            if let Ok(point) = context.rotation_push(&grasp, rotation) {
                candidates.push((grasp, PushMotion::Rotation(rotation), point));
            }
        }
    }
    for (grasp, motion, point) in &candidates {
        let candidate = CandidatePush { plane: &plane, before: *grasp, point, motion: *motion };
        let contact = plane.to_object(&grasp.contact, 0.0);
        let finger = plane.direction_to_object(&unit_at(grasp.angle));
        let object_in_fingertip = inhand::sim::object_in_fingertip(&contact, &plane.normal(), &finger).unwrap();
        let arm_motion = match motion {
            PushMotion::Translation(t) => ArmMotion::Translation { distance: t.norm() },
            PushMotion::Rotation(r) => ArmMotion::Rotation { angle: -r },
        };
        let direction = plane.direction_to_object(&point.direction_plane);
        let command =
            PushCommand::from_object_frame(&object_in_fingertip, &point.point_object, &direction, arm_motion).unwrap();
        let model_check = check_reachable(&ects, &joints, robot, &command).unwrap();
        match reach.check(&candidate) {
            Ok(()) => {
                admitted += 1;
                if model_check != Reachability::Reachable {
                    disagreements.push(format!("{motion:?} at {:?}: admitted, the model check says {model_check:?}", point.point_object));
                }
            }
            Err(_) => refused += 1,
        }
    }
    assert!(admitted >= 3 && refused >= 3, "turned {view_turn}: {admitted} admitted, {refused} refused of {}: the test shows nothing", candidates.len());
    assert!(disagreements.is_empty(), "turned {view_turn}: {} of {admitted} admitted pushes fail the model check:\n{}", disagreements.len(), disagreements.join("\n"));
}
