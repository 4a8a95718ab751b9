//! One ECTS step (eq. 5): two 6×7 Jacobians, their SVDs, damped least squares, null space and
//! limit scaling for the 14-joint YuMi; and the pushing arm's inverse kinematics as the planner's
//! reach screen asks it (`IkConfig::screening`) against the full solve, on a pose in reach and
//! one out of it.

use criterion::{Criterion, criterion_group, criterion_main};
use inhand::control::yumi::default_grasp_configuration;
use inhand::control::{Arm, DualArmModel, Ects, EctsConfig, IkConfig, Twist, rotation_twist, solve_pose};
use inhand::nalgebra::{Translation3, Vector3};
use std::hint::black_box;

fn ects_step(c: &mut Criterion) {
    let q = default_grasp_configuration();
    for a in [1.0, 0.5] {
        let ects =
            Ects::yumi(Arm::Left, 0.01, EctsConfig { coordination: a, ..EctsConfig::default() }).expect("config");
        let relative = rotation_twist(0.1, 0.3, 0.0, 0.2);
        c.bench_function(&format!("ects_step_a{a}"), |b| {
            b.iter(|| ects.step(black_box(&q), &Twist::zero(), black_box(&relative), 0.004).expect("step"))
        });
    }
}

fn ik_solve(c: &mut Criterion) {
    let model = DualArmModel::yumi();
    let arm = Arm::Right;
    let (chain, tool) = (model.arm(arm), model.pusher_in_flange(0.0));
    let start = arm.joints(&default_grasp_configuration());
    let here = chain.tool_pose(&start, &tool);
    let poses = [("near", Vector3::new(0.03, 0.0, -0.02)), ("out_of_reach", Vector3::new(2.0, 0.0, 0.0))];
    for (name, offset) in poses {
        let target = Translation3::from(offset) * here;
        for (config_name, config) in [("full", IkConfig::default()), ("screening", IkConfig::screening())] {
            c.bench_function(&format!("ik/{name}/{config_name}"), |b| {
                b.iter(|| solve_pose(chain, &tool, black_box(&target), black_box(&start), &config))
            });
        }
    }
}

criterion_group!(benches, ects_step, ik_solve);
criterion_main!(benches);
