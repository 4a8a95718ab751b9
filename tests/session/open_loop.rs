//! The open loop (section V's experiments): the first plan executed without visual feedback,
//! planning around push points the arm cannot reach from its own prediction.

use super::support::{run, scenario_with};

#[test]
fn the_open_loop_plans_around_an_unreachable_push_without_looking_again() {
    // The YCB hammer's task: the first plan's push point is beyond the pusher's joint 2 limit.
    let (scenario, text) = scenario_with("ycb_hammer", "");
    let (outcome, collected) = run(&scenario, &text, 0, true);
    assert!(outcome.pushes_executed >= 1, "{outcome:?}");
    assert!(outcome.replans >= 1, "the unreachable point was planned around: {outcome:?}");
    let first_push = collected.steps.iter().find(|s| s.push.is_some()).expect("a push step");
    assert!(first_push.push.as_ref().is_some_and(|p| p.executed));
    assert!(!first_push.avoided.is_empty(), "the avoided push point is recorded");
    // One look before the plan and one to judge the result: no feedback in between.
    assert_eq!(collected.frames, 2, "{:?}", collected.steps.iter().map(|s| &s.decision).collect::<Vec<_>>());
}
