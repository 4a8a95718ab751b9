//! The plan ends where its caller will call the grasp reached: a task's own tolerance (the
//! loop's δ and r_Δ / 2 reduced by the estimate's uncertainty) replaces the configuration's, so
//! no empty plan comes back for a grasp the loop calls not reached.

use super::check;
use crate::support::{boxes_cloud, p3};
use inhand::geometry::{ObjectGrasp, PlanarGrasp, Tolerance};
use inhand::planner::{Coverage, Goal, GoalContact, PlanTask, Planner, PlannerConfig};
use nalgebra::{Unit, Vector2, Vector3};

fn task(offset: Vector2<f64>, angle: f64, tolerance: Option<Tolerance>) -> PlanTask<'static> {
    let initial = ObjectGrasp { contact: p3(0.0, 0.0, 0.0125), closing_axis: Unit::new_normalize(-Vector3::z()), angle: 0.3 };
    PlanTask { initial, goal: Goal { contact: GoalContact::Offset(offset), angle }, tolerance, pusher_side: None, admissibility: None }
}

#[test]
fn a_reduced_tolerance_gets_pushes_where_the_paper_s_would_stop() {
    let config = PlannerConfig::default();
    let mut planner = Planner::new(boxes_cloud(&[([0.0, 0.0, 0.0], [0.06, 0.04, 0.0125])]), Coverage::Full, config.clone()).unwrap();
    let paper = Tolerance::from_paper(config.delta, config.r_delta);
    // 15 mm and 0.06 rad off: inside δ = 20 mm and r_Δ / 2 = 0.085 rad, so the paper's test
    // passes at the start and its plan is empty.
    let (offset, angle) = (Vector2::new(0.015, 0.0), 0.36);
    assert!(planner.plan(&task(offset, angle, None)).unwrap().pushes.is_empty());
    // The loop's test with 3σ of 3 mm and 0.015 rad taken off: both must be planned for.
    let reduced = Tolerance { position: paper.position - 0.009, angle: paper.angle - 0.045 };
    let start = PlanarGrasp::new(Vector2::zeros(), 0.3);
    let goal = PlanarGrasp::new(offset, angle);
    assert!(!reduced.position_reached(&start, &goal) && !reduced.angle_reached(start.angle, goal.angle));
    let plan = planner.plan(&task(offset, angle, Some(reduced))).unwrap();
    assert!(!plan.pushes.is_empty());
    assert!(reduced.reached(&plan.final_grasp, &goal), "{:?}", plan.final_grasp);
    let initial = task(offset, angle, None).initial;
    let context = planner.context(&initial.contact, &initial.closing_axis).unwrap();
    check::assert_obeys_rules(&context, &plan, &config, &reduced);
}
