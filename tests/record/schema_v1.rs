//! Recordings of schema version 1 (JSON on the `/inhand/*` topics, written before the
//! `inhand_msgs` messages) still read and replay: `tests/fixtures/recording_v1_paper_hammer.mcap`
//! is the paper's hammer session as inhand 0.1.0 recorded it (`inhand run --scenario
//! scenarios/paper_hammer.toml --max-pushes 3 --mcap ...`, seed 1).

use crate::support::{inhand, repo_path};
use inhand::record::{read_recording, recording_info, Verdict};

const FIXTURE: &str = "tests/fixtures/recording_v1_paper_hammer.mcap";

#[test]
fn a_version_1_recording_reads_with_its_json_topics() {
    let path = repo_path(FIXTURE);
    let info = recording_info(&path).unwrap();
    let step_topic = info.topics.iter().find(|t| t.topic == "/inhand/step").unwrap();
    assert_eq!((step_topic.schema_encoding.as_str(), step_topic.message_encoding.as_str()), ("jsonschema", "json"));
    assert!(!info.metadata["session"].iter().any(|k| k == "schema_version"), "version 1 did not state its version");

    let recording = read_recording(&path).unwrap();
    assert!(!recording.truncated);
    assert_eq!(recording.session.scenario_name, "paper_hammer");
    assert_eq!(recording.steps.len(), 3);
    assert_eq!(recording.frames.len(), 3);
    assert_eq!(recording.frames.iter().map(|f| f.step).collect::<Vec<_>>(), [0, 1, 2]);
    assert!(recording.frames.iter().all(|f| (f.frame.intrinsics.width, f.frame.intrinsics.height) == (512, 424)));
    assert!(recording.robot_states.len() > 100);
    let outcome = recording.outcome.expect("finished");
    assert_eq!((outcome.verdict, outcome.pushes_executed), (Verdict::Reached, 2));
    assert!(recording.steps[0].plan.is_some() && recording.steps[0].push.as_ref().is_some_and(|p| p.executed));
}

#[test]
fn a_version_1_recording_replays_close_to_what_it_recorded() {
    let (code, stdout, stderr) = inhand(&["replay", repo_path(FIXTURE).to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let replay: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(replay["steps"].as_array().unwrap().len(), 3, "{replay}");
    // Recorded by a release build: a debug build's floating point differs in the last bits; a
    // deliberate change of perception may move this too (then re-record the fixture).
    assert!(replay["max_contact_diff_m"].as_f64().unwrap() <= 1e-3, "{replay}");
    assert!(replay["max_angle_diff_rad"].as_f64().unwrap() <= 1e-2, "{replay}");
}
