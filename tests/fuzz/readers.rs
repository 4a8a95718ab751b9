//! The fuzz targets: each reader of user input, on mutations of a valid seed.

use super::mutate::{apply, edits};
use super::seeds::{depth_png, geometry, recordings, scenario_texts};
use crate::support::repo_path;
use inhand::geometry::ObjectGrasp;
use inhand::nalgebra::{Point3, Unit, Vector3};
use inhand::perception::{parse_camera_json, read_depth_png};
use inhand::planner::{in_hand_path, Coverage, Goal, GoalContact, PlanRequest, PlannerConfig};
use inhand::record::{read_recording, read_rrd_recording, recording_info, rrd_info};
use inhand::scenario::Scenario;
use inhand::session::Task;
use proptest::prelude::*;

const CAMERA_JSON: &str = r#"{"width": 512, "height": 424, "fx": 365.0, "fy": 365.0, "cx": 256.0, "cy": 212.0,
 "depth_scale": 0.001, "camera_in_world": {"translation": [0.1, 0.2, 0.9], "rotation_xyzw": [1.0, 0.0, 0.0, 0.0]}}"#;

/// Writes `bytes` to a fresh file and hands its path to `read`.
fn with_file<T>(name: &str, bytes: &[u8], read: impl FnOnce(&std::path::Path) -> T) -> T {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).expect("write");
    read(&path)
}

proptest! {
    #![proptest_config(super::config())]

    #[test]
    fn fuzz_scenario_parser(which in any::<usize>(), edits in edits()) {
        let seeds = scenario_texts();
        let text = String::from_utf8_lossy(&apply(seeds[which % seeds.len()].as_bytes(), &edits)).into_owned();
        if let Ok(scenario) = Scenario::parse(&text, &repo_path("scenarios/fuzzed.toml")) {
            let _ = Task::from_scenario(&scenario);
        }
    }

    #[test]
    fn fuzz_camera_json(edits in edits()) {
        let text = String::from_utf8_lossy(&apply(CAMERA_JSON.as_bytes(), &edits)).into_owned();
        let _ = parse_camera_json(&text);
    }

    #[test]
    fn fuzz_depth_png_decoder(edits in edits()) {
        let bytes = apply(depth_png(), &edits);
        let result = with_file("depth.png", &bytes, read_depth_png);
        if let Ok(image) = result {
            prop_assert_eq!(image.data.len(), image.width as usize * image.height as usize);
        }
    }

    #[test]
    fn fuzz_mesh_and_cloud_loaders(which in any::<usize>(), edits in edits()) {
        let seeds = geometry();
        let (extension, seed) = &seeds[which % seeds.len()];
        let bytes = apply(seed, &edits);
        with_file(&format!("geometry.{extension}"), &bytes, |path| {
            if *extension == "ply" {
                let _ = inhand::cloud::read_ply(path);
            } else {
                let _ = inhand::cloud::load_mesh(path, 1.0);
            }
        });
    }

    #[test]
    fn fuzz_mcap_reader(edits in edits()) {
        let bytes = apply(&recordings().0, &edits);
        with_file("session.mcap", &bytes, |path| {
            let _ = recording_info(path);
            let _ = read_recording(path);
        });
    }

    #[test]
    fn fuzz_rrd_reader(edits in edits()) {
        let bytes = apply(&recordings().1, &edits);
        with_file("session.rrd", &bytes, |path| {
            let _ = rrd_info(path);
            let _ = read_rrd_recording(path);
        });
    }

    #[test]
    fn fuzz_planner_on_arbitrary_clouds(
        points in proptest::collection::vec((-0.2f64..0.2, -0.2f64..0.2, -0.05f64..0.05), 0..400),
        special in proptest::collection::vec((any::<usize>(), prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(1e300)]), 0..3),
        contact in (-0.2f64..0.2, -0.2f64..0.2, -0.05f64..0.05),
        axis in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        goal in (-0.2f64..0.2, -0.2f64..0.2, -0.05f64..0.05),
        angles in (-7.0f64..7.0, -7.0f64..7.0),
        partial in any::<bool>(),
    ) {
        let mut points: Vec<Point3<f64>> = points.into_iter().map(|(x, y, z)| Point3::new(x, y, z)).collect();
        for (at, value) in special {
            if !points.is_empty() {
                let n = points.len();
                points[at % n].x = value;
            }
        }
        // An empty or non-finite cloud must already be refused here, with an error.
        let Ok(cloud) = inhand::cloud::PointCloud::new(points, None) else { return Ok(()) };
        let closing_axis = Unit::new_normalize(Vector3::new(axis.0, axis.1, axis.2 + 1e-3));
        let initial = ObjectGrasp { contact: Point3::new(contact.0, contact.1, contact.2), closing_axis, angle: angles.0 };
        let goal = Goal { contact: GoalContact::Contact(Point3::new(goal.0, goal.1, goal.2)), angle: angles.1 };
        let coverage = if partial { Coverage::Partial } else { Coverage::Full };
        let request = PlanRequest { cloud: &cloud, coverage, initial, goal, admissibility: None };
        let _ = in_hand_path(&request, &PlannerConfig::default());
    }
}
