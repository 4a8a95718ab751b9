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

/// A file of the real data shipped under `data/` (`data/README.md` says where each comes from).
pub(crate) fn data_file(relative: &str) -> PathBuf {
    repo_path(&format!("data/{relative}"))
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

/// The surface cloud of a union of upright prisms, each a convex outline (counter-clockwise, x
/// and y) between two heights, outer surface only: flat tools and shapes with pointed ends.
pub(crate) fn prisms_cloud(prisms: &[(Vec<[f64; 2]>, f64, f64)]) -> PointCloud {
    let inside = |outline: &[[f64; 2]], z0: f64, z1: f64, p: &Point3<f64>| {
        let n = outline.len();
        p.z > z0 + 1e-6
            && p.z < z1 - 1e-6
            && (0..n).all(|i| {
                let (a, b) = (outline[i], outline[(i + 1) % n]);
                (b[0] - a[0]) * (p.y - a[1]) - (b[1] - a[1]) * (p.x - a[0]) > 1e-6
            })
    };
    let mut points = Vec::new();
    let mut normals = Vec::new();
    for (i, (outline, z0, z1)) in prisms.iter().enumerate() {
        let n = outline.len() as u32;
        let mut vertices: Vec<Point3<f64>> = outline.iter().map(|v| Point3::new(v[0], v[1], *z0)).collect();
        vertices.extend(outline.iter().map(|v| Point3::new(v[0], v[1], *z1)));
        let mut faces = Vec::new();
        for k in 1..n - 1 {
            faces.push([0, k + 1, k]);
            faces.push([n, n + k, n + k + 1]);
        }
        for k in 0..n {
            let next = (k + 1) % n;
            faces.push([k, next, n + next]);
            faces.push([k, n + next, n + k]);
        }
        let mesh = TriMesh::new(vertices, faces).unwrap();
        let sampling = MeshSampling { spacing: 0.001, max_points: 200_000, seed: i as u64 };
        let cloud = sample_surface(&mesh, &sampling).unwrap();
        for (p, normal) in cloud.points().iter().zip(cloud.normals().unwrap()) {
            let covered = prisms.iter().enumerate().any(|(j, (o, a, b))| j != i && inside(o, *a, *b, p));
            if !covered {
                points.push(*p);
                normals.push(*normal);
            }
        }
    }
    PointCloud::new(points, Some(normals)).unwrap()
}

/// A point of the object frame.
pub(crate) fn p3(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

/// The parameters of a hand-made session: no scenario, no joint names, one push.
pub(crate) fn bare_session_info(name: &str) -> inhand::record::SessionInfo {
    inhand::record::SessionInfo {
        scenario_name: name.into(),
        scenario_toml: String::new(),
        scenario_path: String::new(),
        seed: 0,
        open_loop: false,
        max_pushes: 1,
        version: "0".into(),
        grasping_arm: "left".into(),
        joint_names: Vec::new(),
    }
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
        calibration: Default::default(),
        robot_point_fractions: Vec::new(),
        registered_errors_m: Vec::new(),
        registered_errors_rad: Vec::new(),
    }
}
