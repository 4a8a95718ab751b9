//! The depth camera: analytic depth, occlusion by the fingers, dropouts and noise statistics.

use super::fixtures::*;
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Vector3};
use inhand::sim::{CameraConfig, DepthCamera, DepthNoise, KinectArtefacts, RenderedFrame, SimConfig, SurfaceLabel, World};

fn world() -> World {
    box_world(SimConfig::default(), pusher_at(Point3::new(0.0, -0.15, 0.0), -Vector3::y()))
}

/// The default camera calibrated exactly and without the time-of-flight artefacts: the tests
/// below compare its readings with the scene's geometry.
fn calibrated() -> CameraConfig {
    CameraConfig { calibration_error_m: 0.0, calibration_error_deg: 0.0, artefacts: KinectArtefacts::none(), ..CameraConfig::default() }
}

fn render(world: &World, config: &CameraConfig, frame_index: u64) -> RenderedFrame {
    DepthCamera::new(config, world).unwrap().render(world, frame_index, 0.5).unwrap()
}

/// The pixel (u, v) seeing the world point, and its depth along the optical axis.
fn pixel_of(frame: &RenderedFrame, point_world: &Point3<f64>) -> (u32, u32, f64) {
    let p = frame.frame.camera_in_world.inverse_transform_point(point_world);
    let k = &frame.frame.intrinsics;
    ((k.fx * p.x / p.z + k.cx).round() as u32, (k.fy * p.y / p.z + k.cy).round() as u32, p.z)
}

fn label_at(frame: &RenderedFrame, u: u32, v: u32) -> SurfaceLabel {
    frame.labels[(v * frame.frame.intrinsics.width + u) as usize]
}

/// A point on the box's top face away from the grasping fingers.
fn free_top_point() -> Point3<f64> {
    object_in_world() * Point3::new(-0.03, 0.01, HALF_HEIGHT)
}

#[test]
fn box_top_at_a_known_distance_reads_the_analytic_depth_at_the_centre_pixel() {
    let world = world();
    let target = free_top_point();
    let config = CameraConfig { target: Some(target.coords.into()), eye_offset: [0.0, 0.0, 0.8], ..calibrated() };
    let exact = render(&world, &CameraConfig { noise: DepthNoise::none(), ..config.clone() }, 0);
    let noisy = render(&world, &config, 0);
    let (u, v, depth) = pixel_of(&exact, &target);
    assert_eq!((u, v, label_at(&exact, u, v)), (256, 212, SurfaceLabel::Object));
    assert!((depth - 0.8).abs() < 1e-9);
    let read_exact = exact.frame.depth_m(u, v).unwrap();
    assert!((read_exact - 0.8).abs() <= 0.0005 + 1e-9, "read {read_exact}");
    let read_noisy = noisy.frame.depth_m(u, v).unwrap();
    let sigma = DepthNoise::default().sigma(0.8);
    assert!((read_noisy - 0.8).abs() <= 4.0 * sigma + 0.0005, "read {read_noisy}, sigma {sigma}");
    assert_eq!(noisy.frame.timestamp, 0.5);
    assert_eq!(noisy.frame.intrinsics, inhand::perception::CameraIntrinsics::kinect_v2());
}

/// A camera 0.8 m straight above the grasp.
fn looking_down() -> CameraConfig {
    CameraConfig { eye_offset: [0.0, 0.0, 0.8], ..calibrated() }
}

#[test]
fn grasping_finger_occludes_the_box_under_it() {
    let world = world();
    let config = CameraConfig { noise: DepthNoise::none(), ..looking_down() };
    let frame = render(&world, &config, 0);
    // The camera looks straight down at the grasp contact, which the finger covers.
    let contact_world = world.fingertip_in_world() * Point3::origin();
    let (u, v, box_depth) = pixel_of(&frame, &contact_world);
    assert_eq!(label_at(&frame, u, v), SurfaceLabel::GraspingGripper);
    let finger_thickness = world.config().gripper.finger_size[2];
    let read = frame.frame.depth_m(u, v).unwrap();
    assert!((read - (box_depth - finger_thickness)).abs() <= 0.0006, "read {read}, box at {box_depth}");
    // Beside the finger the box is seen again.
    let (u, v, depth) = pixel_of(&frame, &free_top_point());
    assert_eq!(label_at(&frame, u, v), SurfaceLabel::Object);
    assert!((frame.frame.depth_m(u, v).unwrap() - depth).abs() <= 0.0006);
}

#[test]
fn depth_discontinuities_at_the_box_outline_give_no_reading_or_with_the_artefacts_a_flying_pixel() {
    let world = world();
    let noisy = render(&world, &calibrated(), 0);
    let exact = render(&world, &CameraConfig { noise: DepthNoise::none(), ..calibrated() }, 0);
    let width = noisy.frame.intrinsics.width as usize;
    let outline: Vec<usize> = (1..noisy.labels.len() - 1)
        .filter(|&i| noisy.labels[i] == SurfaceLabel::Object && noisy.labels[i + 1] == SurfaceLabel::Table && i % width + 1 < width)
        .collect();
    assert!(outline.len() > 10, "the box's right edge spans many rows");
    assert!(outline.iter().all(|&i| noisy.frame.depth[i] == 0 && noisy.frame.depth[i + 1] == 0));
    assert!(outline.iter().all(|&i| exact.frame.depth[i] != 0));
    // With the Kinect v2's artefacts about half of the edge pixels (probability 0.5) read a depth
    // between the box's and the table's.
    let flying = render(&world, &CameraConfig { artefacts: KinectArtefacts::default(), ..calibrated() }, 0);
    let between = |j: usize, (near, far): (u16, u16)| flying.frame.depth[j] > near + 3 && flying.frame.depth[j] + 3 < far;
    let sides = |i: usize| (exact.frame.depth[i], exact.frame.depth[i + 1]);
    let mixed = outline.iter().flat_map(|&i| [i, i + 1].map(|j| between(j, sides(i)))).filter(|m| *m).count();
    assert!(mixed * 10 >= outline.len() * 2 * 3, "{mixed} of {} edge pixels mixed", 2 * outline.len());
}

#[test]
fn table_depth_noise_has_the_configured_sigma() {
    let world = world();
    let frame = render(&world, &looking_down(), 3);
    let camera_height = frame.frame.camera_in_world.translation.z;
    let table_depth = camera_height - world.table_height();
    let residuals: Vec<f64> = (0..frame.labels.len())
        .filter(|&i| frame.labels[i] == SurfaceLabel::Table && frame.frame.depth[i] != 0)
        .map(|i| frame.frame.depth[i] as f64 * 0.001 - table_depth)
        .collect();
    assert!(residuals.len() > 100_000);
    let (mean, std) = mean_std(&residuals);
    let sigma = DepthNoise::default().sigma(table_depth);
    // Millimetre quantisation adds a uniform error of variance (1 mm)² / 12.
    let expected = (sigma * sigma + 1e-6 / 12.0).sqrt();
    assert!(mean.abs() < 1e-4, "mean {mean}");
    assert!((std / expected - 1.0).abs() < 0.1, "std {std}, expected {expected}");
}

#[test]
fn grazing_incidence_gives_no_reading() {
    let world = world();
    let table = Point3::new(0.4, 0.0, world.table_height());
    let eye = table + Vector3::new(-1.5, 0.0, 0.2);
    let grazing = DepthNoise { discontinuity_jump: f64::INFINITY, ..DepthNoise::default() };
    let config = CameraConfig {
        eye: Some(eye.coords.into()),
        target: Some(table.coords.into()),
        image_down: [0.0, 0.0, -1.0],
        noise: grazing.clone(),
        ..calibrated()
    };
    let frame = render(&world, &config, 0);
    let (u, v, _) = pixel_of(&frame, &table);
    assert_eq!((u, v, label_at(&frame, u, v)), (256, 212, SurfaceLabel::Table));
    assert_eq!(frame.frame.depth_m(u, v), None, "82° from the normal is beyond the 78° limit");
    let lenient = CameraConfig { noise: DepthNoise { grazing_limit_deg: 90.0, ..grazing }, ..config };
    assert!(render(&world, &lenient, 0).frame.depth_m(u, v).is_some());
}

#[test]
fn noise_is_deterministic_per_seed_and_frame_index() {
    let world = world();
    let config = CameraConfig::default();
    let a = render(&world, &config, 7);
    assert_eq!(a, render(&world, &config, 7));
    assert_ne!(a.frame.depth, render(&world, &config, 8).frame.depth);
    let camera = DepthCamera::with_pose(config.intrinsics, a.frame.camera_in_world, config.noise.clone(), 99).unwrap();
    assert_ne!(a.frame.depth, camera.render(&world, 7, 0.5).unwrap().frame.depth);
}

#[test]
fn camera_looking_along_image_down_is_refused() {
    let config = CameraConfig { image_down: [0.0, 0.0, 1.0], eye_offset: [0.0, 0.0, 0.8], ..calibrated() };
    assert!(DepthCamera::new(&config, &world()).is_err());
    let _: Pose = CameraConfig::default().camera_in_world(&Point3::origin()).unwrap();
}

/// `[camera] calibration_error_m` and `calibration_error_deg`: the frames report the calibrated
/// pose while the camera renders from one off by exactly those sizes, so a box corner seen in the
/// image back-projects off the truth by about the error.
#[test]
fn a_miscalibrated_camera_reports_its_calibrated_pose_and_renders_from_the_true_one() {
    let world = world();
    let calibrated = CameraConfig { noise: DepthNoise::none(), ..looking_down() };
    let miscalibrated = CameraConfig { calibration_error_m: 0.002, calibration_error_deg: 0.3, ..calibrated.clone() };
    let exact = DepthCamera::new(&calibrated, &world).unwrap();
    let off = DepthCamera::new(&miscalibrated, &world).unwrap();
    assert_eq!(off.reported_in_world(), exact.camera_in_world(), "perception is told the calibrated pose");
    let error = exact.camera_in_world().inverse() * off.camera_in_world();
    assert!((error.translation.vector.norm() - 0.002).abs() < 1e-12);
    assert!((error.rotation.angle().to_degrees() - 0.3).abs() < 1e-9);

    let (seen_exact, seen_off) = (exact.render(&world, 0, 0.0).unwrap(), off.render(&world, 0, 0.0).unwrap());
    assert_eq!(seen_off.frame.camera_in_world, exact.camera_in_world());
    // The free top point, back-projected from the pixel the calibrated camera sees it at.
    let point = free_top_point();
    let (u, v, _) = pixel_of(&seen_exact, &point);
    let back = |frame: &RenderedFrame| {
        let k = &frame.frame.intrinsics;
        let z = frame.frame.depth_m(u, v).unwrap();
        frame.frame.camera_in_world * Point3::new((f64::from(u) - k.cx) / k.fx * z, (f64::from(v) - k.cy) / k.fy * z, z)
    };
    let shift = (back(&seen_off) - back(&seen_exact)).norm();
    // 2 mm plus 0.3° at 0.8 m (4.2 mm) at most; a surface point moves at least a little.
    assert!(shift > 2e-4 && shift < 0.002 + 0.8 * 0.3f64.to_radians() + 1e-3, "shifted {shift} m");
}
