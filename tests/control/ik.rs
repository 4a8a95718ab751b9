//! The inverse kinematics solver as the planner's reach screen uses it: the same answers, and a
//! solve held at a joint limit given up early.

use inhand::control::yumi::default_grasp_configuration;
use inhand::control::{solve_pose, Arm, DualArmModel, IkConfig, IkOutcome};
use inhand::nalgebra::{Translation3, Vector3};

#[test]
fn a_screening_solve_gives_the_same_answers_and_gives_up_early_out_of_reach() {
    let model = DualArmModel::yumi();
    let arm = Arm::Right;
    let chain = model.arm(arm);
    let tool = model.pusher_in_flange(0.0);
    let start = arm.joints(&default_grasp_configuration());
    let here = chain.tool_pose(&start, &tool);
    let (full, screening) = (IkConfig::default(), IkConfig::screening());

    // 3 cm away: both solve it, to the same joints.
    let near = Translation3::from(Vector3::new(0.03, 0.0, -0.02)) * here;
    match (solve_pose(chain, &tool, &near, &start, &full), solve_pose(chain, &tool, &near, &start, &screening)) {
        (IkOutcome::Solved(a), IkOutcome::Solved(b)) => assert!((a - b).norm() < 1e-12, "{a} vs {b}"),
        other => panic!("a pose 3 cm away is reached: {other:?}"),
    }

    // 2 m away: out of reach; the full solve runs all its iterations, the screen stops once
    // the error no longer shrinks.
    let far = Translation3::from(Vector3::new(2.0, 0.0, 0.0)) * here;
    let IkOutcome::Failed { iterations: all, position_error: full_error, .. } = solve_pose(chain, &tool, &far, &start, &full) else {
        panic!("a pose 2 m away is out of reach");
    };
    let IkOutcome::Failed { iterations: few, position_error: screened_error, .. } = solve_pose(chain, &tool, &far, &start, &screening)
    else {
        panic!("a pose 2 m away is out of reach");
    };
    assert_eq!(all, full.max_iterations);
    assert!(few < all / 2, "the screen gave up after {few} of {all} iterations");
    assert!(screened_error > 1.0 && full_error > 1.0, "both far short: {screened_error}, {full_error}");
}
