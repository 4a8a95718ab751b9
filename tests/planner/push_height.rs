//! The height a push meets a face known only from the footprint's border (a view from above
//! sees the top faces and none of the sides): `footprint_push_depth` beyond the object's top
//! at that border, whether that top is the sliding plane's or a lower step's. A push at the
//! sliding plane's own height would graze a thin tool's edge and miss a lower step entirely.

use crate::support::{p3, prisms_cloud};
use inhand::cloud::PointCloud;
use inhand::geometry::PlanarGrasp;
use inhand::planner::{Coverage, Planner, PlannerConfig};
use nalgebra::{Unit, Vector2, Vector3};

/// The top faces only of a 10 mm thick plate (x from −0.1 to 0, top at z = 0.01) and of a step
/// 25 mm lower (x from −0.002 to 0.06, top at z = −0.015), as a camera above them sees them.
fn tops_seen_from_above() -> PointCloud {
    let full = prisms_cloud(&[
        (vec![[-0.1, -0.03], [0.0, -0.03], [0.0, 0.03], [-0.1, 0.03]], 0.0, 0.01),
        (vec![[-0.002, -0.03], [0.06, -0.03], [0.06, 0.03], [-0.002, 0.03]], -0.025, -0.015),
    ]);
    let tops: Vec<_> = full.points().iter().zip(full.normals().unwrap()).filter(|(_, n)| n.z > 0.9).map(|(p, _)| *p).collect();
    PointCloud::new(tops, None).unwrap()
}

#[test]
fn a_face_seen_only_as_the_footprints_border_is_pushed_beyond_the_top_there() {
    let config = PlannerConfig::default();
    let depth = config.footprint_push_depth;
    assert!(depth > 0.0);
    let mut planner = Planner::new(tops_seen_from_above(), Coverage::Partial, config).unwrap();
    let (contact, axis) = (p3(-0.05, 0.0, 0.01), Unit::new_normalize(-Vector3::z()));
    let context = planner.context(&contact, &axis).unwrap();
    let start = PlanarGrasp::new(Vector2::zeros(), std::f64::consts::FRAC_PI_2);
    let towards = |x: f64| context.plane().project_direction(&Vector3::new(x, 0.0, 0.0));

    // The plate's own end at x = −0.1: its top is the sliding plane.
    let plate_end = context.translation_push(&start, &towards(-1.0)).expect("the plate's −x end is a push point");
    assert!((plate_end.point_object.x + 0.1).abs() < 0.005, "{}", plate_end.point_object);
    assert!((plate_end.point_object.z - (0.01 - depth)).abs() < 1e-3, "pushed at z = {}", plate_end.point_object.z);

    // The lower step's end at x = 0.06: its top is 25 mm below the sliding plane.
    let step_end = context.translation_push(&start, &towards(1.0)).expect("the step's +x end is a push point");
    assert!((step_end.point_object.x - 0.06).abs() < 0.005, "{}", step_end.point_object);
    assert!((step_end.point_object.z - (-0.015 - depth)).abs() < 1e-3, "pushed at z = {}", step_end.point_object.z);
}
