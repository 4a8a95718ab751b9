//! The open loop (section V's experiments): the first plan executed without visual feedback.
//! The pushing arm's reach is a rule of the planner's search, so the plan is reachable as made:
//! no push is found unreachable after planning, and no re-plan is needed to get round one.

use super::support::{run, scenario_with};
use inhand::control::{Arm, DualArm, DualArmModel};
use inhand::planner::{CandidatePush, Coverage, Plan, PlanTask, Planner, PushAdmissibility};
use inhand::session::{loop_planner, simulated_lab, ArmReach, SessionConfig, Task};

#[test]
fn the_open_loop_executes_its_first_plan_whole_because_reach_was_planned_for() {
    // The YCB hammer's task: its direct push point is beyond the pusher's joint 2 limit. The
    // camera is exactly calibrated: with the lab's 2 mm and 0.3° error the one estimate the open
    // loop plans on can sit 9 mm from the truth (seed 0), and the pusher then meets the object
    // where no plan put it, which is the open loop's error, not the reach rule's.
    let (scenario, text) = scenario_with("ycb_hammer", "[camera]\ncalibration_error_m = 0.0\ncalibration_error_deg = 0.0");
    let (outcome, collected) = run(&scenario, &text, 0, true);
    assert!(outcome.pushes_executed >= 1, "{outcome:?}");
    assert_eq!(outcome.replans, 0, "{outcome:?}");
    let pushes: Vec<_> = collected.steps.iter().filter_map(|s| s.push.as_ref()).collect();
    assert!(!pushes.is_empty());
    assert!(pushes.iter().all(|p| p.executed), "a push was found unreachable after planning: {pushes:?}");
    assert!(collected.steps.iter().all(|s| s.avoided.is_empty()));
    // One look before the plan and one to judge the result, no feedback in between; a result far
    // from the plan's prediction (the open loop's error) is judged only once a second look
    // confirms it.
    let decisions: Vec<&str> = collected.steps.iter().map(|s| s.decision.as_str()).collect();
    let confirming = decisions.iter().filter(|d| d.ends_with("looking again to confirm it")).count();
    assert!(decisions.iter().skip_while(|d| d.starts_with("push")).all(|d| !d.starts_with("push")), "{decisions:?}");
    assert_eq!(collected.frames, 2 + confirming, "{decisions:?}");
}

fn reach_refusals(reach: &ArmReach<'_>, plan: &Plan) -> Vec<String> {
    plan.pushes
        .iter()
        .filter_map(|push| {
            let candidate = CandidatePush { plane: &plan.plane, before: push.before, point: &push.point, motion: push.motion };
            reach.check(&candidate).err()
        })
        .collect()
}

#[test]
fn the_arm_reach_rejects_edges_in_the_search_instead_of_pushes_after_it() {
    let scenario = crate::support::scenario("ycb_hammer");
    let task = Task::from_scenario(&scenario).unwrap();
    let (arms, _camera) = simulated_lab(&scenario, &task, 0).unwrap();
    let model = DualArmModel::yumi();
    let joints = arms.joint_positions();
    let fingers = [arms.finger_position(Arm::Left), arms.finger_position(Arm::Right)];
    let reach = ArmReach::new(&model, &scenario.robot, &joints, fingers, &[]);
    let config = loop_planner(&SessionConfig::default(), &scenario.planner);
    let mut planner = Planner::new(scenario.object.cloud().unwrap(), Coverage::Full, config).unwrap();
    let goal = scenario.goal;
    let unconstrained = PlanTask { initial: scenario.grasp, goal, tolerance: None, pusher_side: None, admissibility: None };
    // Planned without the arm, the plan holds a push the arm cannot make, and says why.
    let blind = planner.plan(&unconstrained).unwrap();
    let refusals = reach_refusals(&reach, &blind);
    assert!(!refusals.is_empty(), "every push of the blind plan is reachable: the test shows nothing");
    assert!(refusals.iter().any(|r| r.contains("limit") || r.contains("short")), "{refusals:?}");
    // Planned with it, every push is reachable.
    let planned = planner.plan(&PlanTask { admissibility: Some(&reach), ..unconstrained }).unwrap();
    assert!(reach_refusals(&reach, &planned).is_empty());
    assert_ne!(planned.pushes, blind.pushes);
}
