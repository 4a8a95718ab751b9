//! `inhand info FILE.mcap|FILE.rrd [--json]`: what a recording holds (MCAP: topics with their
//! schema names; Rerun: entities), message counts and the time span.

use crate::record::{recording_info, rrd_info, RrdInfo};
use crate::Result;
use std::path::PathBuf;

/// Arguments of `inhand info`.
#[derive(Debug, clap::Args)]
pub(super) struct InfoArgs {
    /// The recording (`.mcap` or `.rrd`).
    input: PathBuf,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    json: bool,
}

/// The first bytes of every MCAP file.
const MCAP_MAGIC: &[u8] = b"\x89MCAP";

pub(super) fn is_mcap(path: &std::path::Path) -> Result<bool> {
    use std::io::Read;
    let mut head = [0u8; 5];
    let mut file = std::fs::File::open(path).map_err(|e| crate::Error::io(path, e))?;
    let read = file.read(&mut head).map_err(|e| crate::Error::io(path, e))?;
    Ok(&head[..read] == MCAP_MAGIC)
}

pub(super) fn run(args: &InfoArgs) -> Result<i32> {
    if !is_mcap(&args.input)? {
        return run_rrd(args);
    }
    let info = recording_info(&args.input)?;
    if let Some(warning) = &info.warning {
        eprintln!("inhand: warning: {}: {warning}", args.input.display());
    }
    let text = if args.json {
        let mut value = serde_json::to_value(&info).map_err(|e| crate::Error::InvalidConfig(e.to_string()))?;
        value["schema_version"] = 1.into();
        value["format"] = "mcap".into();
        format!("{value}\n")
    } else {
        let span = match (info.start_time_s, info.end_time_s) {
            (Some(a), Some(b)) => format!("{:.3} s to {:.3} s", a, b),
            _ => "no messages".into(),
        };
        let mut text = format!(
            "{}: MCAP ({} profile), {} messages in {} chunk(s), {span}{}\n",
            args.input.display(),
            info.profile,
            info.message_count,
            info.chunk_count,
            if info.truncated { ", truncated" } else { "" }
        );
        for topic in &info.topics {
            text += &format!("  {:32} {:32} {:>6} ({})\n", topic.topic, topic.schema_name, topic.message_count, topic.message_encoding);
        }
        for (name, keys) in &info.metadata {
            text += &format!("  metadata {name}: {}\n", keys.join(", "));
        }
        text
    };
    super::write_stdout(&text);
    Ok(0)
}

fn run_rrd(args: &InfoArgs) -> Result<i32> {
    let info = rrd_info(&args.input)?;
    if let Some(warning) = &info.warning {
        eprintln!("inhand: warning: {}: {warning}", args.input.display());
    }
    let text = if args.json {
        let mut value = serde_json::to_value(&info).map_err(|e| crate::Error::InvalidConfig(e.to_string()))?;
        value["schema_version"] = 1.into();
        value["format"] = "rrd".into();
        value["step_count"] = info.step_count().into();
        format!("{value}\n")
    } else {
        rrd_text(&args.input, &info)
    };
    super::write_stdout(&text);
    Ok(0)
}

fn rrd_text(path: &std::path::Path, info: &RrdInfo) -> String {
    let span = match info.time_range_s {
        Some([a, b]) => format!("{a:.3} s to {b:.3} s"),
        None => "no timed data".into(),
    };
    let mut text = format!(
        "{}: Rerun recording ({}), {} messages, {} step(s), {span}{}\n",
        path.display(),
        info.application_ids.iter().cloned().collect::<Vec<_>>().join(", "),
        info.message_count,
        info.step_count(),
        if info.truncated { ", truncated" } else { "" }
    );
    for (entity, e) in &info.entities {
        let archetypes = e.archetypes.iter().cloned().collect::<Vec<_>>().join(", ");
        text += &format!("  {entity:32} {:>6} row(s)  {archetypes}{}\n", e.rows, if e.has_static { " (static)" } else { "" });
    }
    text
}
