//! World construction: grippers around the object, the table, mesh objects, refused grasps.

use super::fixtures::*;
use inhand::cloud::load_mesh;
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use inhand::parry3d::query::{Ray, RayCast};
use inhand::sim::{
    object_in_fingertip, CameraConfig, DepthCamera, ObjectModel, ProceduralShape, SimConfig, SurfaceLabel, World,
};

fn far_pusher() -> Pose {
    pusher_at(Point3::new(0.0, -0.3, 0.0), -Vector3::y())
}

#[test]
fn grasping_fingers_sit_on_both_sides_of_the_object_along_the_closing_axis() {
    let world = box_world(SimConfig::default(), far_pusher());
    assert!((world.grasp_width() - 2.0 * HALF_HEIGHT).abs() < 1e-6);
    let thickness = world.config().gripper.finger_size[2];
    let grasping: Vec<_> =
        world.gripper_boxes().into_iter().filter(|b| b.label == SurfaceLabel::GraspingGripper).collect();
    let centre_height = |i: usize| grasping[i].box_in_world.translation.z - object_in_world().translation.z;
    // Closing axis −z: this finger above the top face, the other under the bottom face.
    assert!((centre_height(0) - (HALF_HEIGHT + thickness / 2.0)).abs() < 1e-6);
    assert!((centre_height(1) + (HALF_HEIGHT + thickness / 2.0)).abs() < 1e-6);
    // The default table is 4 cm under the object's lowest point.
    assert!((world.table_height() - (0.3 - HALF_HEIGHT - 0.04)).abs() < 1e-9);
}

#[test]
fn grasp_is_settled_onto_the_surface_and_refused_off_the_object() {
    let object = || ObjectModel::procedural(ProceduralShape::PlugBox);
    // 3 mm above the top face: moved down onto it.
    let hovering = object_in_fingertip(&Point3::new(0.01, 0.0, HALF_HEIGHT + 0.003), &-Vector3::z(), &Vector3::x()).unwrap();
    let world = World::new(object(), hovering, hovering.inverse(), far_pusher(), SimConfig::default()).unwrap();
    assert!((world.contact_in_object() - Point3::new(0.01, 0.0, HALF_HEIGHT)).norm() < 1e-9);
    let beside = object_in_fingertip(&Point3::new(0.1, 0.0, HALF_HEIGHT), &-Vector3::z(), &Vector3::x()).unwrap();
    assert!(World::new(object(), beside, beside.inverse(), far_pusher(), SimConfig::default()).is_err());
    let bad = SimConfig { slice_half_thickness: 0.0, ..SimConfig::default() };
    assert!(World::new(object(), hovering, hovering.inverse(), far_pusher(), bad).is_err());
    for (key, bad) in [
        ("initial_grasp_error_m", SimConfig { initial_grasp_error_m: -0.001, ..SimConfig::default() }),
        ("initial_grasp_error_deg", SimConfig { initial_grasp_error_deg: f64::NAN, ..SimConfig::default() }),
    ] {
        let error = bad.validate().expect_err("refused").to_string();
        assert!(error.contains(key), "{error}");
    }
}

#[test]
fn ycb_mesh_in_metres_is_held_seen_and_pushed() {
    let path = crate::support::data_file("ycb/009_gelatin_box.stl");
    let object = ObjectModel::from_mesh(load_mesh(&path, 1.0).unwrap());
    let aabb = object.mesh().local_aabb();
    let above = Point3::new(aabb.center().x, aabb.center().y, aabb.maxs.z + 0.01);
    let ray = Ray::new(above, -Vector3::z());
    let top = ray.point_at(object.mesh().cast_local_ray(&ray, 1.0, false).unwrap());
    let grasp = object_in_fingertip(&top, &-Vector3::z(), &Vector3::x()).unwrap();
    let fingertip_in_world = Pose::translation(0.4, 0.0, 0.3) * grasp.inverse();
    // The pusher touching the box's −x side at mid-height, pointing along +x.
    let side = Point3::new(aabb.mins.x, aabb.center().y, aabb.center().z);
    let pointing_along_x = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    let pusher_in_world = fingertip_in_world * grasp * Pose::from_parts(side.coords.into(), pointing_along_x);
    let mut world = World::new(object, grasp, fingertip_in_world, pusher_in_world, SimConfig::exact()).unwrap();

    let frame = DepthCamera::new(&CameraConfig::default(), &world).unwrap().render(&world, 0, 0.0).unwrap();
    let object_readings = (0..frame.labels.len())
        .filter(|&i| frame.labels[i] == SurfaceLabel::Object && frame.frame.depth[i] != 0)
        .count();
    assert!(object_readings > 500, "the gelatin box is visible beside the finger ({object_readings} pixels)");

    let before = world.contact_in_object();
    let mut pressed = false;
    for _ in 0..20 {
        pressed |= world.move_pusher(Translation3::new(0.001, 0.0, 0.0) * world.pusher_in_world()).pressing;
    }
    assert!(pressed, "the pusher reaches the box");
    assert!(world.contact_in_object().x < before.x - 0.005, "the contact slid along −x on the box");
}
