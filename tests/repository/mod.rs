//! The repository stands on its own (issue 17, item 1): no tracked text refers to a folder beside
//! the clone (`../shared`) or to a data file by an absolute path. System paths (`/dev/null`,
//! `/tmp`, `/var/tmp` caches, fonts under `/usr/share`) are fine.

use crate::support::repo_path;
use std::path::{Path, PathBuf};

/// Folders that are not the project's sources (build outputs, recordings, evaluation output).
const SKIPPED_DIRS: [&str; 5] = [".git", "target", "recordings", "out", ".cargo"];
/// Absolute prefixes a file may name.
const SYSTEM_PREFIXES: [&str; 6] = ["/dev/", "/tmp/", "/var/tmp/", "/usr/share/", "/proc/", "/etc/"];
/// Endings of the files the project reads as data.
const DATA_ENDINGS: [&str; 12] = [".stl", ".obj", ".ply", ".png", ".mcap", ".rrd", ".urdf", ".json", ".toml", ".dat", ".msg", ".mtl"];

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().map(Result::unwrap) {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if entry.file_type().unwrap().is_dir() {
            if !SKIPPED_DIRS.contains(&name.as_str()) {
                files(&path, out);
            }
        } else {
            out.push(path);
        }
    }
}

/// The absolute paths to data files a text names (a path starts after a space, quote, `(`, `=`
/// or a line start).
fn absolute_data_paths(text: &str) -> Vec<String> {
    let starts = text.match_indices('/').filter(|&(i, _)| i == 0 || b" \t\n\"'`(=".contains(&text.as_bytes()[i - 1]));
    starts
        .map(|(i, _)| {
            let end = text[i..].find(|c: char| c.is_whitespace() || "\"'`),;".contains(c)).map_or(text.len(), |e| i + e);
            text[i..end].trim_end_matches(['.', ':']).to_string()
        })
        .filter(|path| path.len() > 1 && path[1..].contains('/'))
        .filter(|path| !SYSTEM_PREFIXES.iter().any(|p| path.starts_with(p)))
        .filter(|path| path.contains("/data/") || DATA_ENDINGS.iter().any(|e| path.to_lowercase().ends_with(e)))
        .collect()
}

#[test]
fn no_file_refers_to_a_folder_beside_the_clone_or_to_data_by_an_absolute_path() {
    let root = repo_path("");
    let mut all = Vec::new();
    files(&root, &mut all);
    assert!(all.len() > 100, "the walk found the repository's files ({})", all.len());
    let mut offences = Vec::new();
    for path in &all {
        let bytes = std::fs::read(path).unwrap();
        // Text, and the text parts of binary files (an MCAP's metadata, an .rrd's strings).
        let text = String::from_utf8_lossy(&bytes);
        let relative = path.strip_prefix(&root).unwrap().display().to_string();
        if relative == "tests/repository/mod.rs" || relative == ".gitignore" {
            continue; // it names what it looks for; a `/` there anchors a pattern at the root
        }
        if text.contains("../shared") {
            offences.push(format!("{relative}: ../shared"));
        }
        offences.extend(absolute_data_paths(&text).into_iter().map(|p| format!("{relative}: {p}")));
    }
    assert!(offences.is_empty(), "files outside the repository are referred to:\n{}", offences.join("\n"));
}

#[test]
fn the_check_sees_what_it_looks_for() {
    assert_eq!(absolute_data_paths("mesh = \"/work/shared/data/ycb/048_hammer.stl\""), ["/work/shared/data/ycb/048_hammer.stl"]);
    assert_eq!(absolute_data_paths("see /home/me/scenes/x.toml."), ["/home/me/scenes/x.toml"], "a trailing full stop is not part of it");
    assert_eq!(absolute_data_paths("see (/home/me/scenes/x.toml)"), ["/home/me/scenes/x.toml"]);
    assert!(absolute_data_paths("> /dev/null; /tmp/x.mcap /var/tmp/venv/bin/rerun, /usr/share/fonts/a.ttf").is_empty());
    assert!(absolute_data_paths("data/ycb/x.stl and ./scenarios/a.toml and a/b").is_empty(), "relative paths are fine");
}
