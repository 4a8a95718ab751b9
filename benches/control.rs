//! One ECTS step (eq. 5): two 6×7 Jacobians, their SVDs, damped least squares, null space and
//! limit scaling for the 14-joint YuMi.

use criterion::{Criterion, criterion_group, criterion_main};
use inhand::control::yumi::default_grasp_configuration;
use inhand::control::{Arm, Ects, EctsConfig, Twist, rotation_twist};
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

criterion_group!(benches, ects_step);
criterion_main!(benches);
