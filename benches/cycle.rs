//! The closed loop's per-push cycle (section "Close the loop"): a 512×424 frame observed
//! (filtered, back-projected, segmented), registered to the fused model and fused, the grasp
//! estimated, and Algorithm 3 re-planned on the fused model from that estimate; on the paper's
//! hammer and plug box in the simulated lab. The registration starts 3 mm and 0.03 rad from the
//! truth, as after a push that slipped. `cargo bench --bench cycle`.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use inhand::control::{Arm, DualArm, DualArmModel};
use inhand::geometry::Pose;
use inhand::nalgebra::{Translation3, UnitQuaternion, Vector3};
use inhand::perception::DepthFrame;
use inhand::planner::{Coverage, PlanRequest, in_hand_path};
use inhand::scenario::Scenario;
use inhand::session::{DepthSource, GraspEstimator, Observation, RobotView, Task, gripper_bodies, simulated_lab};
use std::hint::black_box;
use std::path::PathBuf;

/// The lab after its first look: the estimator holding the first frame's model, a second frame,
/// the robot's view and a registration guess off the truth.
struct Looked {
    task: Task,
    estimator: GraspEstimator,
    frame: DepthFrame,
    view: RobotView,
    guess: Pose,
}

fn looked(stem: &str) -> Looked {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{stem}.toml"));
    let scenario = Scenario::load(&path).expect("shipped scenario");
    let task = Task::from_scenario(&scenario).expect("its task");
    let (arms, mut camera) = simulated_lab(&scenario, &task, 0).expect("its lab");
    let model = DualArmModel::yumi();
    let fingers = [arms.finger_position(Arm::Left), arms.finger_position(Arm::Right)];
    let view = RobotView {
        fingertip_in_world: arms.simulator().world().fingertip_in_world(),
        bodies: gripper_bodies(&model, &arms.joint_positions(), fingers),
        parts: model.placed_parts(&arms.joint_positions(), fingers),
    };
    let first = camera.capture(0.0).expect("renders").expect("a frame");
    let frame = camera.capture(1.0).expect("renders").expect("a frame");
    let mut estimator = GraspEstimator::new(scenario.perception.clone(), task.plane).expect("estimator");
    let start = task.initial_object_in_fingertip;
    estimator.observe(&first, &view, &start, &[start]).expect("first look");
    let slipped = Pose::from_parts(Translation3::new(0.003, -0.002, 0.0), UnitQuaternion::from_scaled_axis(Vector3::z() * 0.03));
    Looked { guess: slipped * start, task, estimator, frame, view }
}

/// One cycle: observe → fuse → estimate, then (with `replan`) Algorithm 3 from the estimate.
fn cycle(lab: &Looked, mut estimator: GraspEstimator, replan: bool) -> usize {
    let observation = estimator.observe(&lab.frame, &lab.view, &lab.guess, &[lab.guess]).expect("observes");
    let Observation::Estimated(estimate) = observation else { panic!("the cycle estimates the grasp") };
    if !replan {
        return 0;
    }
    let cloud = estimator.model_cloud().expect("a model");
    let (initial, goal) = lab.task.replan_grasps(&estimate.grasp.object_in_fingertip).expect("grasps");
    let request = PlanRequest {
        cloud: &cloud,
        coverage: Coverage::Partial,
        initial,
        goal,
        admissibility: None,
    };
    in_hand_path(&request, &lab.task.planner).map_or(0, |plan| plan.pushes.len())
}

fn bench_cycle(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycle");
    group.sample_size(20);
    for stem in ["paper_hammer", "paper_plug_box"] {
        let lab = looked(stem);
        group.bench_function(format!("observe_fuse_estimate/{stem}"), |b| {
            b.iter_batched(|| lab.estimator.clone(), |e| black_box(cycle(&lab, e, false)), BatchSize::LargeInput)
        });
        group.bench_function(format!("observe_fuse_estimate_replan/{stem}"), |b| {
            b.iter_batched(|| lab.estimator.clone(), |e| black_box(cycle(&lab, e, true)), BatchSize::LargeInput)
        });
    }
    group.finish();
}

criterion_group!(benches, bench_cycle);
criterion_main!(benches);
