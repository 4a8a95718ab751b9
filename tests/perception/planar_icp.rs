//! Registration on the grasp's own freedoms (a slide and a turn in the sliding plane), its
//! covariance, and the global search that finds the object again after a jump in the hand.

use super::render::{centre, pose_error, view_cloud, ycb};
use inhand::cloud::{MeshSampling, PointCloud, sample_surface};
use inhand::geometry::{Pose, SlidingPlane};
use inhand::nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use inhand::parry3d::shape::TriMesh;
use inhand::perception::{
    CameraIntrinsics, FusedModel, FusionConfig, IcpConfig, IcpMotion, IcpResult, IcpStatus, IcpTarget, IcpTargetConfig, RelocaliseConfig,
    estimate_grasp, estimate_view_normals, planar_grasp, register, relocalise,
};
use inhand::sim::{ObjectModel, ProceduralShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A held object seen by a camera: the object frame's sliding plane (normal along the mesh's
/// thinnest extent, through the bounding-box centre, as a parallel gripper would close on it)
/// and the object's pose in the camera before any slide.
struct HeldView {
    mesh: TriMesh,
    target: IcpTarget,
    normal: Vector3<f64>,
    contact: Point3<f64>,
    object_in_camera: Pose,
}

impl HeldView {
    fn new(name: &str, axis_angle: Vector3<f64>) -> Self {
        Self::of(ycb(name), axis_angle)
    }

    fn of(mesh: TriMesh, axis_angle: Vector3<f64>) -> Self {
        let extents = mesh.local_aabb().extents();
        let thinnest = (0..3).min_by(|&a, &b| extents[a].total_cmp(&extents[b])).expect("three axes");
        let normal = Vector3::ith(thinnest, 1.0);
        let sampling = MeshSampling { spacing: 0.0015, max_points: 60_000, seed: 1 };
        let model = sample_surface(&mesh, &sampling).expect("the mesh has a surface");
        let target = IcpTarget::new(&model, &IcpTargetConfig::default()).expect("the model indexes");
        let contact = centre(&mesh);
        let object_in_camera = Translation3::new(0.0, 0.0, 0.7)
            * UnitQuaternion::from_scaled_axis(axis_angle)
            * Translation3::from(-contact.coords);
        Self { mesh, target, normal, contact, object_in_camera }
    }

    /// object_from_camera after the fingertip's contact slid by `slide` (two in-plane
    /// components) and turned by `turn` about the normal, object frame.
    fn slid(&self, slide: [f64; 2], turn: f64) -> Pose {
        let (ex, ey) = self.plane().axes();
        let offset = ex * slide[0] + ey * slide[1];
        let motion = Translation3::from(self.contact.coords + offset)
            * UnitQuaternion::from_scaled_axis(self.normal * turn)
            * Translation3::from(-self.contact.coords);
        motion * self.object_in_camera.inverse()
    }

    /// The camera's view of the object at `object_from_camera`, with normals facing the camera,
    /// and depth noise of σ(z) = 1.5 mm · z² along each ray when `rng` is given.
    fn view(&self, object_from_camera: &Pose, rng: Option<&mut ChaCha8Rng>) -> PointCloud {
        let view = view_cloud(&self.mesh, &object_from_camera.inverse(), CameraIntrinsics::kinect_v2());
        let view = match rng {
            Some(rng) => {
                let points = view
                    .points()
                    .iter()
                    .map(|p| {
                        let sigma = 0.0015 * p.z * p.z;
                        let dz = Normal::new(0.0, sigma).expect("a sigma").sample(rng);
                        p * ((p.z + dz) / p.z)
                    })
                    .collect();
                PointCloud::new(points, None).expect("finite")
            }
            None => view,
        };
        let normals = estimate_view_normals(&view, 0.006, Point3::origin());
        view.with_normals(normals).expect("one normal per point")
    }

    /// Replaces the target by a model fused from one noisy view at the start, as a session's
    /// first view defines it (its errors are shared by every registration to it).
    fn model_from_first_view(&mut self, rng: &mut ChaCha8Rng) {
        let before = self.object_in_camera.inverse();
        let mut fused = FusedModel::new(FusionConfig::default()).expect("a valid configuration");
        fused.integrate(&self.view(&before, Some(rng)).transformed(&before)).expect("fuses");
        self.target = IcpTarget::new(&fused.to_cloud().expect("points"), &IcpTargetConfig::default()).expect("indexes");
    }

    /// The fingertip frame F in the camera at the start: at the contact, its closing axis z_F
    /// along the plane's normal.
    fn fingertip_in_camera(&self) -> Pose {
        let closing = UnitQuaternion::rotation_between(&Vector3::z(), &self.normal).unwrap_or_else(UnitQuaternion::identity);
        self.object_in_camera * Translation3::from(self.contact.coords) * closing
    }

    /// The sliding plane through the contact.
    fn plane(&self) -> SlidingPlane {
        SlidingPlane::new(self.contact, &self.normal).expect("a plane")
    }

    fn register(&self, view: &PointCloud, guess: &Pose) -> IcpResult {
        register(view, &self.target, guess, IcpMotion::Planar { normal: self.normal }, &IcpConfig::default())
            .expect("a valid configuration")
    }
}

fn recovers_in_plane_motions(name: &str, axis_angle: Vector3<f64>) {
    let held = HeldView::new(name, axis_angle);
    let before = held.object_in_camera.inverse();
    for (slide, turn) in [([0.012, -0.004], 6f64.to_radians()), ([-0.006, 0.01], -4f64.to_radians())] {
        let truth = held.slid(slide, turn);
        let result = held.register(&held.view(&truth, None), &before);
        let (rot, trans) = pose_error(&result.target_from_source, &truth);
        assert_eq!(result.status, IcpStatus::Converged, "{name}: {result:?}");
        assert!(rot < 0.5 && trans < 1.0, "{name}: error {rot}° {trans} mm, {result:?}");
    }
}

#[test]
fn planar_icp_recovers_a_hammer_slide_and_turn_within_a_millimetre_and_half_degree() {
    recovers_in_plane_motions("048_hammer", Vector3::new(-1.0, 0.2, 0.1));
}

#[test]
fn planar_icp_recovers_a_spatula_slide_and_turn_within_a_millimetre_and_half_degree() {
    recovers_in_plane_motions("033_spatula", Vector3::new(-0.9, 0.3, 0.2));
}

#[test]
fn planar_icp_recovers_a_mustard_bottle_slide_and_turn_within_a_millimetre_and_half_degree() {
    recovers_in_plane_motions("006_mustard_bottle", Vector3::new(-1.2, 0.0, 0.3));
}

#[test]
fn planar_icp_refuses_a_slide_along_a_cylinder_axis_in_its_plane() {
    // A parry cylinder along y (radius 3 cm, 40 cm long), its camera-facing half; the sliding
    // plane's normal is x, so the plane holds the axis: that slide is unobservable.
    let mesh = {
        let (v, i) = inhand::parry3d::shape::Cylinder::new(0.2, 0.03).to_trimesh(96);
        TriMesh::new(v, i).expect("a cylinder mesh")
    };
    let half = |points: usize, seed: u64, visible: f64| {
        let all = sample_surface(&mesh, &MeshSampling { spacing: 0.001, max_points: points, seed }).expect("a surface");
        all.filtered(|i, p| p.y.abs() < visible && all.normals().expect("normals")[i].z < -0.2).expect("points")
    };
    let target = IcpTarget::new(&half(200_000, 1, 0.2), &IcpTargetConfig::default()).expect("indexes");
    let view = half(40_000, 2, 0.1).transformed(&Pose::translation(0.0, 0.01, 0.0));
    let result = register(&view, &target, &Pose::identity(), IcpMotion::Planar { normal: Vector3::x() }, &IcpConfig::default())
        .expect("a valid configuration");
    assert_eq!(result.status, IcpStatus::Degenerate, "{result:?}");
    assert!(result.covariance.is_none(), "an unobservable slide has no bounded covariance: {result:?}");
    let weakest = result.weakest_motion.expect("a least constrained motion");
    assert!(weakest[4].abs() > 0.99, "the unobservable motion is the slide along the axis (y): {weakest:?}");
}

#[test]
fn a_planar_registration_never_leaves_the_plane() {
    let held = HeldView::new("048_hammer", Vector3::new(-1.0, 0.2, 0.1));
    let before = held.object_in_camera.inverse();
    let result = held.register(&held.view(&held.slid([0.01, 0.0], 0.05), None), &before);
    // The motion found, target frame, turns about the normal only and keeps the contact's height.
    let motion = result.target_from_source * before.inverse();
    let axis = motion.rotation.scaled_axis();
    assert!(axis.cross(&held.normal).norm() < 1e-9, "{axis}");
    let moved = motion * held.contact;
    assert!((moved - held.contact).dot(&held.normal).abs() < 1e-9);
}

/// Over a few hundred registrations of noisy views after random slides (up to 1.5 cm and 8°)
/// to a model fused from the first noisy view (as a session's is: its errors are shared by every
/// registration to it), the true grasp lies within the χ²(3) 99 % quantile of the estimate's
/// covariance in at least 95 % of the converged ones.
#[test]
fn the_grasp_covariance_covers_the_true_error_at_its_stated_confidence() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut inside, mut total) = (0, 0);
    for (name, axis_angle) in
        [("048_hammer", Vector3::new(-1.0, 0.2, 0.1)), ("006_mustard_bottle", Vector3::new(-1.2, 0.0, 0.3))]
    {
        let mut held = HeldView::new(name, axis_angle);
        held.model_from_first_view(&mut rng);
        let before = held.object_in_camera.inverse();
        let (plane, fingertip_in_camera) = (held.plane(), held.fingertip_in_camera());
        for _ in 0..15 {
            let slide = [rng.random_range(-0.015..0.015), rng.random_range(-0.015..0.015)];
            let truth = held.slid(slide, rng.random_range(-8f64..8.0).to_radians());
            let (true_grasp, _) = planar_grasp(&(fingertip_in_camera.inverse() * truth.inverse()), &plane);
            for _ in 0..6 {
                let result = held.register(&held.view(&truth, Some(&mut rng)), &before);
                if result.status != IcpStatus::Converged {
                    continue;
                }
                let estimate = estimate_grasp(&result.target_from_source.inverse(), &fingertip_in_camera, &plane, &result);
                let covered = estimate.covers(&true_grasp).expect("a converged fit has a covariance");
                total += 1;
                inside += usize::from(covered);
            }
        }
    }
    assert!(total >= 150, "{total} registrations converged");
    let fraction = inside as f64 / total as f64;
    assert!(fraction >= 0.95, "{inside} of {total} within the 99 % bound ({fraction:.3})");
}

/// The plug box (a flat box: its face fits in any in-plane pose, only its edges fix the turn)
/// after a 1-rad turn, registered from a guess 0.1 rad short (slip) to a model fused from its
/// first noisy view: each estimate's angle uncertainty covers its true error (3σ), or the
/// registration is refused.
#[test]
fn after_a_one_radian_turn_of_the_plug_box_the_angle_sigma_covers_the_error_or_it_is_refused() {
    let mesh = ObjectModel::procedural(ProceduralShape::PlugBox).mesh().clone();
    let mut held = HeldView::of(mesh, Vector3::new(-1.0, 0.2, 0.1));
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    held.model_from_first_view(&mut rng);
    let (plane, fingertip_in_camera) = (held.plane(), held.fingertip_in_camera());
    let truth = held.slid([0.0, 0.0], 1.0);
    let guess = held.slid([0.0, 0.0], 0.9);
    let (true_grasp, _) = planar_grasp(&(fingertip_in_camera.inverse() * truth.inverse()), &plane);
    let mut trusted = 0;
    for _ in 0..8 {
        let result = held.register(&held.view(&truth, Some(&mut rng)), &guess);
        if result.status != IcpStatus::Converged {
            continue;
        }
        trusted += 1;
        let estimate = estimate_grasp(&result.target_from_source.inverse(), &fingertip_in_camera, &plane, &result);
        let error = inhand::geometry::wrap_angle(estimate.grasp.angle - true_grasp.angle).abs();
        assert!(error <= 3.0 * estimate.angle_sigma_rad, "angle error {error} rad against σ {} rad", estimate.angle_sigma_rad);
    }
    assert!(trusted >= 1, "no registration was trusted");
}

/// A jump of 5 cm along the finger: the local registration from the old pose is not trusted, the
/// search of the plane finds the object again.
fn finds_a_jump(name: &str, axis_angle: Vector3<f64>) {
    let held = HeldView::new(name, axis_angle);
    let before = held.object_in_camera.inverse();
    let (ex, ey) = held.plane().axes();
    let extents = held.mesh.local_aabb().extents();
    // Along the object's longest in-plane extent (where a slide in the hand goes).
    let along = if ex.component_mul(&extents).norm() > ey.component_mul(&extents).norm() { [0.05, 0.0] } else { [0.0, 0.05] };
    let truth = held.slid(along, 0.0);
    let view = held.view(&truth, None);
    let found = relocalise(
        &view,
        &held.target,
        &before,
        (&held.normal, &held.contact),
        &IcpConfig::default(),
        &RelocaliseConfig::default(),
    )
    .expect("a valid configuration");
    let best = found
        .iter()
        .filter(|r| r.status == IcpStatus::Converged)
        .min_by(|a, b| a.rmse.total_cmp(&b.rmse))
        .unwrap_or_else(|| panic!("{name}: no refined cell converged: {found:?}"));
    let (rot, trans) = pose_error(&best.target_from_source, &truth);
    assert!(rot < 0.5 && trans < 1.0, "{name}: error {rot}° {trans} mm, {best:?}");
}

#[test]
fn the_plane_search_finds_a_five_centimetre_jump_of_the_hammer() {
    finds_a_jump("048_hammer", Vector3::new(-1.0, 0.2, 0.1));
}

#[test]
fn the_plane_search_finds_a_five_centimetre_jump_of_the_spatula() {
    finds_a_jump("033_spatula", Vector3::new(-0.9, 0.3, 0.2));
}
