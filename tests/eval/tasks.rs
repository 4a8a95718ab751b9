//! Random reachable tasks: on the object, plannable, of every kind, the same from the same seed.

use crate::support::scenario;
use inhand::eval::{draw_tasks, lab_plans, EvalTask, TaskKind, TaskRanges};
use inhand::planner::{in_hand_path, Goal, GoalContact, PlanRequest, Planner};

/// The draw's check without the lab: the planner solves the task.
fn plans(planner: &mut Planner, task: &EvalTask) -> bool {
    planner.plan(&task.plan_task()).is_ok()
}

#[test]
fn drawn_tasks_are_plannable_varied_and_repeatable() {
    let plug_box = scenario("paper_plug_box");
    let ranges = TaskRanges::default();
    let drawn = draw_tasks(&plug_box, 6, 7, &ranges, &mut plans).unwrap();
    assert_eq!(drawn.tasks.len(), 6, "the plug box has room for six tasks ({} candidates)", drawn.candidates);
    let cloud = plug_box.object.cloud().unwrap();
    for task in &drawn.tasks {
        let request = PlanRequest {
            cloud: &cloud,
            coverage: plug_box.object.coverage,
            initial: task.grasp,
            goal: Goal { contact: GoalContact::Offset(task.goal_offset), angle: task.goal_angle },
            admissibility: None,
        };
        assert!(in_hand_path(&request, &plug_box.planner).is_ok(), "task {} plans", task.index);
        // The contact is on the box's top face (z = 12.5 mm), where the finger closes from.
        assert!((task.grasp.contact.z - 0.0125).abs() < 1e-6, "{:?}", task.grasp.contact);
        match task.kind {
            TaskKind::Translation => assert!(task.rotation_rad() == 0.0 && task.translation_m() >= 0.03),
            TaskKind::Rotation => assert!(task.translation_m() == 0.0 && task.rotation_rad() >= 0.25),
            TaskKind::TranslationAndRotation => assert!(task.translation_m() >= 0.03 && task.rotation_rad() >= 0.25),
        }
        assert!(task.translation_m() <= 0.08 + 1e-9 && task.rotation_rad() <= 1.2 + 1e-9);
    }
    let kinds: Vec<TaskKind> = drawn.tasks.iter().map(|t| t.kind).collect();
    assert!(kinds.contains(&TaskKind::Translation) && kinds.contains(&TaskKind::Rotation) && kinds.contains(&TaskKind::TranslationAndRotation));
    let again = draw_tasks(&plug_box, 6, 7, &ranges, &mut plans).unwrap();
    assert_eq!(again.tasks, drawn.tasks, "the same seed draws the same tasks");
    let other = draw_tasks(&plug_box, 6, 8, &ranges, &mut plans).unwrap();
    assert_ne!(other.tasks, drawn.tasks, "another seed draws other tasks");
}

#[test]
fn a_lab_that_cannot_hold_the_object_leaves_no_task() {
    let plug_box = scenario("paper_plug_box");
    let drawn = draw_tasks(&plug_box, 2, 0, &TaskRanges { attempts_per_task: 5, ..TaskRanges::default() }, &mut |_, _| false).unwrap();
    assert!(drawn.tasks.is_empty());
    assert_eq!(drawn.candidates, 10, "it gives up after the attempts allowed");
}

#[test]
fn the_mustard_bottle_is_only_held_where_it_fits_between_the_fingers() {
    let bottle = scenario("ycb_mustard_bottle");
    let drawn = draw_tasks(&bottle, 3, 0, &TaskRanges::default(), &mut plans).unwrap();
    assert!(!drawn.tasks.is_empty());
    let narrow = draw_tasks(&bottle, 3, 0, &TaskRanges { max_grasp_width_m: 0.005, ..TaskRanges::default() }, &mut plans).unwrap();
    assert!(narrow.tasks.is_empty(), "nowhere is the bottle 5 mm thick");
}

/// The evaluation keeps only tasks whose first plan the pushing arm's reach admits: tasks the
/// lab holds and reaches are refused, the same tasks, once every push's approach pose lies
/// 5 m back from its push point (far out of the YuMi's reach; the hold does not depend on it), and
/// the draw then keeps none.
#[test]
fn the_evaluation_draws_only_tasks_the_pushing_arm_can_reach() {
    let plug_box = scenario("paper_plug_box");
    let model = plug_box.object.model().unwrap().expect("a shape");
    let ranges = TaskRanges { attempts_per_task: 10, ..TaskRanges::default() };
    let drawn = draw_tasks(&plug_box, 3, 0, &ranges, &mut |planner, t| lab_plans(&plug_box, &model, planner, t)).unwrap();
    assert_eq!(drawn.tasks.len(), 3, "the plug box's lab reaches three tasks");
    let mut far = plug_box.clone();
    far.robot.push.approach_distance = 5.0;
    let mut planner = inhand::eval::task_planner(&far).unwrap();
    for task in &drawn.tasks {
        assert!(planner.plan(&task.plan_task()).is_ok(), "without the reach the task still plans");
        assert!(!lab_plans(&far, &model, &mut planner, task), "approach poses 5 m away are out of reach: {task:?}");
    }
    let none = draw_tasks(&far, 1, 0, &ranges, &mut |planner, t| lab_plans(&far, &model, planner, t)).unwrap();
    assert!(none.tasks.is_empty(), "{:?}", none.tasks);
}
