//! The Kinect v2's time-of-flight artefacts (issue 16, items 4 and 6): with flying pixels,
//! multipath and jitter on (the Kinect v2 values, the default), the filtered object segment stays
//! on the object's true surface, measured against the simulator's mesh at its true pose, and holds
//! no more robot points than without them.

use super::lab::{lab_with, labels_of, view_at};
use inhand::control::DualArm;
use inhand::parry3d::query::PointQuery;
use inhand::session::{GraspEstimator, PerceptionConfig};
use inhand::sim::KinectArtefacts;

/// How far a scenario's first lab frame's object segment lies from the object's true surface.
#[derive(Debug)]
struct SurfaceCounts {
    points: usize,
    /// Points more than 3 mm off the surface.
    beyond_3mm: usize,
    /// Points more than 10 mm off it (beyond the largest multipath bias: flying pixels).
    beyond_10mm: usize,
    /// Points read from robot pixels.
    robot: usize,
}

fn surface_counts(stem: &str, config: impl Fn(&mut PerceptionConfig)) -> SurfaceCounts {
    // Calibrated exactly: a calibration error moves the whole view off the true surface, which
    // is not what this measures.
    let (robot, camera, task, mut perception) = lab_with(stem, |camera| {
        camera.artefacts = KinectArtefacts::default();
        (camera.calibration_error_m, camera.calibration_error_deg) = (0.0, 0.0);
    });
    config(&mut perception);
    let rendered = camera.render_lab(robot.world(), &robot.surfaces().unwrap(), 0, 0.0).unwrap();
    let estimator = GraspEstimator::new(perception, task.plane).unwrap();
    let view = estimator.object_view(&rendered.frame, &view_at(&robot, &robot.joint_positions())).unwrap().points;
    let world = robot.world();
    let distances: Vec<f64> =
        view.points().iter().map(|p| world.object().mesh().distance_to_point(&world.object_in_world(), p, false)).collect();
    let labels = labels_of(view.points(), &camera, &rendered);
    SurfaceCounts {
        points: view.len(),
        beyond_3mm: distances.iter().filter(|d| **d > 0.003).count(),
        beyond_10mm: distances.iter().filter(|d| **d > 0.010).count(),
        robot: labels.iter().filter(|l| l.is_robot()).count(),
    }
}

#[test]
fn with_the_kinect_artefacts_on_the_filtered_object_segment_keeps_to_the_true_surface() {
    let artefacts = KinectArtefacts::default();
    assert!(artefacts.flying_pixel_probability > 0.0 && artefacts.multipath_gain > 0.0 && artefacts.temporal_jitter_m > 0.0);
    for stem in ["ycb_hammer", "paper_plug_box", "ycb_spatula", "paper_glue_bottle"] {
        let filtered = surface_counts(stem, |_| {});
        let clusters_only = surface_counts(stem, |p| p.depth_filter.flying_pixel_ratio = None);
        let kept = surface_counts(stem, |p| {
            p.depth_filter.flying_pixel_ratio = None;
            p.clusters.min_points = 1;
        });
        eprintln!("{stem}: filtered {filtered:?}, the small clusters' removal alone {clusters_only:?}, neither {kept:?}");
        // Measured: 0-2.0 % of the view more than 3 mm off (the hammer's most: the multipath
        // bias in the corners between its head, its handle and the finger, up to 10 mm, which no
        // depth filter can see), and none more than 10 mm off: the flying pixels whose neighbour
        // across the edge had no reading to compare with (0.2-0.9 % of the view) are specks the
        // small clusters' removal drops.
        let share = |n: usize, of: &SurfaceCounts| n as f64 / of.points as f64;
        assert!(share(filtered.beyond_3mm, &filtered) <= 0.025, "{stem}: {filtered:?}");
        assert!(share(filtered.beyond_10mm, &filtered) <= 0.002, "{stem}: {filtered:?}");
        // The small clusters' removal alone leaves at most 0.1 % more than 10 mm off ...
        assert!(share(clusters_only.beyond_10mm, &clusters_only) <= 0.002, "{stem}: {clusters_only:?}");
        // ... and without either 11-17 % of the view floats more than 10 mm off the surface.
        assert!(share(kept.beyond_10mm, &kept) >= 0.1, "{stem}: the artefacts are not in the frame: {kept:?}");
        // The URDF filter holds up: at most 0.5 % robot points (the bound).
        assert!(filtered.robot * 200 <= filtered.points, "{stem}: {filtered:?}");
    }
}
