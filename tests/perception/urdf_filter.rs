//! The URDF filter (issue 16): the simulated camera sees the whole robot (every link of both
//! arms, the body, both grippers: the YuMi URDF's meshes), and perception removes it by
//! rendering its own inflated hulls of those meshes at the reported joint state into a z-buffer.
//! Robot points are counted against the simulator's per-pixel labels.

use super::lab::{lab_with, labels_of, view_at};
use inhand::control::{Arm, DualArm};
use inhand::session::{GraspEstimator, PerceptionConfig, RobotView};
use inhand::sim::{DepthCamera, KinectArtefacts, SimRobot, SurfaceLabel};
use inhand::perception::back_project;
use inhand::session::{simulated_lab, DepthSource, GroundTruth, Task};

/// A scenario's lab with the time-of-flight artefacts off: the filter alone (`artefacts.rs`
/// measures it with them).
fn lab(stem: &str) -> (SimRobot, DepthCamera, Task, PerceptionConfig) {
    lab_with(stem, |camera| camera.artefacts = KinectArtefacts::none())
}

/// How a frame's object segment came out against the simulator's labels.
#[derive(Debug)]
struct SegmentCounts {
    /// Points of the segment read from robot pixels.
    robot: usize,
    /// Points of the segment read from object pixels.
    object: usize,
    /// Object pixels with a reading in the frame.
    object_readings: usize,
}

/// The counts of the object's segment of a lab frame, perception told the robot is at `told`.
fn segment_counts(stem: &str, told: impl Fn(&SimRobot) -> RobotView, config: impl Fn(&mut PerceptionConfig)) -> SegmentCounts {
    let (robot, camera, task, mut perception) = lab(stem);
    config(&mut perception);
    let rendered = camera.render_lab(robot.world(), &robot.surfaces().unwrap(), 0, 0.0).unwrap();
    let estimator = GraspEstimator::new(perception, task.plane).unwrap();
    let view = estimator.object_view(&rendered.frame, &told(&robot)).unwrap().points;
    let labels = labels_of(view.points(), &camera, &rendered);
    let object_pixels = rendered.labels.iter().zip(&rendered.frame.depth).filter(|(l, d)| **l == SurfaceLabel::Object && **d != 0).count();
    SegmentCounts {
        robot: labels.iter().filter(|l| l.is_robot()).count(),
        object: labels.iter().filter(|l| **l == SurfaceLabel::Object).count(),
        object_readings: object_pixels,
    }
}

/// The grasping arm's `yumi_joint_5` (the wrist's bend) in the 14-joint vector.
fn wrist_bend(robot: &SimRobot) -> usize {
    match robot.grasping_arm() {
        Arm::Left => 5,
        Arm::Right => 12,
    }
}

#[test]
fn the_lab_frame_shows_the_arms_and_the_urdf_filter_leaves_no_more_than_a_mixed_pixel_of_them_in_the_object() {
    for stem in ["ycb_hammer", "paper_plug_box", "ycb_spatula", "paper_glue_bottle"] {
        let (robot, camera, _, _) = lab(stem);
        let rendered = camera.render_lab(robot.world(), &robot.surfaces().unwrap(), 0, 0.0).unwrap();
        let count = |label| rendered.labels.iter().filter(|l| **l == label).count();
        // The arms fill about a third of the image; both grippers are in view.
        assert!(count(SurfaceLabel::RobotArm) > 50_000, "{stem}: {} arm pixels", count(SurfaceLabel::RobotArm));
        assert!(count(SurfaceLabel::GraspingGripper) > 500 && count(SurfaceLabel::Pusher) > 500, "{stem}");
        let q = robot.joint_positions();
        let unfiltered = segment_counts(stem, |r| RobotView { parts: Vec::new(), ..view_at(r, &q) }, |_| {});
        assert!(unfiltered.robot > 1000, "{stem}: without the filter the segment has {} robot points", unfiltered.robot);
        let filtered = segment_counts(stem, |r| view_at(r, &q), |_| {});
        // At most 0.5 % (the bound); the one robot point left in the hammer's frame is a
        // finger pixel whose median-filtered reading is its object neighbour's.
        assert!(filtered.robot * 200 <= filtered.object, "{stem}: {filtered:?}");
        assert!(filtered.object * 4 >= filtered.object_readings * 3, "{stem}: the filter took too much of the object: {filtered:?}");
    }
}

#[test]
fn a_joint_state_off_by_five_degrees_at_the_wrist_leaves_robot_points_that_a_one_centimetre_margin_removes() {
    for stem in ["paper_hammer", "ycb_gelatin_box"] {
        let (robot, ..) = lab(stem);
        let mut told = robot.joint_positions();
        told[wrist_bend(&robot)] += 5f64.to_radians();
        let default_margin = segment_counts(stem, |r| view_at(r, &told), |_| {});
        assert!(default_margin.robot >= 5, "{stem}: {default_margin:?}");
        let wider = segment_counts(stem, |r| view_at(r, &told), |p| p.robot_margin_m = 0.01);
        assert_eq!(wider.robot, 0, "{stem}: {wider:?}");
        assert!(wider.object * 10 >= wider.object_readings * 8, "{stem}: {wider:?}");
    }
}

#[test]
fn a_negative_filter_margin_or_tolerance_is_a_clear_configuration_error() {
    let (.., task, perception) = lab("paper_hammer");
    for (key, config) in [
        ("robot_margin_m", PerceptionConfig { robot_margin_m: -0.001, ..perception.clone() }),
        ("robot_depth_tolerance_m", PerceptionConfig { robot_depth_tolerance_m: f64::NAN, ..perception.clone() }),
    ] {
        let error = GraspEstimator::new(config, task.plane).expect_err("refused").to_string();
        assert!(error.contains(key), "{error}");
    }
}

#[test]
fn the_simulators_truth_counts_a_views_robot_points_as_its_pixel_labels_do() {
    // The scenario as shipped, in the tests' lab and in a session's.
    let (robot, camera, task, _) = lab_with("paper_plug_box", |_| {});
    let rendered = camera.render_lab(robot.world(), &robot.surfaces().unwrap(), 0, 0.0).unwrap();
    let s = crate::support::scenario("paper_plug_box");
    let (_, mut session_camera) = simulated_lab(&s, &task, s.sim.seed).unwrap();
    let truth = session_camera.truth();
    let frame = session_camera.capture(0.0).unwrap().expect("a frame");
    assert_eq!(frame.depth, rendered.frame.depth, "the session's camera renders the same first frame");
    // Every reading of the frame, unfiltered: its robot points are the robot pixels with a reading.
    let all = back_project(&frame, &frame.depth, None).unwrap().unwrap().transformed(&frame.camera_in_world);
    let labelled = rendered.labels.iter().zip(&frame.depth).filter(|(l, d)| l.is_robot() && **d != 0).count();
    assert_eq!(truth.robot_points(all.points(), &frame, &frame.camera_in_world), Some(labelled));
    assert!(labelled > 5_000, "the robot is in view: {labelled} readings");
    assert_eq!(truth.robot_points(&[], &frame, &frame.camera_in_world), Some(0));
}
