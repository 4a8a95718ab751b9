//! `inhand plan`: every shipped scenario plans; JSON follows the interface; exit codes 0/1/2.

use crate::support::{inhand, repo_path};

#[test]
fn every_shipped_scenario_is_accepted_by_plan() {
    let dir = repo_path("scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let (code, stdout, stderr) = inhand(&["plan", "--scenario", path.to_str().unwrap(), "--json"]);
            assert_eq!(code, 0, "{}: {stderr}", path.display());
            let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
            assert_eq!(json["schema_version"], 1);
            assert_eq!(json["feasible"], true);
            count += 1;
        }
    }
    assert!(count >= 4);
}

#[test]
fn plan_json_matches_the_interface() {
    let scenario = repo_path("scenarios/paper_spatula.toml");
    let (code, stdout, _) = inhand(&["plan", "--scenario", scenario.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let pushes = json["pushes"].as_array().unwrap();
    assert_eq!(pushes[0]["kind"], "rotation");
    assert!(pushes[0]["translation"].is_null());
    assert_eq!(pushes[1]["kind"], "translation");
    assert!(pushes[1]["rotation"].is_null());
    let direction: Vec<f64> = serde_json::from_value(pushes[1]["push_direction"].clone()).unwrap();
    assert!((direction.iter().map(|c| c * c).sum::<f64>() - 1.0).abs() < 1e-9, "unit push direction");
    assert_eq!(pushes[1]["push_point"].as_array().unwrap().len(), 3);
    let translations = json["translations"].as_array().unwrap();
    let rotations = json["rotations"].as_array().unwrap();
    assert_eq!(rotations.len(), translations.len() + 1);
    let final_contact: Vec<f64> = serde_json::from_value(json["final_contact"].clone()).unwrap();
    assert!((final_contact[0] - 0.05).abs() < 1e-9 && final_contact[1].abs() < 1e-9);
}

#[test]
fn plan_exit_codes_say_infeasible_or_invalid() {
    let regrasp = repo_path("tests/fixtures/regrasp_needed.toml");
    let (code, stdout, _) = inhand(&["plan", "--scenario", regrasp.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2);
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["feasible"], false);
    assert_eq!(json["reason"], "regrasp_needed");

    let off = repo_path("tests/fixtures/goal_off_object.toml");
    let (code, stdout, _) = inhand(&["plan", "--scenario", off.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2);
    assert!(stdout.contains("\"reason\":\"goal_off_object\""), "{stdout}");

    for bad in ["tests/fixtures/bad_syntax.toml", "tests/fixtures/missing_mesh.toml", "tests/fixtures/nan_contact.toml"] {
        let path = repo_path(bad);
        let (code, stdout, stderr) = inhand(&["plan", "--scenario", path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 1, "{bad}: {stderr}");
        assert!(stdout.is_empty());
        assert_eq!(stderr.trim().lines().count(), 1, "one-line error for {bad}: {stderr}");
        assert!(stderr.contains(".toml") || stderr.contains("missing.stl"), "the error names the file: {stderr}");
    }
    let (code, _, _) = inhand(&["plan", "--scenario", "/nonexistent.toml"]);
    assert_eq!(code, 1);
}

#[test]
fn a_corrupt_mesh_is_a_one_line_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("broken.stl");
    std::fs::write(&mesh, b"solid nothing\nfacet normal 0 0 1\nouter loop\nvertex 0 0").unwrap();
    let scenario = dir.path().join("broken.toml");
    let text = std::fs::read_to_string(repo_path("scenarios/paper_plug_box.toml")).unwrap();
    let start = text.find("[object]").unwrap();
    let end = text[start + 1..].find("\n[").map_or(text.len(), |e| e + start + 1);
    let text = format!("{}[object]\nmesh = \"broken.stl\"\n{}", &text[..start], &text[end..]);
    std::fs::write(&scenario, text).unwrap();
    let (code, _, stderr) = inhand(&["plan", "--scenario", scenario.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("broken.stl"), "{stderr}");
}

/// A grasp on the YCB spatula's handle whose slide towards the handle's end no push realises
/// from there (the greedy and the lattice search both fail).
fn spatula_without_a_plan(dir: &std::path::Path) -> std::path::PathBuf {
    let mesh = repo_path("data/ycb/033_spatula.stl");
    let text = format!(
        "name = \"spatula_no_plan\"\n[object]\nmesh = {:?}\n[grasp]\ncontact = [-0.10, -0.062, 0.02]\nclosing_axis = [0.0, 0.0, -1.0]\nangle = -1.31\n[goal]\noffset = [-0.0386, -0.0103]\nangle = -1.31\n",
        mesh.to_str().unwrap()
    );
    let path = dir.join("spatula_no_plan.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn no_plan_is_explained_in_the_json_and_drawn_in_the_rrd() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = spatula_without_a_plan(dir.path());
    let rrd = dir.path().join("why.rrd");
    let (code, stdout, stderr) = inhand(&["plan", "--scenario", scenario.to_str().unwrap(), "--json", "--rrd", rrd.to_str().unwrap()]);
    assert_eq!(code, 2, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["feasible"], false);
    assert_eq!(json["reason"], "infeasible", "{json}");
    let explanation = &json["explanation"];
    assert_eq!(explanation["exhausted"], true);
    let candidates = explanation["candidates"].as_array().unwrap();
    assert!(!candidates.is_empty());
    let rules = ["eta", "normal_away", "no_border", "border_unobserved", "approach_blocked", "near_gripper", "unreachable", "fingertip_leaves_slice", "finger_body_collides", "sweep_collides"];
    assert!(candidates.iter().all(|c| rules.contains(&c["rule"].as_str().unwrap())), "{candidates:?}");
    let info = inhand::record::rrd_info(&rrd).expect("the drawing decodes");
    let holds = |entity: &str, archetype: &str| info.entities.get(entity).is_some_and(|e| e.archetypes.iter().any(|a| a.contains(archetype)));
    assert!(holds("/plane/slice/support", "Points2D"), "{:?}", info.entities.keys());
    assert!(holds("/plane/slice/border_normals", "Arrows2D"));
    assert!(holds("/plane/explanation/candidates", "Arrows2D"));
    assert!(holds("/summary", "TextDocument"));
}

#[test]
fn a_plan_is_drawn_with_its_path_and_pushes() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("plan.rrd");
    let scenario = repo_path("scenarios/paper_spatula.toml");
    let (code, _, stderr) = inhand(&["plan", "--scenario", scenario.to_str().unwrap(), "--rrd", rrd.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let info = inhand::record::rrd_info(&rrd).expect("the drawing decodes");
    for entity in ["/plane/plan/path", "/plane/plan/pushes", "/plane/plan/fingers", "/plane/start", "/plane/goal"] {
        assert!(info.entities.contains_key(entity), "{entity} missing: {:?}", info.entities.keys());
    }
    assert!(!info.entities.contains_key("/plane/explanation/candidates"));
}
