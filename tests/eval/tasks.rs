//! Random reachable tasks: on the object, plannable, of every kind, the same from the same seed.

use crate::support::scenario;
use inhand::eval::{draw_tasks, TaskKind, TaskRanges};
use inhand::planner::{in_hand_path, Goal, GoalContact, PlanRequest};

#[test]
fn drawn_tasks_are_plannable_varied_and_repeatable() {
    let plug_box = scenario("paper_plug_box");
    let ranges = TaskRanges::default();
    let drawn = draw_tasks(&plug_box, 6, 7, &ranges, &|_| true).unwrap();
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
    let again = draw_tasks(&plug_box, 6, 7, &ranges, &|_| true).unwrap();
    assert_eq!(again.tasks, drawn.tasks, "the same seed draws the same tasks");
    let other = draw_tasks(&plug_box, 6, 8, &ranges, &|_| true).unwrap();
    assert_ne!(other.tasks, drawn.tasks, "another seed draws other tasks");
}

#[test]
fn a_lab_that_cannot_hold_the_object_leaves_no_task() {
    let plug_box = scenario("paper_plug_box");
    let drawn = draw_tasks(&plug_box, 2, 0, &TaskRanges { attempts_per_task: 5, ..TaskRanges::default() }, &|_| false).unwrap();
    assert!(drawn.tasks.is_empty());
    assert_eq!(drawn.candidates, 10, "it gives up after the attempts allowed");
}

#[test]
fn the_mustard_bottle_is_only_held_where_it_fits_between_the_fingers() {
    let bottle = scenario("ycb_mustard_bottle");
    let drawn = draw_tasks(&bottle, 3, 0, &TaskRanges::default(), &|_| true).unwrap();
    assert!(!drawn.tasks.is_empty());
    let narrow = draw_tasks(&bottle, 3, 0, &TaskRanges { max_grasp_width_m: 0.005, ..TaskRanges::default() }, &|_| true).unwrap();
    assert!(narrow.tasks.is_empty(), "nowhere is the bottle 5 mm thick");
}
