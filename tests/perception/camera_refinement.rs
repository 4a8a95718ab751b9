//! The camera's pose refined on the robot it sees: with the lab's calibration error (2 mm and
//! 0.3°, the default), each shipped scenario's first frame gives a camera pose that places the
//! object where it truly is, against the fingers, to a fraction of the calibration's error.

use super::lab::{lab_with, view_at};
use inhand::control::DualArm;
use inhand::geometry::Pose;
use inhand::nalgebra::Point3;
use inhand::parry3d::query::PointQuery;
use inhand::perception::CameraFit;
use inhand::session::{GraspEstimator, ObjectView, PerceptionConfig};
use inhand::sim::{DepthCamera, SimRobot};

const STEMS: [&str; 5] = ["ycb_hammer", "paper_plug_box", "ycb_spatula", "paper_glue_bottle", "paper_hammer"];

/// How far a camera pose `used` (instead of the true `truth`) moves a point `at` it sees, metres.
fn displacement(used: &Pose, truth: &Pose, at: &Point3<f64>) -> f64 {
    (used * (truth.inverse() * at) - at).norm()
}

/// The first frame's object view of a scenario's lab, the camera as `camera` sets it up.
fn first_view(stem: &str, jitter: bool, config: impl Fn(&mut PerceptionConfig)) -> (SimRobot, DepthCamera, Pose, ObjectView) {
    let (robot, camera, task, mut perception) = lab_with(stem, |camera| {
        if !jitter {
            camera.artefacts.temporal_jitter_m = 0.0;
        }
    });
    config(&mut perception);
    let rendered = camera.render_lab(robot.world(), &robot.surfaces().unwrap(), 0, 0.0).unwrap();
    let estimator = GraspEstimator::new(perception, task.plane).unwrap();
    let view = estimator.object_view(&rendered.frame, &view_at(&robot, &robot.joint_positions())).unwrap();
    (robot, camera, rendered.frame.camera_in_world, view)
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

#[test]
fn the_camera_refined_on_the_robot_sees_the_grasp_where_the_true_camera_does() {
    for stem in STEMS {
        // The temporal jitter offsets each frame's depth: a pose that absorbs it is no longer
        // the true camera's, so this measures the pose with the jitter off (the next test
        // measures the object itself with everything on).
        let (robot, camera, calibrated, view) = first_view(stem, false, |_| {});
        let Some(CameraFit::Refined(fit)) = &view.camera_fit else { panic!("{stem}: the camera was not refined: {:?}", view.camera_fit) };
        assert_eq!(view.camera_in_world, fit.camera_in_world);
        let grasp = robot.world().fingertip_in_world() * Point3::origin();
        let truth = camera.camera_in_world();
        let before = displacement(&calibrated, &truth, &grasp);
        let after = displacement(&view.camera_in_world, &truth, &grasp);
        eprintln!("{stem}: the grasp seen {:.2} mm off with the calibrated pose, {:.2} mm with the refined one ({fit:?})", before * 1e3, after * 1e3);
        assert!(before > 0.001, "{stem}: the lab's calibration error is not in the frame");
        assert!(after < 0.3e-3 && after < before / 4.0, "{stem}: {:.2} mm after refinement", after * 1e3);
    }
}

#[test]
fn with_the_refined_camera_the_object_view_lies_on_the_true_surface() {
    for stem in STEMS {
        let off_surface = |view: &ObjectView, robot: &SimRobot| {
            let world = robot.world();
            median(view.points.points().iter().map(|p| world.object().mesh().distance_to_point(&world.object_in_world(), p, false)).collect())
        };
        let (robot, _, _, refined) = first_view(stem, true, |_| {});
        let (_, _, _, calibrated) = first_view(stem, true, |p| p.refine_camera = false);
        assert!(calibrated.camera_fit.is_none());
        let (after, before) = (off_surface(&refined, &robot), off_surface(&calibrated, &robot));
        eprintln!("{stem}: median distance of the view to the true surface {:.2} mm calibrated, {:.2} mm refined", before * 1e3, after * 1e3);
        assert!(after < 0.6e-3 && after < before, "{stem}: {:.2} mm refined, {:.2} mm calibrated", after * 1e3, before * 1e3);
    }
}


