//! One depth frame to the object's points, section V's pipeline: the depth filter, the URDF
//! filter (the robot rendered at the frame's joint state and its readings dropped), the camera's
//! pose refined on the robot's readings near the grasp, back-projection, the table's removal, a
//! crop around the grasp, the small clusters' removal, and normals on what is left.

use super::perception_config::PerceptionConfig;
use super::robot_bodies::{RobotFilterModel, RobotView};
use super::robot_surface::RobotSurfaceModel;
use crate::cloud::PointCloud;
use crate::geometry::Pose;
use crate::perception::{
    back_project, estimate_view_normals, filter_depth, refine_camera_pose, remove_robot_pixels, segment_object, CameraFit, CropRegion,
    DepthFrame, PlaneFit, Segmentation,
};
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};

/// What perception takes from one frame.
#[derive(Debug, Clone)]
pub struct ObjectView {
    /// The object's points in the world frame, with normals facing the camera.
    pub points: PointCloud,
    /// The filtered depth with the robot still in it (a ray that ended on the robot passed
    /// through free space up to it: the observed space keeps that).
    pub depth: Vec<u16>,
    /// The camera pose the points were placed with: the frame's calibrated pose, or its
    /// refinement on the robot.
    pub camera_in_world: Pose,
    /// The refinement on the robot, when it was tried (a frame with no robot, or with
    /// `[perception] refine_camera = false`, has none).
    pub camera_fit: Option<CameraFit>,
}

/// The object's view in `frame`, with normals estimated on the object's points only (after
/// segmentation: the table and the wall are most of a frame, and their normals are never used).
/// `seed` seeds the table fit.
pub(super) fn object_view(
    config: &PerceptionConfig,
    robot_model: (&RobotFilterModel, &RobotSurfaceModel),
    frame: &DepthFrame,
    robot: &RobotView,
    seed: u64,
) -> Result<ObjectView> {
    let depth = filter_depth(frame, &config.depth_filter)?;
    let (mut camera_in_world, mut camera_fit) = (frame.camera_in_world, None);
    let mut without_robot = depth.clone();
    if !robot.parts.is_empty() {
        let (filter, surface) = robot_model;
        let parts = filter.place(&robot.parts);
        remove_robot_pixels(&mut without_robot, &parts, &camera_in_world, &frame.intrinsics, config.robot_depth_tolerance_m);
        if config.refine_camera {
            let fit = fit_camera(config, surface, frame, robot, (&depth, &without_robot))?;
            if let CameraFit::Refined(correction) = &fit {
                camera_in_world = correction.camera_in_world;
                without_robot.clone_from(&depth);
                remove_robot_pixels(&mut without_robot, &parts, &camera_in_world, &frame.intrinsics, config.robot_depth_tolerance_m);
            }
            tracing::debug!(?fit, "camera pose on the robot");
            camera_fit = Some(fit);
        }
    }
    let view_camera = back_project(frame, &without_robot, None)?
        .ok_or_else(|| Error::InvalidCloud("no valid depth reading in the frame".into()))?;
    let view_world = view_camera.transformed(&camera_in_world);
    let segmentation = Segmentation {
        table: Some(PlaneFit { threshold_m: config.table_threshold_m, iterations: 200, seed, up: Some(Vector3::z()), max_tilt_rad: 0.2 }),
        crop: Some(CropRegion::Sphere { centre: robot.fingertip_in_world * Point3::origin(), radius_m: config.crop_radius_m }),
        clusters: Some(config.clusters),
    };
    let object = segment_object(&view_world, &segmentation)?;
    let normals = estimate_view_normals(&object, config.normal_radius_m, camera_in_world * Point3::origin());
    Ok(ObjectView { points: object.with_normals(normals)?, depth, camera_in_world, camera_fit })
}

/// The points of `view` a registration uses: those farther than `clearance` from every gripper
/// body ([`PerceptionConfig::finger_clearance_m`]: where the object meets the fingers, a
/// time-of-flight camera's depth bends); `None` when none is. The fused model keeps the whole
/// view (the planner needs the surface next to the fingers).
pub(super) fn clear_of_the_grippers(view: &PointCloud, robot: &RobotView, clearance: f64) -> Option<PointCloud> {
    if clearance <= 0.0 {
        return Some(view.clone());
    }
    view.filtered(|_, p| robot.bodies.iter().all(|b| b.shape.distance_to_point(&b.pose, p, true) > clearance))
}

/// The camera's pose refined on the frame's robot readings (what the URDF filter dropped from
/// `depth`, leaving `without_robot`) near the grasping fingertip.
fn fit_camera(
    config: &PerceptionConfig,
    surface: &RobotSurfaceModel,
    frame: &DepthFrame,
    robot: &RobotView,
    (depth, without_robot): (&[u16], &[u16]),
) -> Result<CameraFit> {
    let refinement = &config.camera_refinement;
    let fingertip = robot.fingertip_in_world * Point3::origin();
    let Some(target) = surface.near(&robot.parts, &fingertip, refinement.radius_m)? else {
        return Ok(CameraFit::Kept(format!("no robot part within {:.2} m of the grasp", refinement.radius_m)));
    };
    let robot_pixels: Vec<bool> = depth.iter().zip(without_robot).map(|(&d, &kept)| d != 0 && kept == 0).collect();
    let world_in_camera = frame.camera_in_world.inverse();
    let fingertip_in_camera = world_in_camera * fingertip;
    let near: Vec<Point3<f64>> = back_project(frame, depth, Some(&robot_pixels))?
        .map(|cloud| cloud.points().iter().filter(|p| (*p - fingertip_in_camera).norm() <= refinement.radius_m).copied().collect())
        .unwrap_or_default();
    if near.is_empty() {
        return Ok(CameraFit::Kept("no robot reading near the grasp".into()));
    }
    refine_camera_pose(&PointCloud::new(near, None)?, &target, &frame.camera_in_world, refinement)
}
