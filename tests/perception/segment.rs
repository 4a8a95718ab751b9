//! Segmentation: the table and everything outside the grasp region go (the robot went before,
//! from the depth image: `tests/perception/urdf_filter.rs`).

use inhand::cloud::PointCloud;
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Vector3};
use inhand::perception::{CropRegion, PlaneFit, Segmentation, crop, fit_plane, segment_object};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A world-frame scene: a noisy table at z = 0 (1 m × 1 m), a 6 cm cube centred at (0, 0, 0.1)
/// held above the table, and clutter at x = 0.4.
struct Scene {
    cloud: PointCloud,
    object_points: usize,
}

fn scene() -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut points = Vec::new();
    for i in 0..100 {
        for j in 0..100 {
            let noise = (rng.random::<f64>() - 0.5) * 0.002;
            points.push(Point3::new(-0.5 + i as f64 * 0.01, -0.5 + j as f64 * 0.01, noise));
        }
    }
    let mut object_points = 0;
    for i in 0..30 {
        for j in 0..30 {
            // The cube's top and −y side, as a camera would see them.
            let (a, b) = (-0.03 + i as f64 * 0.002, -0.03 + j as f64 * 0.002);
            points.push(Point3::new(a, b, 0.13));
            points.push(Point3::new(a, -0.03, 0.1 + b));
            object_points += 2;
        }
    }
    for i in 0..50 {
        points.push(Point3::new(0.4, -0.1 + i as f64 * 0.004, 0.05));
    }
    Scene { cloud: PointCloud::new(points, None).expect("finite"), object_points }
}

#[test]
fn segmentation_keeps_only_the_object() {
    let scene = scene();
    let segmentation = Segmentation {
        table: Some(PlaneFit { up: Some(Vector3::z()), ..PlaneFit::default() }),
        crop: Some(CropRegion::Sphere { centre: Point3::new(0.0, 0.0, 0.1), radius_m: 0.15 }),
        clusters: None,
    };
    let object = segment_object(&scene.cloud, &segmentation).expect("the object remains");
    let cube = |p: &Point3<f64>| p.x.abs() <= 0.0301 && p.y.abs() <= 0.0301 && (0.069..=0.1301).contains(&p.z);
    assert!(object.points().iter().all(cube), "only cube points remain");
    assert_eq!(object.len(), scene.object_points);
}

#[test]
fn table_fit_is_deterministic_and_refuses_tilted_faces_when_up_is_known() {
    let scene = scene();
    let fit = PlaneFit { up: Some(Vector3::z()), ..PlaneFit::default() };
    let (plane, inliers) = fit_plane(&scene.cloud, &fit).expect("a table");
    assert!(plane.normal.dot(&Vector3::z()) > 0.999 && plane.offset.abs() < 0.001);
    assert!(inliers >= 10_000);
    assert_eq!(fit_plane(&scene.cloud, &fit), Some((plane, inliers)));
    // Only the cube's vertical side: with up = z no admissible plane exists.
    let side: Vec<Point3<f64>> =
        (0..400).map(|i| Point3::new((i % 20) as f64 * 0.002, -0.03, 0.07 + (i / 20) as f64 * 0.002)).collect();
    let side = PointCloud::new(side, None).expect("finite");
    assert_eq!(fit_plane(&side, &fit), None);
    assert!(fit_plane(&side, &PlaneFit::default()).is_some());
}

#[test]
fn box_crop_keeps_points_inside_the_oriented_box() {
    let scene = scene();
    let region =
        CropRegion::Box { pose: Pose::translation(0.4, 0.0, 0.05), half_extents_m: Vector3::new(0.01, 0.2, 0.01) };
    let kept = crop(&scene.cloud, &region).expect("the clutter is inside");
    assert_eq!(kept.len(), 50);
    let nowhere = CropRegion::Sphere { centre: Point3::new(5.0, 5.0, 5.0), radius_m: 0.1 };
    assert!(crop(&scene.cloud, &nowhere).is_none());
}
