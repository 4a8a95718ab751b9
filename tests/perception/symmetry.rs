//! A box's symmetry against the planned motion (issue 15, items 3 and 6): after a push turns a
//! box by most of a half turn, the camera sees faces the first view did not. The model of a
//! perceived object holds only what that view saw, so a pose the push did not reach (a seen face
//! put where an unseen one now is) can fit the view tighter than the true one, whose points over
//! the unseen faces match nothing; where the view cannot tell the fits apart, the planned motion
//! can, and the estimate follows it.

use super::lab::{lab_with, view_at};
use crate::support::scenario;
use inhand::control::DualArm;
use inhand::geometry::{Pose, wrap_angle};
use inhand::nalgebra::Vector2;
use inhand::perception::planar_grasp;
use inhand::session::{GraspEstimator, Observation, predicted_object_in_fingertip};
use inhand::sim::{KinectArtefacts, SimRobot};

/// What the estimator makes of the held `stem` after a push planned to turn the finger by
/// `planned` (DESIGN signs) turned it by `share` of that, and the true grasp angle; the
/// registration starts from the planned motion scaled by the session's hypotheses, as the
/// loop's does.
fn after_a_turn(stem: &str, planned: f64, share: f64) -> (Observation, f64) {
    // Calibrated exactly and without time-of-flight artefacts: what is measured is the choice
    // between the two fits, not the lab's bias.
    let (robot, camera, task, perception) = lab_with(stem, |camera| {
        camera.artefacts = KinectArtefacts::none();
        (camera.calibration_error_m, camera.calibration_error_deg) = (0.0, 0.0);
    });
    let hypotheses = perception.motion_hypotheses.clone();
    let mut estimator = GraspEstimator::new(perception, task.plane).unwrap();
    let joints = robot.joint_positions();
    let first = camera.render_lab(robot.world(), &robot.surfaces().unwrap(), 0, 0.0).unwrap();
    let initial = task.initial_object_in_fingertip;
    let defined = estimator.observe(&first.frame, &view_at(&robot, &joints), &initial, &[]).unwrap();
    assert!(matches!(defined, Observation::Estimated(_)), "{defined:?}");

    let moved = |scale: f64| predicted_object_in_fingertip(&initial, &task.plane, &Vector2::zeros(), planned * scale);
    let turned: Pose = moved(share);
    let object = robot.world().object().clone();
    let turned_robot = SimRobot::new(object, turned, &scenario(stem).robot, robot.world().config().clone()).unwrap();
    let second = camera.render_lab(turned_robot.world(), &turned_robot.surfaces().unwrap(), 1, 1.0).unwrap();
    let guesses: Vec<Pose> = hypotheses.iter().map(|&s| moved(s)).collect();
    let observed = estimator.observe(&second.frame, &view_at(&turned_robot, &joints), &moved(1.0), &guesses).unwrap();
    (observed, planar_grasp(&turned, &task.plane).0.angle)
}

#[test]
fn a_box_that_turned_less_than_a_half_turn_push_planned_is_estimated_where_it_turned() {
    // Planned 3 rad, turned 2.4 (the push slipped). The tightest fit slides the box 2.3 cm along
    // the finger at about the planned angle, far from any plausible motion; a fit nearly as good
    // lies at the true turn.
    let (observed, truth) = after_a_turn("paper_plug_box", 3.0, 0.8);
    let Observation::Estimated(estimate) = observed else { panic!("not estimated: {observed:?}") };
    let (angle, contact) = (estimate.grasp.grasp.angle, estimate.grasp.grasp.contact);
    assert!(wrap_angle(angle - truth).abs() < 0.05, "estimated {angle:+.3} rad, true {truth:+.3} rad");
    assert!(contact.norm() < 0.005, "the contact did not move, estimated at {contact:?}");
}
