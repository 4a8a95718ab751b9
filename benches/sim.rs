//! Rendering one 512×424 Kinect v2 frame of a hammer held from above (issue 3: well under a
//! second in release), for the paper's procedural hammer and the YCB hammer mesh (16k triangles);
//! the lab of `scenarios/ycb_hammer.toml` with the whole robot in view (its URDF meshes,
//! rasterised) against the same lab with only the grippers' boxes (ray cast), in the same run;
//! and one step of the push model.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use inhand::cloud::load_mesh;
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Translation3, Vector3};
use inhand::parry3d::query::{Ray, RayCast};
use inhand::scenario::Scenario;
use inhand::session::Task;
use inhand::sim::{object_in_fingertip, CameraConfig, DepthCamera, ObjectModel, ProceduralShape, SimConfig, SimRobot, World};
use std::path::Path;

/// The object held at the top of its surface above its bounding-box centre shifted by
/// `along_x`, closing axis −z, finger along +y, 0.3 m above the world origin.
fn held_from_above(object: ObjectModel, along_x: f64) -> World {
    let aabb = object.mesh().local_aabb();
    let above = Point3::new(aabb.center().x + along_x, aabb.center().y, aabb.maxs.z + 0.01);
    let ray = Ray::new(above, -Vector3::z());
    let toi = object.mesh().cast_local_ray(&ray, 1.0, false).expect("the object is under the ray");
    let grasp = object_in_fingertip(&ray.point_at(toi), &-Vector3::z(), &Vector3::y()).expect("valid grasp");
    let fingertip_in_world = Pose::translation(0.4, 0.0, 0.3) * grasp.inverse();
    let pusher_in_world = Pose::translation(0.4, -0.2, 0.3);
    World::new(object, grasp, fingertip_in_world, pusher_in_world, SimConfig::default()).expect("valid world")
}

/// The YCB hammer shipped under `data/ycb`.
fn ycb_hammer() -> inhand::parry3d::shape::TriMesh {
    load_mesh(&Path::new(env!("CARGO_MANIFEST_DIR")).join("data/ycb/048_hammer.stl"), 1.0).expect("data/ycb ships the hammer")
}

fn render_frame(c: &mut Criterion) {
    let worlds = [
        ("procedural_hammer", held_from_above(ObjectModel::procedural(ProceduralShape::Hammer), -0.08)),
        ("ycb_hammer", held_from_above(ObjectModel::from_mesh(ycb_hammer()), 0.0)),
    ];
    for (name, world) in &worlds {
        let camera = DepthCamera::new(&CameraConfig::default(), world).expect("valid camera");
        let mut frame_index = 0;
        c.bench_function(&format!("render_512x424_{name}"), |b| {
            b.iter(|| {
                frame_index += 1;
                camera.render(world, frame_index, 0.0).expect("renders")
            })
        });
    }
}

/// The YCB hammer's lab: the robot holding it, the camera of the scenario.
fn render_lab(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/ycb_hammer.toml")).expect("the shipped scenario loads");
    let task = Task::from_scenario(&scenario).expect("its task");
    let object = scenario.object.model().expect("its object").expect("a surface");
    let robot = SimRobot::new(object, task.initial_object_in_fingertip, &scenario.robot, scenario.sim.clone()).expect("the lab");
    let camera = DepthCamera::new(&scenario.camera, robot.world()).expect("its camera");
    let surfaces = robot.surfaces().expect("the robot's meshes");
    c.bench_function("render_512x424_lab_ycb_hammer/robot_meshes", |b| {
        b.iter(|| camera.render_lab(robot.world(), &surfaces, 0, 0.0).expect("renders"))
    });
    c.bench_function("render_512x424_lab_ycb_hammer/gripper_boxes", |b| {
        b.iter(|| camera.render(robot.world(), 0, 0.0).expect("renders"))
    });
}

/// One 1 mm pusher step pressing on the YCB hammer (contact query, push model, surface rays).
fn push_step(c: &mut Criterion) {
    let mut world = held_from_above(ObjectModel::from_mesh(ycb_hammer()), 0.0);
    // Bring the pusher's tip towards the object's −y side, 1 cm under the grasp, in 0.5 mm
    // steps until the next step would press.
    let below_grasp = world.fingertip_in_world() * Point3::origin() - Vector3::z() * 0.01;
    let ray = Ray::new(below_grasp - Vector3::y() * 0.2, Vector3::y());
    let toi = world.object().mesh().cast_ray(&world.object_in_world(), &ray, 0.4, false).expect("side");
    let side = ray.point_at(toi);
    let facing_y = Pose::rotation(-Vector3::z() * std::f64::consts::FRAC_PI_2);
    let mut start = Pose::translation(side.x, side.y - 0.05, side.z) * facing_y;
    world.move_pusher(start);
    let closer = Translation3::new(0.0, 0.0005, 0.0);
    while !world.clone().move_pusher(closer * start).pressing && start.translation.y < side.y + 0.01 {
        start = closer * start;
        world.move_pusher(start);
    }
    let into_object = Translation3::new(0.0, 0.001, 0.0);
    assert!(world.clone().move_pusher(into_object * start).pressing, "the benchmark step presses");
    c.bench_function("push_step_1mm_ycb_hammer", |b| {
        b.iter_batched(
            || world.clone(),
            |mut w| w.move_pusher(into_object * w.pusher_in_world()),
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, render_frame, render_lab, push_step);
criterion_main!(benches);
