//! `inhand eval [--scenarios DIR] [--tasks N] [--seeds N] [--slips LIST] [--lab realistic|ideal]
//! [--out DIR] [--jobs N] [--shard I/N] [--json]`: random reachable tasks on every object, closed
//! loop against open loop; `inhand eval merge DIR... [--out DIR]`: the parts of a sharded
//! evaluation combined; `inhand eval compare BASE OTHER [BASE OTHER ...] [--json]`: two
//! evaluations of the same tasks compared run by run (more pairs of folders pooled).

use crate::eval::{
    merge, prepare, run_all, write_reports, EvalConfig, EvalHeader, Mode, Prepared, RunRecord, Shard, ShardManifest, Summary,
    TaskRanges,
};
use crate::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// Arguments of `inhand eval`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(super) struct EvalArgs {
    #[command(subcommand)]
    command: Option<EvalCommand>,
    /// The folder of scenarios: each `*.toml` with a mesh or shape object is one object.
    #[arg(long, default_value = "scenarios")]
    scenarios: PathBuf,
    /// Random reachable tasks drawn per object.
    #[arg(long, default_value_t = 25)]
    tasks: usize,
    /// Seeds per task (numbered from 0): each seed is one closed-loop and one open-loop run.
    #[arg(long, default_value_t = 1)]
    seeds: u64,
    /// Slip levels: `[sim] slip` and `rotation_slip` of every run.
    #[arg(long, value_delimiter = ',', default_value = "0,0.15,0.3")]
    slips: Vec<f64>,
    /// What every run plans on: the fused view (`perceived`, the product) or the scenario's
    /// known model (`model`, the baseline).
    #[arg(long, value_enum, default_value = "perceived")]
    plan_on: crate::session::PlanOn,
    /// The lab every run is made in: `realistic` (the scenarios over the lab's defaults: the arms
    /// in view, a miscalibrated camera with the Kinect v2's artefacts, pushes that obey friction)
    /// or `ideal` (all of those off), so that a paired evaluation says what they cost.
    #[arg(long, value_enum, default_value = "realistic")]
    lab: crate::eval::Lab,
    /// The seed the tasks are drawn from.
    #[arg(long, default_value_t = 0)]
    task_seed: u64,
    /// Run the tasks of an earlier evaluation (its output folder's `tasks.json`) instead of
    /// drawing new ones, so that figures before and after a change compare on the same tasks.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["tasks", "task_seed"])]
    tasks_from: Option<PathBuf>,
    /// The bound on pushes of every run.
    #[arg(long, default_value_t = 10)]
    max_pushes: usize,
    #[command(flatten)]
    output: OutputArgs,
    /// Run only the I-th of N disjoint parts of the run list (every part draws the same tasks);
    /// `inhand eval merge` combines the parts' folders into the reports of the whole.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
    /// Only plan: draw the tasks without the "the planner solves it" filter, plan each on the
    /// object's full model, and report per object what the greedy search, the lattice search and
    /// the infeasibility proofs made of them (`OUT/planning.md`, `OUT/planning.json`).
    #[arg(long)]
    planning_only: bool,
}

/// `inhand eval`'s subcommands.
#[derive(Debug, clap::Subcommand)]
enum EvalCommand {
    /// Combine the output folders of every part of a sharded evaluation (`--shard I/N`) into the
    /// `summary.md`, `runs.json`, plot and JSON that the unsharded evaluation writes.
    Merge(MergeArgs),
    /// Compare two evaluations of the same tasks and seeds (the second made with `--tasks-from`
    /// the first's folder) run by run: the paired difference of the success rates with its 95 %
    /// interval, and the runs each lost or gained.
    Compare(CompareArgs),
}

/// Arguments of `inhand eval compare`.
#[derive(Debug, clap::Args)]
struct CompareArgs {
    /// The base evaluation's output folder (its `runs.json`) and the other evaluation's; more
    /// pairs of folders (other task draws) pool their runs into one comparison.
    #[arg(required = true, num_args = 2.., value_names = ["BASE", "OTHER"])]
    folders: Vec<PathBuf>,
    /// Print the comparison as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Arguments of `inhand eval merge`.
#[derive(Debug, clap::Args)]
struct MergeArgs {
    /// The parts' output folders (each with `shard.json` and `runs.json`).
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
}

/// Where the reports go, the threads, the JSON summary: the same for an evaluation and a merge.
#[derive(Debug, clap::Args)]
struct OutputArgs {
    /// Where `summary.md`, `runs.json`, `success_vs_slip.png` and the task scenarios go.
    #[arg(long, default_value = "out/eval")]
    out: PathBuf,
    /// Threads: runs at a time, and the drawing of the tasks (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

fn thread_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from)).max(1);
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::InvalidConfig(format!("cannot start {jobs} worker threads: {e}")))
}

pub(super) fn run(args: &EvalArgs, interrupted: Arc<AtomicBool>) -> Result<i32> {
    match &args.command {
        Some(EvalCommand::Merge(merge_args)) => return run_merge(merge_args),
        Some(EvalCommand::Compare(compare_args)) => return run_compare(compare_args),
        None => {}
    }
    if args.tasks == 0 || args.seeds == 0 || args.slips.is_empty() {
        return Err(Error::InvalidConfig("--tasks, --seeds and --slips must not be zero or empty".into()));
    }
    let pool = thread_pool(args.output.jobs)?;
    let mut slips = args.slips.clone();
    slips.sort_by(f64::total_cmp);
    slips.dedup();
    let config = EvalConfig {
        scenarios: args.scenarios.clone(),
        tasks: args.tasks,
        seeds: args.seeds,
        slips: slips.clone(),
        task_seed: args.task_seed,
        ranges: TaskRanges::default(),
        out: args.output.out.clone(),
        plan_on: args.plan_on,
        lab: args.lab,
        tasks_from: args.tasks_from.clone(),
    };
    if args.planning_only {
        return planning_only(args, &config, &pool);
    }
    let spinner = ProgressBar::new_spinner().with_message("drawing reachable tasks");
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    let prepared = prepare(&config, &pool)?;
    spinner.finish_and_clear();
    // A frozen task set has the tasks it has; only a draw can fall short of --tasks.
    for object in prepared.objects.iter().filter(|o| args.tasks_from.is_none() && o.drawn.tasks.len() < args.tasks) {
        tracing::warn!(
            "{}: {} reachable task(s) of {} found in {} candidates",
            object.name,
            object.drawn.tasks.len(),
            args.tasks,
            object.drawn.candidates
        );
    }
    let specs = match args.shard {
        Some(shard) => shard.select(&prepared.specs),
        None => prepared.specs.clone(),
    };
    let bar = progress_bar(specs.len());
    let successes = [AtomicUsize::new(0), AtomicUsize::new(0)];
    let on_done = |record: &RunRecord| {
        let mode = Mode::BOTH.iter().position(|&m| m == record.spec.mode).unwrap_or(0);
        if record.success() {
            successes[mode].fetch_add(1, Ordering::Relaxed);
        }
        if let Err(e) = &record.outcome {
            bar.suspend(|| tracing::warn!("{}: {e}", record.spec.scenario_file.display()));
        }
        bar.set_message(format!(
            "reached: closed loop {}, open loop {}",
            successes[0].load(Ordering::Relaxed),
            successes[1].load(Ordering::Relaxed)
        ));
        bar.inc(1);
    };
    let runs = run_all(&specs, args.max_pushes, &pool, &interrupted, &on_done);
    bar.finish_and_clear();
    let was_interrupted = runs.len() < specs.len();
    let names: Vec<String> = prepared.objects.iter().map(|o| o.name.clone()).collect();
    let summary = Summary::of(&runs, &names, &slips);
    let header = EvalHeader {
        tasks: args.tasks,
        seeds: args.seeds,
        slips,
        task_seed: args.task_seed,
        max_pushes: args.max_pushes,
        plan_on: args.plan_on,
        lab: args.lab,
        interrupted: was_interrupted,
        shard: args.shard,
        tasks_from: args.tasks_from.clone(),
    };
    if let Some(shard) = args.shard {
        ShardManifest::new(shard, &args.scenarios, &header, prepared.specs.len()).write(&args.output.out)?;
    }
    report(&args.output.out, &header, &prepared, &runs, &summary, args.output.json)
}

fn run_merge(args: &MergeArgs) -> Result<i32> {
    let spinner = ProgressBar::new_spinner().with_message("drawing the evaluation's tasks again");
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    let merged = merge(&args.parts, &args.output.out, &thread_pool(args.output.jobs)?);
    spinner.finish_and_clear();
    let merged = merged?;
    report(&args.output.out, &merged.header, &merged.prepared, &merged.runs, &merged.summary, args.output.json)
}

fn run_compare(args: &CompareArgs) -> Result<i32> {
    if args.folders.len() % 2 != 0 {
        return Err(Error::InvalidConfig(format!(
            "eval compare takes folders in pairs (BASE OTHER ...), got {}",
            args.folders.len()
        )));
    }
    let folders: Vec<(&Path, &Path)> = args.folders.chunks(2).map(|pair| (pair[0].as_path(), pair[1].as_path())).collect();
    let comparison = crate::eval::compare(&folders)?;
    if args.json {
        super::print_json(&crate::eval::comparison_json(&comparison));
    } else {
        super::write_stdout(&crate::eval::comparison_markdown(&folders, &comparison));
    }
    Ok(0)
}

/// Writes the reports into `out` and prints the summary; an interrupted evaluation is an error
/// after its reports are written.
fn report(out: &std::path::Path, header: &EvalHeader, prepared: &Prepared, runs: &[RunRecord], summary: &Summary, json: bool) -> Result<i32> {
    if let Some(warning) = write_reports(out, header, prepared, runs, summary)? {
        eprintln!("inhand: warning: {warning}");
    }
    if json {
        super::print_json(&crate::eval::summary_json(summary, header));
    } else {
        super::write_stdout(&text_report(summary, out));
    }
    if header.interrupted {
        return Err(Error::Interrupted);
    }
    Ok(0)
}

/// `--planning-only`: the planning census.
fn planning_only(args: &EvalArgs, config: &EvalConfig, pool: &rayon::ThreadPool) -> Result<i32> {
    let spinner = ProgressBar::new_spinner().with_message("planning the drawn tasks");
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    let rows = crate::eval::planning_census(config, pool)?;
    spinner.finish_and_clear();
    std::fs::create_dir_all(&args.output.out).map_err(|e| Error::io(&args.output.out, e))?;
    let markdown = crate::eval::census_markdown(&rows);
    let json = crate::eval::census_json(&rows);
    for (name, text) in [("planning.md", markdown.clone()), ("planning.json", format!("{json:#}\n"))] {
        let path = args.output.out.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    }
    if args.output.json {
        super::print_json(&json);
    } else {
        super::write_stdout(&markdown);
    }
    Ok(0)
}

fn progress_bar(total: usize) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    let style = ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {elapsed} (eta {eta}) {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

fn text_report(summary: &Summary, out: &std::path::Path) -> String {
    let mut text = String::new();
    for object in &summary.objects {
        let [closed, open] = &object.modes;
        text.push_str(&format!(
            "{}: closed loop {}/{} reached, open loop {}/{}\n",
            object.name, closed.successes, closed.runs, open.successes, open.runs
        ));
    }
    let [closed, open] = &summary.overall;
    text.push_str(&format!(
        "all: closed loop {:.1} %, open loop {:.1} %; tables in {}\n",
        100.0 * closed.success_rate,
        100.0 * open.success_rate,
        out.join("summary.md").display()
    ));
    text
}
