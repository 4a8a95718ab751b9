//! `inhand replay IN.mcap|IN.rrd [--rrd OUT.rrd] [--json]`: perception and planning again on a
//! recording's frames and joint states, compared with what the session decided. The input's
//! format is told by its content, not its name.

use super::recordings;
use crate::record::{read_recording, read_rrd_recording, Recorders};
use crate::session::replay;
use crate::Result;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `inhand replay`.
#[derive(Debug, clap::Args)]
pub(super) struct ReplayArgs {
    /// The recording (`.mcap` or `.rrd`).
    input: PathBuf,
    #[command(flatten)]
    rerun: recordings::RerunOutput,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    json: bool,
}

pub(super) fn run(args: &ReplayArgs) -> Result<i32> {
    let format = if super::info::is_mcap(&args.input)? { "mcap" } else { "rrd" };
    let recording = if format == "mcap" { read_recording(&args.input)? } else { read_rrd_recording(&args.input)? };
    if let Some(warning) = &recording.warning {
        eprintln!("inhand: warning: {}: {warning}", args.input.display());
    }
    let mut recorders = Recorders::none();
    recordings::add(&mut recorders, &args.rerun, None)?;
    let report = replay(&recording, &mut recorders)?;
    let text = if args.json {
        let steps: Vec<_> = report
            .steps
            .iter()
            .map(|s| json!({
                    "step": s.step,
                    "contact": s.contact,
                    "angle": s.angle,
                    "pushes_planned": s.pushes_planned,
                    "plan_matches": s.plan_matches,
                    "contact_diff_m": s.contact_diff_m,
                    "angle_diff_rad": s.angle_diff_rad,
                }))
            .collect();
        format!(
            "{}\n",
            json!({
                "schema_version": 1,
                "format": format,
                "truncated": report.truncated,
                "steps": steps,
                "max_contact_diff_m": report.max_contact_diff_m,
                "max_angle_diff_rad": report.max_angle_diff_rad,
            })
        )
    } else {
        let mut text = format!(
            "{}: {} step(s) replayed{}; largest differences from the recording: {:.2e} m, {:.2e} rad\n",
            args.input.display(),
            report.steps.len(),
            if report.truncated { " (truncated recording)" } else { "" },
            report.max_contact_diff_m,
            report.max_angle_diff_rad
        );
        for s in &report.steps {
            text += &format!(
                "  step {}: contact ({:+.4}, {:+.4}) m, angle {:+.3} rad ({:.1e} m, {:.1e} rad from the recording), {} push(es) planned{}\n",
                s.step,
                s.contact[0],
                s.contact[1],
                s.angle,
                s.contact_diff_m,
                s.angle_diff_rad,
                s.pushes_planned,
                if s.plan_matches { "" } else { " (differs from the recording)" }
            );
        }
        text
    };
    super::write_stdout(&text);
    Ok(0)
}
