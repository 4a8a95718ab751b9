//! Depth I/O and filtering: the real OpenNI2 frame, round trips, and clear errors on bad files.

use inhand::Error;
use inhand::geometry::Pose;
use inhand::perception::{
    BilateralFilter, CameraIntrinsics, DepthFilter, DepthFrame, Smoothing, back_project, depth_view_cloud,
    filter_depth, parse_camera_json, read_depth_frame, read_depth_png, read_mask_png, write_depth_png,
};
use opencv::core::{Mat, MatTraitConstManual, Vector};
use opencv::imgcodecs;
use std::path::{Path, PathBuf};

fn real_frame_path() -> PathBuf {
    crate::support::data_file("real-depth/openni2_depth_mm_16bit.png")
}

fn openni2() -> CameraIntrinsics {
    CameraIntrinsics { width: 640, height: 480, fx: 572.9, fy: 542.7, cx: 319.5, cy: 239.5, depth_scale: 0.001 }
}

/// Non-zero pixels counted straight from OpenCV's decoding, independently of the module.
fn non_zero_pixels(path: &Path) -> usize {
    let image = imgcodecs::imread(path.to_str().expect("utf-8 path"), imgcodecs::IMREAD_UNCHANGED).expect("readable");
    image.data_typed::<u16>().expect("16-bit").iter().filter(|&&d| d != 0).count()
}

#[test]
fn real_openni2_frame_back_projects_every_reading_without_nan() {
    let path = real_frame_path();
    let frame = read_depth_frame(&path, openni2(), Pose::identity(), 0.0).expect("the real frame reads");
    let expected = non_zero_pixels(&path);
    assert!(expected > 100_000, "the scene has readings ({expected})");
    let cloud = back_project(&frame, &frame.depth, None).expect("sizes match").expect("points");
    assert_eq!(cloud.len(), expected);
    assert!(cloud.points().iter().all(|p| p.coords.iter().all(|c| c.is_finite()) && p.z > 0.0));
    // Filtering removes some readings (flying pixels at the shelf edges) but keeps most.
    let filtered = filter_depth(&frame, &DepthFilter::default()).expect("filters");
    let kept = filtered.iter().filter(|&&d| d != 0).count();
    assert!(kept < expected && kept > expected * 8 / 10, "kept {kept} of {expected}");
    // The segmented view of a central 80×80 window: camera-facing unit normals, no NaN.
    let mask: Vec<bool> =
        (0..480usize).flat_map(|v| (0..640usize).map(move |u| (280..360).contains(&u) && (200..280).contains(&v))).collect();
    let view = depth_view_cloud(&frame, Some(&mask), &DepthFilter::default(), 0.02).expect("a view");
    assert!(view.len() > 1000 && view.len() <= 6400);
    for (p, n) in view.points().iter().zip(view.normals().expect("normals")) {
        assert!((n.norm() - 1.0).abs() < 1e-9 && n.dot(&p.coords) <= 0.0, "normal {n} at {p}");
    }
}

#[test]
fn depth_png_round_trips_and_truncated_or_8_bit_files_are_clear_errors() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let intrinsics =
        CameraIntrinsics { width: 64, height: 48, fx: 50.0, fy: 50.0, cx: 32.0, cy: 24.0, depth_scale: 0.001 };
    let depth: Vec<u16> = (0..64 * 48).map(|i| if i % 7 == 0 { 0 } else { 500 + i as u16 }).collect();
    let frame = DepthFrame::new(depth, intrinsics, Pose::identity(), 0.0).expect("a frame");
    let path = dir.path().join("depth.png");
    write_depth_png(&path, &frame).expect("writes");
    let back = read_depth_frame(&path, intrinsics, Pose::identity(), 0.0).expect("reads back");
    assert_eq!(back.depth, frame.depth);

    let bytes = std::fs::read(&path).expect("written");
    let truncated = dir.path().join("truncated.png");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).expect("writes");
    assert!(matches!(read_depth_png(&truncated), Err(Error::File { .. })));
    let garbage = dir.path().join("garbage.png");
    std::fs::write(&garbage, b"not a png at all").expect("writes");
    assert!(matches!(read_depth_png(&garbage), Err(Error::File { .. })));
    assert!(matches!(read_depth_png(&dir.path().join("missing.png")), Err(Error::Io { .. })));

    let eight_bit = dir.path().join("eight.png");
    let pixels = vec![7u8; 64 * 48];
    let mat = Mat::new_rows_cols_with_data(48, 64, &pixels).expect("wraps");
    imgcodecs::imwrite(eight_bit.to_str().expect("utf-8"), &mat, &Vector::new()).expect("writes");
    let error = read_depth_png(&eight_bit).expect_err("8-bit is refused");
    assert!(error.to_string().contains("16-bit"), "{error}");
    // ... but an 8-bit mask is fine: non-zero pixels belong to the object.
    let mask = read_mask_png(&eight_bit).expect("a mask");
    assert!(mask.data.iter().all(|&m| m) && mask.data.len() == 64 * 48);

    let wrong_size = CameraIntrinsics { width: 32, ..intrinsics };
    assert!(matches!(read_depth_frame(&path, wrong_size, Pose::identity(), 0.0), Err(Error::File { .. })));
    assert!(matches!(read_depth_frame(&truncated, intrinsics, Pose::identity(), 0.0), Err(Error::File { .. })));
}

#[test]
fn camera_json_accepts_plain_fields_ros_k_tum_factor_and_extrinsics() {
    let plain = parse_camera_json(r#"{"width":512,"height":424,"fx":365,"fy":366,"cx":256,"cy":212}"#).expect("plain");
    assert_eq!(plain.intrinsics.fy, 366.0);
    assert_eq!(plain.intrinsics.depth_scale, 0.001);
    assert!(plain.camera_in_world.is_none());
    let ros1 = parse_camera_json(r#"{"width":640,"height":480,"K":[572.9,0,320,0,542.7,240,0,0,1]}"#).expect("K");
    assert_eq!(
        (ros1.intrinsics.fx, ros1.intrinsics.fy, ros1.intrinsics.cx, ros1.intrinsics.cy),
        (572.9, 542.7, 320.0, 240.0)
    );
    let ros2 = parse_camera_json(
        r#"{"width":640,"height":480,"k":[500,0,320,0,500,240,0,0,1],"depth_factor":5000,
            "camera_in_world":{"translation":[0.5,0,0.8],"rotation_xyzw":[0,0,0,2]}}"#,
    )
    .expect("k");
    assert_eq!(ros2.intrinsics.fx, 500.0);
    assert!((ros2.intrinsics.depth_scale - 0.0002).abs() < 1e-15);
    let pose = ros2.camera_in_world.expect("extrinsics");
    assert!((pose.translation.vector.x - 0.5).abs() < 1e-15 && pose.rotation.angle() < 1e-12);
    for bad in [
        r#"{"width":640,"height":480,"K":[1,2,3]}"#,
        r#"{"width":640,"height":480}"#,
        r#"{"width":0,"height":480,"fx":1,"fy":1,"cx":0,"cy":0}"#,
        r#"{"width":640,"height":480,"fx":1,"fy":1,"cx":0,"cy":0,"depth_scale":0.001,"depth_factor":1000}"#,
        r#"{"width":640,"height":480,"fx":1,"fy":1,"cx":0,"cy":0,"camera_in_world":{"translation":[0,0,0],"rotation_xyzw":[0,0,0,0]}}"#,
        "not json",
    ] {
        assert!(matches!(parse_camera_json(bad), Err(Error::InvalidConfig(_))), "{bad}");
    }
}

/// A 40×30 frame: a flat background at 1 m with a 10×10 foreground square at 0.6 m.
fn step_frame() -> DepthFrame {
    let intrinsics =
        CameraIntrinsics { width: 40, height: 30, fx: 40.0, fy: 40.0, cx: 20.0, cy: 15.0, depth_scale: 0.001 };
    let depth = (0..30usize)
        .flat_map(|v| {
            (0..40usize).map(move |u| if (10..20).contains(&u) && (10..20).contains(&v) { 600 } else { 1000 })
        })
        .collect();
    DepthFrame::new(depth, intrinsics, Pose::identity(), 0.0).expect("a frame")
}

#[test]
fn flying_pixel_filter_drops_both_sides_of_a_depth_edge_and_range_limits_apply() {
    let frame = step_frame();
    let no_smoothing = DepthFilter { smoothing: Smoothing::None, ..DepthFilter::default() };
    let depth = filter_depth(&frame, &no_smoothing).expect("filters");
    let at = |u: usize, v: usize| depth[v * 40 + u];
    assert_eq!(at(15, 15), 600, "interior of the square kept");
    assert_eq!(at(30, 5), 1000, "background kept");
    assert_eq!(at(10, 15), 0, "foreground edge pixel dropped");
    assert_eq!(at(9, 15), 0, "background pixel next to the edge dropped");
    let near_only = DepthFilter {
        max_depth_m: 0.8,
        flying_pixel_ratio: None,
        smoothing: Smoothing::None,
        ..DepthFilter::default()
    };
    let depth = filter_depth(&frame, &near_only).expect("filters");
    assert_eq!(depth.iter().filter(|&&d| d != 0).count(), 100);
}

#[test]
fn median_and_bilateral_smoothing_remove_a_spike_but_never_fill_holes() {
    let mut frame = step_frame();
    frame.depth[5 * 40 + 30] = 1100; // a spike on the background
    frame.depth[25 * 40 + 30] = 0; // a hole
    for smoothing in [
        Smoothing::Median { kernel: 3 },
        Smoothing::Bilateral(BilateralFilter { diameter_px: 5, sigma_depth_m: 0.2, sigma_space_px: 2.0 }),
    ] {
        let filter = DepthFilter { flying_pixel_ratio: None, smoothing, ..DepthFilter::default() };
        let depth = filter_depth(&frame, &filter).expect("filters");
        assert!(depth[5 * 40 + 30].abs_diff(1000) < 40, "{smoothing:?}: spike {}", depth[5 * 40 + 30]);
        assert_eq!(depth[25 * 40 + 30], 0, "{smoothing:?} filled a hole");
        assert_eq!(depth[15 * 40 + 15], 600, "{smoothing:?} blurred the square's interior");
    }
    let bad = DepthFilter { smoothing: Smoothing::Median { kernel: 7 }, ..DepthFilter::default() };
    assert!(matches!(filter_depth(&frame, &bad), Err(Error::InvalidConfig(_))));
}

#[test]
fn depth_view_cloud_keeps_the_masked_object_in_the_optical_frame_with_normals_facing_the_camera() {
    let frame = step_frame();
    let mask: Vec<bool> =
        (0..30usize).flat_map(|v| (0..40usize).map(move |u| (12..18).contains(&u) && (12..18).contains(&v))).collect();
    let filter = DepthFilter { smoothing: Smoothing::None, ..DepthFilter::default() };
    let view = depth_view_cloud(&frame, Some(&mask), &filter, 0.02).expect("a view");
    assert_eq!(view.len(), 36);
    let normals = view.normals().expect("normals");
    for (p, n) in view.points().iter().zip(normals) {
        assert!((p.z - 0.6).abs() < 1e-12);
        // x right: the mask (columns 12-17) lies left of the principal point (column 20).
        assert!(p.x < 0.0);
        assert!(n.z < -0.99, "normal {n} faces the camera (−z)");
    }
    // y down: the top mask row (12) is above the principal point (row 15), the bottom one (17) below.
    let (lo, hi) = view.bounds();
    assert!((lo.y - (12.0 - 15.0) / 40.0 * 0.6).abs() < 1e-12 && (hi.y - (17.0 - 15.0) / 40.0 * 0.6).abs() < 1e-12);
    let empty = vec![false; 1200];
    assert!(matches!(depth_view_cloud(&frame, Some(&empty), &filter, 0.02), Err(Error::InvalidCloud(_))));
    assert!(depth_view_cloud(&frame, Some(&empty[..10]), &filter, 0.02).is_err());
}
