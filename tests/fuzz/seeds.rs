//! The valid inputs the fuzz targets mutate, built once per test process.

use crate::support::{data_file, repo_path};
use inhand::cloud::PointCloud;
use inhand::geometry::Pose;
use inhand::nalgebra::Point3;
use inhand::perception::{CameraIntrinsics, DepthFrame};
use inhand::record::{McapRecorder, Recorder, RerunRecorder, RerunSink, RobotState, SessionInfo};
use std::sync::OnceLock;

/// The shipped scenarios and the test fixtures, as text.
pub(crate) fn scenario_texts() -> &'static [String] {
    static TEXTS: OnceLock<Vec<String>> = OnceLock::new();
    TEXTS.get_or_init(|| {
        ["scenarios", "tests/fixtures"]
            .iter()
            .flat_map(|dir| std::fs::read_dir(repo_path(dir)).expect("folder").map(|e| e.expect("entry").path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| std::fs::read_to_string(p).expect("readable"))
            .collect()
    })
}

/// The real OpenNI2 depth PNG.
pub(crate) fn depth_png() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| std::fs::read(data_file("real-depth/openni2_depth_mm_16bit.png")).expect("readable"))
}

/// Meshes and clouds: a small binary STL (the first 200 triangles of the YCB gelatin box), an
/// OBJ and a PLY written from a few points.
pub(crate) fn geometry() -> &'static [(&'static str, Vec<u8>)] {
    static FILES: OnceLock<Vec<(&'static str, Vec<u8>)>> = OnceLock::new();
    FILES.get_or_init(|| {
        let stl = std::fs::read(data_file("ycb/009_gelatin_box.stl")).expect("readable");
        let mut small_stl = stl[..80].to_vec();
        small_stl.extend_from_slice(&200u32.to_le_bytes());
        small_stl.extend_from_slice(&stl[84..84 + 200 * 50]);
        let obj = b"v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n".to_vec();
        let dir = tempfile::tempdir().expect("tempdir");
        let ply_path = dir.path().join("seed.ply");
        let points = (0..50).map(|i| Point3::new(i as f64 * 1e-3, (i % 7) as f64 * 1e-3, 0.01)).collect();
        inhand::cloud::write_ply(&ply_path, &PointCloud::new(points, None).expect("cloud")).expect("ply");
        vec![("stl", small_stl), ("obj", obj), ("ply", std::fs::read(&ply_path).expect("ply bytes"))]
    })
}

/// A small session (two 40×30 frames) as written by the MCAP and the Rerun recorders.
pub(crate) fn recordings() -> &'static (Vec<u8>, Vec<u8>) {
    static FILES: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    FILES.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let (mcap, rrd) = (dir.path().join("seed.mcap"), dir.path().join("seed.rrd"));
        let mut mcap_recorder = McapRecorder::create(&mcap).expect("mcap");
        let mut rerun_recorder = RerunRecorder::create(&RerunSink::File(rrd.clone())).expect("rrd");
        for recorder in [&mut mcap_recorder as &mut dyn Recorder, &mut rerun_recorder] {
            record_small_session(recorder);
        }
        drop((mcap_recorder, rerun_recorder));
        (std::fs::read(&mcap).expect("mcap bytes"), std::fs::read(&rrd).expect("rrd bytes"))
    })
}

fn record_small_session(recorder: &mut dyn Recorder) {
    let scenario_toml = std::fs::read_to_string(repo_path("scenarios/paper_plug_box.toml")).expect("scenario");
    let info = SessionInfo {
        scenario_name: "paper_plug_box".into(),
        scenario_toml,
        scenario_path: repo_path("scenarios/paper_plug_box.toml").display().to_string(),
        seed: 1,
        open_loop: false,
        max_pushes: 2,
        version: "fuzz".into(),
        grasping_arm: "left".into(),
        joint_names: (0..14).map(|j| format!("joint_{j}")).collect(),
    };
    recorder.start(&info).expect("start");
    let intrinsics = CameraIntrinsics { width: 40, height: 30, fx: 30.0, fy: 30.0, cx: 20.0, cy: 15.0, depth_scale: 0.001 };
    for k in 0..2usize {
        let state = RobotState {
            time: k as f64,
            joint_positions: vec![0.1; 14],
            joint_velocities: vec![0.0; 14],
            finger_positions: [0.01, 0.0],
            fingertip_in_world: (&Pose::translation(0.4, 0.1, 0.3)).into(),
            pusher_in_world: (&Pose::translation(0.4, -0.1, 0.3)).into(),
        };
        recorder.robot_state(&state).expect("state");
        let depth = (0..1200).map(|i| 600 + (i % 40) as u16).collect();
        let frame = DepthFrame::new(depth, intrinsics, Pose::translation(0.0, 0.0, 1.0), k as f64 + 0.5).expect("frame");
        recorder.depth_frame(k, &frame).expect("frame");
        let model = PointCloud::new(vec![Point3::new(0.0, 0.0, 0.0), Point3::new(0.01, 0.0, 0.0)], None).expect("cloud");
        recorder.object_model(k, k as f64 + 0.6, &model, &Pose::translation(0.4, 0.1, 0.28)).expect("model");
    }
    recorder.finish(&crate::support::no_plan_outcome()).expect("finish");
}
