//! The camera's pose refined on the robot it sees. A hand-eye calibration leaves millimetres and
//! tenths of a degree of error in the camera's pose; at 0.75 m a 0.3° error alone moves a view
//! 4 mm against the fingers, whose pose comes from forward kinematics, and that error enters
//! every grasp estimate and every push. But the robot is in the frame: its links and grippers at
//! the reported joint state are a known surface in the robot base frame, and registering the
//! frame's robot readings (the pixels the URDF filter drops) to that surface measures the
//! camera's pose in the frame the fingers are known in, as model-based depth tracking of robots
//! does (DART, Schmidt, Newcombe and Fox, RSS 2014). The robot within 0.4 m of the grasp is
//! used: both grippers and the arms' last links, seen where the object is. On the shipped
//! scenarios' first frames a 0.25 m radius (the grippers alone, whose concave corners the
//! Kinect's multipath bends) left 0.3-0.5 mm of error at the grasp, 0.4 m leaves 0.1 mm
//! (`tests/perception/camera_refinement.rs`).
//!
//! A correction larger than a calibration can be off by, a fit with too few robot readings or one
//! ICP does not trust keeps the calibrated pose, and says why.

use super::icp::{IcpConfig, IcpStatus, IcpTarget, register};
use super::icp_system::IcpMotion;
use crate::cloud::PointCloud;
use crate::geometry::Pose;
use crate::{Error, Result};

/// How the camera's pose is refined on the robot's surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraRefinementConfig {
    /// Robot readings and robot surface within this of the grasping fingertip are fitted, metres.
    pub radius_m: f64,
    /// A correction moving the camera further than this is refused, metres (a calibration that
    /// far off is a wrong calibration, not a residual).
    pub max_translation_m: f64,
    /// A correction turning it further than this is refused, degrees.
    pub max_rotation_deg: f64,
    /// Fewer robot readings than this are not fitted.
    pub min_readings: usize,
    /// The registration of the robot readings (camera frame) to the robot's surface (base frame).
    pub icp: IcpConfig,
}

impl Default for CameraRefinementConfig {
    fn default() -> Self {
        Self {
            radius_m: 0.4,
            max_translation_m: 0.02,
            max_rotation_deg: 2.0,
            min_readings: 300,
            // The calibration's error moves robot readings by up to about a centimetre: the
            // coarse stage's 2 cm covers it. Readings are thinned to 3 mm (the robot fills
            // thousands of pixels; a fit needs hundreds); the URDF filter's inflated hulls also
            // take the object's readings next to the fingers, which the kernel down-weights.
            icp: IcpConfig {
                max_correspondence_m: 0.02,
                fine_correspondence_m: 0.003,
                coarse_source_voxel_m: 0.008,
                fine_source_voxel_m: 0.003,
                kernel_scale_m: 0.001,
                min_inlier_ratio: 0.5,
                min_inliers: 150,
                ..IcpConfig::default()
            },
        }
    }
}

/// A camera pose measured on the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraCorrection {
    /// The refined optical frame in the robot base frame.
    pub camera_in_world: Pose,
    /// How far it moved the calibrated camera, metres.
    pub translation_m: f64,
    /// How far it turned it, degrees.
    pub rotation_deg: f64,
    /// Robot readings that matched the robot's surface.
    pub inliers: usize,
}

/// What [`refine_camera_pose`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraFit {
    /// The camera's pose measured on the robot.
    Refined(CameraCorrection),
    /// The calibrated pose kept, and why.
    Kept(String),
}

/// Registers `robot_readings` (the frame's robot points, optical frame) to `robot_surface` (the
/// robot's surface near the grasp at the reported joint state, base frame, with outward normals)
/// from the calibrated pose `calibrated_in_world`, on all six freedoms. Errors only on an unusable
/// configuration; a fit not to be trusted is [`CameraFit::Kept`] with its reason.
pub fn refine_camera_pose(
    robot_readings: &PointCloud,
    robot_surface: &IcpTarget,
    calibrated_in_world: &Pose,
    config: &CameraRefinementConfig,
) -> Result<CameraFit> {
    if !(config.radius_m > 0.0 && config.max_translation_m >= 0.0 && config.max_rotation_deg >= 0.0) {
        return Err(Error::InvalidConfig(format!("unusable camera refinement {config:?}")));
    }
    if robot_readings.len() < config.min_readings {
        return Ok(CameraFit::Kept(format!(
            "{} robot readings near the grasp, {} needed",
            robot_readings.len(),
            config.min_readings
        )));
    }
    let fit = register(robot_readings, robot_surface, calibrated_in_world, IcpMotion::Free, &config.icp)?;
    if fit.status != IcpStatus::Converged {
        return Ok(CameraFit::Kept(format!(
            "the robot readings' registration is {:?} ({} inliers, {:.2} of the readings, RMSE {:.1} mm)",
            fit.status,
            fit.inliers,
            fit.inlier_ratio,
            fit.rmse * 1e3
        )));
    }
    let moved = calibrated_in_world.inverse() * fit.target_from_source;
    let translation_m = (fit.target_from_source.translation.vector - calibrated_in_world.translation.vector).norm();
    let rotation_deg = moved.rotation.angle().to_degrees();
    if translation_m > config.max_translation_m || rotation_deg > config.max_rotation_deg {
        return Ok(CameraFit::Kept(format!(
            "the fit moves the camera {:.1} mm and {rotation_deg:.2}°, more than a calibration is off by ({:.1} mm, {:.2}°)",
            translation_m * 1e3,
            config.max_translation_m * 1e3,
            config.max_rotation_deg
        )));
    }
    Ok(CameraFit::Refined(CameraCorrection { camera_in_world: fit.target_from_source, translation_m, rotation_deg, inliers: fit.inliers }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::{MeshSampling, sample_surface};
    use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
    use parry3d_f64::shape::{Cuboid, TriMesh};

    /// Three boxes at different places and orientations: a surface that fixes all six freedoms.
    fn surface() -> PointCloud {
        let mut points = Vec::new();
        let mut normals = Vec::new();
        let placements = [
            Pose::translation(0.0, 0.0, 0.0),
            Pose::from_parts(Translation3::new(0.12, 0.03, 0.02), UnitQuaternion::from_euler_angles(0.3, 0.2, 0.5)),
            Pose::from_parts(Translation3::new(-0.05, 0.1, -0.04), UnitQuaternion::from_euler_angles(-0.4, 0.6, 0.1)),
        ];
        for pose in placements {
            let (vertices, triangles) = Cuboid::new(Vector3::new(0.04, 0.025, 0.06)).to_trimesh();
            let mesh = TriMesh::new(vertices, triangles).unwrap();
            let cloud = sample_surface(&mesh, &MeshSampling { spacing: 0.002, ..Default::default() }).unwrap();
            points.extend(cloud.points().iter().map(|p| pose * p));
            normals.extend(cloud.normals().unwrap().iter().map(|n| pose.rotation * n));
        }
        PointCloud::new(points, Some(normals)).unwrap()
    }

    /// The surface's points facing a camera at `camera_in_world`, in its optical frame.
    fn readings(surface: &PointCloud, camera_in_world: &Pose) -> PointCloud {
        let eye = camera_in_world * Point3::origin();
        let points: Vec<Point3<f64>> = surface
            .points()
            .iter()
            .zip(surface.normals().unwrap())
            .filter(|(p, n)| n.dot(&(eye - **p)) > 0.0)
            .map(|(p, _)| camera_in_world.inverse() * p)
            .collect();
        PointCloud::new(points, None).unwrap()
    }

    fn looking_at_the_boxes() -> Pose {
        Pose::from_parts(Translation3::new(0.0, -0.2, 0.7), UnitQuaternion::from_euler_angles(2.7, 0.1, 0.2))
    }

    #[test]
    fn a_camera_two_millimetres_and_a_third_of_a_degree_off_is_found_on_the_robot_surface() {
        let surface = surface();
        let target = IcpTarget::new(&surface, &Default::default()).unwrap();
        let truth = looking_at_the_boxes();
        let calibrated = truth * Pose::from_parts(Translation3::new(0.0015, -0.001, 0.0008), UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.2, 0.1).normalize() * 0.3f64.to_radians()));
        let CameraFit::Refined(fit) = refine_camera_pose(&readings(&surface, &truth), &target, &calibrated, &Default::default()).unwrap() else {
            panic!("the fit was refused");
        };
        let error = truth.inverse() * fit.camera_in_world;
        assert!(error.translation.vector.norm() < 1e-4, "{error:?}");
        assert!(error.rotation.angle() < 0.01f64.to_radians(), "{error:?}");
        assert!((fit.rotation_deg - 0.3).abs() < 0.02 && (fit.translation_m - 0.002).abs() < 0.002, "{fit:?}");
    }

    #[test]
    fn too_few_readings_or_a_correction_beyond_a_calibrations_error_keep_the_calibrated_pose_and_say_why() {
        let surface = surface();
        let target = IcpTarget::new(&surface, &Default::default()).unwrap();
        let truth = looking_at_the_boxes();
        let few = PointCloud::new(readings(&surface, &truth).points()[..100].to_vec(), None).unwrap();
        let CameraFit::Kept(why) = refine_camera_pose(&few, &target, &truth, &Default::default()).unwrap() else { panic!("fitted 100 readings") };
        assert!(why.contains("100 robot readings"), "{why}");
        let tight = CameraRefinementConfig { max_translation_m: 0.0005, ..Default::default() };
        let off = truth * Pose::translation(0.004, 0.0, 0.0);
        let CameraFit::Kept(why) = refine_camera_pose(&readings(&surface, &truth), &target, &off, &tight).unwrap() else { panic!("accepted a 4 mm correction") };
        assert!(why.contains("more than a calibration is off by"), "{why}");
        let broken = CameraRefinementConfig { radius_m: -1.0, ..Default::default() };
        assert!(refine_camera_pose(&few, &target, &truth, &broken).is_err());
    }
}
