//! The points next to the fingers (`[perception] finger_clearance_m`): where the object meets the
//! fingers a time-of-flight camera's depth bends (multipath), and those points stay with the hand
//! while the object turns. Registered with them, a box's estimate follows the hand a little at
//! every step; without them it follows the box.

use super::lab::{lab_with, view_at};
use crate::support::scenario;
use inhand::control::DualArm;
use inhand::geometry::{Pose, wrap_angle};
use inhand::nalgebra::Vector2;
use inhand::perception::planar_grasp;
use inhand::session::{GraspEstimator, Observation, predicted_object_in_fingertip};
use inhand::sim::{KinectArtefacts, SimRobot};

/// The largest angle error of the estimates of `stem` turned `steps` times by `turn` (finger
/// turns, DESIGN signs) where `planned` was planned each time (a push outside the friction cone
/// turns the object less), registered from the session's hypotheses, seen by an exactly
/// calibrated camera with the Kinect's multipath and no other artefact.
fn worst_angle_error(stem: &str, (turn, planned): (f64, f64), steps: usize, clearance: f64) -> f64 {
    let (robot, camera, task, mut perception) = lab_with(stem, |camera| {
        camera.artefacts = KinectArtefacts { flying_pixel_probability: 0.0, temporal_jitter_m: 0.0, ..KinectArtefacts::default() };
        (camera.calibration_error_m, camera.calibration_error_deg) = (0.0, 0.0);
    });
    perception.finger_clearance_m = clearance;
    let hypotheses = perception.motion_hypotheses.clone();
    let mut estimator = GraspEstimator::new(perception, task.plane).unwrap();
    let joints = robot.joint_positions();
    let first = camera.render_lab(robot.world(), &robot.surfaces().unwrap(), 0, 0.0).unwrap();
    let mut held = task.initial_object_in_fingertip;
    let defined = estimator.observe(&first.frame, &view_at(&robot, &joints), &held, &[]).unwrap();
    assert!(matches!(defined, Observation::Estimated(_)), "{defined:?}");
    let (object, robot_config, sim) = (robot.world().object().clone(), scenario(stem).robot, robot.world().config().clone());
    let mut estimated = held;
    let mut worst: f64 = 0.0;
    for step in 1..=steps {
        let moved = |from: &Pose, scale: f64| predicted_object_in_fingertip(from, &task.plane, &Vector2::zeros(), planned * scale);
        held = moved(&held, turn / planned);
        let turned = SimRobot::new(object.clone(), held, &robot_config, sim.clone()).unwrap();
        let frame = camera.render_lab(turned.world(), &turned.surfaces().unwrap(), step as u64, step as f64).unwrap();
        let guesses: Vec<Pose> = hypotheses.iter().map(|&s| moved(&estimated, s)).collect();
        let observed = estimator.observe(&frame.frame, &view_at(&turned, &joints), &moved(&estimated, 1.0), &guesses).unwrap();
        let Observation::Estimated(estimate) = observed else { panic!("{stem} step {step}: {observed:?}") };
        estimated = estimate.grasp.object_in_fingertip;
        let truth = planar_grasp(&held, &task.plane).0.angle;
        worst = worst.max(wrap_angle(estimate.grasp.grasp.angle - truth).abs());
    }
    worst
}

#[test]
fn without_the_points_next_to_the_fingers_a_turning_box_is_followed_not_the_hand() {
    // Six pushes planned to turn the plug box 0.3 rad each turn it 0.12 rad.
    let cleared = worst_angle_error("paper_plug_box", (0.12, 0.3), 6, 0.012);
    let kept = worst_angle_error("paper_plug_box", (0.12, 0.3), 6, 0.0);
    eprintln!("plug box, six turns of 0.12 rad: worst angle error {cleared:.4} rad cleared, {kept:.4} rad with the points next to the fingers");
    // Measured: 0.011 rad against 0.035 rad.
    assert!(cleared < 0.02, "{cleared} rad");
    assert!(kept > 2.0 * cleared, "the multipath next to the fingers did not bend the estimates: {kept} against {cleared} rad");
}

#[test]
fn a_negative_or_undefined_clearance_is_a_clear_configuration_error() {
    let (.., task, perception) = lab_with("paper_plug_box", |_| {});
    for clearance in [-0.001, f64::NAN, f64::INFINITY] {
        let config = inhand::session::PerceptionConfig { finger_clearance_m: clearance, ..perception.clone() };
        let error = GraspEstimator::new(config, task.plane).expect_err("refused").to_string();
        assert!(error.contains("finger_clearance_m"), "{error}");
    }
}
