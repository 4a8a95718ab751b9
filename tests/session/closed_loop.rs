//! The incremental-replanning tests of the closed loop: with slip (`slip = 0.3`) the closed loop
//! reaches the goal where the open loop (the paper's execution) often does not, and every push
//! comes from a plan re-derived from the latest estimate.

use super::support::{run, scenario_with};

const SEEDS: u64 = 20;
const SLIP: &str = "[sim]\nslip = 0.3";
/// The closed loop's longest translation per push (`SessionConfig::max_step_translation_m`).
const MAX_STEP: f64 = 0.025;

/// Successes over `SEEDS` seeds: (closed loop, open loop).
fn successes(stem: &str) -> (u64, u64) {
    let (scenario, text) = scenario_with(stem, SLIP);
    let mut closed = 0;
    let mut open = 0;
    for seed in 0..SEEDS {
        closed += u64::from(run(&scenario, &text, seed, false).0.success);
        open += u64::from(run(&scenario, &text, seed, true).0.success);
    }
    (closed, open)
}

/// The closed loop reaches the goal in at least `min_closed` of the 20 runs; the open loop, on
/// the same seeds, in at least `margin` runs fewer.
fn assert_closed_loop_wins(stem: &str, min_closed: u64, margin: u64) {
    let (closed, open) = successes(stem);
    eprintln!("{stem}: closed loop {closed}/{SEEDS}, open loop {open}/{SEEDS} with slip 0.3");
    assert!(closed >= min_closed, "{stem}: closed loop reached the goal in only {closed} of {SEEDS} runs");
    assert!(open + margin <= closed, "{stem}: open loop {open}/{SEEDS} is not clearly below closed loop {closed}/{SEEDS}");
}

#[test]
fn closed_loop_beats_open_loop_on_the_hammer_with_slip() {
    assert_closed_loop_wins("paper_hammer", 19, 3);
}

#[test]
fn closed_loop_beats_open_loop_on_the_glue_bottle_with_slip() {
    assert_closed_loop_wins("paper_glue_bottle", 19, 3);
}

#[test]
fn closed_loop_beats_open_loop_on_the_plug_box_with_slip() {
    assert_closed_loop_wins("paper_plug_box", 19, 3);
}

#[test]
fn closed_loop_beats_open_loop_on_the_spatula_with_slip() {
    // With the whole robot in view the closed loop reached 18/20 while the retreated pusher's arm
    // stayed where it was (seeds 9 and 15: it hid half of the thin blade); parked after each push
    // it reaches 20/20, as when the camera saw only the grippers.
    assert_closed_loop_wins("paper_spatula", 19, 3);
}

#[test]
fn every_push_comes_from_a_plan_re_derived_from_the_latest_estimate() {
    let (scenario, text) = scenario_with("paper_plug_box", SLIP);
    let mut count_changed = false;
    for seed in 0..6 {
        let (_, collected) = run(&scenario, &text, seed, false);
        let pushes: Vec<_> = collected.steps.iter().filter(|s| s.push.is_some()).collect();
        assert!(pushes.len() >= 2, "seed {seed}: the box needs several pushes");
        for step in &pushes {
            let executed = &step.push.as_ref().unwrap().push;
            if let Some([dx, dy]) = executed.translation {
                assert!((dx * dx + dy * dy).sqrt() <= MAX_STEP + 1e-12, "seed {seed}: a translation longer than one step");
            }
            let plan = step.plan.as_ref().expect("a push follows a plan of the same cycle");
            let estimate = step.estimate.as_ref().expect("a plan follows an estimate");
            let start = plan.pushes[0].contact_before;
            let d = ((start[0] - estimate.grasp.contact[0]).powi(2) + (start[1] - estimate.grasp.contact[1]).powi(2)).sqrt();
            assert!(d < 1e-9, "seed {seed} step {}: the plan starts {d} m from the estimate", step.step);
        }
        // Without slip the remaining pushes would be the first plan's minus those done.
        for pair in pushes.windows(2) {
            let before = pair[0].plan.as_ref().unwrap().pushes.len();
            let after = pair[1].plan.as_ref().unwrap().pushes.len();
            count_changed |= after != before - 1;
        }
    }
    assert!(count_changed, "slip never changed the remaining push count");
}

#[test]
fn a_long_planned_translation_is_executed_one_bounded_step_at_a_time() {
    // The hammer's task is one long slide (the paper's Fig. 10).
    let (scenario, text) = scenario_with("paper_hammer", SLIP);
    let (_, collected) = run(&scenario, &text, 0, false);
    let first = collected.steps.iter().find_map(|s| s.plan.as_ref()).expect("a plan");
    let [dx, dy] = first.pushes[0].translation.expect("the hammer's first push slides the contact");
    assert!((dx * dx + dy * dy).sqrt() > MAX_STEP, "the first planned slide is {} m: the bound is not exercised", (dx * dx + dy * dy).sqrt());
    let executed: Vec<f64> = collected
        .steps
        .iter()
        .filter_map(|s| s.push.as_ref()?.push.translation)
        .map(|[dx, dy]| (dx * dx + dy * dy).sqrt())
        .collect();
    assert!(executed.len() >= 2, "{executed:?}");
    assert!(executed.iter().all(|&t| t <= MAX_STEP + 1e-12), "{executed:?}");
}
