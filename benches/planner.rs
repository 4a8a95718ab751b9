//! Algorithm 3 on the YCB hammer (`data/ycb/048_hammer.stl`): a full plan on the whole
//! mesh cloud and on the partial view a camera above sees, and a re-plan from a contact half-way,
//! as the closed loop does after each push. `cargo bench --bench planner`.

use criterion::{criterion_group, criterion_main, Criterion};
use inhand::cloud::{load_mesh, sample_surface, MeshSampling, PointCloud};
use inhand::geometry::ObjectGrasp;
use inhand::planner::{in_hand_path, Coverage, Goal, GoalContact, PlanRequest, PlannerConfig};
use nalgebra::{Point3, Unit, Vector2, Vector3};
use parry3d_f64::query::{Ray, RayCast};
use std::hint::black_box;
use std::path::PathBuf;

fn hammer() -> Option<(parry3d_f64::shape::TriMesh, PointCloud)> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/ycb/048_hammer.stl");
    let mesh = load_mesh(&path, 1.0).ok()?;
    let cloud = sample_surface(&mesh, &MeshSampling::default()).ok()?;
    Some((mesh, cloud))
}

/// The points a camera 1 m above sees: those whose ray upwards leaves the mesh unobstructed.
fn seen_from_above(mesh: &parry3d_f64::shape::TriMesh, cloud: &PointCloud) -> PointCloud {
    let identity = nalgebra::Isometry3::identity();
    cloud
        .filtered(|_, p| {
            let ray = Ray::new(p + Vector3::z() * 1e-4, Vector3::z());
            !mesh.intersects_ray(&identity, &ray, 1.0)
        })
        .expect("the top of the hammer is visible")
}

fn bench_planner(c: &mut Criterion) {
    let Some((mesh, full)) = hammer() else {
        eprintln!("planner bench skipped: data/ycb/048_hammer.stl not found");
        return;
    };
    let partial = seen_from_above(&mesh, &full);
    let config = PlannerConfig::default();
    let initial = ObjectGrasp {
        contact: Point3::new(-0.0349, -0.0185, 0.0263),
        closing_axis: Unit::new_normalize(-Vector3::z()),
        angle: 0.0,
    };
    let goal = Goal { contact: GoalContact::Offset(Vector2::new(-0.0133, -0.0315)), angle: -0.29 };
    let goal_object = Point3::new(-0.0349 - 0.0133, -0.0185 + 0.0315, 0.0263);
    let mut group = c.benchmark_group("in_hand_path");
    group.sample_size(20);
    for (name, cloud, coverage) in [("full_mesh", &full, Coverage::Full), ("partial_view", &partial, Coverage::Partial)] {
        let request = PlanRequest { cloud, coverage, initial, goal, avoid: &[] };
        in_hand_path(&request, &config).expect("the hammer task plans");
        group.bench_function(format!("plan/{name}/{}pts", cloud.len()), |b| {
            b.iter(|| in_hand_path(black_box(&request), &config))
        });
        let halfway = ObjectGrasp { contact: Point3::new(-0.041, -0.003, 0.0263), angle: -0.29, ..initial };
        let replan = PlanRequest { initial: halfway, goal: Goal { contact: GoalContact::Contact(goal_object), angle: -0.29 }, ..request };
        group.bench_function(format!("replan/{name}"), |b| b.iter(|| in_hand_path(black_box(&replan), &config)));
    }
    group.finish();
}

criterion_group!(benches, bench_planner);
criterion_main!(benches);
