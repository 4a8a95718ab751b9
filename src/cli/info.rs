//! `inhand info FILE.mcap [--json]`: what a recording holds.

use crate::record::recording_info;
use crate::Result;
use std::path::PathBuf;

/// Arguments of `inhand info`.
#[derive(Debug, clap::Args)]
pub(super) struct InfoArgs {
    /// The recording (`.mcap`).
    input: PathBuf,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    json: bool,
}

pub(super) fn run(args: &InfoArgs) -> Result<i32> {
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
