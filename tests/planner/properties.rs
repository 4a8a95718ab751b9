//! Property test: random boxes, contacts, goals and angles never make the planner panic, and
//! every plan it returns passes the reached test with its own sequences (section III-G):
//! Σ t^k = p_d − p0 within δ and Σ r^k = α_d − α0 within r_Δ / 2.

use crate::support::{boxes_cloud, p3};
use inhand::geometry::{wrap_angle, ObjectGrasp};
use inhand::planner::{in_hand_path, Coverage, Goal, GoalContact, PlanRequest, PlannerConfig};
use nalgebra::{Unit, Vector2, Vector3};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn plans_on_random_boxes_reach_the_goal_by_their_own_sums(
        half_x in 0.03f64..0.09, half_y in 0.02f64..0.06, half_z in 0.005f64..0.03,
        contact_u in -0.8f64..0.8, contact_v in -0.8f64..0.8,
        goal_u in -0.8f64..0.8, goal_v in -0.8f64..0.8,
        angle0 in -3.1f64..3.1, angle_d in -3.1f64..3.1,
        axis_up in proptest::bool::ANY,
        partial in proptest::bool::ANY,
    ) {
        let full = boxes_cloud(&[([0.0, 0.0, 0.0], [half_x, half_y, half_z])]);
        let top = if axis_up { -half_z } else { half_z };
        let cloud = if partial {
            full.filtered(|i, _| full.normals().unwrap()[i].z * top.signum() > 0.9).unwrap()
        } else {
            full
        };
        let initial = ObjectGrasp {
            contact: p3(contact_u * half_x, contact_v * half_y, top),
            closing_axis: Unit::new_normalize(Vector3::new(0.0, 0.0, -top.signum())),
            angle: angle0,
        };
        let goal_object = p3(goal_u * half_x, goal_v * half_y, top);
        let goal = Goal { contact: GoalContact::Contact(goal_object), angle: angle_d };
        let coverage = if partial { Coverage::Partial } else { Coverage::Full };
        let config = PlannerConfig::default();
        let request = PlanRequest { cloud: &cloud, coverage, initial, goal, avoid: &[] };
        if let Ok(plan) = in_hand_path(&request, &config) {
            let sum_t: Vector2<f64> = plan.translations.iter().sum();
            let sum_r: f64 = plan.rotations.iter().sum();
            let goal_plane = plan.plane.project(&goal_object);
            prop_assert!((sum_t - goal_plane).norm() <= config.delta + 1e-9, "Σt = {sum_t}, goal {goal_plane}");
            prop_assert!(wrap_angle(angle0 + sum_r - angle_d).abs() <= config.r_delta / 2.0 + 1e-9);
            prop_assert!((sum_t - plan.final_grasp.contact).norm() < 1e-9);
            prop_assert_eq!(plan.rotations.len(), plan.translations.len() + 1);
            prop_assert!(plan.pushes.len() <= 2 * plan.translations.len() + 1);
        }
    }
}
