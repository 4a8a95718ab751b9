//! The planner on the YCB hammer (`data/ycb/048_hammer.stl`), held as `scenarios/ycb_hammer.toml`
//! holds it in the simulated lab, with the pushing arm's reach as the admissibility predicate
//! (IK of each push's approach and end poses from the lab's joint state):
//!
//! - `plan/{full_mesh,partial_view}`: a new planner (its index built) and one plan, on the whole
//!   mesh cloud and on the partial view a camera above sees (on the full mesh the greedy
//!   Algorithm 3 plans the task in three pushes and the lattice search, bounded by that count,
//!   finds two that end as close to the goal; on the partial view the greedy's two are the
//!   fewest);
//! - `plan_greedy/full_mesh`: the same with the greedy Algorithm 3 alone
//!   (`max_graph_expansions = 0`, the paper's planner);
//! - `replan/{full_mesh,partial_view}`: a plan from half-way with the planner's structures kept,
//!   as the closed loop re-plans after each push;
//! - `replan_after_view/fused_views`: a second view fused into a model of one, the kept index
//!   updated, and a plan;
//! - `graph/fused_view`: a task the greedy Algorithm 3 fails on, planned by the lattice search on
//!   the model of one view.
//!
//! `cargo bench --bench planner`; `tools/bench_planner_baseline.sh` runs the planner of another
//! commit on the same tasks for the before/after ratios of `BENCHMARKS.md`.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use inhand::cloud::{PointCloud, load_mesh, sample_surface, MeshSampling};
use inhand::control::{Arm, DualArm, DualArmModel, JointVector, RobotConfig};
use inhand::geometry::ObjectGrasp;
use inhand::perception::{FusedModel, FusionConfig};
use inhand::planner::{Coverage, Goal, GoalContact, PlanTask, Planner, PlannerConfig, SearchKind};
use inhand::scenario::Scenario;
use inhand::session::{ArmReach, Task, loop_planner, simulated_lab, SessionConfig};
use nalgebra::{Point3, Unit, Vector2, Vector3};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::TriMesh;
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

/// The task of the earlier benchmark (commit 157bc86), so the before/after ratios compare like
/// with like: c0 on the handle, a 34 mm slide and a 0.29 rad turn, and the grasp half-way.
const CONTACT: [f64; 3] = [-0.0349, -0.0185, 0.0263];
const ANGLE: f64 = 0.0;
const GOAL_OFFSET: [f64; 2] = [-0.0133, -0.0315];
const GOAL_ANGLE: f64 = -0.29;
const HALFWAY: [f64; 3] = [-0.041, -0.003, 0.0263];
/// A task the greedy Algorithm 3 fails on, from the same grasp.
const DETOUR_OFFSET: [f64; 2] = [0.04, 0.03];
const DETOUR_ANGLE: f64 = -2.0;

/// The points a camera far along `towards` sees: those whose ray that way leaves the mesh
/// unobstructed (with `facing`, only those whose normal faces the camera).
fn seen_from(mesh: &TriMesh, cloud: &PointCloud, towards: Vector3<f64>, facing: bool) -> PointCloud {
    let identity = nalgebra::Isometry3::identity();
    let towards = towards.normalize();
    cloud
        .filtered(|i, p| {
            let faces = !facing || cloud.normals().is_none_or(|n| n[i].dot(&towards) > 0.0);
            faces && !mesh.intersects_ray(&identity, &Ray::new(p + towards * 1e-4, towards), 1.0)
        })
        .expect("the hammer is visible")
}

/// The lab of `scenarios/ycb_hammer.toml`: the joint state and the loop's planner settings.
struct Lab {
    model: DualArmModel,
    robot: RobotConfig,
    joints: JointVector,
    fingers: [f64; 2],
    planner: PlannerConfig,
}

fn lab() -> Lab {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/ycb_hammer.toml");
    let scenario = Scenario::load(&path).expect("the shipped scenario");
    let task = Task::from_scenario(&scenario).expect("its task");
    let (arms, _camera) = simulated_lab(&scenario, &task, 0).expect("its lab");
    Lab {
        model: DualArmModel::yumi(),
        robot: scenario.robot.clone(),
        joints: arms.joint_positions(),
        fingers: [arms.finger_position(Arm::Left), arms.finger_position(Arm::Right)],
        planner: loop_planner(&SessionConfig::default(), &scenario.planner),
    }
}

/// From `contact` (at α0 = `ANGLE` at the start, at the goal's angle half-way) to the grasp
/// `offset` from the start's contact, at `angle`.
fn task<'a>(contact: [f64; 3], offset: [f64; 2], angle: f64, reach: &'a ArmReach<'a>) -> PlanTask<'a> {
    let initial_angle = if contact == CONTACT { ANGLE } else { angle };
    let initial = ObjectGrasp { contact: Point3::from(contact), closing_axis: Unit::new_normalize(-Vector3::z()), angle: initial_angle };
    let goal_object = Point3::new(CONTACT[0] + offset[0], CONTACT[1] - offset[1], CONTACT[2]);
    let goal = if contact == CONTACT {
        Goal { contact: GoalContact::Offset(Vector2::from(offset)), angle }
    } else {
        Goal { contact: GoalContact::Contact(goal_object), angle }
    };
    PlanTask { initial, goal, tolerance: None, pusher_side: None, admissibility: Some(reach) }
}

fn bench_planner(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/ycb/048_hammer.stl");
    let mesh = load_mesh(&path, 1.0).expect("the shipped hammer mesh");
    let full = Arc::new(sample_surface(&mesh, &MeshSampling::default()).expect("samples"));
    // The partial view of the earlier benchmark (every sample with a free ray upwards), and two
    // views fused as the loop fuses them (normals facing the camera, voxel-downsampled).
    let partial = Arc::new(seen_from(&mesh, &full, Vector3::z(), false));
    let above = seen_from(&mesh, &full, Vector3::z(), true);
    let oblique = seen_from(&mesh, &full, Vector3::new(0.5, -0.3, 1.0), true);
    let mut fused = FusedModel::new(FusionConfig::default()).expect("fusion");
    fused.integrate(&above).expect("the first view");
    let first_view = Arc::new(fused.to_cloud().expect("a model"));
    fused.take_delta();
    fused.integrate(&oblique).expect("the second view");
    let second_view = Arc::new(fused.to_cloud().expect("a model"));
    let delta = fused.take_delta();

    let lab = lab();
    let reach = ArmReach::new(&lab.model, &lab.robot, &lab.joints, lab.fingers, &[]);
    let plan = task(CONTACT, GOAL_OFFSET, GOAL_ANGLE, &reach);
    let replan = task(HALFWAY, GOAL_OFFSET, GOAL_ANGLE, &reach);
    let detour = task(CONTACT, DETOUR_OFFSET, DETOUR_ANGLE, &reach);

    let mut group = c.benchmark_group("in_hand_path");
    group.sample_size(20);
    for (name, cloud, coverage) in [("full_mesh", &full, Coverage::Full), ("partial_view", &partial, Coverage::Partial)] {
        let fresh = || Planner::new(cloud.clone(), coverage, lab.planner.clone()).expect("a planner");
        let found = fresh().plan(&plan).expect("the hammer task plans");
        let search = if coverage == Coverage::Full { SearchKind::Graph } else { SearchKind::Greedy };
        assert_eq!((found.search, found.pushes.len()), (search, 2));
        group.bench_function(format!("plan/{name}/{}pts", cloud.len()), |b| b.iter(|| fresh().plan(black_box(&plan))));
        if coverage == Coverage::Full {
            let greedy_only = PlannerConfig { max_graph_expansions: 0, ..lab.planner.clone() };
            let greedy = || Planner::new(cloud.clone(), coverage, greedy_only.clone()).expect("a planner");
            assert_eq!(greedy().plan(&plan).expect("plans").pushes.len(), 3);
            group.bench_function(format!("plan_greedy/{name}/{}pts", cloud.len()), |b| b.iter(|| greedy().plan(black_box(&plan))));
        }
        let mut kept = fresh();
        kept.plan(&plan).expect("plans");
        kept.plan(&replan).expect("the half-way task plans");
        group.bench_function(format!("replan/{name}"), |b| b.iter(|| kept.plan(black_box(&replan))));
    }
    let mut kept = Planner::new(first_view.clone(), Coverage::Partial, lab.planner.clone()).expect("a planner");
    kept.plan(&plan).expect("plans");
    group.bench_function("replan_after_view/fused_views", |b| {
        b.iter_batched(
            || kept.clone(),
            |mut planner| {
                planner.update_model(second_view.clone(), &delta);
                planner.plan(black_box(&replan))
            },
            BatchSize::LargeInput,
        )
    });
    let found = kept.plan(&detour).expect("the detour plans");
    assert_eq!(found.search, SearchKind::Graph, "the greedy fails on the detour task");
    group.bench_function("graph/fused_view", |b| b.iter(|| kept.plan(black_box(&detour))));
    group.finish();
}

criterion_group!(benches, bench_planner);
criterion_main!(benches);
