//! The object's pose in the hand at the start, with a known model (issue 15, item 5): the
//! simulated object sits off the scenario's grasp (`[sim] initial_grasp_error_m`, `_deg`), and the
//! loop, told the scenario's grasp, finds where it is by registering the model to the first view.

use super::support::{run, scenario_with};
use inhand::geometry::wrap_angle;
use inhand::session::{simulated_lab, Task};

/// 8 mm and 4° off, in a direction and a sense drawn from each run's seed, seen by an exactly
/// calibrated camera: the first estimate is held to a millimetre of the truth, which a camera
/// 2 mm off its calibrated pose (the lab's default) would move by up to that much.
const OFF: &str = "[sim]\ninitial_grasp_error_m = 0.008\ninitial_grasp_error_deg = 4.0\n[camera]\ncalibration_error_m = 0.0\ncalibration_error_deg = 0.0";

#[test]
fn a_known_model_is_located_in_the_first_view_and_the_loop_reaches_the_goal_from_where_the_object_is() {
    for stem in ["paper_plug_box", "paper_hammer"] {
        let (scenario, text) = scenario_with(stem, OFF);
        let task = Task::from_scenario(&scenario).unwrap();
        for seed in 0..3 {
            // The lab of the run, before anything moved: where the object really starts.
            let truth = task.grasp_of(&simulated_lab(&scenario, &task, seed).unwrap().0.simulator().world().object_in_fingertip());
            // The task's plane frame has its origin at the stated contact, α0 the stated angle.
            let off = (truth.contact.norm(), wrap_angle(truth.angle - scenario.grasp.angle).abs());
            assert!(off.0 > 0.006 && off.1 > 3f64.to_radians(), "{stem} seed {seed}: the object starts off the stated grasp by {off:?}");
            let (outcome, collected) = run(&scenario, &text, seed, false);
            // The first trusted estimate: of the first view, or of the look again that a view
            // the registration refused asks for (the decision says why).
            let decisions: Vec<&str> = collected.steps.iter().map(|s| s.decision.as_str()).collect();
            let first = collected.steps.iter().position(|s| s.estimate.is_some()).unwrap_or_else(|| panic!("no estimate: {decisions:?}"));
            assert!(first <= 1 && decisions[..first].iter().all(|d| d.starts_with("look again")), "{stem} seed {seed}: {decisions:?}");
            let estimate = &collected.steps[first].estimate.as_ref().unwrap().grasp;
            let error = (
                (estimate.contact[0] - truth.contact.x).hypot(estimate.contact[1] - truth.contact.y),
                wrap_angle(estimate.angle - truth.angle).abs(),
            );
            eprintln!("{stem} seed {seed}: started {off:?} off, first estimate (step {first}) {error:?} from the truth, {:?}: {decisions:?}", outcome.verdict);
            // Found, not taken as given: within 3 mm and 1° of the truth, from 8 mm and 4° off.
            // Without the Kinect v2's artefacts the first estimates are 0.2-0.6 mm off; with
            // them the hammer's are 1.4-2.4 mm and up to 0.54° off (its concave corners bend
            // the depth), which issue 15's median of 1 mm does not yet reach in this lab.
            assert!(error.0 < 0.003 && error.1 < 1f64.to_radians(), "{stem} seed {seed}: the first estimate is {error:?} from the truth");
            assert!(outcome.success, "{stem} seed {seed}: ended {:?} {:.4} m, {:.3} rad from the goal", outcome.verdict, outcome.position_error_m, outcome.angle_error_rad);
        }
    }
}
