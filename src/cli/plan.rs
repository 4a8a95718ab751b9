//! `inhand plan --scenario FILE [--json]`: the plan of Algorithm 3 for a scenario.

use crate::planner::{in_hand_path, Plan, PlanRequest, PushMotion};
use crate::scenario::Scenario;
use crate::{Error, Result};
use serde_json::{json, Value};
use std::path::PathBuf;

/// Arguments of `inhand plan`.
#[derive(Debug, clap::Args)]
pub(super) struct PlanArgs {
    /// The scenario TOML file.
    #[arg(long)]
    scenario: PathBuf,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    json: bool,
}

pub(super) fn run(args: &PlanArgs) -> Result<i32> {
    let scenario = Scenario::load(&args.scenario)?;
    let cloud = scenario.object.cloud()?;
    tracing::info!(points = cloud.len(), "object cloud loaded");
    let request = PlanRequest {
        cloud: &cloud,
        coverage: scenario.object.coverage,
        initial: scenario.grasp,
        goal: scenario.goal,
        avoid: &[],
    };
    match in_hand_path(&request, &scenario.planner) {
        Ok(plan) => {
            if args.json {
                super::print_json(&plan_json(&plan));
            } else {
                print_text(&scenario, &plan);
            }
            Ok(0)
        }
        Err(Error::Infeasible(why)) => {
            if args.json {
                super::print_json(&json!({
                    "schema_version": 1, "feasible": false, "reason": why.reason(), "detail": why.to_string(),
                }));
            } else {
                super::write_stdout(&format!("{}: no plan: {why}\n", scenario.name));
            }
            Ok(2)
        }
        Err(e) => Err(e),
    }
}

/// The plan in the JSON interface of the `plan` command.
pub(crate) fn plan_json(plan: &Plan) -> Value {
    let pushes: Vec<Value> = plan
        .pushes
        .iter()
        .map(|push| {
            let (kind, rotation, translation) = match push.motion {
                PushMotion::Rotation(r) => ("rotation", json!(r), Value::Null),
                PushMotion::Translation(t) => ("translation", Value::Null, json!([t.x, t.y])),
            };
            let point = push.point.point_object;
            let direction = push.direction_object(&plan.plane);
            json!({
                "kind": kind,
                "push_point": [point.x, point.y, point.z],
                "push_direction": [direction.x, direction.y, direction.z],
                "rotation": rotation,
                "translation": translation,
            })
        })
        .collect();
    json!({
        "schema_version": 1,
        "feasible": true,
        "pushes": pushes,
        "translations": plan.translations.iter().map(|t| json!([t.x, t.y])).collect::<Vec<_>>(),
        "rotations": plan.rotations,
        "final_contact": [plan.final_grasp.contact.x, plan.final_grasp.contact.y],
        "final_angle": plan.final_grasp.angle,
    })
}

fn print_text(scenario: &Scenario, plan: &Plan) {
    use std::fmt::Write;
    let mut text = String::new();
    let (f, g) = (&plan.final_grasp, &plan.goal);
    let _ = writeln!(
        text,
        "{}: {} push(es), final contact ({:.4}, {:.4}) m, final angle {:.3} rad (goal ({:.4}, {:.4}), {:.3})",
        scenario.name, plan.pushes.len(), f.contact.x, f.contact.y, f.angle, g.contact.x, g.contact.y, g.angle
    );
    for (i, push) in plan.pushes.iter().enumerate() {
        let p = push.point.point_object;
        let u = push.direction_object(&plan.plane);
        let what = match push.motion {
            PushMotion::Rotation(r) => format!("rotate the finger by {r:+.3} rad"),
            PushMotion::Translation(t) => format!("slide the contact by ({:+.4}, {:+.4}) m", t.x, t.y),
        };
        let _ = writeln!(
            text,
            "  {}. {what}: push at ({:.4}, {:.4}, {:.4}) along ({:+.3}, {:+.3}, {:+.3})",
            i + 1, p.x, p.y, p.z, u.x, u.y, u.z
        );
    }
    super::write_stdout(&text);
}
