//! `inhand run --scenario FILE [--seed N] [--open-loop] [--max-pushes N] [--rrd OUT.rrd |
//! --spawn | --connect [URL]] [--mcap OUT.mcap] [--json]`: a closed-loop (or open-loop) session in simulation.

use super::progress::Progress;
use crate::record::{Recorders, SessionOutcome, Verdict};
use crate::scenario::Scenario;
use crate::session::{run_simulated, SimulatedRun};
use crate::Result;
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
    let run = SimulatedRun {
        scenario_toml,
        seed: args.seed.unwrap_or(scenario.sim.seed),
        open_loop: args.open_loop,
        max_pushes: args.max_pushes,
        interrupted: Some(interrupted),
    };
    let mut recorders = Recorders::none();
    let last = crate::record::LastDecision::new();
    let last_decision = last.handle();
    recorders.push(Box::new(Progress::new(args.json)));
    recorders.push(Box::new(last));
    super::recordings::add(&mut recorders, &args.rerun, args.mcap.as_deref())?;
    let outcome = run_simulated(&scenario, &run, &mut recorders)?;
    // A session that ends otherwise than reached says why: its last decision.
    let why = (outcome.verdict != Verdict::Reached).then(|| last_decision.borrow().clone());
    report(&scenario.name, &outcome, why.as_deref(), args.json);
    Ok(if outcome.success { 0 } else { 2 })
}

fn report(name: &str, outcome: &SessionOutcome, why: Option<&str>, as_json: bool) {
    let text = if as_json {
        let mut value = outcome.to_json();
        if let Some(why) = why {
            value["why"] = why.into();
        }
        format!("{value}\n")
    } else {
        let why = why.map_or(String::new(), |why| format!("\n  why: {why}"));
        format!(
            "{name}: {} after {} push(es), {} re-plan(s); true grasp {:.1} mm and {:.3} rad from the goal; estimate off by {:.1} mm and {:.3} rad{why}\n",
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
