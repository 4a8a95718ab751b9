//! Faults injected in the simulated lab (`[faults]`): each is noticed and answered (look again,
//! re-plan, or stop with a clear verdict), and none ends in a wrong "reached".

use super::support::{run, scenario_with, Collected};
use inhand::record::{SessionOutcome, Verdict};

/// The plug box (several pushes) with `faults` as its `[faults]` table, seed 5, seen by an
/// exactly calibrated camera: the tests below hold the estimates to millimetres of the truth, and
/// a camera 2 mm off its calibrated pose (the lab's default) moves every estimate by up to that
/// much, whatever the faults (`inhand eval` measures the lab as it is).
fn run_with_faults(faults: &str) -> (SessionOutcome, Collected) {
    let extra = format!("[faults]\n{faults}\n[camera]\ncalibration_error_m = 0.0\ncalibration_error_deg = 0.0");
    let (scenario, text) = scenario_with("paper_plug_box", &extra);
    let (outcome, collected) = run(&scenario, &text, 5, false);
    assert!(outcome.verdict != Verdict::Reached || outcome.success, "a wrong success: {outcome:?}");
    (outcome, collected)
}

fn decisions(collected: &Collected) -> Vec<&str> {
    collected.steps.iter().map(|s| s.decision.as_str()).collect()
}

#[test]
fn a_dropped_frame_costs_a_second_look_not_the_session() {
    let (outcome, collected) = run_with_faults("empty_frames = [1]");
    let decisions = decisions(&collected);
    assert!(decisions.iter().any(|d| d.starts_with("look again: no object in view")), "{decisions:?}");
    assert!(outcome.success, "{outcome:?}");
}

#[test]
fn frames_with_half_their_pixels_missing_still_give_good_estimates() {
    let (outcome, collected) = run_with_faults("sparse_frames = [1, 2]");
    assert!(outcome.success, "{outcome:?}");
    // A step's truth is recorded after its push: the truth the next step's view saw.
    let mut compared = 0;
    for pair in collected.steps.windows(2) {
        if let (Some(truth), Some(estimate)) = (&pair[0].truth, &pair[1].estimate) {
            let (e, t) = (estimate.grasp.contact, truth.contact);
            let error = ((e[0] - t[0]).powi(2) + (e[1] - t[1]).powi(2)).sqrt();
            assert!(error < 3e-3, "step {}: estimate {error} m off", pair[1].step);
            compared += 1;
        }
    }
    assert!(compared >= 2, "{compared} estimates compared");
}

#[test]
fn a_sudden_five_centimetre_slip_is_not_mistaken_for_success() {
    let (outcome, collected) = run_with_faults("jump_after_pushes = 1\njump_m = 0.05");
    let decisions = decisions(&collected);
    // The jump is either seen (the estimate of the view after it follows the object) or noticed
    // (the loop looks again): no push is planned from an estimate that missed it. A step's truth
    // is recorded after its push, the truth the next step's view saw.
    let mut compared = 0;
    for pair in collected.steps.windows(2) {
        if let (Some(truth), Some(estimate)) = (&pair[0].truth, &pair[1].estimate) {
            let (e, t) = (estimate.grasp.contact, truth.contact);
            let error = ((e[0] - t[0]).powi(2) + (e[1] - t[1]).powi(2)).sqrt();
            let looked_again = pair[1].decision.starts_with("look again");
            assert!(error < 5e-3 || looked_again, "step {}: estimate {error} m off: {decisions:?}", pair[1].step);
            compared += 1;
        }
    }
    assert!(compared >= 2, "{compared} estimates compared: {decisions:?}");
    assert!(outcome.success || outcome.verdict != Verdict::Reached, "{outcome:?}");
}

#[test]
fn a_pusher_that_keeps_missing_the_object_stops_the_loop() {
    let (outcome, collected) = run_with_faults("pusher_offset_after_pushes = 1\npusher_offset_m = 0.05");
    assert_eq!(outcome.verdict, Verdict::NoPlan, "{outcome:?}");
    assert!(!outcome.success);
    let last = collected.steps.last().expect("steps").decision.as_str();
    assert!(last.contains("found no object"), "{last}");
    // The first push touched; the misses after it are bounded, not the whole push budget.
    assert!(outcome.pushes_executed <= 1 + 3, "{outcome:?}");
}

#[test]
fn an_object_that_leaves_the_grasp_is_reported_lost() {
    let (outcome, collected) = run_with_faults("release_after_pushes = 1");
    assert_eq!(outcome.verdict, Verdict::ObjectLost, "{outcome:?}");
    assert!(!outcome.success);
    let decisions = decisions(&collected);
    assert!(decisions.last().is_some_and(|d| d.starts_with("object lost")), "{decisions:?}");
}

#[test]
fn a_jump_far_from_the_planned_motion_is_fused_only_once_a_second_look_agrees() {
    // Seed 0: the first push slides the grasp 2 cm along the finger, then the plug box slides
    // 5 cm the other way in the hand (a jump along the push would look like a push that
    // overshot).
    let (scenario, text) = scenario_with("paper_plug_box", "[faults]\njump_after_pushes = 1\njump_m = -0.05");
    let (outcome, collected) = run(&scenario, &text, 0, false);
    assert!(outcome.verdict != Verdict::Reached || outcome.success, "a wrong success: {outcome:?}");
    let decisions = decisions(&collected);
    let asked = decisions
        .iter()
        .position(|d| d.ends_with("looking again to confirm it"))
        .unwrap_or_else(|| panic!("no confirming look: {decisions:?}"));
    // Nothing was fused at the look that asked; the next registered estimate follows the jump.
    assert!(collected.steps[asked].estimate.is_none(), "{decisions:?}");
    let (truth, estimate) = collected.steps[asked..]
        .windows(2)
        .find_map(|pair| Some((pair[0].truth.clone()?, pair[1].estimate.clone().filter(|e| e.icp.is_some())?)))
        .unwrap_or_else(|| panic!("no registered estimate after the confirming look: {decisions:?}"));
    let error = ((estimate.grasp.contact[0] - truth.contact[0]).powi(2) + (estimate.grasp.contact[1] - truth.contact[1]).powi(2)).sqrt();
    assert!(error < 5e-3, "the confirmed estimate is {error} m off: {decisions:?}");
}
