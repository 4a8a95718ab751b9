//! A recording cut off by a killed process reads up to its last complete chunk; one with no
//! complete chunk is refused with a one-line error naming the file.

use super::session_events::{session_events, write_session, CYCLES};
use inhand::record::{read_recording, recording_info};
use inhand::Error;
use std::path::Path;

fn write_cut(source: &Path, target: &Path, fraction: f64) -> usize {
    let bytes = std::fs::read(source).expect("read");
    let cut = (bytes.len() as f64 * fraction) as usize;
    std::fs::write(target, &bytes[..cut]).expect("write");
    cut
}

#[test]
fn a_file_cut_at_60_and_90_percent_reads_up_to_its_last_complete_chunk() {
    let dir = tempfile::tempdir().expect("tempdir");
    let full = dir.path().join("full.mcap");
    let events = session_events();
    write_session(&full, &events, true);
    let mut frames_read = Vec::new();
    for fraction in [0.6, 0.9] {
        let cut = dir.path().join(format!("cut{fraction}.mcap"));
        write_cut(&full, &cut, fraction);
        let recording = read_recording(&cut).expect("a cut file with complete chunks reads");
        assert!(recording.truncated);
        let warning = recording.warning.expect("a warning");
        assert!(warning.contains("cut off"), "{warning}");
        assert_eq!(recording.session, events.info);
        assert_eq!(recording.outcome, None, "the outcome is written last");
        // What was read is a prefix of what was written.
        assert!(recording.frames.len() < CYCLES);
        for (read, (_, written)) in recording.frames.iter().zip(&events.frames) {
            assert_eq!(read.frame.depth, written.depth);
        }
        assert_eq!(recording.steps[..], events.steps[..recording.steps.len()]);
        assert!(recording_info(&cut).expect("info").truncated);
        frames_read.push(recording.frames.len());
    }
    assert!(frames_read[0] <= frames_read[1] && frames_read[1] >= 1, "{frames_read:?}");
}

#[test]
fn a_killed_recorder_leaves_a_readable_prefix() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("killed.mcap");
    let events = session_events();
    write_session(&path, &events, false);
    let recording = read_recording(&path).expect("readable");
    assert!(recording.truncated);
    assert_eq!(recording.frames.len(), CYCLES, "every step was flushed");
    assert_eq!(recording.steps, events.steps);
    assert_eq!(recording.outcome, None);
}

#[test]
fn a_file_cut_in_the_summary_has_all_messages() {
    let dir = tempfile::tempdir().expect("tempdir");
    let full = dir.path().join("full.mcap");
    let events = session_events();
    write_session(&full, &events, true);
    let cut = dir.path().join("cut.mcap");
    let bytes = std::fs::read(&full).expect("read");
    std::fs::write(&cut, &bytes[..bytes.len() - 30]).expect("write");
    let recording = read_recording(&cut).expect("readable");
    assert!(recording.truncated);
    assert!(recording.warning.expect("warning").contains("all recorded messages are present"));
    assert_eq!(recording.outcome, Some(events.outcome));
}

#[test]
fn a_file_without_a_complete_chunk_is_refused_with_a_one_line_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let full = dir.path().join("full.mcap");
    write_session(&full, &session_events(), true);
    let bytes = std::fs::read(&full).expect("read");
    // Magic + header record, then the first bytes of the metadata record.
    for cut in [0, 5, 8, 30, 60] {
        let path = dir.path().join(format!("cut{cut}.mcap"));
        std::fs::write(&path, &bytes[..cut]).expect("write");
        match read_recording(&path) {
            Err(Error::File { path: p, message }) => {
                assert_eq!(p, path);
                assert!(!message.contains('\n'), "{message}");
                assert!(message.contains("no complete chunk") || message.contains("not an MCAP"), "{message}");
            }
            other => panic!("cut at {cut}: expected a file error, got {other:?}"),
        }
        assert!(recording_info(&path).is_err());
    }
}

#[test]
fn hostile_lengths_and_garbage_are_errors_not_panics() {
    let dir = tempfile::tempdir().expect("tempdir");
    let full = dir.path().join("full.mcap");
    write_session(&full, &session_events(), true);
    let bytes = std::fs::read(&full).expect("read");
    // After the magic, the header record's length field: claim 2^62 bytes.
    let mut hostile = bytes.clone();
    hostile[9..17].copy_from_slice(&(1u64 << 62).to_le_bytes());
    let path = dir.path().join("hostile.mcap");
    std::fs::write(&path, &hostile).expect("write");
    assert!(read_recording(&path).is_err());
    // Flip bytes all over the file: every outcome is a result, never a panic or a hang.
    for position in (9..bytes.len()).step_by(bytes.len() / 50) {
        let mut damaged = bytes.clone();
        damaged[position] ^= 0xa5;
        std::fs::write(&path, &damaged).expect("write");
        let _ = read_recording(&path);
        let _ = recording_info(&path);
    }
    // Not an MCAP file at all.
    std::fs::write(&path, b"PLY\nformat ascii 1.0\n").expect("write");
    assert!(matches!(read_recording(&path), Err(Error::File { .. })));
}
