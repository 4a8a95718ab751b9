//! The `inhand` command line: one file per subcommand; `main.rs` only calls [`main`].
//!
//! Every command exits 0 when done, 2 for a clean negative verdict (no plan, not reached), 1 for
//! invalid input or an internal error with a one-line message on stderr. Logs go to stderr
//! (`-v` for more), data to stdout; every JSON output carries `"schema_version": 1`.

mod eval;
mod info;
mod plan;
mod progress;
mod recordings;
mod replay;
mod run;

use clap::{Parser, Subcommand};

/// Dual-arm in-hand manipulation from visual feedback.
#[derive(Debug, Parser)]
#[command(name = "inhand", version, about)]
struct Cli {
    /// More log output on stderr (-v info, -vv debug, -vvv trace).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan the pushes from c0 to cd for a scenario (Algorithm 3).
    Plan(plan::PlanArgs),
    /// Run a closed-loop (or open-loop) session in simulation.
    Run(run::RunArgs),
    /// Re-run perception and planning on a recording and compare.
    Replay(replay::ReplayArgs),
    /// Show what a recording holds.
    Info(info::InfoArgs),
    /// Random reachable tasks on every object, closed loop against open loop.
    Eval(eval::EvalArgs),
}

/// Runs the command line and returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 1 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    init_logging(cli.verbose);
    let interrupted = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = interrupted.clone();
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst)) {
        tracing::warn!("no Ctrl-C handler: {e}");
    }
    let outcome = match cli.command {
        Command::Plan(args) => plan::run(&args),
        Command::Run(args) => run::run(&args, interrupted),
        Command::Replay(args) => replay::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Eval(args) => eval::run(&args, interrupted),
    };
    match outcome {
        Ok(code) => code,
        Err(e) => {
            eprintln!("inhand: {e}");
            e.exit_code()
        }
    }
}

fn init_logging(verbosity: u8) {
    let level = match verbosity {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(format!("inhand={level}")));
    let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
}

/// Writes one JSON value and a newline to stdout.
fn print_json(value: &serde_json::Value) {
    write_stdout(&format!("{value}\n"));
}

/// Writes text to stdout; a closed pipe (`inhand plan … | head`) is not an error.
fn write_stdout(text: &str) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("inhand: cannot write to stdout: {e}");
        }
    }
}
