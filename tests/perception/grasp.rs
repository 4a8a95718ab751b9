//! The grasp estimate recovers a simulated slip of the object in the hand.

use super::render::{centre, view_cloud, ycb};
use inhand::cloud::{MeshSampling, sample_surface};
use inhand::geometry::{Pose, SlidingPlane, wrap_angle};
use inhand::nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use inhand::perception::{
    CameraIntrinsics, IcpConfig, IcpMotion, IcpTarget, IcpTargetConfig, estimate_grasp, planar_grasp, register,
};

#[test]
fn grasp_estimate_recovers_a_slip_within_two_millimetres_and_one_degree() {
    let mesh = ycb("048_hammer");
    let model =
        sample_surface(&mesh, &MeshSampling { spacing: 0.0015, max_points: 60_000, seed: 4 }).expect("a surface");
    let target = IcpTarget::new(&model, &IcpTargetConfig::default()).expect("indexes");
    // The fingertip frame F in the world: closing axis z_F horizontal (world y), finger along
    // world −z (pointing down to the contact means x_F, towards the gripper base, is up).
    let fingertip_in_world = Pose::from_parts(
        Translation3::new(0.5, 0.0, 0.3),
        UnitQuaternion::from_basis_unchecked(&[Vector3::z(), -Vector3::x(), Vector3::y()]),
    );
    // The object held 4 cm from its bounding-box centre, its frame turned 20° about z_F.
    let c = centre(&mesh);
    let object_in_fingertip_before: Pose = UnitQuaternion::from_scaled_axis(Vector3::z() * 0.35)
        * Translation3::from(-(c.coords + Vector3::new(0.0, -0.04, 0.0)));
    // The camera, 0.6 m from the fingertip on the world −x side, looks along world +x.
    let camera_in_world = Pose::from_parts(
        Translation3::new(-0.1, 0.0, 0.3),
        UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]),
    );
    // The slip: the object moves by −t = 8 mm along −x_F and turns by −4° about z_F through the contact.
    let slip = UnitQuaternion::from_scaled_axis(Vector3::z() * (-4f64).to_radians());
    let object_in_fingertip_after = Translation3::new(-0.008, 0.0, 0.0) * slip * object_in_fingertip_before;

    let fingertip_in_object = object_in_fingertip_before.inverse();
    let plane =
        SlidingPlane::new(fingertip_in_object * Point3::origin(), &(fingertip_in_object.rotation * Vector3::z()))
            .expect("a plane");
    let object_in_camera =
        |object_in_fingertip: &Pose| camera_in_world.inverse() * fingertip_in_world * object_in_fingertip;
    let before = object_in_camera(&object_in_fingertip_before);
    let after = object_in_camera(&object_in_fingertip_after);
    let view = view_cloud(&mesh, &after, CameraIntrinsics::kinect_v2());
    // The controller expected no slip: the guess is the pose before.
    let result = register(&view, &target, &before.inverse(), IcpMotion::Free, &IcpConfig::default()).expect("valid config");
    assert!(result.converged, "{result:?}");
    let object_in_world = camera_in_world * result.target_from_source.inverse();
    let estimate = estimate_grasp(&object_in_world, &fingertip_in_world, &plane, &result);
    let (truth, _) = planar_grasp(&object_in_fingertip_after, &plane);
    let (start, _) = planar_grasp(&object_in_fingertip_before, &plane);
    assert!((start.contact - truth.contact).norm() > 0.007, "the slip moved the contact");
    assert!((estimate.grasp.contact - truth.contact).norm() < 0.002, "{estimate:?} vs {truth:?}");
    assert!(wrap_angle(estimate.grasp.angle - truth.angle).abs() < 1f64.to_radians(), "{estimate:?} vs {truth:?}");
    assert!(estimate.trusted);
    assert!(estimate.position_sigma_m > 0.0 && estimate.position_sigma_m < 0.001, "{estimate:?}");
    assert!(estimate.angle_sigma_rad > 0.0 && estimate.angle_sigma_rad < 0.01, "{estimate:?}");
}

#[test]
fn planar_grasp_of_the_identity_is_the_plane_origin_and_finger_angle() {
    // F = object frame: the contact is the object origin, the finger along object x.
    let plane = SlidingPlane::new(Point3::origin(), &Vector3::z()).expect("a plane");
    let (grasp, contact) = planar_grasp(&Pose::identity(), &plane);
    assert!(grasp.contact.norm() < 1e-12 && contact.coords.norm() < 1e-12);
    assert!(grasp.angle.abs() < 1e-12);
    // Moving the object by −5 mm along x_F puts the contact at +5 mm on the object.
    let (moved, _) = planar_grasp(&Pose::translation(-0.005, 0.0, 0.0), &plane);
    assert!((moved.contact.x - 0.005).abs() < 1e-12);
    // Turning the object by −r about z_F turns the finger by +r in the object frame.
    let (turned, _) = planar_grasp(&Pose::rotation(Vector3::z() * -0.3), &plane);
    assert!((turned.angle - 0.3).abs() < 1e-12);
}
