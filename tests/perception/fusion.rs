//! Fusion: views from several angles cover more of the object than any single one.

use super::render::{centre, view_cloud, ycb};
use inhand::cloud::{MeshSampling, PointCloud, SpatialGrid, sample_surface};
use inhand::geometry::Pose;
use inhand::nalgebra::{Translation3, UnitQuaternion, Vector3};
use inhand::parry3d::shape::TriMesh;
use inhand::perception::{CameraIntrinsics, FusedModel, FusionConfig};

/// Fraction of the mesh's surface samples with a model point within 3 mm.
fn coverage(model: &PointCloud, surface: &PointCloud) -> f64 {
    let grid = SpatialGrid::new(model.points(), 0.003);
    let covered = surface.points().iter().filter(|p| grid.nearest_within(p, 0.003).is_some()).count();
    covered as f64 / surface.len() as f64
}

fn camera_pose(mesh: &TriMesh, yaw: f64) -> Pose {
    // The camera circles the object at 0.6 m, 40° above its equator.
    Translation3::new(0.0, 0.0, 0.6)
        * UnitQuaternion::from_scaled_axis(Vector3::x() * -2.0)
        * UnitQuaternion::from_scaled_axis(Vector3::z() * yaw)
        * Translation3::from(-centre(mesh).coords)
}

#[test]
fn fusing_views_from_several_angles_covers_more_than_any_single_view() {
    let mesh = ycb("006_mustard_bottle");
    let surface =
        sample_surface(&mesh, &MeshSampling { spacing: 0.003, max_points: 50_000, seed: 2 }).expect("a surface");
    let mut fused = FusedModel::new(FusionConfig::default()).expect("valid");
    let mut best_single: f64 = 0.0;
    for k in 0..4 {
        let object_in_camera = camera_pose(&mesh, k as f64 * std::f64::consts::FRAC_PI_2);
        let view = view_cloud(&mesh, &object_in_camera, CameraIntrinsics::kinect_v2());
        let mut single = FusedModel::new(FusionConfig::default()).expect("valid");
        single.integrate_view(&view, &object_in_camera.inverse()).expect("integrates");
        best_single = best_single.max(coverage(&single.to_cloud().expect("points"), &surface));
        let report = fused.integrate_view(&view, &object_in_camera.inverse()).expect("integrates");
        assert!(report.new_voxels > 0 && report.refused_points == 0);
    }
    let fused_coverage = coverage(&fused.to_cloud().expect("points"), &surface);
    assert!(best_single < 0.6, "a single view sees at most about half ({best_single})");
    assert!(fused_coverage > best_single + 0.2, "fused {fused_coverage} vs best single {best_single}");
}

#[test]
fn a_full_model_refuses_new_voxels_but_keeps_refining_known_ones() {
    let mesh = ycb("006_mustard_bottle");
    let object_in_camera = camera_pose(&mesh, 0.0);
    let view = view_cloud(&mesh, &object_in_camera, CameraIntrinsics::kinect_v2());
    let config = FusionConfig { max_voxels: 100, ..FusionConfig::default() };
    let mut model = FusedModel::new(config).expect("valid");
    let report = model.integrate_view(&view, &object_in_camera.inverse()).expect("integrates");
    assert_eq!(model.len(), 100);
    assert_eq!(report.new_voxels, 100);
    assert!(report.refused_points > 0);
    assert_eq!(report.new_voxels + report.updated_points + report.refused_points, view.len());
    let again = model.integrate_view(&view, &object_in_camera.inverse()).expect("integrates");
    assert_eq!(again.new_voxels, 0);
    assert_eq!(again.updated_points, report.new_voxels + report.updated_points);
    assert!(FusedModel::new(FusionConfig { voxel_m: 0.0, ..FusionConfig::default() }).is_err());
}
