//! ICP: recovers known motions of partial views, and says so when it cannot.

use super::render::{centre, pose_error, view_cloud, ycb};
use inhand::cloud::{MeshSampling, PointCloud, sample_surface};
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use inhand::parry3d::shape::{Cylinder, TriMesh};
use inhand::perception::{CameraIntrinsics, IcpConfig, IcpMotion, IcpResult, IcpStatus, IcpTarget, IcpTargetConfig, register};
use inhand::sim::{ObjectModel, ProceduralShape};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The object posed `distance` metres in front of the camera, centred, turned by `axis_angle`.
fn object_in_camera(mesh: &TriMesh, axis_angle: Vector3<f64>, distance: f64) -> Pose {
    Translation3::new(0.0, 0.0, distance)
        * UnitQuaternion::from_scaled_axis(axis_angle)
        * Translation3::from(-centre(mesh).coords)
}

fn model_of(mesh: &TriMesh) -> IcpTarget {
    let sampling = MeshSampling { spacing: 0.0015, max_points: 60_000, seed: 1 };
    let model = sample_surface(mesh, &sampling).expect("the mesh has a surface");
    IcpTarget::new(&model, &IcpTargetConfig::default()).expect("the model indexes")
}

/// `truth` disturbed by `rotation_deg` about a fixed axis and `translation_m` along another,
/// both in the model frame: the controller's guess.
fn disturbed(truth: &Pose, rotation_deg: f64, translation_m: f64) -> Pose {
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    let offset = Vector3::new(1.0, 1.0, -0.5).normalize() * translation_m;
    let c = truth * Point3::origin();
    let about_centre = Translation3::from(c.coords + offset)
        * UnitQuaternion::from_scaled_axis(axis * rotation_deg.to_radians())
        * Translation3::from(-c.coords);
    about_centre * truth
}

fn register_view(mesh: &TriMesh, axis_angle: Vector3<f64>) -> (IcpResult, Pose) {
    let pose = object_in_camera(mesh, axis_angle, 0.6);
    let view = view_cloud(mesh, &pose, CameraIntrinsics::kinect_v2());
    let truth = pose.inverse(); // object_from_camera
    let guess = disturbed(&truth, 5.0, 0.01);
    let result = register(&view, &model_of(mesh), &guess, IcpMotion::Free, &IcpConfig::default()).expect("valid config");
    (result, truth)
}

#[test]
fn icp_recovers_hammer_view_motion_within_a_millimetre_and_half_degree() {
    let mesh = ycb("048_hammer");
    for axis_angle in [Vector3::new(-1.0, 0.2, 0.1), Vector3::new(-0.6, 0.0, 0.9)] {
        let (result, truth) = register_view(&mesh, axis_angle);
        let (rot, trans) = pose_error(&result.target_from_source, &truth);
        assert_eq!(result.status, IcpStatus::Converged, "{result:?}");
        assert!(rot < 0.5 && trans < 1.0, "error {rot}° {trans} mm, {result:?}");
    }
}

#[test]
fn icp_recovers_mustard_bottle_view_motion_within_a_millimetre_and_half_degree() {
    let mesh = ycb("006_mustard_bottle");
    for axis_angle in [Vector3::new(-1.2, 0.0, 0.0), Vector3::new(-0.8, 0.5, 0.3)] {
        let (result, truth) = register_view(&mesh, axis_angle);
        let (rot, trans) = pose_error(&result.target_from_source, &truth);
        assert_eq!(result.status, IcpStatus::Converged, "{result:?}");
        assert!(rot < 0.5 && trans < 1.0, "error {rot}° {trans} mm, {result:?}");
    }
}

#[test]
fn icp_reports_a_plane_seen_from_above_as_degenerate() {
    // The paper's spatula (Fig. 12) seen from above, cropped to a 2.5 cm patch of its flat blade:
    // the in-plane slide and turn are unobservable, and the guess was 2° and 5 mm off.
    let mesh = ObjectModel::procedural(ProceduralShape::Spatula).mesh().clone();
    let pose = object_in_camera(&mesh, Vector3::new(std::f64::consts::PI, 0.0, 0.0), 0.6);
    let view = view_cloud(&mesh, &pose, CameraIntrinsics::kinect_v2());
    let mut depths: Vec<f64> = view.points().iter().map(|p| p.z).collect();
    depths.sort_by(f64::total_cmp);
    let median = depths[depths.len() / 2];
    let band = view.filtered(|_, p| (p.z - median).abs() < 0.001).expect("the blade is in view");
    let mean = band.points().iter().map(|p| p.coords).sum::<Vector3<f64>>() / band.len() as f64;
    let blade = band.filtered(|_, p| (p.coords - mean).norm() < 0.025).expect("a patch of the blade");
    let truth = pose.inverse();
    let result = register(&blade, &model_of(&mesh), &disturbed(&truth, 2.0, 0.005), IcpMotion::Free, &IcpConfig::default())
        .expect("valid config");
    assert_eq!(result.status, IcpStatus::Degenerate, "{result:?}");
    assert!(!result.converged && result.conditioning < IcpConfig::default().min_conditioning, "{result:?}");
}

fn cylinder_cloud(points: usize, seed: u64, visible_half_length: f64) -> PointCloud {
    // A parry cylinder lies along y: radius 3 cm, 40 cm long; the view is its camera-facing half.
    let mesh = {
        let (v, i) = Cylinder::new(0.2, 0.03).to_trimesh(96);
        TriMesh::new(v, i).expect("a cylinder mesh")
    };
    let sampling = MeshSampling { spacing: 0.001, max_points: points, seed };
    let all = sample_surface(&mesh, &sampling).expect("a surface");
    all.filtered(|i, p| {
        let normal = all.normals().expect("sampled with normals")[i];
        p.y.abs() < visible_half_length && normal.z < -0.2
    })
    .expect("some points face the camera")
}

#[test]
fn icp_reports_a_slide_along_a_cylinder_axis_as_degenerate() {
    let model = IcpTarget::new(&cylinder_cloud(200_000, 1, 0.2), &IcpTargetConfig::default()).expect("indexes");
    let view = cylinder_cloud(40_000, 2, 0.1);
    let slid = Pose::translation(0.0, 0.01, 0.0);
    let result =
        register(&view.transformed(&slid), &model, &Pose::identity(), IcpMotion::Free, &IcpConfig::default()).expect("valid config");
    assert_eq!(result.status, IcpStatus::Degenerate, "{result:?}");
}

#[test]
fn icp_reports_too_small_an_overlap() {
    let mesh = ycb("048_hammer");
    let pose = object_in_camera(&mesh, Vector3::new(-1.0, 0.2, 0.1), 0.6);
    let view = view_cloud(&mesh, &pose, CameraIntrinsics::kinect_v2());
    let sampling = MeshSampling { spacing: 0.0015, max_points: 60_000, seed: 1 };
    let full = sample_surface(&mesh, &sampling).expect("a surface");
    // The model only knows a 3 cm ball of the object: most of the view has nothing to match.
    let seen = view.transformed(&pose.inverse());
    let anchor = seen.points()[seen.len() / 2];
    let part = full.filtered(|_, p| (p - anchor).norm() < 0.03).expect("the ball holds points");
    let model = IcpTarget::new(&part, &IcpTargetConfig::default()).expect("indexes");
    let result = register(&view, &model, &pose.inverse(), IcpMotion::Free, &IcpConfig::default()).expect("valid config");
    assert_eq!(result.status, IcpStatus::InsufficientOverlap, "{result:?}");
    assert!(result.inlier_ratio < 0.3);
}

/// The peer benchmark's depthview scene (`bench_peers.py --shape depthview --trans-m 0.01`), made
/// the same way in Rust: a 50,000-point model of the procedural hammer, a Kinect v2 view of it at
/// 0.6 m moved by 5° about (1, 2, 3) and 1 cm along (1, −1, 0.5), 1 mm Gaussian noise; registered
/// from the identity.
#[test]
fn icp_registers_the_peer_benchmark_scene_within_a_tenth_degree_and_half_millimetre() {
    let object = ObjectModel::procedural(ProceduralShape::Hammer);
    let sampling = MeshSampling { spacing: 0.0005, max_points: 50_000, seed: 3 };
    let model = object.surface_cloud(&sampling).expect("a surface");
    let camera_from_object = Translation3::new(0.0, 0.0, 0.6)
        * UnitQuaternion::from_scaled_axis(Vector3::new(1.0, 0.3, 0.2).normalize() * (-60f64).to_radians());
    let base = view_cloud(object.mesh(), &camera_from_object, CameraIntrinsics::kinect_v2())
        .transformed(&camera_from_object.inverse());
    let truth_motion = Translation3::from(Vector3::new(1.0, -1.0, 0.5).normalize() * 0.01)
        * UnitQuaternion::from_scaled_axis(Vector3::new(1.0, 2.0, 3.0).normalize() * 5f64.to_radians());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let noise = Normal::new(0.0, 0.001).expect("a valid sigma");
    let source: Vec<Point3<f64>> =
        base.points().iter().map(|p| truth_motion * p + Vector3::from_fn(|_, _| noise.sample(&mut rng))).collect();
    let source = PointCloud::new(source, None).expect("finite");
    // The model has no normals, like the exported peer clouds: the target estimates them.
    let bare = PointCloud::new(model.points().to_vec(), None).expect("finite");
    let target = IcpTarget::new(&bare, &IcpTargetConfig::default()).expect("indexes");
    let result = register(&source, &target, &Pose::identity(), IcpMotion::Free, &IcpConfig::default()).expect("valid config");
    let (rot, trans) = pose_error(&result.target_from_source, &truth_motion.inverse());
    assert_eq!(result.status, IcpStatus::Converged, "{result:?}");
    assert!(rot < 0.1 && trans < 0.5, "error {rot}° {trans} mm, {result:?}");
}

#[test]
fn icp_result_does_not_depend_on_the_thread_count() {
    let mesh = ycb("048_hammer");
    let pose = object_in_camera(&mesh, Vector3::new(-1.0, 0.2, 0.1), 0.6);
    let view = view_cloud(&mesh, &pose, CameraIntrinsics::kinect_v2());
    let model = model_of(&mesh);
    let guess = disturbed(&pose.inverse(), 3.0, 0.005);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
        pool.install(|| register(&view, &model, &guess, IcpMotion::Free, &IcpConfig::default()).expect("valid config"))
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn icp_refuses_an_unusable_configuration() {
    let cloud = PointCloud::new(vec![Point3::origin(), Point3::new(0.01, 0.0, 0.0), Point3::new(0.0, 0.01, 0.0)], None)
        .expect("finite");
    let target = IcpTarget::new(&cloud, &IcpTargetConfig::default()).expect("indexes");
    let config = IcpConfig { max_correspondence_m: -1.0, ..IcpConfig::default() };
    assert!(register(&cloud, &target, &Pose::identity(), IcpMotion::Free, &config).is_err());
}

#[test]
fn icp_with_robust_kernel_ignores_outliers_near_the_object() {
    let mesh = ycb("048_hammer");
    let pose = object_in_camera(&mesh, Vector3::new(-1.0, 0.2, 0.1), 0.6);
    let view = view_cloud(&mesh, &pose, CameraIntrinsics::kinect_v2());
    // 20 % of the view again as clutter: points pushed 4-20 mm towards the camera.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let offset = rand_distr::Uniform::new(0.004, 0.02).expect("a range");
    let mut points = view.points().to_vec();
    points.extend(view.points().iter().step_by(5).map(|p| p - p.coords.normalize() * offset.sample(&mut rng)));
    let cluttered = PointCloud::new(points, None).expect("finite");
    let truth = pose.inverse();
    let result = register(&cluttered, &model_of(&mesh), &disturbed(&truth, 5.0, 0.01), IcpMotion::Free, &IcpConfig::default())
        .expect("valid config");
    let (rot, trans) = pose_error(&result.target_from_source, &truth);
    assert_eq!(result.status, IcpStatus::Converged, "{result:?}");
    assert!(rot < 0.5 && trans < 1.0, "error {rot}° {trans} mm, {result:?}");
}

#[test]
fn icp_reports_not_converged_when_the_budget_runs_out() {
    let mesh = ycb("048_hammer");
    let pose = object_in_camera(&mesh, Vector3::new(-1.0, 0.2, 0.1), 0.6);
    let view = view_cloud(&mesh, &pose, CameraIntrinsics::kinect_v2());
    let config = IcpConfig { max_iterations: 1, ..IcpConfig::default() };
    let result = register(&view, &model_of(&mesh), &disturbed(&pose.inverse(), 5.0, 0.01), IcpMotion::Free, &config).expect("valid");
    assert_eq!(result.status, IcpStatus::NotConverged, "{result:?}");
    assert!(!result.converged);
}

#[test]
fn without_the_coarse_stage_icp_reaches_only_as_far_as_the_fine_distance() {
    let mesh = ycb("048_hammer");
    let pose = object_in_camera(&mesh, Vector3::new(-1.0, 0.2, 0.1), 0.6);
    let view = view_cloud(&mesh, &pose, CameraIntrinsics::kinect_v2());
    let truth = pose.inverse();
    let model = model_of(&mesh);
    let fine_only = IcpConfig { coarse_stage: false, ..IcpConfig::default() };
    // A guess 2 mm and 1° off lies within the fine stage's 6 mm: the fine stage alone recovers it.
    let near = register(&view, &model, &disturbed(&truth, 1.0, 0.002), IcpMotion::Free, &fine_only).expect("valid config");
    let (rot, trans) = pose_error(&near.target_from_source, &truth);
    assert_eq!(near.status, IcpStatus::Converged, "{near:?}");
    assert!(rot < 0.5 && trans < 1.0, "error {rot}° {trans} mm, {near:?}");
    // A guess 2 cm off is pulled in by the coarse stage only.
    let far = disturbed(&truth, 3.0, 0.02);
    let with_coarse = register(&view, &model, &far, IcpMotion::Free, &IcpConfig::default()).expect("valid config");
    let (rot, trans) = pose_error(&with_coarse.target_from_source, &truth);
    assert!(rot < 0.5 && trans < 1.0, "error {rot}° {trans} mm, {with_coarse:?}");
    let without = register(&view, &model, &far, IcpMotion::Free, &fine_only).expect("valid config");
    let (_, trans) = pose_error(&without.target_from_source, &truth);
    assert!(trans > 5.0 && without.status != IcpStatus::Converged, "the fine stage alone recovered a 2 cm error: {without:?}");
}
