//! One depth frame to the object's points, section V's pipeline: the depth filter, the URDF
//! filter (the robot rendered at the frame's joint state and its readings dropped), back-
//! projection, the table's removal, a crop around the grasp, and normals on what is left.

use super::estimator::RobotView;
use super::perception_config::PerceptionConfig;
use super::robot_bodies::RobotFilterModel;
use crate::cloud::PointCloud;
use crate::perception::{
    back_project, estimate_view_normals, filter_depth, remove_robot_pixels, segment_object, CropRegion, DepthFrame,
    PlaneFit, Segmentation,
};
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};

/// The object points of `frame` in the world frame, with normals estimated on the object's
/// points only (after segmentation: the table and the wall are most of a frame, and their
/// normals are never used), and the filtered depth with the robot still in it (a ray that ended
/// on the robot passed through free space up to it: the observed space keeps that). `seed`
/// seeds the table fit.
pub(super) fn object_view(
    config: &PerceptionConfig,
    robot_filter: &RobotFilterModel,
    frame: &DepthFrame,
    robot: &RobotView,
    seed: u64,
) -> Result<(PointCloud, Vec<u16>)> {
    let depth = filter_depth(frame, &config.depth_filter)?;
    let mut without_robot = depth.clone();
    if !robot.parts.is_empty() {
        let parts = robot_filter.place(&robot.parts);
        remove_robot_pixels(&mut without_robot, &parts, &frame.camera_in_world, &frame.intrinsics, config.robot_depth_tolerance_m);
    }
    let view_camera = back_project(frame, &without_robot, None)?
        .ok_or_else(|| Error::InvalidCloud("no valid depth reading in the frame".into()))?;
    let view_world = view_camera.transformed(&frame.camera_in_world);
    let segmentation = Segmentation {
        table: Some(PlaneFit { threshold_m: config.table_threshold_m, iterations: 200, seed, up: Some(Vector3::z()), max_tilt_rad: 0.2 }),
        crop: Some(CropRegion::Sphere { centre: robot.fingertip_in_world * Point3::origin(), radius_m: config.crop_radius_m }),
    };
    let object = segment_object(&view_world, &segmentation)?;
    let camera_position = frame.camera_in_world * Point3::origin();
    let normals = estimate_view_normals(&object, config.normal_radius_m, camera_position);
    Ok((object.with_normals(normals)?, depth))
}
