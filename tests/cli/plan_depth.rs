//! `inhand plan` on a depth frame, the paper's own input: a view of the glue bottle rendered by
//! the simulated camera, written as a 16-bit PNG with its camera JSON and an object mask.

use crate::support::repo_path;
use inhand::perception::{back_project, write_depth_png, DepthFrame};
use inhand::scenario::Scenario;
use inhand::session::{simulated_lab, DepthSource, Task};
use inhand::sim::{CameraConfig, DepthCamera, KinectArtefacts, SurfaceLabel};
use nalgebra::Point3;
use std::process::Command;

#[test]
fn plan_runs_on_a_segmented_depth_frame_in_the_camera_frame() {
    let scenario = Scenario::load(&repo_path("scenarios/paper_glue_bottle.toml")).unwrap();
    let task = Task::from_scenario(&scenario).unwrap();
    let (arms, mut camera_source) = simulated_lab(&scenario, &task, 1).unwrap();
    let robot = arms.simulator();
    let world = robot.world();
    // Without the time-of-flight artefacts and calibrated exactly: the plan is compared with the
    // full model's, which needs the outline as it is and where it is (with the artefacts, mixed
    // pixels along the bottle's outline make borders with other normals, and the plan is one
    // diagonal push to the goal).
    let exact = CameraConfig { artefacts: KinectArtefacts::none(), calibration_error_m: 0.0, calibration_error_deg: 0.0, ..CameraConfig::default() };
    let camera = DepthCamera::new(&exact, world).unwrap();
    let rendered = camera.render(world, 0, 0.0).unwrap();
    assert!(camera_source.capture(0.0).unwrap().is_some());
    let dir = tempfile::tempdir().unwrap();
    write_depth_png(&dir.path().join("frame.png"), &rendered.frame).unwrap();
    let mask: Vec<u16> = rendered.labels.iter().map(|l| (*l == SurfaceLabel::Object) as u16).collect();
    let mask_frame = DepthFrame { depth: mask, ..rendered.frame.clone() };
    write_depth_png(&dir.path().join("mask.png"), &mask_frame).unwrap();
    let k = rendered.frame.intrinsics;
    std::fs::write(
        dir.path().join("frame.json"),
        format!(r#"{{"fx": {}, "fy": {}, "cx": {}, "cy": {}, "width": {}, "height": {}}}"#, k.fx, k.fy, k.cx, k.cy, k.width, k.height),
    )
    .unwrap();
    // The grasp and the goal in the camera's optical frame.
    let object_to_camera = rendered.frame.camera_in_world.inverse() * world.object_in_world();
    let contact = object_to_camera * scenario.grasp.contact;
    let axis = object_to_camera.rotation * scenario.grasp.closing_axis.into_inner();
    let goal = object_to_camera * task.goal_contact_object;
    let plane = inhand::geometry::SlidingPlane::new(contact, &axis).unwrap();
    let finger = object_to_camera.rotation * task.plane.direction_to_object(&inhand::geometry::unit_at(scenario.grasp.angle));
    let angle = inhand::geometry::angle_of(&plane.project_direction(&finger));
    let p = |q: Point3<f64>| format!("[{}, {}, {}]", q.x, q.y, q.z);
    let toml = |planner: &str| {
        format!(
            "name = \"bottle_from_depth\"\n[object]\ndepth = \"frame.png\"\nintrinsics = \"frame.json\"\nmask = \"mask.png\"\n\
             [grasp]\ncontact = {}\nclosing_axis = [{}, {}, {}]\nangle = {angle}\n[goal]\ncontact = {}\nangle = {angle}\n{planner}",
            p(contact), axis.x, axis.y, axis.z, p(goal)
        )
    };
    let plan = |name: &str, planner: &str| -> serde_json::Value {
        let path = dir.path().join(name);
        std::fs::write(&path, toml(planner)).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_inhand")).args(["plan", "--scenario", path.to_str().unwrap(), "--json"]).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{stderr} {}", String::from_utf8_lossy(&out.stdout));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(json["feasible"], true);
        let final_contact: Vec<f64> = serde_json::from_value(json["final_contact"].clone()).unwrap();
        let goal_plane = plane.project(&goal);
        assert!(((final_contact[0] - goal_plane.x).powi(2) + (final_contact[1] - goal_plane.y).powi(2)).sqrt() <= 0.02);
        json
    };
    let push_point = |push: &serde_json::Value| {
        let point: Vec<f64> = serde_json::from_value(push["push_point"].clone()).unwrap();
        Point3::new(point[0], point[1], point[2])
    };

    // The paper's greedy Algorithm 3 alone: along the bottle, then sideways, as on the full model,
    // the first push at the bottle's −x end, seen in the depth image (camera frame).
    let greedy = plan("greedy.toml", "[planner]\nmax_graph_expansions = 0\n");
    let pushes = greedy["pushes"].as_array().unwrap();
    assert_eq!(pushes.len(), 2, "along the bottle, then sideways, as on the full model: {greedy}");
    let end_in_camera = object_to_camera * Point3::new(-0.085, 0.0, 0.0);
    assert!((push_point(&pushes[0]) - end_in_camera).norm() < 0.03, "{:?} vs {end_in_camera}", push_point(&pushes[0]));

    // By default the lattice search finds the same end in fewer pushes, each at a point of the
    // bottle the depth image shows.
    let fewest = plan("fewest.toml", "");
    let pushes = fewest["pushes"].as_array().unwrap();
    assert_eq!((pushes.len(), fewest["search"].as_str()), (1, Some("graph")), "{fewest}");
    let object: Vec<bool> = rendered.labels.iter().map(|l| *l == SurfaceLabel::Object).collect();
    let seen = back_project(&rendered.frame, &rendered.frame.depth, Some(&object)).unwrap().expect("the bottle is in view");
    for push in pushes {
        let at = push_point(push);
        let nearest = seen.points().iter().map(|q| (q - at).norm()).fold(f64::INFINITY, f64::min);
        assert!(nearest < 0.006, "push point {at} is {nearest} m from the seen bottle");
    }
}
