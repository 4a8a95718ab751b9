//! `inhand run --scenario FILE [--seed N] [--open-loop] [--max-pushes N] [--rrd OUT.rrd |
//! --spawn | --connect [URL]] [--mcap OUT.mcap] [--json]`: a closed-loop (or open-loop) session in simulation.

use super::progress::Progress;
use crate::control::Arm;
use crate::record::{Recorders, SessionInfo, SessionOutcome};
use crate::scenario::Scenario;
use crate::session::{run_session, simulated_lab, PlanOn, PlanningModel, SessionConfig, SessionParts, Task};
use crate::Result;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `inhand run`.
#[derive(Debug, clap::Args)]
pub(super) struct RunArgs {
    /// The scenario TOML file (its object must be a mesh or a shape).
    #[arg(long)]
    scenario: PathBuf,
    /// Seed of the simulator's slip and the camera noise (overrides `[sim] seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Execute the first plan without visual feedback (the paper's experiments).
    #[arg(long)]
    open_loop: bool,
    /// The bound on pushes.
    #[arg(long, default_value_t = 10)]
    max_pushes: usize,
    #[command(flatten)]
    rerun: super::recordings::RerunOutput,
    /// Save the MCAP recording to this file.
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    json: bool,
}

pub(super) fn run(args: &RunArgs, interrupted: std::sync::Arc<std::sync::atomic::AtomicBool>) -> Result<i32> {
    let scenario = Scenario::load(&args.scenario)?;
    let scenario_toml = std::fs::read_to_string(&args.scenario).map_err(|e| crate::Error::io(&args.scenario, e))?;
    let seed = args.seed.unwrap_or(scenario.sim.seed);
    let task = Task::from_scenario(&scenario)?;
    let planning_model = match scenario.perception.plan_on {
        PlanOn::Model => PlanningModel::Known(std::sync::Arc::new(scenario.object.cloud()?)),
        PlanOn::Perceived => PlanningModel::Perceived,
    };
    let config = SessionConfig {
        planning_model,
        max_pushes: args.max_pushes,
        open_loop: args.open_loop,
        perception: scenario.perception.clone(),
        interrupted: Some(interrupted),
        ..SessionConfig::default()
    };
    let info = SessionInfo {
        scenario_name: scenario.name.clone(),
        scenario_toml,
        scenario_path: args.scenario.display().to_string(),
        seed,
        open_loop: args.open_loop,
        max_pushes: args.max_pushes,
        version: env!("CARGO_PKG_VERSION").to_string(),
        grasping_arm: match scenario.robot.grasping_arm {
            Arm::Left => "left".into(),
            Arm::Right => "right".into(),
        },
        joint_names: joint_names(),
    };
    let (mut arms, mut camera) = simulated_lab(&scenario, &task, seed)?;
    let mut recorders = Recorders::none();
    recorders.push(Box::new(Progress::new(args.json)));
    super::recordings::add(&mut recorders, &args.rerun, args.mcap.as_deref())?;
    let truth = camera.truth();
    let parts = SessionParts { robot: &mut arms, source: &mut camera, truth: Some(&truth), recorder: &mut recorders };
    let outcome = run_session(&task, &scenario.robot, &config, &info, parts)?;
    report(&scenario.name, &outcome, args.json);
    Ok(if outcome.success { 0 } else { 2 })
}

fn report(name: &str, outcome: &SessionOutcome, as_json: bool) {
    let text = if as_json {
        let value = json!({
            "schema_version": 1,
            "success": outcome.success,
            "seed": outcome.seed,
            "pushes_executed": outcome.pushes_executed,
            "replans": outcome.replans,
            "position_error_m": outcome.position_error_m,
            "angle_error_rad": outcome.angle_error_rad,
            "estimate_error_m": outcome.estimate_error_m,
            "estimate_error_rad": outcome.estimate_error_rad,
            "verdict": outcome.verdict.as_str(),
        });
        format!("{value}\n")
    } else {
        format!(
            "{name}: {} after {} push(es), {} re-plan(s); true grasp {:.1} mm and {:.3} rad from the goal; estimate off by {:.1} mm and {:.3} rad\n",
            outcome.verdict.as_str(),
            outcome.pushes_executed,
            outcome.replans,
            outcome.position_error_m * 1e3,
            outcome.angle_error_rad,
            outcome.estimate_error_m * 1e3,
            outcome.estimate_error_rad
        )
    };
    super::write_stdout(&text);
}

/// The 14 joint names of the YuMi model, left arm then right, chain order.
fn joint_names() -> Vec<String> {
    let model = crate::control::DualArmModel::yumi();
    [Arm::Left, Arm::Right].iter().flat_map(|&arm| model.arm(arm).joints.iter().map(|j| j.name.to_string()).collect::<Vec<_>>()).collect()
}
