//! The scenario file of one evaluation run: the object's scenario with a drawn task's grasp and
//! goal and a slip level. It is written beside the results, so that
//! `inhand run --scenario tasks/<file> --seed S [--open-loop]` repeats any run exactly.

use super::tasks::EvalTask;
use super::Lab;
use crate::session::PlanOn;
use crate::{Error, Result};
use std::path::Path;
use toml::{Table, Value};

/// The keys of `[object]` that name files, relative to the scenario's folder.
const OBJECT_FILE_KEYS: [&str; 5] = ["mesh", "cloud", "depth", "intrinsics", "mask"];

/// The TOML of the scenario at `path` (whose text is `text`) with `task` as its `[grasp]` and
/// `[goal]`, the push errors `[sim] slip` and `rotation_slip` both set to `slip`, `[perception]
/// plan_on` set to `plan_on`, the keys of `lab` ([`Lab::apply`]), and its object's files named by
/// absolute paths (so the file works from any folder).
pub fn task_scenario_toml(text: &str, path: &Path, name: &str, task: &EvalTask, (slip, plan_on, lab): (f64, PlanOn, Lab)) -> Result<String> {
    let mut table: Table = toml::from_str(text).map_err(|e| Error::file(path, e.message().replace('\n', " ")))?;
    let folder = std::path::absolute(path.parent().unwrap_or(Path::new("."))).map_err(|e| Error::io(path, e))?;
    if let Some(Value::Table(object)) = table.get_mut("object") {
        for key in OBJECT_FILE_KEYS {
            if let Some(Value::String(file)) = object.get_mut(key) {
                if Path::new(file.as_str()).is_relative() {
                    *file = folder.join(file.as_str()).display().to_string();
                }
            }
        }
    }
    let grasp = &task.grasp;
    table.insert("name".into(), Value::String(name.into()));
    table.insert(
        "grasp".into(),
        Value::Table(Table::from_iter([
            ("contact".to_string(), floats(grasp.contact.iter())),
            ("closing_axis".to_string(), floats(grasp.closing_axis.iter())),
            ("angle".to_string(), Value::Float(grasp.angle)),
        ])),
    );
    table.insert(
        "goal".into(),
        Value::Table(Table::from_iter([
            ("offset".to_string(), floats(task.goal_offset.iter())),
            ("angle".to_string(), Value::Float(task.goal_angle)),
        ])),
    );
    let sim = subtable(&mut table, "sim").map_err(|why| Error::file(path, why))?;
    sim.insert("slip".into(), Value::Float(slip));
    sim.insert("rotation_slip".into(), Value::Float(slip));
    let perception = subtable(&mut table, "perception").map_err(|why| Error::file(path, why))?;
    perception.insert("plan_on".into(), Value::String(plan_on.as_str().into()));
    lab.apply(&mut table).map_err(|why| Error::file(path, why))?;
    let header = format!(
        "# Task {} ({:?}) of `inhand eval` on {}, slip {slip}, {} lab.\n",
        task.index,
        task.kind,
        path.display(),
        lab.as_str()
    );
    let body = toml::to_string(&table).map_err(|e| Error::file(path, format!("cannot write the task scenario: {e}")))?;
    Ok(header + &body)
}

/// `table[key]` as a table, created empty when missing; refused (saying which) when the key
/// holds anything else.
pub(super) fn subtable<'a>(table: &'a mut Table, key: &str) -> std::result::Result<&'a mut Table, String> {
    match table.entry(key).or_insert_with(|| Value::Table(Table::new())) {
        Value::Table(inner) => Ok(inner),
        _ => Err(format!("[{key}] must be a table")),
    }
}

fn floats<'a>(values: impl Iterator<Item = &'a f64>) -> Value {
    Value::Array(values.map(|&v| Value::Float(v)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::tasks::TaskKind;
    use crate::geometry::ObjectGrasp;
    use crate::planner::GoalContact;
    use crate::scenario::Scenario;
    use nalgebra::{Point3, Unit, Vector2, Vector3};

    #[test]
    fn the_task_file_parses_to_the_task_with_absolute_object_paths() {
        let original = "name = \"m\"\n[object]\nmesh = \"meshes/m.stl\"\n[grasp]\ncontact = [0.0, 0.0, 0.0]\nclosing_axis = [0.0, 0.0, -1.0]\nangle = 0.0\n[goal]\noffset = [0.01, 0.0]\nangle = 0.0\n[sim]\nslip = 0.1\n";
        let task = EvalTask {
            index: 2,
            kind: TaskKind::TranslationAndRotation,
            grasp: ObjectGrasp { contact: Point3::new(0.01, -0.02, 0.03), closing_axis: Unit::new_normalize(-Vector3::z()), angle: 0.4 },
            goal_offset: Vector2::new(0.05, -0.01),
            goal_angle: -0.3,
        };
        let text = task_scenario_toml(original, Path::new("/tmp/objects/m.toml"), "m_task2", &task, (0.3, PlanOn::Model, Lab::Realistic)).unwrap();
        let scenario = Scenario::parse(&text, Path::new("/tmp/elsewhere/tasks/m_task2.toml")).unwrap();
        assert_eq!(scenario.name, "m_task2");
        assert_eq!(scenario.grasp, task.grasp);
        assert_eq!(scenario.goal.contact, GoalContact::Offset(task.goal_offset));
        assert_eq!(scenario.goal.angle, -0.3);
        assert_eq!((scenario.sim.slip, scenario.sim.rotation_slip), (0.3, 0.3));
        assert_eq!(scenario.object.source, crate::scenario::ObjectSource::Mesh("/tmp/objects/meshes/m.stl".into()));
        assert_eq!(scenario.perception.plan_on, PlanOn::Model, "the baseline's choice is written, not the default");
        let perceived = task_scenario_toml(original, Path::new("/tmp/objects/m.toml"), "m_task2", &task, (0.3, PlanOn::Perceived, Lab::Ideal)).unwrap();
        let ideal = Scenario::parse(&perceived, Path::new("/t.toml")).unwrap();
        assert_eq!(ideal.perception.plan_on, PlanOn::Perceived);
        // The lab's keys are written into the file; the realistic lab's are the defaults.
        assert_eq!((ideal.camera.render_arms, ideal.sim.push_friction), (false, f64::INFINITY));
        assert_eq!((scenario.camera.render_arms, scenario.sim.push_friction), (true, 0.3));
    }
}
