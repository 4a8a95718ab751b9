//! A test-only pinhole depth camera: casts one parry ray per pixel at a mesh, writes millimetres.

use inhand::cloud::{PointCloud, load_mesh};
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Vector3};
use inhand::parry3d::query::{Ray, RayCast};
use inhand::parry3d::shape::TriMesh;
use inhand::perception::{CameraIntrinsics, DepthFrame, back_project};

/// A YCB mesh shipped under `data/ycb`.
pub(super) fn ycb(name: &str) -> TriMesh {
    let path = crate::support::data_file(&format!("ycb/{name}.stl"));
    load_mesh(&path, 1.0).expect("the shipped YCB meshes are readable")
}

/// The centre of a mesh's bounding box (object frame).
pub(super) fn centre(mesh: &TriMesh) -> Point3<f64> {
    mesh.local_aabb().center()
}

/// Renders `mesh` posed at `object_in_camera` into a depth frame (millimetres, 0 = no hit).
pub(super) fn render(mesh: &TriMesh, object_in_camera: &Pose, intrinsics: CameraIntrinsics) -> DepthFrame {
    let (w, h) = (intrinsics.width as usize, intrinsics.height as usize);
    let mut depth = vec![0u16; w * h];
    // Only the pixels under the projected bounding box can hit.
    let aabb = mesh.local_aabb();
    let mut u_range = (w as f64, 0.0f64);
    let mut v_range = (h as f64, 0.0f64);
    for corner in aabb.vertices() {
        let c = object_in_camera * corner;
        let z = c.z.max(1e-3);
        let (u, v) = (intrinsics.fx * c.x / z + intrinsics.cx, intrinsics.fy * c.y / z + intrinsics.cy);
        u_range = (u_range.0.min(u), u_range.1.max(u));
        v_range = (v_range.0.min(v), v_range.1.max(v));
    }
    let clamp = |x: f64, n: usize| x.clamp(0.0, n as f64 - 1.0) as usize;
    for v in clamp(v_range.0 - 1.0, h)..=clamp(v_range.1 + 1.0, h) {
        for u in clamp(u_range.0 - 1.0, w)..=clamp(u_range.1 + 1.0, w) {
            let direction = Vector3::new(
                (u as f64 - intrinsics.cx) / intrinsics.fx,
                (v as f64 - intrinsics.cy) / intrinsics.fy,
                1.0,
            );
            let ray = Ray::new(Point3::origin(), direction);
            // The ray's z component is 1, so the time of impact is the depth in metres.
            if let Some(z) = mesh.cast_ray(object_in_camera, &ray, 10.0, true) {
                depth[v * w + u] = (z / intrinsics.depth_scale).round() as u16;
            }
        }
    }
    DepthFrame::new(depth, intrinsics, Pose::identity(), 0.0).expect("the rendered buffer has the camera's size")
}

/// The rendered view as a cloud in the camera frame (no filtering).
pub(super) fn view_cloud(mesh: &TriMesh, object_in_camera: &Pose, intrinsics: CameraIntrinsics) -> PointCloud {
    let frame = render(mesh, object_in_camera, intrinsics);
    back_project(&frame, &frame.depth, None).expect("sizes match").expect("the object is in view")
}

/// Rotation error (degrees) and translation error (millimetres) of `estimate` against `truth`.
pub(super) fn pose_error(estimate: &Pose, truth: &Pose) -> (f64, f64) {
    let e = truth.inverse() * estimate;
    (e.rotation.angle().to_degrees(), e.translation.vector.norm() * 1000.0)
}
