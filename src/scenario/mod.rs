//! Scenario files: the TOML that names an object, an initial grasp c0 and a desired grasp cd
//! (other tools write these files: the required keys are a stable interface).
//!
//! ```toml
//! name = "hammer"
//! [object]
//! mesh = "048_hammer.stl"          # or cloud = "x.ply", or shape = "hammer"; relative to this file
//! [grasp]
//! contact = [-0.0349, -0.0185, 0.0263]  # p̃0, object frame, metres
//! closing_axis = [0.0, 0.0, -1.0]       # z̃, from this fingertip towards the other one
//! angle = 0.0                            # α0, radians
//! [goal]
//! offset = [-0.0133, -0.0315]            # p_d − p0 in the sliding plane, or contact = [x, y, z]
//! angle = -0.29                          # α_d
//! [planner]                              # optional, paper defaults
//! ```

mod object;

pub use object::{ObjectSource, ObjectSpec};

use crate::geometry::ObjectGrasp;
use crate::planner::{Goal, GoalContact, PlannerConfig};
use crate::{Error, Result};
use nalgebra::{Point3, Unit, Vector2, Vector3};
use serde::Deserialize;
use std::path::{Path, PathBuf};


/// A parsed, validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario's name.
    pub name: String,
    /// The file it came from.
    pub path: PathBuf,
    /// The object, with paths resolved against the scenario's folder.
    pub object: ObjectSpec,
    /// c0 in the object frame.
    pub grasp: ObjectGrasp,
    /// cd.
    pub goal: Goal,
    /// Planner parameters (paper defaults unless given).
    pub planner: PlannerConfig,
    /// The simulated camera (`[camera]`).
    pub camera: crate::sim::CameraConfig,
    /// The robot (`[robot]`).
    pub robot: crate::control::RobotConfig,
    /// The simulator's errors (`[sim]`).
    pub sim: crate::sim::SimConfig,
    /// Deliberate faults of the simulated lab (`[faults]`; none by default).
    pub faults: crate::sim::Faults,
    /// The perception pipeline of a session (`[perception]`).
    pub perception: crate::session::PerceptionConfig,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    object: object::ObjectTable,
    grasp: GraspTable,
    goal: GoalTable,
    #[serde(default)]
    planner: PlannerConfig,
    #[serde(default)]
    camera: crate::sim::CameraConfig,
    #[serde(default)]
    robot: crate::control::RobotConfig,
    #[serde(default)]
    sim: crate::sim::SimConfig,
    #[serde(default)]
    faults: crate::sim::Faults,
    #[serde(default)]
    perception: crate::session::PerceptionConfig,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GraspTable {
    contact: [f64; 3],
    closing_axis: [f64; 3],
    angle: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalTable {
    offset: Option<[f64; 2]>,
    contact: Option<[f64; 3]>,
    angle: f64,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self> {
        crate::files::check_size(path, crate::files::MAX_TEXT_BYTES, "a scenario")?;
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses scenario text; `path` names it in errors and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| Error::file(path, toml_error_line(text, &e)))?;
        let base = path.parent().unwrap_or(Path::new("."));
        let invalid = |message: String| Error::file(path, message);
        let contact = Point3::from(file.grasp.contact);
        let axis = Vector3::from(file.grasp.closing_axis);
        if !contact.iter().chain(axis.iter()).all(|c| c.is_finite()) || !file.grasp.angle.is_finite() {
            return Err(invalid("[grasp] values must be finite".into()));
        }
        let closing_axis = Unit::try_new(axis, 1e-12)
            .ok_or_else(|| invalid("[grasp] closing_axis must not be the zero vector".into()))?;
        let goal_contact = match (file.goal.offset, file.goal.contact) {
            (Some(offset), None) => GoalContact::Offset(Vector2::from(offset)),
            (None, Some(contact)) => GoalContact::Contact(Point3::from(contact)),
            _ => return Err(invalid("[goal] needs exactly one of `offset` and `contact`".into())),
        };
        let finite_goal = match goal_contact {
            GoalContact::Offset(v) => v.iter().all(|c| c.is_finite()),
            GoalContact::Contact(p) => p.iter().all(|c| c.is_finite()),
        };
        if !finite_goal || !file.goal.angle.is_finite() {
            return Err(invalid("[goal] values must be finite".into()));
        }
        file.planner.validate().map_err(|e| invalid(e.to_string()))?;
        file.robot.validate().map_err(|e| invalid(e.to_string()))?;
        file.sim.validate().map_err(|e| invalid(e.to_string()))?;
        file.faults.validate().map_err(|e| invalid(e.to_string()))?;
        Ok(Self {
            name: file.name,
            path: path.to_path_buf(),
            object: ObjectSpec::from_table(file.object, base).map_err(invalid)?,
            grasp: ObjectGrasp { contact, closing_axis, angle: file.grasp.angle },
            goal: Goal { contact: goal_contact, angle: file.goal.angle },
            planner: file.planner,
            camera: file.camera,
            robot: file.robot,
            sim: file.sim,
            faults: file.faults,
            perception: file.perception,
        })
    }
}

/// A TOML error on one line: the message and where it is.
fn toml_error_line(text: &str, error: &toml::de::Error) -> String {
    let message = error.message().trim().replace('\n', " ");
    match error.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("line {line}: {message}")
        }
        None => message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
name = "box"
[object]
shape = "plug_box"
[grasp]
contact = [0.0, 0.0, 0.0125]
closing_axis = [0.0, 0.0, -1.0]
angle = 0.0
[goal]
offset = [0.02, 0.0]
angle = 0.0
"#;

    #[test]
    fn minimal_scenario_parses_with_paper_defaults() {
        let s = Scenario::parse(MINIMAL, Path::new("/tmp/x.toml")).unwrap();
        assert_eq!(s.planner, PlannerConfig::default());
        assert_eq!(s.goal.contact, GoalContact::Offset(Vector2::new(0.02, 0.0)));
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let bad = MINIMAL.replace("angle = 0.0\n[goal]", "angel = 0.0\n[goal]");
        let e = Scenario::parse(&bad, Path::new("/tmp/x.toml")).unwrap_err().to_string();
        assert!(e.starts_with("/tmp/x.toml: line "), "{e}");
        assert!(!e.contains('\n'), "{e}");
        let both = MINIMAL.replace("offset = [0.02, 0.0]", "offset = [0.02, 0.0]\ncontact = [0.0, 0.0, 0.0]");
        assert!(Scenario::parse(&both, Path::new("x.toml")).is_err());
        let zero = MINIMAL.replace("[0.0, 0.0, -1.0]", "[0.0, 0.0, 0.0]");
        assert!(Scenario::parse(&zero, Path::new("x.toml")).unwrap_err().to_string().contains("closing_axis"));
    }
}
