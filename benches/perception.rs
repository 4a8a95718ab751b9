//! Perception benchmarks.
//!
//! - `icp_peer_export/*`: our ICP on exactly the clouds of the peer benchmark
//!   (`bench_peers.py --shape depthview --trans-m 0.01 --export-dir DIR`, a peer script not shipped here), with
//!   `INHAND_PEER_EXPORT=DIR` (skipped when unset); prints a `RESULT` line with the final error.
//!   `tools/bench_icp_peers.sh` runs it next to the peers and prints the side-by-side table.
//! - Self-generated data (a 512×424 Kinect v2 frame of the procedural hammer at 0.6 m in front of
//!   a wall at 1 m): back-projection and filtering of the frame, nearest-neighbour queries of
//!   [`VoxelIndex`] against the hashed [`SpatialGrid`] and against parry (a BVH over the model's
//!   points, and the object's triangle mesh as a surface), each structure's build, ICP of the
//!   view against a 50,000-point model (free, planar, the plane search after a 5 cm jump, and the
//!   refinement against the observed free space), and fusion (insert + normals) of one view.
//! - The URDF filter on a frame of the simulated lab (`scenarios/paper_hammer.toml`: the whole
//!   robot in view): `urdf_filter/lab_frame_512x424/threads_1` renders the robot's 21 inflated
//!   hulls and drops their readings; beside it, in the same run, the removal it replaced
//!   (`urdf_filter/baseline_gripper_boxes/threads_1`: back-projecting the frame and dropping the
//!   points within 6 mm of the six gripper boxes, as `perception::remove_robot` did up to
//!   1cc118b; it never removed the arms).
//! - A whole frame's object view on the same lab frame (`GraspEstimator::object_view`: depth
//!   filter, URDF filter, table, crop, normals) with the camera's pose refined on the robot
//!   (`object_view/refined_on_robot/threads_1`) and with the calibrated pose
//!   (`object_view/calibrated/threads_1`), in the same run.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use inhand::cloud::{MeshSampling, PointCloud, SpatialGrid, estimate_normals};
use inhand::geometry::Pose;
use inhand::nalgebra::{Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use inhand::parry3d::bounding_volume::Aabb;
use inhand::parry3d::partitioning::{Bvh, BvhBuildStrategy};
use inhand::parry3d::query::{PointProjection, PointQuery, Ray, RayCast};
use inhand::perception::{
    CameraIntrinsics, DepthFilter, DepthFrame, DepthViewSpace, FreeSpaceFitConfig, FusedModel, FusionConfig, HiddenBodies, IcpConfig, IcpMotion,
    IcpTarget, IcpTargetConfig, RelocaliseConfig, VoxelIndex, back_project, estimate_view_normals, filter_depth, fit_to_free_space, register,
    relocalise,
};
use inhand::control::{Arm, DualArm, DualArmModel};
use inhand::parry3d::bounding_volume::BoundingVolume;
use inhand::perception::{PlacedFilterMesh, RobotBody, remove_robot_pixels};
use inhand::scenario::Scenario;
use inhand::session::{GraspEstimator, RobotFilterModel, RobotView, Task, gripper_bodies};
use inhand::sim::{DepthCamera, ObjectModel, ProceduralShape, SimRobot};
use std::hint::black_box;
use std::path::{Path, PathBuf};

/// Reads a raw little-endian f64 file.
fn read_f64(path: &Path) -> Option<Vec<f64>> {
    let bytes = std::fs::read(path).ok()?;
    Some(bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect())
}

fn read_cloud(path: &Path) -> Option<PointCloud> {
    let values = read_f64(path)?;
    let points = values.chunks_exact(3).map(|c| Point3::new(c[0], c[1], c[2])).collect();
    PointCloud::new(points, None).ok()
}

/// The exported scene: target (model), source (view) and T_gt (source = T_gt · model).
struct PeerScene {
    target: PointCloud,
    source: PointCloud,
    truth_target_from_source: Pose,
}

fn peer_scene(dir: &Path, n: usize) -> Option<PeerScene> {
    let target = read_cloud(&dir.join(format!("target_{n}.f64")))?;
    let source = read_cloud(&dir.join(format!("source_{n}.f64")))?;
    let t = read_f64(&dir.join(format!("Tgt_{n}.f64")))?;
    let m = Matrix4::from_row_slice(&t);
    let rotation = Rotation3::from_matrix(&Matrix3::from(m.fixed_view::<3, 3>(0, 0)));
    let gt = Pose::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&rotation),
    );
    Some(PeerScene { target, source, truth_target_from_source: gt.inverse() })
}

fn pose_error(estimate: &Pose, truth: &Pose) -> (f64, f64) {
    let e = truth.inverse() * estimate;
    (e.rotation.angle().to_degrees(), e.translation.vector.norm() * 1000.0)
}

fn pool(threads: usize) -> Option<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().ok()
}

fn bench_peer_export(c: &mut Criterion) {
    let Some(dir) = std::env::var_os("INHAND_PEER_EXPORT").map(PathBuf::from) else {
        eprintln!("INHAND_PEER_EXPORT not set: skipping the peer-export ICP benchmark");
        return;
    };
    let n: usize = std::env::var("INHAND_PEER_POINTS").ok().and_then(|v| v.parse().ok()).unwrap_or(50_000);
    let Some(scene) = peer_scene(&dir, n) else {
        eprintln!("no readable export for N={n} in {}: skipping", dir.display());
        return;
    };
    let target = match IcpTarget::new(&scene.target, &IcpTargetConfig::default()) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("cannot index the exported model: {e}");
            return;
        }
    };
    let config = IcpConfig::default();
    for threads in [1usize, 2] {
        let Some(pool) = pool(threads) else { continue };
        let run = || register(&scene.source, &target, &Pose::identity(), IcpMotion::Free, &config);
        if let Ok(result) = pool.install(run) {
            let (rot, trans) = pose_error(&result.target_from_source, &scene.truth_target_from_source);
            println!(
                "RESULT ours_plane N={n} threads={threads} src={} tgt={} iters={} status={:?} rot_err_deg={rot:.4} trans_err_mm={trans:.3} rmse_mm={:.3} inliers={:.3} cond={:.2e}",
                scene.source.len(),
                scene.target.len(),
                result.iterations,
                result.status,
                result.rmse * 1000.0,
                result.inlier_ratio,
                result.conditioning
            );
        }
        c.bench_function(&format!("icp_peer_export/{n}/threads_{threads}"), |b| {
            b.iter(|| pool.install(|| black_box(register(&scene.source, &target, &Pose::identity(), IcpMotion::Free, &config))))
        });
    }
}

/// The self-generated scene: a Kinect v2 frame of the procedural hammer and its 50k-point model.
struct OwnScene {
    object: ObjectModel,
    frame: DepthFrame,
    view: PointCloud,
    object_from_camera: Pose,
    model: PointCloud,
}

fn own_scene() -> Option<OwnScene> {
    let intrinsics = CameraIntrinsics::kinect_v2();
    let object = ObjectModel::procedural(ProceduralShape::Hammer);
    let object_in_camera = Translation3::new(0.0, 0.0, 0.6)
        * UnitQuaternion::from_scaled_axis(Vector3::new(1.0, 0.3, 0.2).normalize() * (-60f64).to_radians());
    let (w, h) = (intrinsics.width as usize, intrinsics.height as usize);
    let mut depth = vec![1000u16; w * h];
    let mut mask = vec![false; w * h];
    for v in 0..h {
        for u in 0..w {
            let direction = Vector3::new(
                (u as f64 - intrinsics.cx) / intrinsics.fx,
                (v as f64 - intrinsics.cy) / intrinsics.fy,
                1.0,
            );
            if let Some(z) =
                object.mesh().cast_ray(&object_in_camera, &Ray::new(Point3::origin(), direction), 1.0, true)
            {
                depth[v * w + u] = (z * 1000.0).round() as u16;
                mask[v * w + u] = true;
            }
        }
    }
    let frame = DepthFrame::new(depth, intrinsics, Pose::identity(), 0.0).ok()?;
    let view = back_project(&frame, &frame.depth, Some(&mask)).ok()??;
    let model = object.surface_cloud(&MeshSampling { spacing: 0.0005, max_points: 50_000, seed: 3 }).ok()?;
    Some(OwnScene { object, frame, view, object_from_camera: object_in_camera.inverse(), model })
}

fn bench_own(c: &mut Criterion) {
    let Some(scene) = own_scene() else {
        eprintln!("could not build the self-generated scene");
        return;
    };
    let filter = DepthFilter::default();
    c.bench_function("depth/filter_and_back_project_512x424", |b| {
        b.iter(|| {
            let depth = filter_depth(&scene.frame, &filter).ok()?;
            black_box(back_project(&scene.frame, &depth, None).ok()?)
        })
    });

    let Some(pool) = pool(1) else { return };
    let Ok(target) = IcpTarget::new(&scene.model, &IcpTargetConfig::default()) else { return };
    let guess = Translation3::new(0.007, -0.007, 0.0035)
        * UnitQuaternion::from_scaled_axis(Vector3::new(1.0, 2.0, 3.0).normalize() * 5f64.to_radians())
        * scene.object_from_camera;
    let config = IcpConfig::default();
    if let Ok(result) = register(&scene.view, &target, &guess, IcpMotion::Free, &config) {
        let (rot, trans) = pose_error(&result.target_from_source, &scene.object_from_camera);
        println!(
            "RESULT own_hammer_view src={} status={:?} rot_err_deg={rot:.4} trans_err_mm={trans:.3}",
            scene.view.len(),
            result.status
        );
    }
    c.bench_function("icp/own_hammer_view_vs_50k/threads_1", |b| {
        b.iter(|| pool.install(|| black_box(register(&scene.view, &target, &guess, IcpMotion::Free, &config))))
    });

    // The session's registration (issue 15): on the grasp's freedoms, of a view with normals
    // facing the camera (matches facing apart are rejected), from a guess 1 cm and 5° off in the
    // sliding plane (object z); and the search of that plane after a 5 cm jump.
    let normal = Vector3::z();
    let centre = scene.object_from_camera * Point3::from(scene.view.points().iter().map(|p| p.coords).sum::<Vector3<f64>>() / scene.view.len() as f64);
    let in_plane = |x: f64, y: f64, turn: f64| {
        Translation3::from(centre.coords + Vector3::new(x, y, 0.0))
            * UnitQuaternion::from_scaled_axis(normal * turn)
            * Translation3::from(-centre.coords)
    };
    let view_normals = estimate_view_normals(&scene.view, 0.006, Point3::origin());
    // A view without its normals would leave the planar benchmarks out unnoticed: fail instead.
    let view = scene.view.clone().with_normals(view_normals).expect("the hammer view takes its own normals");
    let planar = IcpMotion::Planar { normal };
    let guess = in_plane(0.007, -0.007, 5f64.to_radians()) * scene.object_from_camera;
    c.bench_function("icp/own_hammer_view_vs_50k_planar/threads_1", |b| {
        b.iter(|| pool.install(|| black_box(register(&view, &target, &guess, planar, &config))))
    });
    let jumped = in_plane(0.05, 0.0, 0.0).inverse() * scene.object_from_camera;
    c.bench_function("icp/relocalise_5cm_jump/threads_1", |b| {
        b.iter(|| {
            pool.install(|| {
                black_box(relocalise(&view, &target, &jumped, (&normal, &centre), &config, &RelocaliseConfig::default()))
            })
        })
    });
    // The refinement against the observed free space (issue 15): the view registered 4 mm and
    // 1° off in the sliding plane, the frame itself as the space seen, searched whatever the
    // fraction seen through (the trigger at 0): its cost beside the planar registration's.
    let mut space = DepthViewSpace::new();
    space.add_view(scene.frame.depth.clone(), scene.frame.intrinsics, scene.object_from_camera, HiddenBodies::default());
    let slid = in_plane(0.004, 0.0, 1f64.to_radians()) * scene.object_from_camera;
    let always = FreeSpaceFitConfig { trigger_fraction: 0.0, ..FreeSpaceFitConfig::default() };
    if let Some(fit) = fit_to_free_space(&view, &target, &space, &slid, (&normal, &centre), &config, &always) {
        let (rot, trans) = pose_error(&fit.target_from_source, &scene.object_from_camera);
        println!("RESULT free_space_fit seen_through={:?} evaluations={} rot_err_deg={rot:.4} trans_err_mm={trans:.3}", fit.seen_through, fit.evaluations);
    }
    c.bench_function("icp/free_space_fit_4mm_slide/threads_1", |b| {
        b.iter(|| pool.install(|| black_box(fit_to_free_space(&view, &target, &space, &slid, (&normal, &centre), &config, &always))))
    });

    // Nearest neighbour within 6 mm of every view point (aligned): dense index vs hashed grid.
    let queries: Vec<Point3<f64>> = scene.view.points().iter().map(|p| scene.object_from_camera * p).collect();
    let normals = estimate_normals(&scene.model, 20, 0.01, None);
    if let Ok(index) = VoxelIndex::new(scene.model.points(), &normals, 0.004) {
        c.bench_function("nn/voxel_index_6mm", |b| {
            b.iter(|| queries.iter().filter_map(|q| index.nearest_within(q, 0.006, u32::MAX)).count())
        });
    }
    let grid = SpatialGrid::new(scene.model.points(), 0.006);
    c.bench_function("nn/spatial_grid_6mm", |b| {
        b.iter(|| queries.iter().filter_map(|q| grid.nearest_within(q, 0.006)).count())
    });
    // The same queries through parry (issue 15, item 7): a BVH with one leaf per model point, and
    // the object's triangle mesh as a surface (the closest point on it, not a sample).
    let points = scene.model.points();
    let bvh_of_points = || Bvh::from_leaves(BvhBuildStrategy::default(), &points.iter().map(|p| Aabb::new(*p, *p)).collect::<Vec<_>>());
    let bvh = bvh_of_points();
    let nearest_in_bvh = |q: &Point3<f64>| bvh.project_point(q, 0.006, |i, _| Some(PointProjection::new(false, points[i as usize])));
    c.bench_function("nn/parry_bvh_points_6mm", |b| b.iter(|| queries.iter().filter_map(nearest_in_bvh).count()));
    let mesh = scene.object.mesh();
    c.bench_function("nn/parry_trimesh_surface_6mm", |b| {
        b.iter(|| queries.iter().filter_map(|q| mesh.project_local_point_with_max_dist(q, false, 0.006)).count())
    });
    if let Ok(index) = VoxelIndex::new(points, &normals, 0.004) {
        let found = [
            queries.iter().filter_map(|q| index.nearest_within(q, 0.006, u32::MAX)).count(),
            queries.iter().filter_map(nearest_in_bvh).count(),
            queries.iter().filter_map(|q| mesh.project_local_point_with_max_dist(q, false, 0.006)).count(),
        ];
        println!("RESULT nn_6mm queries={} found voxel_index={} parry_bvh={} parry_trimesh={}", queries.len(), found[0], found[1], found[2]);
    }
    c.bench_function("nn/build_voxel_index_50k", |b| b.iter(|| black_box(VoxelIndex::new(points, &normals, 0.004).is_ok())));
    c.bench_function("nn/build_parry_bvh_50k", |b| b.iter(|| black_box(bvh_of_points())));

    c.bench_function("fusion/view_normals_6mm/threads_1", |b| {
        b.iter(|| pool.install(|| black_box(estimate_view_normals(&scene.view, 0.006, Point3::origin()))))
    });
    let Ok(empty) = FusedModel::new(FusionConfig::default()) else { return };
    let mut seeded = empty.clone();
    if seeded.integrate_view(&scene.view, &scene.object_from_camera).is_err() {
        return;
    }
    c.bench_function("fusion/integrate_view_with_normals/threads_1", |b| {
        b.iter_batched(
            || seeded.clone(),
            |mut model| {
                pool.install(|| black_box(model.integrate_view(&scene.view, &scene.object_from_camera).is_ok()))
            },
            BatchSize::LargeInput,
        )
    });
}

/// A frame of the simulated lab and what the filter is told of the robot.
struct LabFrame {
    frame: DepthFrame,
    parts: Vec<PlacedFilterMesh>,
    boxes: Vec<RobotBody>,
    robot: RobotView,
    task: Task,
    scenario: Scenario,
}

fn lab_frame() -> Option<LabFrame> {
    let scenario = Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_hammer.toml")).ok()?;
    let task = Task::from_scenario(&scenario).ok()?;
    let object = scenario.object.model().ok()??;
    let robot = SimRobot::new(object, task.initial_object_in_fingertip, &scenario.robot, scenario.sim.clone()).ok()?;
    let camera = DepthCamera::new(&scenario.camera, robot.world()).ok()?;
    let frame = camera.render_lab(robot.world(), &robot.surfaces().ok()?, 0, 0.0).ok()?.frame;
    let (joints, fingers) = (robot.joint_positions(), [robot.finger_position(Arm::Left), robot.finger_position(Arm::Right)]);
    let model = DualArmModel::yumi();
    let placed = model.placed_parts(&joints, fingers);
    let parts = RobotFilterModel::yumi(0.006).ok()?.place(&placed);
    let boxes = gripper_bodies(&model, &joints, fingers);
    let robot = RobotView { fingertip_in_world: robot.world().fingertip_in_world(), bodies: boxes.clone(), parts: placed };
    Some(LabFrame { frame, parts, boxes, robot, task, scenario })
}

/// The baseline: the frame back-projected to the world and the points within `margin` of the
/// gripper boxes dropped (the removal before the URDF filter).
fn box_removal_baseline(frame: &DepthFrame, boxes: &[RobotBody], margin: f64) -> Option<usize> {
    let cloud = back_project(frame, &frame.depth, None).ok()??.transformed(&frame.camera_in_world);
    let bounds: Vec<Aabb> = boxes.iter().map(|b| b.shape.compute_aabb(&b.pose).loosened(margin)).collect();
    let kept = cloud.filtered(|_, p| {
        !boxes.iter().zip(&bounds).any(|(body, aabb)| aabb.contains_local_point(p) && body.shape.distance_to_point(&body.pose, p, true) <= margin)
    });
    Some(kept.map_or(0, |c| c.len()))
}

fn bench_urdf_filter(c: &mut Criterion) {
    let Some(lab) = lab_frame() else {
        eprintln!("could not build the lab frame");
        return;
    };
    let Some(pool) = pool(1) else { return };
    let mut depth = lab.frame.depth.clone();
    let dropped = remove_robot_pixels(&mut depth, &lab.parts, &lab.frame.camera_in_world, &lab.frame.intrinsics, 0.004);
    let triangles: usize = lab.parts.iter().map(|p| p.mesh.triangle_count()).sum();
    let readings = lab.frame.depth.iter().filter(|d| **d != 0).count();
    println!("RESULT urdf_filter parts={} triangles={triangles} dropped={dropped} of {readings} readings", lab.parts.len());
    c.bench_function("urdf_filter/lab_frame_512x424/threads_1", |b| {
        b.iter_batched(
            || lab.frame.depth.clone(),
            |mut depth| remove_robot_pixels(&mut depth, &lab.parts, &lab.frame.camera_in_world, &lab.frame.intrinsics, 0.004),
            BatchSize::LargeInput,
        )
    });
    c.bench_function("urdf_filter/baseline_gripper_boxes/threads_1", |b| {
        b.iter(|| pool.install(|| black_box(box_removal_baseline(&lab.frame, &lab.boxes, 0.006))))
    });
    for (name, refine) in [("calibrated", false), ("refined_on_robot", true)] {
        let mut config = lab.scenario.perception.clone();
        config.refine_camera = refine;
        let Ok(estimator) = GraspEstimator::new(config, lab.task.plane) else { return };
        c.bench_function(&format!("object_view/{name}/threads_1"), |b| {
            b.iter(|| pool.install(|| black_box(estimator.object_view(&lab.frame, &lab.robot).is_ok())))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench_peer_export, bench_own, bench_urdf_filter
}
criterion_main!(benches);
