//! Recording one 512×424 depth frame to MCAP (CDR Image + CameraInfo + /tf, zstd chunk, flush),
//! and reading a 20-frame recording back.

use criterion::{criterion_group, criterion_main, Criterion};
use inhand::geometry::Pose;
use inhand::perception::{CameraIntrinsics, DepthFrame};
use inhand::record::{read_recording, McapRecorder, Recorder, SessionInfo};

fn session() -> SessionInfo {
    SessionInfo {
        scenario_name: "bench".into(),
        scenario_toml: String::new(),
        scenario_path: String::new(),
        seed: 1,
        open_loop: false,
        max_pushes: 10,
        version: "bench".into(),
        grasping_arm: "right".into(),
        joint_names: (0..14).map(|j| format!("joint_{j}")).collect(),
    }
}

/// A frame of smooth depth (about 0.8 m, like a table with an object) with noise-like low bits.
fn frame(timestamp: f64) -> DepthFrame {
    let intrinsics = CameraIntrinsics::kinect_v2();
    let w = intrinsics.width as usize;
    let depth = (0..w * intrinsics.height as usize).map(|i| 800 + ((i % w) / 8) as u16 + ((i * 7919) % 5) as u16).collect();
    DepthFrame::new(depth, intrinsics, Pose::translation(0.5, 0.0, 0.8), timestamp).expect("valid frame")
}

fn record_frames(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("tempdir");
    let frame = frame(0.5);
    let mut recorder = McapRecorder::create(dir.path().join("bench.mcap")).expect("create");
    recorder.start(&session()).expect("start");
    let mut k = 0;
    c.bench_function("mcap_record_depth_frame_512x424", |b| {
        b.iter(|| {
            k += 1;
            recorder.depth_frame(k, &DepthFrame { timestamp: k as f64 * 0.1, ..frame.clone() }).expect("frame")
        })
    });

    let path = dir.path().join("read.mcap");
    let mut recorder = McapRecorder::create(&path).expect("create");
    recorder.start(&session()).expect("start");
    for k in 0..20 {
        recorder.depth_frame(k, &DepthFrame { timestamp: k as f64 * 0.1, ..frame.clone() }).expect("frame");
    }
    drop(recorder);
    eprintln!("20-frame recording: {} bytes", std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0));
    c.bench_function("mcap_read_recording_20_frames", |b| b.iter(|| read_recording(&path).expect("readable")));
}

criterion_group!(benches, record_frames);
criterion_main!(benches);
