//! Helpers shared by the integration tests.

use inhand::cloud::{sample_surface, MeshSampling, PointCloud};
use inhand::scenario::Scenario;
use nalgebra::{Point3, Vector3};
use parry3d_f64::shape::{Cuboid, TriMesh};
use std::path::PathBuf;

/// Runs the `inhand` binary: its exit code, stdout and stderr.
pub(crate) fn inhand(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inhand")).args(args).output().expect("the binary runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

/// A path inside the repository.
pub(crate) fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// A file of the workplace's real data (`../shared/data` beside the repository, or the folder
/// `INHAND_SHARED_DATA` names); a clear failure when it is not there.
pub(crate) fn shared_data(relative: &str) -> PathBuf {
    let root = std::env::var_os("INHAND_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let path = root.join(relative);
    assert!(
        path.exists(),
        "real test data {} not found: these tests read ../shared/data beside the checkout (or set INHAND_SHARED_DATA)",
        path.display()
    );
    path
}

/// A shipped scenario by file stem.
pub(crate) fn scenario(stem: &str) -> Scenario {
    Scenario::load(&repo_path(&format!("scenarios/{stem}.toml"))).expect("shipped scenarios load")
}

/// The surface cloud of a union of axis-aligned boxes (centre, half extents), outer surface only.
pub(crate) fn boxes_cloud(boxes: &[([f64; 3], [f64; 3])]) -> PointCloud {
    let mut points = Vec::new();
    let mut normals = Vec::new();
    for (i, (center, half)) in boxes.iter().enumerate() {
        let (vertices, indices) = Cuboid::new(Vector3::from(*half)).to_trimesh();
        let shifted = vertices.into_iter().map(|v| v + Vector3::from(*center)).collect();
        let mesh = TriMesh::new(shifted, indices).unwrap();
        let sampling = MeshSampling { spacing: 0.001, max_points: 200_000, seed: i as u64 };
        let cloud = sample_surface(&mesh, &sampling).unwrap();
        for (p, n) in cloud.points().iter().zip(cloud.normals().unwrap()) {
            let inside_other = boxes.iter().enumerate().any(|(j, (c, h))| {
                j != i && (0..3).all(|k| (p[k] - c[k]).abs() < h[k] - 1e-6)
            });
            if !inside_other {
                points.push(*p);
                normals.push(*n);
            }
        }
    }
    PointCloud::new(points, Some(normals)).unwrap()
}

/// A point of the object frame.
pub(crate) fn p3(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

/// The outcome of a session that ended without a plan and did nothing.
pub(crate) fn no_plan_outcome() -> inhand::record::SessionOutcome {
    inhand::record::SessionOutcome {
        success: false,
        seed: 0,
        pushes_executed: 0,
        replans: 0,
        position_error_m: 0.0,
        angle_error_rad: 0.0,
        estimate_error_m: 0.0,
        estimate_error_rad: 0.0,
        verdict: inhand::record::Verdict::NoPlan,
    }
}
