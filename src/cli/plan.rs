//! `inhand plan --scenario FILE [--json] [--rrd FILE]`: the plan for a scenario (the greedy
//! Algorithm 3, then the lattice search), or why there is none.

use crate::geometry::{PlanarGrasp, SlidingPlane};
use crate::planner::{CandidateMotion, Explanation, GoalContact, Plan, PlanTask, Planner, PushMotion};
use crate::scenario::Scenario;
use crate::{Error, Infeasible, Result};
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
    /// Draw the slice, its borders and normals, and the plan or the rejected candidates into a
    /// Rerun recording.
    #[arg(long, value_name = "FILE")]
    rrd: Option<PathBuf>,
}

pub(super) fn run(args: &PlanArgs) -> Result<i32> {
    let scenario = Scenario::load(&args.scenario)?;
    let cloud = scenario.object.cloud()?;
    tracing::info!(points = cloud.len(), "object cloud loaded");
    let mut planner = Planner::new(cloud, scenario.object.coverage, scenario.planner.clone())?;
    let request = PlanTask { initial: scenario.grasp, goal: scenario.goal, tolerance: None, pusher_side: None, admissibility: None };
    let outcome = planner.plan(&request);
    if let Some(path) = &args.rrd {
        draw(&mut planner, &scenario, path, &outcome)?;
    }
    match outcome {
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
                let mut out = json!({
                    "schema_version": 1, "feasible": false, "reason": why.reason(), "detail": why.to_string(),
                });
                if let Infeasible::NoPlan(explanation) = &why {
                    out["explanation"] = explanation.to_json();
                }
                super::print_json(&out);
            } else {
                super::write_stdout(&format!("{}: no plan: {why}\n", scenario.name));
                if let Infeasible::NoPlan(explanation) = &why {
                    super::write_stdout(&explanation_text(explanation));
                }
            }
            Ok(2)
        }
        Err(e) => Err(e),
    }
}

/// Writes the `--rrd` drawing of the outcome (an error that is not a verdict draws nothing).
fn draw(planner: &mut Planner, scenario: &Scenario, path: &std::path::Path, outcome: &Result<Plan>) -> Result<()> {
    let drawn = match outcome {
        Ok(plan) => Ok(plan),
        Err(Error::Infeasible(Infeasible::NoPlan(explanation))) => Err(explanation.as_ref()),
        Err(_) => return Ok(()),
    };
    let plane = SlidingPlane::new(scenario.grasp.contact, &scenario.grasp.closing_axis)?;
    let goal_contact = match scenario.goal.contact {
        GoalContact::Offset(offset) => offset,
        GoalContact::Contact(p) => plane.project(&p),
    };
    let initial = PlanarGrasp::new(nalgebra::Vector2::zeros(), scenario.grasp.angle);
    let goal = PlanarGrasp::new(goal_contact, scenario.goal.angle);
    let context = planner.context(&scenario.grasp.contact, &scenario.grasp.closing_axis)?;
    crate::record::write_plan_rrd(path, &context, &initial, &goal, drawn)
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
        "search": plan.search.name(),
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
        "{}: {} push(es) by the {} search, final contact ({:.4}, {:.4}) m, final angle {:.3} rad (goal ({:.4}, {:.4}), {:.3})",
        scenario.name, plan.pushes.len(), plan.search.name(), f.contact.x, f.contact.y, f.angle, g.contact.x, g.contact.y, g.angle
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

/// The candidates the search rejected where it ended, one line each, grouped by rule.
fn explanation_text(explanation: &Explanation) -> String {
    use std::fmt::Write;
    let mut text = String::new();
    if !explanation.greedy_detail.is_empty() {
        let _ = writeln!(text, "  greedy search: {}", explanation.greedy_detail);
    }
    for candidate in &explanation.candidates {
        let what = match candidate.motion {
            CandidateMotion::Translation(d) => format!("slide along ({:+.3}, {:+.3})", d.x, d.y),
            CandidateMotion::Rotation(r) => format!("rotate by {r:+.3} rad"),
        };
        let detail = candidate.rejection.detail.as_deref().map(|d| format!(": {d}")).unwrap_or_default();
        let _ = writeln!(text, "  {what}: rejected by {}{detail}", candidate.rejection.rule.name());
    }
    text
}
