//! Properties of the planner on random boxes, contacts, goals and angles: a planner that keeps
//! its structures plans exactly as a new one does (or fails with the same explanation), a kept
//! index updated by a fused view equals one built on the fused model (also when the view reaches
//! beyond the index's grid), and every plan passes
//! the reached test push by push under the rules of III-E and III-F.

use super::check;
use crate::support::{boxes_cloud, p3};
use inhand::cloud::PointCloud;
use inhand::geometry::{ObjectGrasp, Tolerance};
use inhand::perception::{FusedModel, FusionConfig};
use inhand::planner::{Coverage, Goal, GoalContact, Plan, PlanTask, Planner, PlannerConfig};
use inhand::Result;
use nalgebra::{Unit, Vector3};
use proptest::prelude::*;

/// The lattice search bounded, so a property case stays quick in a debug build (the property
/// holds whatever the bound).
fn config() -> PlannerConfig {
    PlannerConfig { max_graph_expansions: 400, ..PlannerConfig::default() }
}

fn same_outcome(fresh: &Result<Plan>, kept: &Result<Plan>) -> std::result::Result<(), TestCaseError> {
    match (fresh, kept) {
        (Ok(a), Ok(b)) => {
            prop_assert_eq!(a.pushes.len(), b.pushes.len());
            prop_assert_eq!(a.search, b.search);
            for (p, q) in a.pushes.iter().zip(&b.pushes) {
                prop_assert!((p.point.point_object - q.point.point_object).norm() < 1e-9);
                prop_assert!((p.point.direction_plane - q.point.direction_plane).norm() < 1e-9);
                prop_assert!((p.before.contact - q.before.contact).norm() < 1e-9);
                prop_assert!((p.before.angle - q.before.angle).abs() < 1e-9);
            }
            prop_assert!((a.final_grasp.contact - b.final_grasp.contact).norm() < 1e-9);
        }
        (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string()),
        _ => prop_assert!(false, "fresh {:?} against kept {:?}", fresh.as_ref().map(|p| p.pushes.len()), kept.as_ref().map(|p| p.pushes.len())),
    }
    Ok(())
}

fn check_plan(planner: &mut Planner, task: &PlanTask<'_>, plan: &Plan) {
    let config = planner.config().clone();
    let context = planner.context(&task.initial.contact, &task.initial.closing_axis).unwrap();
    check::assert_obeys_rules(&context, plan, &config, &Tolerance::from_paper(config.delta, config.r_delta));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_kept_planner_plans_as_a_new_one_and_its_plans_obey_the_rules(
        half_x in 0.03f64..0.09, half_y in 0.02f64..0.06, half_z in 0.005f64..0.03,
        block in proptest::option::of((-0.8f64..0.8, -0.8f64..0.8)),
        grasps in proptest::collection::vec(((-0.8f64..0.8, -0.8f64..0.8, -3.1f64..3.1), (-0.8f64..0.8, -0.8f64..0.8, -3.1f64..3.1)), 3),
        axis_up in proptest::bool::ANY,
        partial in proptest::bool::ANY,
    ) {
        let mut boxes = vec![([0.0, 0.0, 0.0], [half_x, half_y, half_z])];
        if let Some((u, v)) = block {
            boxes.push(([u * half_x, v * half_y, half_z + 0.01], [0.006, 0.01, 0.01]));
        }
        let full = boxes_cloud(&boxes);
        let top = if axis_up { -half_z } else { half_z };
        let cloud = if partial {
            full.filtered(|i, _| full.normals().unwrap()[i].z * top.signum() > 0.9).unwrap()
        } else {
            full
        };
        let coverage = if partial { Coverage::Partial } else { Coverage::Full };
        let mut kept = Planner::new(cloud.clone(), coverage, config()).unwrap();
        for ((cu, cv, angle0), (gu, gv, angle_d)) in grasps {
            let initial = ObjectGrasp {
                contact: p3(cu * half_x, cv * half_y, top),
                closing_axis: Unit::new_normalize(Vector3::new(0.0, 0.0, -top.signum())),
                angle: angle0,
            };
            let goal = Goal { contact: GoalContact::Contact(p3(gu * half_x, gv * half_y, top)), angle: angle_d };
            let task = PlanTask { initial, goal, tolerance: None, pusher_side: None, admissibility: None };
            let fresh = Planner::new(cloud.clone(), coverage, config()).unwrap().plan(&task);
            let again = kept.plan(&task);
            same_outcome(&fresh, &again)?;
            if let Ok(plan) = &again {
                check_plan(&mut kept, &task, plan);
            }
        }
        prop_assert_eq!(kept.counters().builds, 1, "one closing axis, one index");
    }

    #[test]
    fn an_index_updated_by_a_view_plans_as_one_built_on_the_fused_model(
        half_x in 0.04f64..0.09, half_y in 0.025f64..0.06,
        grasp in (-0.6f64..0.6, -0.6f64..0.6, -3.1f64..3.1),
        goal in (-0.6f64..0.6, -0.6f64..0.6, -3.1f64..3.1),
        side in prop_oneof![Just(Vector3::x()), Just(-Vector3::y()), Just(Vector3::new(-0.6, 0.5, 0.0))],
        first_sees_one_end in proptest::bool::ANY,
    ) {
        let half_z = 0.012;
        let full = boxes_cloud(&[([0.0, 0.0, 0.0], [half_x, half_y, half_z])]);
        let view = |towards: Vector3<f64>| -> PointCloud {
            full.filtered(|i, _| full.normals().unwrap()[i].dot(&towards.normalize()) > 0.3).unwrap()
        };
        let mut fused = FusedModel::new(FusionConfig::default()).unwrap();
        // A first view of one end only: the second reaches beyond the kept index's grid.
        let first_view = view(Vector3::z());
        let first_view = if first_sees_one_end { first_view.filtered(|_, p| p.x < -0.5 * half_x).unwrap() } else { first_view };
        fused.integrate(&first_view).unwrap();
        let first = fused.to_cloud().unwrap();
        fused.take_delta();
        fused.integrate(&view(Vector3::z() + side)).unwrap();
        let second = fused.to_cloud().unwrap();
        let delta = fused.take_delta();
        prop_assert!(!delta.is_empty());

        let initial = ObjectGrasp {
            contact: p3(grasp.0 * half_x, grasp.1 * half_y, half_z),
            closing_axis: Unit::new_normalize(-Vector3::z()),
            angle: grasp.2,
        };
        let task = PlanTask {
            initial,
            goal: Goal { contact: GoalContact::Contact(p3(goal.0 * half_x, goal.1 * half_y, half_z)), angle: goal.2 },
            tolerance: None,
            pusher_side: None,
            admissibility: None,
        };
        let spacing = FusionConfig::default().voxel_m;
        let mut updated = Planner::with_sample_spacing(first, Coverage::Partial, config(), spacing).unwrap();
        let _ = updated.plan(&task);
        updated.update_model(second.clone(), &delta);
        let again = updated.plan(&task);
        prop_assert_eq!(updated.counters().builds, 1);
        prop_assert_eq!(updated.counters().updates, 1);
        if first_sees_one_end {
            prop_assert_eq!(updated.counters().grown, 1, "the second view reaches 1.5 half-lengths beyond the first");
        }
        let fresh = Planner::with_sample_spacing(second, Coverage::Partial, config(), spacing).unwrap().plan(&task);
        same_outcome(&fresh, &again)?;
    }
}
